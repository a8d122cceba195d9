"""Execute a clicked sequence in MuJoCo and keep the motion for playback in the viewer.

The runner (`strider_plan.sim.runner.run`) returns metrics and touchdowns but not the joint
trajectory. The trajectory is taken through the runner's own extension point, the policy
registry: the upper policy runs wrapped in `RecordingPolicy`, registered under `RECORDER`, which
passes every call through unchanged and keeps the simulator state it is shown each policy tick.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..robots import RobotConfig
from ..scenario import Scenario

#: Registry name of the recording wrapper (re-registered for each execution).
RECORDER = "strider-view-recorder"


@dataclass
class Trajectory:
    """Simulator states at the policy rate: time, joints (cfg.joints order), pelvis pose."""

    t: list[float] = field(default_factory=list)
    q: list[np.ndarray] = field(default_factory=list)
    base_pos: list[np.ndarray] = field(default_factory=list)
    base_R: list[np.ndarray] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.t)


class RecordingPolicy:
    """A policy that is another policy, and records the state in the privileged input of each act()."""

    def __init__(self, inner: Any, sink: Trajectory) -> None:
        self._inner = inner
        self.bound = inner.bound
        self._sink = sink

    @property
    def card(self) -> Any:
        return self._inner.card

    def reset(self) -> None:
        self._inner.reset()

    def act(self, obs: np.ndarray, privileged: Any) -> np.ndarray:
        s = privileged.state
        self._sink.t.append(float(s.t))
        self._sink.q.append(np.array(s.q, dtype=float))
        self._sink.base_pos.append(np.array(s.base_pos, dtype=float))
        self._sink.base_R.append(np.array(s.base_R, dtype=float))
        return self._inner.act(obs, privileged)

    def __getattr__(self, name: str) -> Any:  # anything else the runner asks of a policy
        return getattr(self._inner, name)


def execute(scen: Scenario, cfg: RobotConfig, lower: str, upper: str) -> tuple[Any, Trajectory]:
    """`run` the scenario with `lower`/`upper` (recording through the upper); (RunResult, trajectory)."""
    from ..sim.registry import register_policy, resolve_policy
    from ..sim.runner import RunOptions, run

    traj = Trajectory()
    register_policy(RECORDER, lambda role, c: RecordingPolicy(resolve_policy(upper, role, c), traj))
    res = run(scen, RunOptions(lower=lower, upper=RECORDER, progress=False))
    res.report["upper"] = upper
    return res, traj
