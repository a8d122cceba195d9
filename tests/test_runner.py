"""The runner end to end: scripted commands -> IK -> replay / hold -> MuJoCo -> metrics, plot, video."""

import json

import imageio.v2 as imageio
import numpy as np
import pytest
import torch

from strider_plan.scenario import load_scenario, parse_scenario
from strider_plan.sim.card import CARD_FILE, ModelCard, ObsSection
from strider_plan.sim.observations import PAPER_ACTOR_TERMS
from strider_plan.sim.runner import RunOptions, run
from strider_plan.sim.sources import SourceError

from .conftest import SCENARIOS
from .test_sim_env import scenario

STEPS = [
    {"side": "left", "xy": [0.25, 0.12], "yaw": 0.0},
    {"side": "right", "xy": [0.45, -0.12], "yaw": 0.1},
    {"side": "left", "xy": [0.55, 0.14], "yaw": 0.1},
]


def steps_scenario():
    return parse_scenario(
        {
            "name": "steps",
            "terrain": {"resolution": 0.02, "size": [3.0, 2.0], "origin": [-1.0, -1.0], "features": []},
            "tasks": [{"type": "stand", "duration": 0.2}, {"type": "footsteps", "steps": STEPS}, {"type": "stand", "duration": 0.3}],
        }
    )


def test_replay_footsteps_writes_metrics_and_plot(tmp_path):
    res = run(steps_scenario(), RunOptions(lower="replay", upper="replay", json=tmp_path / "m.json", plot=tmp_path / "p.png", progress=False))
    doc = json.loads((tmp_path / "m.json").read_text())
    assert set(doc) >= {"fell", "fall_time_s", "summary", "steps"}
    assert doc["fell"] is False
    s = doc["summary"]
    assert s["steps_commanded"] == 3 and s["steps_touched"] == 3
    # kinematic replay of the IK: footholds within IK tolerance (+ the 2 mm kinematic sink)
    assert s["e2d_mm_mean"] < 10.0 and s["e3d_mm_mean"] < 12.0 and s["yaw_err_deg_mean"] < 2.0
    for st, spec in zip(doc["steps"], STEPS):
        assert st["side"] == spec["side"] and st["target"]["x"] == spec["xy"][0]
    assert (tmp_path / "p.png").stat().st_size > 10_000
    assert 3.5 - 0.03 <= doc["sim_time_s"] <= 5.0  # 0.2 + 3 x 1.0 + 0.3 s of tasks, plus the generator's settling
    assert res.report["commands"] == "generator"


def test_scripted_commands_run_the_same_steps(tmp_path):
    res = run(steps_scenario(), RunOptions(lower="replay", upper="replay", commands="scripted", progress=False))
    s = res.report["summary"]
    assert s["steps_commanded"] == 3 and s["steps_touched"] == 3 and s["e2d_mm_mean"] < 10.0
    assert res.report["sim_time_s"] == pytest.approx(3.5, abs=0.03)


def test_a_falling_run_still_writes_its_metrics(tmp_path):
    """A limp policy (zero action scale, weak gains) falls: the run stops at the fall and still writes its metrics."""
    card_dir = tmp_path / "limp"
    card_dir.mkdir()
    torch.jit.trace(torch.nn.Linear(588, 15), torch.zeros(1, 588)).save(str(card_dir / "policy.pt"))
    ModelCard(
        name="limp",
        role="lower",
        format="torchscript",
        file="policy.pt",
        joints="lower",
        action_scale=0.0,
        pd={"legs": {"kp": 2.0, "kd": 0.1}},
        observation=ObsSection.from_specs(PAPER_ACTOR_TERMS, 6),
    ).write(card_dir / CARD_FILE)
    scen = scenario()
    scen = scen.model_copy(update={"tasks": (*steps_scenario().tasks[:1], steps_scenario().tasks[0].model_copy(update={"duration": 3.0}))})
    run(scen, RunOptions(lower=str(card_dir), upper="hold", json=tmp_path / "f.json", progress=False))
    doc = json.loads((tmp_path / "f.json").read_text())
    assert doc["fell"] is True and 0.0 < doc["fall_time_s"] < 3.0
    assert doc["fall_reason"]
    assert doc["sim_time_s"] == pytest.approx(doc["fall_time_s"], abs=doc["policy_dt"])  # the fall ended the run
    assert doc["summary"]["height_mae_cm"] is not None


def test_video_is_written(tmp_path):
    scen = steps_scenario().model_copy(update={"tasks": steps_scenario().tasks[:1]})
    res = run(scen, RunOptions(lower="hold", upper="hold", video=tmp_path / "v.mp4", progress=False))
    r = imageio.get_reader(str(tmp_path / "v.mp4"))
    frames = [f for f in r]
    assert 4 <= len(frames) <= 5  # 0.2 s at 20 fps
    assert frames[0].shape == (360, 480, 3) and np.asarray(frames[-1]).std() > 5
    assert res.files["video"].stat().st_size > 1000


