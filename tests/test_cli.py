"""The console script reads as one tool: every listed command module exists, old names still parse."""

from pathlib import Path

import pytest

from strider_plan import cli

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def test_a_listed_module_that_does_not_exist_fails_loudly(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(cli, "COMMAND_MODULES", (*cli.COMMAND_MODULES, "strider_plan.nothing.cli"))
    with pytest.raises(ImportError, match=r"COMMAND_MODULES lists strider_plan\.nothing\.cli"):
        cli.build_parser()


def test_check_validates_a_scenario(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert cli.main(["check", str(SCENARIOS / "flat_walk.yaml")]) == 0
    assert ": ok (" in capsys.readouterr().out
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nrobot: g1\nterrain: {size: [1, 1]}\nwhat: 1\n")
    assert cli.main(["check", str(bad)]) == 2
    assert "what" in capsys.readouterr().err


@pytest.mark.parametrize(("argv", "func"), [(["show", "s.yaml", "--png", "x.png"], "_show"), (["ik", "s.yaml"], "_ik"), (["bench", "seeds"], "run_from_args"), (["trace", "t.json"], "run_from_args")])
def test_renamed_commands_keep_their_old_names(argv: list[str], func: str) -> None:
    assert cli.build_parser().parse_args(argv).func.__name__ == func


def test_robustness_names_a_bad_policy(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["bench", "robustness", "--scenarios", "flat_walk", "--seeds", "1", "--lower", "no_such_policy"]) == 2
    err = capsys.readouterr().err
    assert "--lower" in err and "no_such_policy" in err and "expert" in err


def test_robustness_refuses_a_negative_target_noise(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["bench", "robustness", "--scenarios", "flat_walk", "--seeds", "1", "--target-noise", "-0.01"]) == 2
    assert "--target-noise" in capsys.readouterr().err


def test_robustness_noise_burst_is_checked_and_drawn_per_seed(capsys: pytest.CaptureFixture[str]) -> None:
    """--noise-burst D,T0,T1 needs three numbers and a target noise; each seed draws its own window in
    [T0, T1], the same one every time."""
    from strider_plan.experts.sweep import SeedJob

    for bad in (["--noise-burst", "0.3,2"], ["--noise-burst", "0.3,5,2"], ["--noise-burst", "0.3,2,5", "--target-noise", "0"]):
        assert cli.main(["bench", "robustness", "--scenarios", "flat_walk", "--seeds", "1", "--target-noise", "0.1", *bad]) == 2
        assert "--noise-burst" in capsys.readouterr().err
    windows = [SeedJob("flat_walk", k, 1.0, target_noise=0.1, noise_burst=(0.3, 2.0, 5.0)).noise_window() for k in range(6)]
    assert all(2.0 <= a <= 5.0 and b == pytest.approx(a + 0.3) for a, b in windows)
    assert len({a for a, _ in windows}) == 6
    assert SeedJob("flat_walk", 4, 1.0, target_noise=0.1, noise_burst=(0.3, 2.0, 5.0)).noise_window() == windows[4]
    assert SeedJob("flat_walk", 4, 1.0).noise_window() is None
