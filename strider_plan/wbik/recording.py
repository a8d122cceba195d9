"""Recordings of a kinematic playback: a self-contained meshcat HTML, or a PNG strip.

``.html``: the robot's meshes (Pinocchio ``MeshcatVisualizer`` on the URDF copy with absolute
mesh paths), the terrain as a triangle mesh of the height map, the scenario's objects and the
footstep targets, animated with meshcat's ``Animation`` and frozen into one HTML file by
``Visualizer.static_html()`` (it needs the local meshcat server that ``meshcat.Visualizer()``
starts; the file then opens offline in any browser). The robot meshes make it ~30 MB.

``.png``: a strip of side views (x–z) of the robot's joint origins, for places where a browser is
not at hand.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["write_recording"]


def _terrain_mesh(hm, step: int = 2):
    import meshcat.geometry as mg

    ny, nx = hm.shape
    xs = hm.origin[0] + (np.arange(0, nx, step) + 0.5) * hm.resolution
    ys = hm.origin[1] + (np.arange(0, ny, step) + 0.5) * hm.resolution
    X, Y = np.meshgrid(xs, ys)
    Z = np.nan_to_num(np.asarray(hm.lookup_exact(X, Y)), nan=-0.5)
    verts = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
    h, w = X.shape
    idx = np.arange(h * w).reshape(h, w)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return mg.TriangularMeshGeometry(verts, faces)


def _html(pb, res, out: Path, stride: int) -> Path:
    import meshcat
    import meshcat.animation as ma
    import meshcat.geometry as mg
    import meshcat.transformations as mt
    import pinocchio as pin
    from pinocchio.visualize import MeshcatVisualizer

    from ..robots import placo_urdf_path

    path = str(placo_urdf_path(pb.cfg))
    model, col, vis_model = pin.buildModelsFromUrdf(path, root_joint=pin.JointModelFreeFlyer())
    vis = meshcat.Visualizer()
    viz = MeshcatVisualizer(model, col, vis_model)
    viz.initViewer(viewer=vis, loadModel=False)
    viz.loadViewerModel(rootNodeName="robot")
    vis["terrain"].set_object(_terrain_mesh(pb.gen.heightmap()), mg.MeshLambertMaterial(color=0x9A9A8A))
    for o in pb.scen.objects:
        vis["objects"][o.name].set_object(mg.Box(list(o.size)), mg.MeshLambertMaterial(color=0xC08040))
    for k, st in enumerate(pb.gen.commanded_steps):
        f = st.target
        node = vis["footholds"][f"{k:03d}"]
        node.set_object(mg.Box([0.18, 0.07, 0.005]), mg.MeshLambertMaterial(color=0x3070D0 if st.side == "left" else 0xD03030, opacity=0.6))
        node.set_transform(mt.translation_matrix([f.x + 0.035, f.y, f.z + 0.003]) @ mt.rotation_matrix(f.yaw, [0, 0, 1]))
    # camera: beside the course, looking at its middle (meshcat's camera node is y-up)
    x0, y0, x1, y1 = pb.gen.heightmap().extent
    vis["/Cameras/default"].set_transform(mt.translation_matrix([0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.6]))
    vis["/Cameras/default/rotated/<object>"].set_property("position", [0.0, 1.6, 0.55 * (x1 - x0) + 1.0])
    rate = pb.gen.p.rate
    anim = ma.Animation(default_framerate=max(1, round(rate / stride)))
    real_viewer = viz.viewer
    for i, rec in enumerate(res.ticks[::stride]):
        with anim.at_frame(vis, i) as frame:
            viz.viewer = frame
            viz.display(rec.q)
            for name, T in rec.objects.items():
                frame["objects"][name].set_transform(T)
    viz.viewer = real_viewer
    vis.set_animation(anim, play=True, repetitions=1)
    html = vis.static_html()
    out.write_text(html)
    return out


def _png(pb, res, out: Path, stride: int) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pinocchio as pin

    model = pb.ik.model
    data = model.createData()
    frames = res.ticks[:: max(stride, len(res.ticks) // 12 or 1)][:12]
    fig, axes = plt.subplots(1, len(frames), figsize=(2.0 * len(frames), 3.2), sharey=True)
    axes = np.atleast_1d(axes)
    for ax, rec in zip(axes, frames):
        pin.forwardKinematics(model, data, rec.q)
        pts = np.array([data.oMi[j].translation for j in range(1, model.njoints)])
        for j in range(2, model.njoints):
            p = model.parents[j]
            if p >= 1:
                a, b = data.oMi[p].translation, data.oMi[j].translation
                ax.plot([a[0], b[0]], [a[2], b[2]], "k-", lw=1)
        ax.plot(pts[:, 0], pts[:, 2], "o", ms=1.5)
        cx = float(pts[:, 0].mean())
        ax.set_xlim(cx - 0.6, cx + 0.6)
        ax.set_ylim(-0.1, 1.5)
        ax.set_aspect("equal")
        ax.set_title(f"t={rec.t:.1f}s {rec.mode}", fontsize=7)
        ax.tick_params(labelsize=6)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def write_recording(pb, res, out: Path, stride: int = 5) -> Path:
    """Write ``res`` (a :class:`~strider_plan.commands.playback.PlaybackResult`) to ``out`` (.html or .png)."""
    out = Path(out)
    if out.suffix.lower() == ".png":
        return _png(pb, res, out, stride)
    if out.suffix.lower() not in (".html", ".htm"):
        from ..errors import UserError

        raise UserError(f"{out}: the recording is .html (meshcat) or .png (strip)")
    return _html(pb, res, out, stride)
