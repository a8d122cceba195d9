import pytest

from strider_plan.scenario import ScenarioError, dump_scenario, load_scenario

from .conftest import SCENARIOS

SCENARIO_FILES = sorted(SCENARIOS.glob("*.yaml"))
REQUIRED = {"flat_walk", "stairs_box", "stepping_stones", "gap", "slope", "rough", "trash_pedal", "bullet_dodge"}


def test_bundled_scenarios_validate():
    assert REQUIRED <= {p.stem for p in SCENARIO_FILES}
    for p in SCENARIO_FILES:
        scen = load_scenario(p)
        assert scen.name == p.stem and scen.tasks


def _write(tmp_path, text):
    p = tmp_path / "s.yaml"
    p.write_text(text)
    return p


BASE = "name: s\nterrain: {size: [4, 3], origin: [-1, -1.5], features: [%s]}\n"


@pytest.mark.parametrize(
    "feature, expected",
    [
        ("{type: tower, center: [0, 0]}", r"terrain.features.0: unknown type 'tower'"),
        ("{type: box, center: [0, 0], size: [0.5, 0.5], height: 0.2, colour: red}", r"terrain.features.0.box.colour: unknown key"),
        ("{type: box, center: [0, 0], size: [0.5, -0.5], height: 0.2}", r"terrain.features.0.box.size: .*> 0"),
        ("{type: stairs, start: [0, 0], width: 1, steps: 0, tread: 0.3, riser: 0.1}", r"terrain.features.0.stairs.steps: .*greater than or equal to 1"),
        ("{type: box, center: [0, 0], size: [0.5, 0.5], height: .nan}", r"terrain.features.0.box.height: .*finite"),
    ],
)
def test_bad_feature_names_file_field_and_expectation(tmp_path, feature, expected):
    p = _write(tmp_path, BASE % feature)
    with pytest.raises(ScenarioError, match=expected) as e:
        load_scenario(p)
    assert str(p) in str(e.value)


def test_unknown_top_level_key_and_task_reference(tmp_path):
    with pytest.raises(ScenarioError, match=r"startt: unknown key"):
        load_scenario(_write(tmp_path, BASE % "" + "startt: [0, 0, 0]\n"))
    with pytest.raises(ScenarioError, match=r"unknown object 'crate'"):
        load_scenario(_write(tmp_path, BASE % "" + "tasks: [{type: reach, object: crate}]\n"))
    with pytest.raises(ScenarioError, match=r"exactly one of 'steps' or 'goal'"):
        load_scenario(_write(tmp_path, BASE % "" + "tasks: [{type: footsteps}]\n"))


def test_not_yaml_and_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match="not valid YAML"):
        load_scenario(_write(tmp_path, "name: [unclosed\n"))
    with pytest.raises(ScenarioError, match="cannot read"):
        load_scenario(tmp_path / "nope.yaml")


def test_round_trip(tmp_path):
    scen = load_scenario(SCENARIOS / "stairs_box.yaml")
    dump_scenario(scen, tmp_path / "rt.yaml")
    again = load_scenario(tmp_path / "rt.yaml")
    assert again.model_dump(exclude={"base_dir"}) == scen.model_dump(exclude={"base_dir"})
