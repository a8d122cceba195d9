"""Export a training run as a deployable policy folder: ``policy.onnx``, ``policy.pt`` (TorchScript, the
same network) and the model card ``policy.yaml`` that ``strider-plan run --lower/--upper FOLDER``
reads; the card points at the ONNX graph (the faster of the two on one CPU thread).

Beside them: ``train_config.yaml`` (the run's config) and ``curves.png`` (its training curves).

The exported graph is the student path alone (:class:`~strider_plan.learning.networks.DeployedActor`):
the observation normaliser, E_S's posterior mean as the latent, D_S, and the residual joint
offsets. Both files are checked to give the same action to 1e-5 on random observations.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import torch

from strider_plan.robots import load_robot_config
from strider_plan.robots.config import Gains
from strider_plan.sim.card import CARD_FILE, ModelCard, bind_card

from .cards import build_actor
from .config import TrainConfig, TrainConfigError
from .networks import DeployedActor
from .trainer import CHECKPOINT

__all__ = ["export_run", "ExportError"]

#: Largest |TorchScript − ONNX| action difference accepted.
MATCH_TOL = 1e-5


class ExportError(ValueError):
    """A run that cannot be exported, or an export whose two formats disagree."""


def _explicit(card: ModelCard, cfg) -> ModelCard:
    """The card with the joints, q0, action scale and PD gains it was trained with written out per
    joint, so that loading it guesses nothing from the robot config's defaults."""
    b = bind_card(card, cfg)
    full = [cfg.joints.index(j) for j in b.joints]
    return card.model_copy(
        update={
            "joints": list(b.joints),
            "q0": {j: float(b.q0[i]) for j, i in zip(b.joints, full, strict=True)},
            "action_scale": {j: float(s) for j, s in zip(b.joints, b.scale, strict=True)},
            "pd": {j: Gains(kp=float(b.kp[i]), kd=float(b.kd[i])) for j, i in zip(b.joints, full, strict=True)},
        }
    )


def export_run(run: str | Path, out: str | Path, name: str | None = None) -> dict:
    """Write ``out/`` from ``run/checkpoint.pt``; returns what was written and the format check."""
    run, out = Path(run), Path(out)
    ck = run / CHECKPOINT
    if not ck.is_file():
        raise ExportError(f"{run}: no {CHECKPOINT} (is it a training run folder?)")
    sd = torch.load(ck, weights_only=False)
    try:
        tc = TrainConfig.model_validate(sd["config"])
    except Exception as e:
        raise TrainConfigError(f"{ck}: the saved config does not validate: {e}") from None
    cfg = load_robot_config("g1")
    card = ModelCard.model_validate(sd["card"])
    actor = build_actor(tc, card, cfg)
    # the final fit on the aggregated buffer where the run made one at its last iteration; a run
    # resumed past its final fit ships its rolling student (the notes say which)
    final = sd.get("final_actor") if sd.get("final_iteration", -1) == sd["iteration"] else None
    actor.load_state_dict(final if final is not None else sd["actor"])
    module = DeployedActor(actor).eval()
    n_obs = actor.norm.mean.numel()
    example = torch.zeros(1, n_obs)
    out.mkdir(parents=True, exist_ok=True)
    with torch.no_grad():
        traced = torch.jit.trace(module, example)
    traced.save(str(out / "policy.pt"))
    torch.onnx.export(module, (example,), str(out / "policy.onnx"), input_names=["obs"], output_names=["action"], dynamic_axes={"obs": {0: "batch"}, "action": {0: "batch"}}, dynamo=False)
    notes = (
        f"LD-PPO variant {tc.variant}, role {tc.role}; {f'fine-tuned from {tc.init}: ' if tc.init else ''}trained {sd['iteration']} iterations, {sd['samples']} samples"
        f"{f', then {tc.ld.final_steps} final distillation steps on the aggregated buffer' if final is not None else ' (the rolling student: no final fit at this iteration)'}, "
        f"{sd['wall'] / 3600:.2f} h wall. Deployed with the student latent at its posterior mean (no sampling). policy.onnx holds the same graph."
    )
    # the card runs the ONNX graph: one policy step costs about 0.09 ms there against 0.23 ms through
    # TorchScript (student, one thread); policy.pt is the same network for torch users
    card = _explicit(card.model_copy(update={"name": name or card.name, "notes": notes, "format": "onnx", "file": "policy.onnx"}), cfg)
    card.write(out / CARD_FILE)
    # the check: TorchScript and ONNX give the same action
    import onnxruntime as ort

    rng = np.random.default_rng(0)
    x = (actor.norm.mean.numpy() + rng.standard_normal((64, n_obs)) * np.sqrt(actor.norm.var.numpy())).astype(np.float32)
    with torch.no_grad():
        a_ts = torch.jit.load(str(out / "policy.pt"))(torch.from_numpy(x)).numpy()
    sess = ort.InferenceSession(str(out / "policy.onnx"), providers=["CPUExecutionProvider"])
    a_onnx = sess.run(None, {"obs": x})[0]
    diff = float(np.max(np.abs(a_ts - a_onnx)))
    if diff > MATCH_TOL:
        raise ExportError(f"{out}: TorchScript and ONNX disagree by {diff:.2e} (> {MATCH_TOL:.0e})")
    shutil.copy(run / "config.yaml", out / "train_config.yaml")
    if (run / "metrics.jsonl").is_file():
        from .curves import plot_curves

        plot_curves({card.name: run}, out / "curves.png", title=f"{card.name}: training ({tc.variant})", role=tc.role)
    return {"out": str(out), "iteration": sd["iteration"], "samples": sd["samples"], "final_fit": final is not None, "max_abs_diff_torchscript_onnx": diff}
