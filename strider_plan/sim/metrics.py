"""Execution metrics (docs/metrics.md, paper §IV), one JSON document per run.

* Per commanded step, at the swing foot's **first touchdown** — the first policy step at which
  the foot's vertical contact force exceeds ``ContactConfig.touch_force`` after the foot has
  been unloaded (lift-off) for at least ``MetricsRecorder.min_air_time``, searching from the
  step's nominal lift-off (phase 0.3 of its window) less ``lift_off_slack`` to the end of the
  window plus ``touchdown_grace`` (contact flicker of the stance foot during the prepare phase
  is not a step) — the measured foot frame against the target, both in
  the **stance-foot command frame** (the stance foot's pose when the step was commanded, flattened
  to yaw): e_2D = √(e_x² + e_y²), e_3D = √(e_x² + e_y² + e_z²), yaw error.
* Posture MAE against the command: height (pelvis above the supporting sole: the mean height of
  the feet in contact, the lower foot when none is), torso roll/pitch in the heading frame, torso
  yaw relative to the pelvis.
* Wrist (hand frame) position error (MAE, median, P95, cm) and geodesic orientation error (deg)
  wherever the command carries hand targets: both hands pooled in the summary, each hand apart in
  the report's ``wrists`` (with ``n``) and every sample's errors in ``wrist_errors`` (so that
  runs can be pooled: the paper's Table II pools samples, not runs' figures).
* vel_err_mean: mean |(v_x, v_y)_cmd − (v_x, v_y)| (m/s, pelvis heading frame) in walk mode.
* Falls (``MujocoEnv`` fall check) end the run and are reported, never hidden. Samples after a
  fall are not recorded. A figure that does not apply is ``null``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from strider_plan.frames import geodesic_angle, heading_frame, rpy_from_mat, wrap_angle, yaw_of_mat
from strider_plan.planning.plan import FootPose
from strider_plan.planning.swing import LIFT_OFF
from strider_plan.sim.command import CommandedStep, CommandFrame
from strider_plan.sim.state import SimState

__all__ = ["Sample", "MetricsRecorder", "step_errors", "wrist_errors", "wrist_stats", "SUMMARY_KEYS"]

SUMMARY_KEYS = (
    "steps_commanded", "steps_touched", "e2d_mm_mean", "e3d_mm_mean", "yaw_err_deg_mean",
    "height_mae_cm", "roll_mae_deg", "pitch_mae_deg", "yaw_mae_deg",
    "wrist_pos_mae_cm", "wrist_pos_median_cm", "wrist_pos_p95_cm", "wrist_ori_mae_deg", "vel_err_mean",
)  # fmt: skip  # one row each: footholds, posture, wrists and velocity

_SIDE = {"left": 0, "right": 1}


@dataclass
class Sample:
    """What the metrics keep of one policy step."""

    t: float
    contact: np.ndarray  # (2,) bool
    foot_pos: np.ndarray  # (2, 3)
    foot_yaw: np.ndarray  # (2,)
    height: float  # pelvis above the supporting sole
    rpy_torso: np.ndarray  # (3,) roll, pitch in the heading frame; yaw rel. pelvis
    vel_xy: np.ndarray  # (2,) pelvis velocity, heading frame
    hand_pos: np.ndarray  # (2, 3)
    hand_R: np.ndarray  # (2, 3, 3)
    command: CommandFrame

    @staticmethod
    def of(s: SimState, cmd: CommandFrame) -> Sample:
        H = heading_frame(s.base_R)
        c = s.contact
        h_sole = float(s.foot_pos[c, 2].mean()) if c.any() else float(s.foot_pos[:, 2].min())
        rp = rpy_from_mat(H.T @ s.torso_R)
        rpy = np.array([rp[0], rp[1], wrap_angle(yaw_of_mat(s.torso_R) - yaw_of_mat(s.base_R))])
        return Sample(
            t=s.t,
            contact=c.copy(),
            foot_pos=s.foot_pos.copy(),
            foot_yaw=s.foot_yaw,
            height=float(s.base_pos[2] - h_sole),
            rpy_torso=rpy,
            vel_xy=(H.T @ s.base_lin_vel)[:2],
            hand_pos=s.hand_pos.copy(),
            hand_R=s.hand_R.copy(),
            command=cmd,
        )


def step_errors(target: FootPose, stance: FootPose, measured: FootPose) -> dict[str, float]:
    """Errors (mm, deg) of a measured touchdown against its target in the stance-foot command frame."""
    c, s = np.cos(stance.yaw), np.sin(stance.yaw)
    R = np.array([[c, -s], [s, c]])
    d = R.T @ np.array([measured.x - target.x, measured.y - target.y])
    ez = measured.z - target.z
    return {
        "ex_mm": 1e3 * float(d[0]),
        "ey_mm": 1e3 * float(d[1]),
        "ez_mm": 1e3 * float(ez),
        "e2d_mm": 1e3 * float(np.hypot(d[0], d[1])),
        "e3d_mm": 1e3 * float(np.sqrt(d[0] ** 2 + d[1] ** 2 + ez**2)),
        "yaw_err_deg": float(np.degrees(wrap_angle(measured.yaw - target.yaw))),
    }


def wrist_errors(samples: list[Sample]) -> dict[str, dict[str, np.ndarray]]:
    """Per hand (left, right): the position error (cm) and geodesic orientation error (deg) of
    every sample whose command carries hand targets."""
    hs = [s for s in samples if s.command.hand_pos is not None and s.command.hand_R is not None]
    pos = np.array([100 * np.linalg.norm(s.hand_pos - s.command.hand_pos, axis=1) for s in hs]).reshape(-1, 2)
    ori = np.array([np.degrees(geodesic_angle(s.hand_R, s.command.hand_R)) for s in hs]).reshape(-1, 2)
    return {side: {"pos_cm": pos[:, k], "ori_deg": ori[:, k]} for side, k in _SIDE.items()}


def wrist_stats(pos_cm: np.ndarray, ori_deg: np.ndarray) -> dict[str, float | int | None]:
    """n, position MAE / median / P95 (cm) and orientation MAE (deg) of pooled wrist errors (None when empty)."""
    if len(pos_cm) == 0:
        return {"n": 0, "pos_mae_cm": None, "pos_median_cm": None, "pos_p95_cm": None, "ori_mae_deg": None}
    return {"n": len(pos_cm), "pos_mae_cm": float(np.mean(pos_cm)), "pos_median_cm": float(np.median(pos_cm)), "pos_p95_cm": float(np.percentile(pos_cm, 95)), "ori_mae_deg": float(np.mean(ori_deg))}


def _mean(x: list[float] | np.ndarray) -> float | None:
    return float(np.mean(x)) if len(x) else None


@dataclass
class MetricsRecorder:
    #: Seconds after a step's window in which a late touchdown still counts.
    touchdown_grace: float = 0.3
    #: Seconds before the nominal lift-off (phase 0.3) from which an early lift-off counts.
    lift_off_slack: float = 0.15
    #: Seconds the foot must stay unloaded for a lift-off (2 policy steps at 50 Hz).
    min_air_time: float = 0.04
    #: A re-contact within this horizontal distance (m) of where the foot stood when the window
    #: opened is an aborted lift, not the touchdown (unless the target itself lies that close):
    #: the step expert's lift-off gate unloads the foot, holds it while the DCM settles and
    #: reloads it in place (stairs_box's step-to swings onto a tread, 60 ms unloaded).
    aborted_lift_radius: float = 0.02
    samples: list[Sample] = field(default_factory=list)

    def record(self, state: SimState, command: CommandFrame) -> None:
        self.samples.append(Sample.of(state, command))

    def add(self, sample: Sample) -> None:
        self.samples.append(sample)

    def _touchdown(self, st: CommandedStep) -> Sample | None:
        k = _SIDE[st.side]
        t0 = st.t_start + LIFT_OFF * (st.t_end - st.t_start) - self.lift_off_slack
        air_since: float | None = None
        start: np.ndarray | None = None  # where the foot stood when the window opened
        in_place = False  # the target itself lies within aborted_lift_radius of start
        r = self.aborted_lift_radius
        for smp in self.samples:
            if smp.t < t0 or smp.t > st.t_end + self.touchdown_grace:
                continue
            if start is None:
                start = smp.foot_pos[k, :2].copy()
                in_place = float(np.hypot(st.target.x - start[0], st.target.y - start[1])) < r
            if not smp.contact[k]:
                air_since = smp.t if air_since is None else air_since
            elif air_since is not None and smp.t - air_since >= self.min_air_time - 1e-9:
                if in_place or float(np.linalg.norm(smp.foot_pos[k, :2] - start)) >= r:
                    return smp
                air_since = None  # an aborted lift: the foot is back where it stood
            else:
                air_since = None
        return None

    def step_records(self, steps: list[CommandedStep]) -> list[dict]:
        out = []
        for st in steps:
            rec: dict = {
                "index": st.index,
                "side": st.side,
                "target": asdict(st.target),
                "stance": asdict(st.stance),
                "t_start": st.t_start,
                "t_end": st.t_end,
                "touched": False,
                "t_touchdown": None,
                "measured": None,
            }
            smp = self._touchdown(st)
            if smp is not None:
                k = _SIDE[st.side]
                m = FootPose(*map(float, smp.foot_pos[k]), float(smp.foot_yaw[k]))
                rec.update(touched=True, t_touchdown=smp.t, measured=asdict(m), **step_errors(st.target, st.stance, m))
            out.append(rec)
        return out

    def summary(self, steps: list[CommandedStep], step_recs: list[dict] | None = None) -> dict:
        recs = self.step_records(steps) if step_recs is None else step_recs
        touched = [r for r in recs if r["touched"]]
        S = self.samples
        out: dict = {
            "steps_commanded": len(recs),
            "steps_touched": len(touched),
            "e2d_mm_mean": _mean([r["e2d_mm"] for r in touched]),
            "e3d_mm_mean": _mean([r["e3d_mm"] for r in touched]),
            "yaw_err_deg_mean": _mean([abs(r["yaw_err_deg"]) for r in touched]),
        }
        if S:
            cmd = np.array([s.command.command for s in S])
            h = np.array([s.height for s in S])
            rpy = np.array([s.rpy_torso for s in S])
            out["height_mae_cm"] = 100 * float(np.mean(np.abs(h - cmd[:, 3])))
            for i, n in enumerate(("roll", "pitch", "yaw")):
                out[f"{n}_mae_deg"] = float(np.degrees(np.mean(np.abs(wrap_angle(rpy[:, i] - cmd[:, 4 + i])))))
        else:
            out.update(height_mae_cm=None, roll_mae_deg=None, pitch_mae_deg=None, yaw_mae_deg=None)
        we = wrist_errors(S)
        w = wrist_stats(np.concatenate([e["pos_cm"] for e in we.values()]), np.concatenate([e["ori_deg"] for e in we.values()]))
        out.update(wrist_pos_mae_cm=w["pos_mae_cm"], wrist_pos_median_cm=w["pos_median_cm"], wrist_pos_p95_cm=w["pos_p95_cm"], wrist_ori_mae_deg=w["ori_mae_deg"])
        ws = [s for s in S if s.command.mode == "walk"]
        out["vel_err_mean"] = _mean([float(np.linalg.norm(s.vel_xy - s.command.command[:2])) for s in ws])
        return {k: out[k] for k in SUMMARY_KEYS}

    def report(self, steps: list[CommandedStep], fell: bool, fall_time: float | None, extra: dict | None = None) -> dict:
        """The run's JSON document: ``{"fell", "fall_time_s", "summary", "steps", "wrists", "wrist_errors", ...extra}``."""
        recs = self.step_records(steps)
        we = wrist_errors(self.samples)
        doc = {
            "fell": bool(fell),
            "fall_time_s": fall_time,
            "summary": self.summary(steps, recs),
            "steps": recs,
            "wrists": {side: wrist_stats(e["pos_cm"], e["ori_deg"]) for side, e in we.items()},
            "wrist_errors": {side: {k: np.round(v, 4).tolist() for k, v in e.items()} for side, e in we.items()},
        }
        if extra:
            doc.update(extra)
        return doc
