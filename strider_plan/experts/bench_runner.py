"""The bench's closed-loop runner and its shared cases: :class:`BenchRunner` (one expert run on a bench
world), :class:`CaseResult` (one printed line) and the stairs course. Used by ``bench`` (the cases)
and ``robustness`` (target noise, recovery, stair descent), which both build on it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from strider_plan.robots.config import RobotConfig

from .command import FOOT, ExpertInput
from .config import ExpertParams
from .rollout import Rollout

__all__ = ["CaseResult", "BenchRunner", "STAIRS_START", "STAIRS_FEATURES", "STAIRS_STEPS", "PAPER_TABLE1_POSTURE"]


@dataclass
class CaseResult:
    case: str
    fell: bool
    figures: dict[str, float] = field(default_factory=dict)
    expert_ms_mean: float = 0.0
    expert_ms_p95: float = 0.0
    expert_cpu_ms_mean: float = 0.0
    rtf: float = 0.0  #: simulated seconds per wall second (sim + expert)

    def line(self) -> str:
        figs = " ".join(f"{k}={v:.4g}" for k, v in self.figures.items())
        return f"{self.case:<22} fell={self.fell!s:<5} {figs}  | expert {self.expert_ms_mean:.2f} ms/tick (p95 {self.expert_ms_p95:.2f}, cpu {self.expert_cpu_ms_mean:.2f}), RTF {self.rtf:.1f}"


#: The paper's Table I (real robot, LD-PPO): body-posture tracking MAE, height (cm), roll, pitch, yaw (deg).
PAPER_TABLE1_POSTURE = {"h_cm": 3.428, "roll_deg": 0.998, "pitch_deg": 0.964, "yaw_deg": 4.582}


class BenchRunner:
    """One closed-loop expert run on a bench world: posture-command offsets, their tracking errors,
    pushes and walking helpers for the bench cases (and the tests that check them)."""

    def __init__(self, cfg: RobotConfig, model, params: ExpertParams, **kw) -> None:
        self.r = Rollout(cfg, model, params, **kw)
        self.h = cfg.pelvis_height
        self.wall0, self.sim0 = time.perf_counter(), self.r.data.time
        #: posture command offsets (dh, roll, pitch, torso yaw) added to every command; its
        #: tracking errors are recorded each tick while ``track_posture`` is set
        self.posture = np.zeros(4)
        self.track_posture = False
        self.posture_errs: list[list[float]] = []
        self._trunk = model.site("trunk").id

    def cmd(self) -> np.ndarray:
        c = np.zeros(15)
        c[3] = self.h + self.posture[0]
        c[4:7] = self.posture[1:]
        return c

    def _record_posture(self, c: np.ndarray) -> None:
        """Errors of the posture channels (height above the lower sole, torso roll and pitch in
        the world, torso yaw relative to the pelvis) against command ``c``."""
        from strider_plan.frames import rpy_from_mat, wrap_angle

        d = self.r.data
        rt, rp = rpy_from_mat(d.site_xmat[self._trunk].reshape(3, 3)), rpy_from_mat(d.xmat[1].reshape(3, 3))
        zf = min(self.r.expert.feet[s].pos[2] for s in ("left", "right"))
        self.posture_errs.append([self.r.pelvis[2] - zf - c[3], rt[0] - c[4], rt[1] - c[5], wrap_angle(rt[2] - rp[2] - c[6])])

    def posture_mae(self) -> dict[str, float]:
        e = np.abs(np.array(self.posture_errs)).mean(0)
        return {"h_mae_cm": 100 * float(e[0]), "roll_mae_deg": float(np.degrees(e[1])), "pitch_mae_deg": float(np.degrees(e[2])), "yaw_mae_deg": float(np.degrees(e[3]))}

    def stand(self, n: int) -> None:
        for _ in range(n):
            if self.r.fallen:
                return
            c = self.cmd()
            self.r.tick(ExpertInput(c, np.zeros(2)))
            if self.track_posture:
                self._record_posture(c)

    def ramp_posture(self, target, n: int = 50) -> None:
        """Stand while the posture offsets (dh, roll, pitch, torso yaw) ramp linearly to ``target``
        over ``n`` ticks."""
        for k in range(1, n + 1):
            self.posture = (k / n) * np.asarray(target, dtype=float)
            self.stand(1)

    def steps(self, seq, T: float = 1.0) -> None:
        n = int(round(T / self.r.params.policy_dt))
        for side, *target in seq:
            c = self.cmd()
            c[FOOT[side]] = target
            for i in range(n):
                if self.r.fallen:
                    return
                ph = np.zeros(2)
                ph[0 if side == "left" else 1] = i / n
                self.r.tick(ExpertInput(c, ph, phase_rate=1.0 / T))
                if self.track_posture:
                    self._record_posture(c)

    def walk(self, v, seconds: float, period: float = 0.8, push: tuple[float, np.ndarray] | None = None) -> np.ndarray:
        """Walk; returns the pelvis velocity (heading frame: vx, vy, vyaw) of each tick after 1 s."""
        out = []
        n = int(round(seconds / self.r.params.policy_dt))
        for i in range(n):
            if self.r.fallen:
                break
            if push is not None and abs(i * self.r.params.policy_dt - push[0]) < 1e-9:
                self.r.push(push[1], 0.1)
            c = self.cmd()
            c[:3] = v
            phl = (i * self.r.params.policy_dt / period) % 1.0
            self.r.tick(ExpertInput(c, np.array([phl, (phl + 0.5) % 1.0]), phase_rate=1.0 / period))
            R = self.r.data.xmat[1].reshape(3, 3)
            if i * self.r.params.policy_dt >= 1.0:
                out.append([*(R[:2, :2].T @ self.r.data.qvel[:2]), self.r.data.qvel[5]])
        return np.array(out).reshape(-1, 3)

    def result(self, case: str, figures: dict[str, float]) -> CaseResult:
        t = np.array(self.r.expert_time) * 1e3
        c = np.array(self.r.expert_cpu_time) * 1e3
        wall = time.perf_counter() - self.wall0
        return CaseResult(case, self.r.fallen, figures, float(t.mean()), float(np.percentile(t, 95)), float(c.mean()), (self.r.data.time - self.sim0) / wall)


#: The stairs case: a flat approach, 3 steps of 0.12 m riser / 0.30 m tread from x = STAIRS_START,
#: a landing; the same course as ``tests/data/stairs_up.yaml``.
STAIRS_START = 0.185  #: first riser (m): the start toes (foot frames at x = 0) 6 cm short of it
STAIRS_FEATURES = [
    {"type": "stairs", "start": [STAIRS_START, 0.0], "yaw": 0.0, "width": 1.4, "steps": 3, "tread": 0.30, "riser": 0.12},
    {"type": "box", "center": [STAIRS_START + 0.9 + 0.4, 0.0], "size": [0.8, 1.4], "height": 0.36},
]
#: step-to footholds (side, world x, y, z): foot frames 0.035 m behind the tread centres (sole centres on them)
STAIRS_STEPS = [(side, x, 0.12 if side == "left" else -0.12, z) for x, z in ((0.0, 0.0), (0.30, 0.12), (0.60, 0.24), (0.90, 0.36), (1.20, 0.36)) for side in ("left", "right")]