def test_scripted_source_names_the_tasks_it_cannot_run():
    scen = load_scenario(SCENARIOS / "stairs_box.yaml")
    with pytest.raises(SourceError, match=r"tasks\.\d+"):
        run(scen, RunOptions(lower="hold", upper="hold", commands="scripted", progress=False, duration=0.1))


@pytest.mark.slow
def test_flat_walk_replay_json_plot_video(tmp_path):
    run(SCENARIOS / "flat_walk.yaml", RunOptions(lower="replay", upper="replay", json=tmp_path / "m.json", plot=tmp_path / "p.png", video=tmp_path / "v.mp4", progress=False))
    doc = json.loads((tmp_path / "m.json").read_text())
    assert doc["fell"] is False and doc["summary"]["vel_err_mean"] is not None
    assert (tmp_path / "v.mp4").stat().st_size > 10_000


def test_cli_run_prints_and_writes_json(tmp_path, capsys):
    from strider_plan.cli import main

    code = main(["run", str(SCENARIOS / "flat_walk.yaml"), "--lower", "hold", "--upper", "hold", "--duration", "0.2", "--json", str(tmp_path / "r.json"), "--no-progress"])
    assert code == 0
    out = capsys.readouterr().out
    assert "fell: False" in out and "e2d_mm_mean" in out
    assert json.loads((tmp_path / "r.json").read_text())["summary"]["steps_commanded"] == 0
    assert main(["run", str(SCENARIOS / "flat_walk.yaml"), "--lower", "nope", "--duration", "0.1", "--no-progress"]) == 2


def test_reset_noise_is_seeded():
    """--reset-noise draws the initial state from the seed: the same seed repeats, another differs."""
    scen = parse_scenario({"name": "n", "terrain": {"size": [3.0, 2.0], "origin": [-1.0, -1.0]}, "tasks": [{"type": "stand", "duration": 0.05}]})

    def start(seed: int, k: float) -> np.ndarray:
        return run(scen, RunOptions(seed=seed, reset_noise=k, duration=0.02, progress=False)).pelvis[0]

    assert np.array_equal(start(0, 0.0), start(1, 0.0))
    assert np.array_equal(start(3, 1.0), start(3, 1.0))
    assert not np.allclose(start(3, 1.0), start(4, 1.0))


def test_target_noise_is_seeded_and_off_by_default():
    """--target-noise perturbs the lower policy's targets from the seed's own stream: the same seed
    repeats, another differs, 0 leaves the run as it was; a negative σ is refused."""
    scen = parse_scenario({"name": "n", "terrain": {"size": [3.0, 2.0], "origin": [-1.0, -1.0]}, "tasks": [{"type": "stand", "duration": 0.3}]})

    def path(seed: int, sigma: float) -> np.ndarray:
        return run(scen, RunOptions(lower="hold", seed=seed, target_noise=sigma, duration=0.2, progress=False)).pelvis

    quiet = path(3, 0.0)
    assert np.array_equal(quiet, path(4, 0.0))
    assert np.array_equal(path(3, 0.05), path(3, 0.05))
    assert not np.allclose(path(3, 0.05), quiet) and not np.allclose(path(3, 0.05), path(4, 0.05))
    with pytest.raises(ValueError, match="target_noise"):
        RunOptions(target_noise=-0.1)


def test_the_seed_seeds_ompl(monkeypatch):
    """The run's seed also seeds OMPL (the body path under the footstep plan), before it plans."""
    import strider_plan.sim.runner as runner

    seen = []
    monkeypatch.setattr(runner, "seed_ompl", seen.append)
    scen = parse_scenario({"name": "n", "terrain": {"size": [3.0, 2.0], "origin": [-1.0, -1.0]}, "tasks": [{"type": "stand", "duration": 0.05}]})
    run(scen, RunOptions(seed=7, duration=0.02, progress=False))
    assert seen == [7]


def test_target_noise_window_limits_the_noise_to_a_burst():
    """With ``noise_window`` the target noise acts only inside it: the run is the quiet one up to
    the window's start and differs after it; a bad window is refused."""
    scen = parse_scenario({"name": "n", "terrain": {"size": [3.0, 2.0], "origin": [-1.0, -1.0]}, "tasks": [{"type": "stand", "duration": 0.5}]})

    def path(window) -> np.ndarray:
        return run(scen, RunOptions(lower="hold", seed=3, target_noise=0.05, noise_window=window, duration=0.3, progress=False)).pelvis

    quiet = run(scen, RunOptions(lower="hold", seed=3, duration=0.3, progress=False)).pelvis
    burst = path((0.1, 0.2))
    k = 5  # policy ticks of 0.02 s before the window opens at 0.1 s
    assert np.array_equal(burst[:k], quiet[:k])
    assert not np.allclose(burst, quiet)
    assert np.array_equal(burst, path((0.1, 0.2)))
    for bad in ((0.2, 0.1), (-0.1, 0.1)):
        with pytest.raises(ValueError, match="noise_window"):
            RunOptions(target_noise=0.05, noise_window=bad)
