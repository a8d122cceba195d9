"""MuJoCo execution: environment, observations as data, policy protocol + model cards, metrics, runner.

Modules (one concern each):

* ``config``  — typed SimConfig (rates, falls, reset noise, contact threshold, DR ranges);
* ``scene``   — the MuJoCo scene of a scenario (robot + terrain + objects + carry welds);
* ``env``     — ``MujocoEnv`` (reset, step, step_kinematic, push, attach/detach, randomize, state);
* ``state``   — ``SimState``, the privileged state read from MjData;
* ``batch``   — ``BatchEnv``, N environments on a thread pool;
* ``command`` — ``CommandFrame`` (15-D command, phases, hand targets, IK posture), channel names;
* ``observations`` — named terms, paper layouts, ``ObservationBuilder`` with history;
* ``card``    — ``ModelCard`` (policy.yaml) and its binding to a robot;
* ``policy``  — the ``Policy`` protocol, ``Privileged``, ``Controller``;
* ``loaders`` — TorchScript / ONNX checkpoints with a card;
* ``builtin`` — ``hold`` and ``replay``; ``registry`` — policy names (``expert`` from strider_plan.experts);
* ``sources`` — command streams (the command generator adapter, a scripted stand-in);
* ``metrics`` — the run's JSON; ``runner`` — ``strider-plan run``; ``render``/``plot`` — video, Fig. 5.
"""
