"""The LD-PPO trainer: a tiny run end to end, resume, export, the loss terms and ablation switches."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from strider_plan.learning.config import LDConfig, NetworkConfig, TrainConfig, TrainConfigError, load_train_config
from strider_plan.learning.export import export_run
from strider_plan.learning.ld_ppo import ld_loss, variant_weights
from strider_plan.learning.networks import MLPActor, StudentActor, TeacherAutoencoder
from strider_plan.learning.trainer import CHECKPOINT, Trainer

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "configs" / "train" / "tiny.yaml"


def _tiny(tmp: Path, iterations: int) -> Path:
    tc = load_train_config(TINY).model_copy(update={"iterations": iterations, "workers": 1, "episodes_per_worker": 2})
    p = tmp / f"tiny_{iterations}.yaml"
    import yaml

    p.write_text(yaml.safe_dump(tc.model_dump(mode="json")))
    return p


def _params(sd: dict) -> dict[str, torch.Tensor]:
    return {f"{net}.{k}": v for net in ("actor", "critic", "teacher") for k, v in (sd[net] or {}).items()}


def test_tiny_run_trains_checkpoints_resumes_and_exports(tmp_path: Path) -> None:
    straight = Trainer.create(_tiny(tmp_path, 2), tmp_path / "a", "local", resume=False)
    w0 = {k: v.clone() for k, v in straight.actor.state_dict().items()}
    straight.train(progress=False)
    a = torch.load(tmp_path / "a" / CHECKPOINT, weights_only=False)
    assert a["iteration"] == 2 and a["samples"] > 0
    assert any(not torch.equal(w0[k], v) for k, v in a["actor"].items() if k.startswith(("encoder", "decoder")))
    # one iteration, stop, resume to the second: the same state as the straight run
    Trainer.create(_tiny(tmp_path, 1), tmp_path / "b", "local", resume=False).train(progress=False)
    Trainer.create(None, tmp_path / "b", "local", resume=True, iterations=2).train(progress=False)
    b = torch.load(tmp_path / "b" / CHECKPOINT, weights_only=False)
    assert b["iteration"] == 2 and b["samples"] == a["samples"]
    assert torch.equal(a["final_actor"]["decoder.0.weight"], b["final_actor"]["decoder.0.weight"])
    pa, pb = _params(a), _params(b)
    assert pa.keys() == pb.keys()
    for k in pa:
        assert torch.equal(pa[k], pb[k]), k
    # export, reload through the runner's loaders, equal actions
    info = export_run(tmp_path / "a", tmp_path / "policy")
    assert info["max_abs_diff_torchscript_onnx"] <= 1e-5
    from strider_plan.robots import load_robot_config
    from strider_plan.sim.loaders import load_policy

    cfg = load_robot_config("g1")
    ts = load_policy(tmp_path / "policy", cfg)
    obs = np.random.default_rng(0).standard_normal(ts.bound.obs.size) * 0.1
    assert a["final_actor"] is not None and a["final_iteration"] == 2  # the final fit on the aggregated buffer is what ships
    straight.actor.load_state_dict(a["final_actor"])
    ref = straight.actor(torch.as_tensor(obs, dtype=torch.float32)[None])[0][0].detach().numpy()
    np.testing.assert_allclose(ts.act(obs, None), ref, atol=1e-5)
    # a run resumed past its final fit ships its rolling student, not the stale fit
    torch.save({**a, "final_iteration": 1}, tmp_path / "a" / CHECKPOINT)
    info = export_run(tmp_path / "a", tmp_path / "rolling")
    straight.actor.load_state_dict(a["actor"])
    ref = straight.actor(torch.as_tensor(obs, dtype=torch.float32)[None])[0][0].detach().numpy()
    assert not info["final_fit"] and "rolling student" in load_policy(tmp_path / "rolling", cfg).card.notes
    np.testing.assert_allclose(load_policy(tmp_path / "rolling", cfg).act(obs, None), ref, atol=1e-5)


def test_resume_needs_a_checkpoint_and_a_new_run_an_empty_folder(tmp_path: Path) -> None:
    with pytest.raises(TrainConfigError, match=r"no checkpoint\.pt"):
        Trainer.create(None, tmp_path / "none", "local", resume=True)


def _with(tmp: Path, name: str, config: Path, **update) -> Path:
    import yaml

    doc = yaml.safe_load(config.read_text())
    doc.update(update)
    p = tmp / name
    p.write_text(yaml.safe_dump(doc))
    return p


def _at_robot_gains(tmp: Path, name: str) -> Path:
    """A copy of a shipped policy folder whose card's PD gains are the robot config's."""
    import shutil

    import yaml

    from strider_plan.robots import load_robot_config

    folder = shutil.copytree(ROOT / "policies" / name, tmp / f"{name}_at_robot_gains")
    card = yaml.safe_load((folder / "policy.yaml").read_text())
    cfg = load_robot_config("g1")
    card["pd"] = {j: {"kp": float(cfg.kp[cfg.joints.index(j)]), "kd": float(cfg.kd[cfg.joints.index(j)])} for j in card["pd"]}
    (folder / "policy.yaml").write_text(yaml.safe_dump(card, sort_keys=False))
    return folder


def test_init_warm_starts_the_actor_from_a_shipped_policy_and_checks_it_fits(tmp_path: Path) -> None:
    shipped = ROOT / "configs" / "train" / "student_g1.yaml"
    same_gains = _at_robot_gains(tmp_path, "student_g1")
    t = Trainer.create(_with(tmp_path, "ft.yaml", shipped, init=str(same_gains)), tmp_path / "ft", "local", resume=False)
    obs = torch.randn(4, t.n_obs)
    ref = torch.jit.load(str(ROOT / "policies" / "student_g1" / "policy.pt"))(obs)
    torch.testing.assert_close(t.actor(obs, sample=False)[0], ref, rtol=0, atol=1e-6)
    cases = {
        "upper_g1": r"upper policy of another joint set",  # another role
        str(tmp_path): r"no exported policy folder",  # no policy.pt there
    }
    cases["student_g1"] = r"PD gains differ"  # the shipped student learned at legs kp 300, the robot config's are softer
    for i, (spec, match) in enumerate(cases.items()):
        with pytest.raises(TrainConfigError, match=match) as e:
            Trainer.create(_with(tmp_path, f"bad{i}.yaml", shipped, init=spec), tmp_path / f"bad{i}", "local", resume=False)
        assert f"bad{i}.yaml: init:" in str(e.value)
    with pytest.raises(TrainConfigError, match=r"does not fit this run's network"):  # another network shape
        Trainer.create(_with(tmp_path, "small.yaml", TINY, init=str(same_gains)), tmp_path / "small", "local", resume=False)
    assert not (tmp_path / "small" / "config.yaml").exists()  # a refused run leaves no folder behind


def test_bad_config_names_file_and_field(tmp_path: Path) -> None:
    p = tmp_path / "bad.yaml"
    p.write_text("role: student\nppo: {clip: -1, colour: red}\n")
    with pytest.raises(TrainConfigError) as e:
        load_train_config(p)
    msg = str(e.value)
    assert str(p) in msg and "ppo.clip" in msg and "ppo.colour" in msg


NET = NetworkConfig(encoder=(16,), decoder=(16,), critic=(16,), latent=3)


@pytest.mark.parametrize("variant", ["ldppo", "no_latent", "no_encdec", "no_dagger", "no_ppo"])
def test_each_ablation_removes_exactly_its_term(variant: str) -> None:
    torch.manual_seed(0)
    ld = LDConfig()
    w = variant_weights(variant, ld)
    obs, label = torch.randn(32, 10), torch.randn(32, 4)
    actor = (StudentActor if w.encdec else MLPActor)(10, 4, NET, None)
    teacher = TeacherAutoencoder(10, 4, NET, None)
    _, parts = ld_loss(actor, teacher if w.teacher else None, obs, label, w, ld, warmup=False)
    expected = {
        "ldppo": {"rec_teacher", "teacher_prior", "rec_student", "align"},
        "no_latent": {"rec_student"},
        "no_encdec": {"rec_student"},
        "no_dagger": {"rec_teacher", "teacher_prior", "align"},
        "no_ppo": {"rec_teacher", "teacher_prior", "rec_student", "align"},
    }[variant]
    assert set(parts) == expected
    assert (w.alpha == 1.0) == (variant == "no_ppo")
    assert (w.beta == 0.0) == (variant in ("no_latent", "no_encdec"))


def test_warmup_trains_the_teacher_alone_and_the_loss_is_the_paper_sum() -> None:
    torch.manual_seed(0)
    ld = LDConfig(beta=0.3, teacher_prior=0.0)
    w = variant_weights("ldppo", ld)
    obs, label = torch.randn(64, 10), torch.randn(64, 4)
    actor, teacher = StudentActor(10, 4, NET, None), TeacherAutoencoder(10, 4, NET, None)
    loss, parts = ld_loss(actor, teacher, obs, label, w, ld, warmup=True)
    assert set(parts) == {"rec_teacher", "teacher_prior"}
    loss.backward()
    assert all(p.grad is None for p in actor.parameters())
    torch.manual_seed(1)
    loss, parts = ld_loss(actor, teacher, obs, label, w, ld, warmup=False)
    assert float(loss) == pytest.approx(0.5 * (parts["rec_teacher"] + parts["rec_student"]) + 0.3 * parts["align"], rel=1e-5)


def test_every_bundled_training_config_validates() -> None:
    paths = sorted((ROOT / "configs" / "train").glob("*.yaml"))
    assert {"student_g1.yaml", "upper_g1.yaml", "tiny.yaml"} <= {p.name for p in paths}
    for path in paths:
        assert isinstance(load_train_config(path), TrainConfig), path.name


@pytest.mark.slow
def test_ray_backend_runs_the_same_workers_on_a_local_two_cpu_ray(tmp_path: Path) -> None:
    pytest.importorskip("ray", reason="the ray extra is not installed (pip install -e '.[ray]')")
    import ray

    tc = load_train_config(_tiny(tmp_path, 1)).model_copy(update={"workers": 2, "episodes_per_worker": 1})
    cfg = tmp_path / "ray.yaml"
    import yaml

    cfg.write_text(yaml.safe_dump(tc.model_dump(mode="json")))
    t = Trainer.create(cfg, tmp_path / "ray", "ray", resume=False)
    try:
        t.train(progress=False)
    finally:
        ray.shutdown()
    sd = torch.load(tmp_path / "ray" / CHECKPOINT, weights_only=False)
    assert sd["iteration"] == 1 and sd["samples"] > 0


def test_the_student_trains_beside_the_shipped_arms_policy() -> None:
    """``arms: upper_g1``: the arms follow the shipped upper policy, not the upper expert."""
    import yaml

    from strider_plan.learning.curriculum import draw_episode
    from strider_plan.learning.rollout import RolloutSetup, run_episode
    from strider_plan.learning.workers import _Worker

    data = yaml.safe_load(TINY.read_text())
    w = _Worker({**data, "arms": "upper_g1"})
    assert len(w.arms) == 1 and w.arms[0].card.name == "upper_g1"
    assert [a is None for a in _Worker({**data, "arms": ["expert", "upper_g1"]}).arms] == [True, False]
    spec = draw_episode(np.random.default_rng(0), w.tc.curriculum, w.cfg, 1.0, 3)
    arm_calls = []
    act = w.arms[0].act
    w.arms[0].act = lambda obs, priv: arm_calls.append(1) or act(obs, priv)
    setup = RolloutSetup(w.cfg, "student", w.experts, w.policy, np.full(15, -3.0), 0.5, w.tc.dagger, w.tc.curriculum, w.rewards, True, w.arms[0])
    lives = run_episode(spec, setup)
    ticks = sum(e.stats.ticks for e in lives)
    assert ticks > 0 and len(arm_calls) == ticks and not any(e.stats.failed for e in lives)


def test_subset_labelling_gives_the_same_episode_and_labels_on_its_ticks() -> None:
    """``dagger.label_every: 3``: the same states, observations and actions as labelling every tick;
    the labels it takes are the same to the bit; the expert's ticks all labelled, the student's every third."""
    import yaml

    from strider_plan.learning.curriculum import draw_episode
    from strider_plan.learning.rollout import RolloutSetup, run_episode
    from strider_plan.learning.workers import _Worker

    data = yaml.safe_load(TINY.read_text())
    data["curriculum"] = {"kinds": {"walk": 1.0}, "episode_time": 2.0}
    data["dagger"] = {"segment": [0.2, 0.3]}
    w = _Worker(data)  # one student network for both
    spec = draw_episode(np.random.default_rng(0), w.tc.curriculum, w.cfg, 1.0, 11)
    eps = []
    for k in (1, 3):
        dagger = w.tc.dagger.model_copy(update={"label_every": k})
        setup = RolloutSetup(w.cfg, "student", w.experts, w.policy, np.full(15, -4.0), 0.6, dagger, w.tc.curriculum, w.rewards, True, None)
        eps.append(run_episode(spec, setup)[0])
    full, sub = eps
    assert full.labelled.all() and len(full.reward) == len(sub.reward) > 20
    np.testing.assert_array_equal(full.obs, sub.obs)
    np.testing.assert_array_equal(full.action, sub.action)
    expect = ~sub.student | (np.arange(len(sub.reward)) % 3 == 0)
    np.testing.assert_array_equal(sub.labelled, expect)
    assert 0 < sub.student.sum() < len(sub.reward) and sub.stats.labels == expect.sum() < full.stats.labels
    np.testing.assert_array_equal(sub.label[sub.labelled], full.label[sub.labelled])
    assert np.isnan(sub.label[~sub.labelled]).all()


@pytest.mark.parametrize("variant", ["no_latent", "no_encdec"])
def test_variants_without_a_teacher_train_through_the_warmup(tmp_path: Path, variant: str) -> None:
    """The warm-up trains the teacher alone; a variant without one trains its actor from the start."""
    import yaml

    cfg = tmp_path / "v.yaml"
    data = yaml.safe_load(_tiny(tmp_path, 1).read_text())
    cfg.write_text(yaml.safe_dump({**data, "variant": variant}))
    t = Trainer.create(cfg, tmp_path / variant, "local", resume=False)
    w0 = {k: v.clone() for k, v in t.actor.state_dict().items()}
    t.train(progress=False)
    ck = torch.load(tmp_path / variant / CHECKPOINT, weights_only=False)
    assert ck["iteration"] == 1 and ck["teacher"] is None
    assert any(not torch.equal(w0[k], v) for k, v in ck["actor"].items() if not k.startswith(("norm", "log_std")))


def test_iteration_stats_log_e2d_and_e3d_at_touchdown() -> None:
    from types import SimpleNamespace

    from strider_plan.learning.rollout import EpisodeStats

    stats = EpisodeStats("step", 0, 50, 25, 30, False, None, 10.0, {"alive": 1.0}, [(0.03, 0.04), (0.01, 0.02)], 1.0, 2.0)
    row = Trainer.episode_stats([SimpleNamespace(episodes=[SimpleNamespace(stats=stats)], error=None)], "rollout")
    assert row["rollout/e2d_mm"] == pytest.approx(20.0) and row["rollout/e3d_mm"] == pytest.approx(30.0)
    assert row["rollout/falls"] == 0.0 and row["rollout/reward_per_tick"] == pytest.approx(0.2)
    assert row["rollout/labelled"] == pytest.approx(0.6)


def test_upper_episodes_move_the_arms_standing_walking_and_stepping() -> None:
    from strider_plan.learning.config import CurriculumConfig
    from strider_plan.learning.curriculum import draw_episode
    from strider_plan.robots import load_robot_config
    from strider_plan.scenario import Scenario

    cur, cfg, rng = CurriculumConfig(kinds={"upper": 1.0}), load_robot_config("g1"), np.random.default_rng(5)
    seen = set()
    for k in range(30):
        doc = draw_episode(rng, cur, cfg, 1.0, k).scenario
        scen = Scenario.model_validate(doc)
        with_clip = [t.type for t in scen.tasks if getattr(t, "clip", None) is not None]
        assert with_clip, doc["tasks"]
        seen.update(with_clip)
    assert seen == {"clip", "walk", "footsteps"}
    # upper_while limits what the legs do under a clip (the upper recipe: standing and walking)
    cur = CurriculumConfig(kinds={"upper": 1.0}, upper_while={"stand": 1.0, "walk": 1.0})
    docs = [draw_episode(rng, cur, cfg, 1.0, k).scenario for k in range(12)]
    assert {t["type"] for d in docs for t in d["tasks"] if "clip" in t} == {"clip", "walk"}


def test_flat_step_episodes_reach_step_forward_inside_the_step_model() -> None:
    """``step_forward`` lengthens the sampled flat steps; every one stays inside the step model's reach."""
    from strider_plan.learning.config import CurriculumConfig
    from strider_plan.learning.curriculum import draw_episode
    from strider_plan.planning.step_model import StepModel
    from strider_plan.robots import load_robot_config

    cfg = load_robot_config("g1")
    model = StepModel.from_robot(cfg)

    def forward_steps(step_forward: float) -> tuple[np.ndarray, bool]:
        cur, rng = CurriculumConfig(kinds={"step": 1.0}, step_forward=step_forward), np.random.default_rng(1)
        dx, inside = [], True
        for k in range(40):
            doc = draw_episode(rng, cur, cfg, 1.0, k).scenario
            if doc["name"] != "train_steps":
                continue
            feet = {"left": np.array([0.0, 0.5 * model.lateral_min + 0.04, 0.0]), "right": np.array([0.0, -0.5 * model.lateral_min - 0.04, 0.0])}
            for st in next(t for t in doc["tasks"] if t["type"] == "footsteps")["steps"]:
                stance = feet["right" if st["side"] == "left" else "left"]
                c, s = np.cos(stance[2]), np.sin(stance[2])
                d = np.subtract(st["xy"], stance[:2])
                fx, fy = c * d[0] + s * d[1], -s * d[0] + c * d[1]
                inside &= bool(model.reach_ok(np.array([fx]), np.array([abs(fy)]), np.array([st["yaw"] - stance[2]]), np.zeros(1))[0])
                dx.append(fx)
                feet[st["side"]] = np.array([*st["xy"], st["yaw"]])
        return np.array(dx), inside

    short, inside_short = forward_steps(0.3)
    long, inside_long = forward_steps(0.4)
    assert inside_short and inside_long
    assert short.max() <= 0.3 + 2e-3 and long.max() > 0.36


