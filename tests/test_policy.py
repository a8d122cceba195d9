"""Policy protocol, model cards, TorchScript / ONNX loaders, built-ins and the name registry."""

from pathlib import Path

import numpy as np
import onnx
import pytest
import torch
from onnx import TensorProto, helper, numpy_helper

from strider_plan.robots import load_robot_config
from strider_plan.scenario import parse_scenario
from strider_plan.sim.card import CARD_FILE, CardError, ModelCard, ObsSection
from strider_plan.sim.command import CommandFrame
from strider_plan.sim.env import MujocoEnv
from strider_plan.sim.loaders import OnnxPolicy, TorchScriptPolicy, load_policy
from strider_plan.sim.observations import PAPER_ACTOR_TERMS, PAPER_HISTORY
from strider_plan.sim.policy import Controller, Policy
from strider_plan.sim.registry import register_policy, resolve_policy
from strider_plan.sim.runner import RunOptions, run

CFG = load_robot_config("g1")
N_ACTOR = 6 * 98


def paper_card(fmt, file, **kw) -> ModelCard:
    d = dict(name="t", role="lower", format=fmt, file=file, joints="lower", observation=ObsSection.from_specs(PAPER_ACTOR_TERMS, PAPER_HISTORY))
    d.update(kw)
    return ModelCard(**d)


def save_torchscript(path: Path, n_in: int, n_out: int, seed: int = 0) -> torch.nn.Module:
    torch.manual_seed(seed)
    net = torch.nn.Sequential(torch.nn.Linear(n_in, 32), torch.nn.Tanh(), torch.nn.Linear(32, n_out))
    ts = torch.jit.trace(net, torch.zeros(1, n_in))
    ts.save(str(path))
    return net


