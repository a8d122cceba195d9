"""Training curves from runs' ``metrics.jsonl``: reward per tick, the distillation losses, the
fraction of lives that fell and the foothold error at touchdown, against samples."""

from __future__ import annotations

import json
from pathlib import Path

__all__ = ["read_metrics", "plot_curves"]

#: (metric key, axis title) of each panel, per role.
PANELS = {
    "student": (
        ("rollout/reward_per_tick", "reward per tick (rollouts)"),
        ("loss/rec_student", "student reconstruction MSE (action units²)"),
        ("rollout/falls", "lives that fell (rollouts)"),
        ("eval/episode_s", "student alone: seconds per life (evaluation)"),
    ),
    "upper": (
        ("rollout/reward_per_tick", "reward per tick (rollouts)"),
        ("loss/rec_student", "student reconstruction MSE (action units²)"),
        ("rollout/term_hand_pose", "hand-pose kernel exp(-(e/5 cm)²) (rollouts)"),
        ("eval/term_hand_pose", "hand-pose kernel, policy alone (evaluation)"),
    ),
}


def read_metrics(run: str | Path) -> list[dict]:
    path = Path(run) / "metrics.jsonl"
    if not path.is_file():
        raise FileNotFoundError(f"{run}: no metrics.jsonl (is it a training run folder?)")
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def plot_curves(runs: dict[str, str | Path], png: str | Path, title: str = "", role: str = "student") -> Path:
    """One figure, a panel per metric of ``role``, a line per run (label -> run folder)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = PANELS[role]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.4))
    for label, run in runs.items():
        rows = read_metrics(run)
        for ax, (key, name) in zip(axes, panels, strict=True):
            pts = [(r["samples"], r[key]) for r in rows if r.get(key) is not None]
            if pts:
                ax.plot(*zip(*pts, strict=True), label=label, lw=1.2)
            ax.set_title(name, fontsize=9)
            ax.set_xlabel("samples")
            ax.grid(alpha=0.3)
    axes[1].set_yscale("log")
    axes[0].legend(fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    png = Path(png)
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png
