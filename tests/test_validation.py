"""The one YAML loader: every kind of project file fails the same way, naming the file and the field."""

from __future__ import annotations

import pytest

from strider_plan.learning.config import TrainConfigError, load_train_config
from strider_plan.robots.config import RobotConfigError, load_robot_config
from strider_plan.scenario import ScenarioError, load_scenario
from strider_plan.sim.card import CardError, load_card

LOADERS = [
    (load_scenario, ScenarioError, "scenario"),
    (load_card, CardError, "model card"),
    (load_train_config, TrainConfigError, "training config"),
    (load_robot_config, RobotConfigError, "robot config"),
]


@pytest.mark.parametrize(("load", "error", "what"), LOADERS)
def test_every_loader_names_the_file_and_the_problem(tmp_path, load, error, what):
    bad_yaml = tmp_path / "bad.yaml"
    bad_yaml.write_text("a: [1, 2\n")
    with pytest.raises(error, match=rf"{bad_yaml}: not valid YAML"):
        load(bad_yaml)
    a_list = tmp_path / "list.yaml"
    a_list.write_text("- 1\n- 2\n")
    with pytest.raises(error, match=rf"{a_list}: expected a mapping at the top level of the {what}, got list"):
        load(a_list)
    unknown = tmp_path / "unknown.yaml"
    unknown.write_text("no_such_field_anywhere: 1\n")
    with pytest.raises(error, match=rf"{unknown}: invalid {what}(.|\n)*\n  no_such_field_anywhere: unknown key"):
        load(unknown)


def test_a_missing_file_is_named(tmp_path):
    for load, error, _ in LOADERS[:3]:
        with pytest.raises(error, match=r"missing\.yaml: cannot read"):
            load(tmp_path / "missing.yaml")
