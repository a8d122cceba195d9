"""Checkpoint loaders: TorchScript and ONNX weights with a ``policy.yaml`` model card beside them.

``load_policy(path, cfg)`` takes the card, its folder or the weights file. At load the card is
bound to the robot (joint names, term sizes) and the network is probed with a zero observation of
the card's size: a network that wants another size, or returns another number of actions, is
refused with a message naming the card's layout.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from strider_plan.robots import RobotConfig
from strider_plan.sim.card import CARD_FILE, BoundCard, CardError, ModelCard, bind_card, load_card
from strider_plan.sim.policy import Privileged

__all__ = ["TorchScriptPolicy", "OnnxPolicy", "load_policy", "find_card"]


def find_card(path: str | Path) -> Path:
    """The card for ``path``: the yaml itself, ``<dir>/policy.yaml`` or the one beside weights."""
    p = Path(path)
    if p.is_dir():
        p = p / CARD_FILE
    elif p.suffix not in (".yaml", ".yml"):
        p = p.parent / CARD_FILE
    if not p.is_file():
        raise CardError(f"{path}: no model card ({p} does not exist)")
    return p


def _layout_text(b: BoundCard) -> str:
    return ", ".join(f"{n}:{s}" for n, _, s in b.obs.layout()) + f" (x{b.card.observation.history} frames = {b.obs.size})"


class TorchScriptPolicy:
    """A TorchScript module ``obs (1, n) -> action (1, m)``; recurrent modules keep their hidden
    state inside and are reset by ``card.reset_method`` (or by restoring their initial buffers)."""

    def __init__(self, bound: BoundCard, weights: Path) -> None:
        import torch

        self.bound = bound
        self._torch = torch
        try:
            self.module = torch.jit.load(str(weights), map_location="cpu").eval()
        except Exception as e:  # torch raises many types for a bad file
            raise CardError(f"{weights}: not a loadable TorchScript module ({e})") from None
        self._initial = {k: v.clone() for k, v in self.module.state_dict().items() if not k.endswith(("weight", "bias"))}
        self._reset_fn = getattr(self.module, bound.card.reset_method, None) if bound.card.recurrent else None
        self._probe(weights)

    @property
    def card(self) -> ModelCard:
        return self.bound.card

    def _probe(self, weights: Path) -> None:
        n = self.bound.obs.size
        try:
            out = self._forward(np.zeros(n, np.float32))
        except Exception as e:  # whatever the network raises on a wrong input shape
            raise CardError(f"{weights}: the network rejects an observation of size {n} from the card's layout {_layout_text(self.bound)}: {str(e).splitlines()[0]}") from None
        if out.size != self.bound.n_action:
            raise CardError(f"{weights}: the network returns {out.size} actions, the card's joints are {self.bound.n_action}")
        self.reset()

    def _forward(self, obs: np.ndarray) -> np.ndarray:
        torch = self._torch
        with torch.no_grad():
            y = self.module(torch.as_tensor(obs, dtype=torch.float32).reshape(1, -1))
        if isinstance(y, (tuple, list)):
            y = y[0]
        return y.detach().numpy().reshape(-1).astype(float)

    def reset(self) -> None:
        if not self.bound.card.recurrent:
            return
        if self._reset_fn is not None:
            self._reset_fn()
        else:
            with self._torch.no_grad():
                sd = self.module.state_dict()
                for k, v in self._initial.items():
                    sd[k].copy_(v)

    def act(self, obs: np.ndarray, privileged: Privileged) -> np.ndarray:
        return self._forward(obs)


class OnnxPolicy:
    """An ONNX graph with one input ``(1, n)`` and the action as its first output."""

    def __init__(self, bound: BoundCard, weights: Path) -> None:
        import onnxruntime as ort

        if bound.card.recurrent:
            raise CardError(f"{weights}: recurrent ONNX policies are not supported (export a TorchScript module)")
        self.bound = bound
        try:
            opts = ort.SessionOptions()
            opts.intra_op_num_threads = 1  # one policy step is a small graph: a thread pool costs more than it saves
            opts.inter_op_num_threads = 1
            self.session = ort.InferenceSession(str(weights), sess_options=opts, providers=["CPUExecutionProvider"])
        except Exception as e:  # onnxruntime raises its own types for a bad file
            raise CardError(f"{weights}: not a loadable ONNX model ({e})") from None
        inputs = self.session.get_inputs()
        if len(inputs) != 1:
            raise CardError(f"{weights}: expected one input, the graph has {[i.name for i in inputs]}")
        self._input = inputs[0].name
        shape = inputs[0].shape
        n = bound.obs.size
        if len(shape) != 2 or (isinstance(shape[1], int) and shape[1] != n):
            raise CardError(f"{weights}: the graph's input {self._input!r} has shape {shape}; the card's layout gives (1, {n}): {_layout_text(bound)}")
        out = self._forward(np.zeros(n, np.float32))
        if out.size != bound.n_action:
            raise CardError(f"{weights}: the graph returns {out.size} actions, the card's joints are {bound.n_action}")

    @property
    def card(self) -> ModelCard:
        return self.bound.card

    def _forward(self, obs: np.ndarray) -> np.ndarray:
        y = self.session.run(None, {self._input: np.asarray(obs, np.float32).reshape(1, -1)})[0]
        return np.asarray(y, float).reshape(-1)

    def reset(self) -> None:
        pass

    def act(self, obs: np.ndarray, privileged: Privileged) -> np.ndarray:
        return self._forward(obs)


def load_policy(path: str | Path, cfg: RobotConfig) -> TorchScriptPolicy | OnnxPolicy:
    """Load a checkpoint through its card (see module docstring)."""
    card_path = find_card(path)
    card = load_card(card_path)
    bound = bind_card(card, cfg, where=str(card_path))
    if card.format == "builtin":
        raise CardError(f"{card_path}: format 'builtin' cards describe the built-in policies; load them by name")
    if card.file is None:
        raise CardError(f"{card_path}: 'file' is required for format {card.format!r}")
    weights = card_path.parent / card.file
    if not weights.is_file():
        raise CardError(f"{card_path}: file: no such weights file {weights}")
    return TorchScriptPolicy(bound, weights) if card.format == "torchscript" else OnnxPolicy(bound, weights)
