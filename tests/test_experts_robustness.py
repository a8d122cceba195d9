"""The lower expert under the perturbations a student's rollouts bring: a stair descent, a lateral push
while walking, and a recovery from a state reached by 0.3 s of joint-target noise (bare 50 Hz loop)."""

import numpy as np
import pytest

from strider_plan.experts.bench_runner import BenchRunner
from strider_plan.experts.config import ExpertParams
from strider_plan.experts.robustness import recovery_runs, run_stairs_down
from strider_plan.experts.rollout import build_world
from strider_plan.robots import load_robot_config

CFG = load_robot_config("g1")


@pytest.mark.slow
def test_stairs_descent_step_to():
    """Three 0.12 m stairs down, step-to, every foothold touched within 1 cm (3D)."""
    b = run_stairs_down(CFG)
    assert not b.r.fallen
    assert len(b.r.touchdowns) == 10
    assert max(td.e3d for td in b.r.touchdowns) < 0.01
    assert max(b.r.expert.feet[s].pos[2] for s in ("left", "right")) < 0.01  # both feet on the ground


@pytest.mark.slow
@pytest.mark.parametrize("fy", [60.0, -60.0])
def test_lateral_push_while_walking(fy):
    """Walking at 0.3 m/s, a 60 N × 0.1 s push from either side at 2 s: no fall, still walking forward."""
    b = BenchRunner(CFG, build_world(CFG), ExpertParams())
    b.stand(10)
    vel = b.walk(np.array([0.3, 0.0, 0.0]), 5.0, push=(2.0, np.array([0.0, fy, 0.0])))
    b.stand(25)
    assert not b.r.fallen
    assert vel[:, 0].mean() > 0.2


@pytest.mark.parametrize("t_push, deg", [(2.0, 270), (2.2, 90)])
def test_hard_lateral_push_while_walking(t_push, deg):
    """Walking at 0.4 m/s, the 80 N × 0.1 s pushes that fell before the hip strategy (the CoM task's
    weight raised while the commanded ZMP is outside the soles): no fall."""
    u = np.array([np.cos(np.radians(deg)), np.sin(np.radians(deg)), 0.0])
    b = BenchRunner(CFG, build_world(CFG), ExpertParams())
    b.stand(10)
    b.walk(np.array([0.4, 0.0, 0.0]), t_push + 3.0, push=(t_push, 80.0 * u))
    b.stand(25)
    assert not b.r.fallen


@pytest.mark.slow
def test_recovery_from_target_noise():
    """0.3 s of σ 0.05 rad noise on every lower joint target from mid-gait (noise seed 2), then the
    expert alone (a regression test: over seeds 0-9 only 4/10 walking and 7/10 stepping runs recover)."""
    ok = recovery_runs(0.05, 1, CFG, seed0=2)
    assert ok["walk"] == [True] and ok["steps"] == [True]
