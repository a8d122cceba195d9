"""The paper's Fig. 5 overhead view: commanded (red) vs executed (green) foothold poses with yaw."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from strider_plan.draw.topview import draw_heightmap, figure_for, foot_outline, save
from strider_plan.robots import RobotConfig
from strider_plan.terrain.heightmap import HeightMap

__all__ = ["plot_footholds", "COMMANDED", "EXECUTED"]

COMMANDED = "tab:red"
EXECUTED = "tab:green"


def _pose(ax, x: float, y: float, yaw: float, cfg: RobotConfig, color: str, lw: float = 1.4, alpha: float = 1.0) -> None:
    s = cfg.feet.sole
    o = foot_outline(x, y, yaw, s.l_r, s.l_f, s.w)
    ax.plot(o[:, 0], o[:, 1], color=color, lw=lw, alpha=alpha)
    L = 0.8 * s.l_f
    ax.arrow(x, y, L * np.cos(yaw), L * np.sin(yaw), color=color, width=0.004, head_width=0.025, length_includes_head=True, alpha=alpha)


def plot_footholds(path: str | Path, hm: HeightMap, cfg: RobotConfig, report: dict, touchdowns: list[dict], pelvis_cmd: np.ndarray | None, pelvis_exec: np.ndarray, title: str = "") -> Path:
    """Top view: height map, commanded step targets (red), their executed first touchdowns
    (green, solid), every other touchdown (green, faint), commanded (red dashed) and executed
    (green) pelvis paths."""
    fig, ax = figure_for(hm)
    draw_heightmap(ax, hm, cmap="Greys", with_colorbar=bool(np.ptp(hm.grid) > 0))
    for r in report["steps"]:
        t = r["target"]
        _pose(ax, t["x"], t["y"], t["yaw"], cfg, COMMANDED, lw=2.8)  # wider: visible under a close execution
        if r["measured"] is not None:
            m = r["measured"]
            _pose(ax, m["x"], m["y"], m["yaw"], cfg, EXECUTED, lw=1.2)
    for td in touchdowns:
        _pose(ax, td["x"], td["y"], td["yaw"], cfg, EXECUTED, lw=0.8, alpha=0.45)
    if pelvis_cmd is not None and len(pelvis_cmd):
        ax.plot(pelvis_cmd[:, 0], pelvis_cmd[:, 1], "--", color=COMMANDED, lw=1.0, label="commanded pelvis")
    ax.plot(pelvis_exec[:, 0], pelvis_exec[:, 1], "-", color=EXECUTED, lw=1.0, label="executed pelvis")
    ax.plot([], [], color=COMMANDED, label="commanded foothold")
    ax.plot([], [], color=EXECUTED, label="executed (first touchdown)")
    s = report["summary"]
    info = f"fell: {report['fell']}"
    if s.get("e2d_mm_mean") is not None:
        info += f"   e2D {s['e2d_mm_mean']:.1f} mm   e3D {s['e3d_mm_mean']:.1f} mm   yaw {s['yaw_err_deg_mean']:.1f} deg"
    ax.set_title(f"{title}   {info}".strip())
    ax.legend(loc="upper right", fontsize=7)
    return save(fig, path)
