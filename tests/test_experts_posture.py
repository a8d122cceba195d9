"""Posture commands held while stepping (issue 6): height −8 cm, torso pitch 0.3 rad and torso yaw
0.5 rad over four flat steps: no fall, every step touched down, MAE within a margin of the bench's
figures (bench: h 1.6 cm, roll 0.29°, pitch 0.53°, yaw 0.90° over eight steps each way; the
paper's Table I, real robot: 3.43 cm, 1.00°, 0.96°, 4.58°)."""

from strider_plan.experts.bench_runner import BenchRunner
from strider_plan.experts.config import ExpertParams
from strider_plan.experts.rollout import build_world
from strider_plan.robots import load_robot_config

CFG = load_robot_config("g1")


def test_posture_held_while_stepping() -> None:
    b = BenchRunner(CFG, build_world(CFG), ExpertParams())
    b.stand(10)
    b.ramp_posture([-0.08, 0.0, 0.3, 0.5])
    b.track_posture = True
    b.steps([(("left", "right")[k % 2], 0.25, 0.22 if k % 2 == 0 else -0.22, 0.0, 0.0) for k in range(4)])
    assert not b.r.fallen
    assert len(b.r.touchdowns) == 4
    assert max(td.e2d for td in b.r.touchdowns) < 0.01
    mae = b.posture_mae()
    assert mae["h_mae_cm"] < 3.0 and mae["roll_mae_deg"] < 1.0 and mae["pitch_mae_deg"] < 1.5 and mae["yaw_mae_deg"] < 3.0, mae