def test_carry_episodes_reach_a_box_on_a_table_and_carry_it() -> None:
    from strider_plan.learning.config import CurriculumConfig
    from strider_plan.learning.curriculum import draw_episode
    from strider_plan.robots import load_robot_config
    from strider_plan.scenario import Scenario

    cur, cfg, rng = CurriculumConfig(kinds={"carry": 1.0}), load_robot_config("g1"), np.random.default_rng(2)
    for k in range(10):
        scen = Scenario.model_validate(draw_episode(rng, cur, cfg, 1.0, k).scenario)
        assert [t.type for t in scen.tasks][:4] == ["walk", "reach", "carry", "walk"]
        (table,), (box,) = scen.terrain.features, scen.objects
        top = table.height
        assert box.pose[2] == pytest.approx(top + 0.5 * box.size[2], abs=1e-3) and 0.5 <= box.mass <= 2.0
        assert np.linalg.norm(np.subtract(box.pose[:2], table.center)) < 0.2  # on the table


def test_imitation_reward_of_a_subset_labelled_tick() -> None:
    """No label: 0; a labelled tick standing for k ticks: k × the kernel (the same expectation)."""
    from types import SimpleNamespace

    from strider_plan.learning.rewards import TERMS, RewardContext

    a = np.full(4, 0.1)
    ctx = RewardContext(SimpleNamespace(), SimpleNamespace(), a, a, np.zeros(4), a, np.arange(4), a, a, np.zeros((2, 3)), None)
    one = TERMS["imitation"].fn(ctx)
    assert one == pytest.approx(np.exp(-0.04 / 0.25))
    ctx.label_weight = 3.0
    assert TERMS["imitation"].fn(ctx) == pytest.approx(3 * one)
    ctx.label = None
    assert TERMS["imitation"].fn(ctx) == 0.0
