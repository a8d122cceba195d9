"""Step expert on stairs (issue 6): 3 steps of 0.12 m riser / 0.30 m tread, explicit footholds."""

from pathlib import Path

import numpy as np

from strider_plan.experts.bench import STAIRS_FEATURES, STAIRS_STEPS, run_stairs
from strider_plan.experts.config import ExpertParams
from strider_plan.experts.swing import riser_window_start
from strider_plan.robots import load_robot_config
from strider_plan.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]

CFG = load_robot_config("g1")


def test_riser_window_holds_the_foot_back_until_clear():
    from strider_plan.planning.swing import swing_height, swing_horizontal

    # 0.30 m forward, 0.12 m up, apex 0.14: at most 4 cm of forward travel below z_target + 3 cm
    s0 = riser_window_start(0.0, 0.12, 0.14, 0.30, 0.04, 0.15, 0.9, 0.5)
    s = np.linspace(0.0, 1.0, 101)  # the sampling of riser_window_start
    z = swing_height(swing_horizontal(s), 0.0, 0.12, 0.14)
    fwd = 0.30 * swing_horizontal(np.clip((s - s0) / (0.9 - s0), 0.0, 1.0))
    assert 0.0 < s0 <= 0.5
    rising = np.arange(len(s)) < np.argmax(z)
    assert np.all(fwd[(z < 0.15) & rising] <= 0.04 + 1e-9)
    assert s0 < 0.5  # the forward move starts before the latest allowed


def test_stairs_up_step_to_no_fall():
    """Step-to gait at 1.4 s per step: every step touches down within 12 mm of its tread foothold."""
    b, world_err = run_stairs(CFG, step_time=1.4)
    assert not b.r.fallen
    assert len(world_err) == len(STAIRS_STEPS)
    assert max(world_err) < 0.012, world_err
    assert max(td.e3d for td in b.r.touchdowns) < 0.010
    # standing on the landing at the end
    assert min(b.r.expert.feet[s].pos[2] for s in ("left", "right")) > 0.34


def test_stairs_scenario_matches_the_bench_course():
    scen = load_scenario(ROOT / "tests" / "data" / "stairs_up.yaml")
    st = scen.terrain.features[0]
    ref = STAIRS_FEATURES[0]
    assert (st.type, list(st.start), st.steps, st.tread, st.riser) == ("stairs", ref["start"], ref["steps"], ref["tread"], ref["riser"])
    steps = scen.tasks[0].steps
    assert [(s.side, *s.xy) for s in steps] == [(side, x, y) for side, x, y, _ in STAIRS_STEPS]


def test_stairs_up_carrying_a_known_payload():
    """1.5 kg at both hands (a weight on the hand sites), its mass in the QP's dynamics."""
    b, world_err = run_stairs(CFG, step_time=1.4, payload=1.5)
    assert not b.r.fallen
    assert len(world_err) == len(STAIRS_STEPS)
    assert max(world_err) < 0.012, world_err


def test_payload_in_the_qp_dynamics_holds_the_weight():
    """Standing with 3 kg at the hands: with its mass modelled, the QP's foot forces carry robot + payload."""
    from strider_plan.experts.bench_runner import BenchRunner
    from strider_plan.experts.rollout import build_world

    b = BenchRunner(CFG, build_world(CFG), ExpertParams(), hand_load=3.0)
    b.r.expert.holding, b.r.expert.payload_mass = ("left", "right"), 3.0
    b.stand(50)
    fz = b.r.expert.debug.solution.forces[:, :, 2].sum()
    assert abs(fz - (b.r.expert.qp.mass + 3.0) * 9.81) < 15.0
    assert not b.r.fallen