def save_onnx(path: Path, n_in: int, n_out: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """obs (1, n_in) @ W + b with the onnx helper API (no exporter needed)."""
    rng = np.random.default_rng(seed)
    W = rng.normal(size=(n_in, n_out)).astype(np.float32) * 0.01
    b = rng.normal(size=(n_out,)).astype(np.float32)
    graph = helper.make_graph(
        [helper.make_node("MatMul", ["obs", "W"], ["xw"]), helper.make_node("Add", ["xw", "b"], ["action"])],
        "policy",
        [helper.make_tensor_value_info("obs", TensorProto.FLOAT, [1, n_in])],
        [helper.make_tensor_value_info("action", TensorProto.FLOAT, [1, n_out])],
        initializer=[numpy_helper.from_array(W, "W"), numpy_helper.from_array(b, "b")],
    )
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    onnx.checker.check_model(model)
    onnx.save(model, str(path))
    return W, b


@pytest.fixture(scope="module")
def env():
    scen = parse_scenario({"name": "p", "terrain": {"resolution": 0.02, "size": [3.0, 3.0], "origin": [-1.5, -1.5], "features": []}, "tasks": [{"type": "stand", "duration": 2.0}]})
    return MujocoEnv(scen, CFG)


def drive(env, pol: Policy, steps=5):
    ctl = Controller(pol, env.hm)
    s = env.reset()
    ctl.reset(s.t)
    outs = []
    for _ in range(steps):
        idx, q = ctl.act(s, CommandFrame.standing(s.t, CFG.pelvis_height))
        target = s.q_nominal.copy()
        target[idx] = q
        outs.append(ctl.last_action.copy())
        s = env.step(target)
    return outs, ctl


def test_torchscript_policy_with_card_loads_and_runs(tmp_path, env):
    net = save_torchscript(tmp_path / "policy.pt", N_ACTOR, 15)
    paper_card("torchscript", "policy.pt").write(tmp_path / CARD_FILE)
    pol = load_policy(tmp_path, CFG)
    assert isinstance(pol, TorchScriptPolicy) and isinstance(pol, Policy)
    outs, ctl = drive(env, pol)
    obs = ctl.bound.obs.observe(ctl.context(env.state(), CommandFrame.standing(env.time, 0.75)))
    want = net(torch.as_tensor(obs, dtype=torch.float32)[None]).detach().numpy()[0]
    np.testing.assert_allclose(pol.act(obs, None), want, atol=1e-5)
    assert all(o.shape == (15,) for o in outs)


def test_onnx_policy_with_card_loads_and_runs(tmp_path, env):
    W, b = save_onnx(tmp_path / "policy.onnx", N_ACTOR, 15)
    paper_card("onnx", "policy.onnx").write(tmp_path / CARD_FILE)
    pol = load_policy(tmp_path / "policy.onnx", CFG)  # the card beside the weights
    assert isinstance(pol, OnnxPolicy)
    _outs, _ctl = drive(env, pol)
    obs = np.random.default_rng(0).normal(size=N_ACTOR)
    np.testing.assert_allclose(pol.act(obs, None), obs.astype(np.float32) @ W + b, rtol=1e-4, atol=1e-4)


def test_card_with_a_wrong_size_is_refused(tmp_path):
    save_torchscript(tmp_path / "policy.pt", N_ACTOR, 15)
    paper_card("torchscript", "policy.pt", observation=ObsSection.from_specs(PAPER_ACTOR_TERMS, 6).model_copy(update={"size": 500})).write(tmp_path / CARD_FILE)
    with pytest.raises(CardError, match=r"observation.size is 500.*98 x 6 = 588"):
        load_policy(tmp_path, CFG)
    bad_term = ObsSection(history=6, terms=[{"name": "base_ang_vel"}, {"name": "command", "size": 12}])
    paper_card("torchscript", "policy.pt", observation=bad_term).write(tmp_path / CARD_FILE)
    with pytest.raises(CardError, match=r"term 'command'.*size 12.*15"):
        load_policy(tmp_path, CFG)


def test_network_that_wants_another_size_is_refused(tmp_path):
    save_torchscript(tmp_path / "policy.pt", 100, 15)
    paper_card("torchscript", "policy.pt").write(tmp_path / CARD_FILE)
    with pytest.raises(CardError, match=r"size 588.*base_ang_vel:3"):
        load_policy(tmp_path, CFG)
    save_onnx(tmp_path / "policy.onnx", 100, 15)
    paper_card("onnx", "policy.onnx").write(tmp_path / CARD_FILE)
    with pytest.raises(CardError, match=r"input 'obs' has shape \[1, 100\].*\(1, 588\)"):
        load_policy(tmp_path, CFG)
    save_onnx(tmp_path / "policy.onnx", N_ACTOR, 12)
    with pytest.raises(CardError, match=r"returns 12 actions.*15"):
        load_policy(tmp_path, CFG)


def test_wrong_joint_names_and_robot_are_refused(tmp_path):
    save_torchscript(tmp_path / "policy.pt", N_ACTOR, 2)
    paper_card("torchscript", "policy.pt", joints=["left_knee_joint", "left_knee"]).write(tmp_path / CARD_FILE)
    with pytest.raises(CardError, match=r"joints \['left_knee'\] are not joints of robot g1"):
        load_policy(tmp_path, CFG)
    paper_card("torchscript", "policy.pt", joints=["left_knee_joint", "left_elbow_joint"]).write(tmp_path / CARD_FILE)
    with pytest.raises(CardError, match="outside it"):
        load_policy(tmp_path, CFG)
    paper_card("torchscript", "policy.pt", robot="h1").write(tmp_path / CARD_FILE)
    with pytest.raises(CardError, match="robot 'h1'"):
        load_policy(tmp_path, CFG)
    (tmp_path / CARD_FILE).write_text("name: x\nrole: lower\nformat: torchscript\n")
    with pytest.raises(CardError, match="invalid model card"):
        load_policy(tmp_path, CFG)


class _Recurrent(torch.nn.Module):
    """A GRU policy keeping its hidden state in a buffer; reset() zeroes it."""

    def __init__(self, n_in: int, n_out: int) -> None:
        super().__init__()
        torch.manual_seed(0)
        self.cell = torch.nn.GRUCell(n_in, 8)
        self.head = torch.nn.Linear(8, n_out)
        self.register_buffer("h", torch.zeros(1, 8))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        h = self.cell(x, self.h)
        self.h.copy_(h)
        return 0.05 * torch.tanh(self.head(h))

    @torch.jit.export
    def reset(self) -> None:
        self.h.zero_()


LEGGED_GYM_CARD = """
name: velocity_legged_gym_style
role: lower
format: torchscript
file: policy.pt
robot: g1
joints: [left_hip_pitch_joint, left_hip_roll_joint, left_hip_yaw_joint, left_knee_joint, left_ankle_pitch_joint, left_ankle_roll_joint,
         right_hip_pitch_joint, right_hip_roll_joint, right_hip_yaw_joint, right_knee_joint, right_ankle_pitch_joint, right_ankle_roll_joint]
q0: {left_knee_joint: 0.6, right_knee_joint: 0.6}
action_scale: 0.25
pd:
  legs: {kp: 100.0, kd: 2.5}
  "*_ankle_*": {kp: 40.0, kd: 1.0}
sim: {timestep: 0.004, decimation: 5}
observation:
  history: 1
  terms:
    - {name: base_lin_vel, scale: 2.0}
    - {name: base_ang_vel, scale: 0.25}
    - {name: projected_gravity}
    - {name: command, channels: [vx, vy, vyaw], scale: [2.0, 2.0, 0.25]}
    - {name: joint_pos, joints: policy}
    - {name: joint_vel, joints: policy, scale: 0.05}
    - {name: last_action}
    - {name: clock, period: 0.8}
recurrent: true
reset_method: reset
"""


def test_a_velocity_policy_from_elsewhere_is_wrapped_by_its_card(tmp_path):
    n_in = 3 + 3 + 3 + 3 + 12 + 12 + 12 + 2
    torch.jit.script(_Recurrent(n_in, 12)).save(str(tmp_path / "policy.pt"))
    (tmp_path / CARD_FILE).write_text(LEGGED_GYM_CARD)
    pol = load_policy(tmp_path, CFG)
    b = pol.bound
    assert b.obs.size == n_in and b.n_action == 12
    # hidden state lives in the module and is reset by reset()
    x = np.ones(n_in, np.float32)
    seq1 = [pol.act(x, None) for _ in range(3)]
    assert not np.allclose(seq1[0], seq1[2])
    pol.reset()
    np.testing.assert_allclose([pol.act(x, None) for _ in range(3)], seq1, atol=1e-7)
    # run through the runner: its rates, gains and joint subset are applied
    scen = parse_scenario({"name": "lg", "terrain": {"resolution": 0.02, "size": [3.0, 3.0], "origin": [-1.5, -1.5], "features": []}, "tasks": [{"type": "stand", "duration": 0.4}]})
    res = run(scen, RunOptions(lower=str(tmp_path), upper="hold", progress=False))
    env = res.env
    assert env.dt == pytest.approx(0.004) and env.decimation == 5
    kp = dict(zip(CFG.joints, env.kp))
    assert kp["left_knee_joint"] == 100.0 and kp["right_ankle_pitch_joint"] == 40.0 and kp["waist_yaw_joint"] == CFG.kp[CFG.joints.index("waist_yaw_joint")]
    ctrl = dict(zip(CFG.joints, env.state().ctrl))
    assert ctrl["waist_pitch_joint"] == pytest.approx(CFG.q0["waist_pitch_joint"])  # not in the card: held at q0
    assert abs(ctrl["left_knee_joint"] - 0.6) <= 0.25 * 0.05 + 1e-9  # the card's own q0 + scale * a
    assert res.report["sim_time_s"] == pytest.approx(0.4)


def test_builtins_and_registry():
    assert resolve_policy("hold", "lower", CFG).bound.joints == CFG.lower_joints
    rep = resolve_policy("replay", "upper", CFG)
    assert rep.card.mode == "dynamic" and rep.bound.joints == CFG.upper_joints
    assert resolve_policy("replay", "lower", CFG).card.mode == "kinematic"
    register_policy("test_named", lambda role, cfg: resolve_policy("hold", role, cfg))
    assert resolve_policy("test_named", "upper", CFG).bound.joints == CFG.upper_joints
    with pytest.raises(CardError, match="not a built-in"):
        resolve_policy("no_such_policy", "lower", CFG)
    try:
        pol = resolve_policy("expert", "lower", CFG)
    except CardError as e:  # the experts package registers nothing yet: a clear message
        assert "expert" in str(e)
    else:
        assert isinstance(pol, Policy)


def test_hold_adds_gravity_compensation():
    pol = resolve_policy("hold", "lower", CFG)
    scen = parse_scenario({"name": "h", "terrain": {"resolution": 0.02, "size": [3.0, 3.0], "origin": [-1.5, -1.5], "features": []}})
    env = MujocoEnv(scen, CFG)
    s = env.reset()
    from strider_plan.sim.policy import Privileged

    a = pol.act(np.zeros(pol.bound.obs.size), Privileged(s, CommandFrame.standing(0.0, 0.75)))
    target = pol.bound.targets(a)
    off = target - s.q_nominal[pol.bound.idx]
    knee = CFG.lower_joints.index("left_knee_joint")
    assert abs(off[knee]) > 0.01  # the knee carries the body: a visible offset
    np.testing.assert_allclose(off, pol.gravity_offset(s.q_nominal, s.base_pos, s.base_R)[pol.bound.idx])
