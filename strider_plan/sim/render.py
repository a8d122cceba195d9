"""Offscreen video of a run (MuJoCo ``Renderer``; EGL or OSMesa through ``MUJOCO_GL``) and viewers.

Rendering needs an OpenGL backend: with no display set ``MUJOCO_GL=egl`` (package ``libegl1``)
or ``MUJOCO_GL=osmesa`` (``libosmesa6``); :func:`ensure_gl_backend` picks EGL when nothing is set
and no display exists. Videos are written as H.264 mp4 through imageio-ffmpeg.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

__all__ = ["ensure_gl_backend", "VideoParams", "VideoRecorder", "has_display"]


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def ensure_gl_backend() -> str:
    """Select EGL for headless rendering unless ``MUJOCO_GL`` is set (call before rendering).

    MuJoCo picks its GL context class when it is imported; if that happened without
    ``MUJOCO_GL`` and there is no display, the EGL context class is swapped in here.
    """
    if "MUJOCO_GL" not in os.environ and not has_display():
        os.environ["MUJOCO_GL"] = "egl"
        os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
        from mujoco.egl import GLContext
        from mujoco.rendering.classic import gl_context

        gl_context.GLContext = GLContext
    return os.environ.get("MUJOCO_GL", "glfw")


@dataclass(frozen=True)
class VideoParams:
    #: 20 fps at 480x360 without shadows: software EGL (no GPU) renders G1's 290k-triangle visual
    #: meshes in ~0.2 s a frame, so a 20 s run takes about a minute to record.
    fps: int = 20
    width: int = 480
    height: int = 360
    distance: float = 3.0  # m, tracking camera distance to the pelvis
    azimuth: float = 135.0  # deg
    elevation: float = -20.0  # deg


class VideoRecorder:
    """Renders the scene from a camera tracking a body and writes an mp4."""

    def __init__(self, model: mujoco.MjModel, path: str | Path, track_body: int, params: VideoParams = VideoParams()) -> None:
        ensure_gl_backend()
        import imageio.v2 as imageio

        self.params = params
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            self.renderer = mujoco.Renderer(model, params.height, params.width)
        except Exception as e:  # GL backends raise various errors
            raise RuntimeError(f"offscreen rendering failed with MUJOCO_GL={os.environ.get('MUJOCO_GL')!r} ({e}); install libegl1 (MUJOCO_GL=egl) or libosmesa6 (MUJOCO_GL=osmesa)") from None
        self.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
        self.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
        self.opt = mujoco.MjvOption()
        self.opt.geomgroup[0] = 0  # robot collision meshes (the visual ones are group 1)
        self.cam = mujoco.MjvCamera()
        self.cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        self.cam.trackbodyid = track_body
        self.cam.distance, self.cam.azimuth, self.cam.elevation = params.distance, params.azimuth, params.elevation
        self.writer = imageio.get_writer(str(self.path), fps=params.fps, codec="libx264", quality=7, macro_block_size=8)
        self.frames = 0
        self._next_t = 0.0

    def maybe_capture(self, data: mujoco.MjData) -> None:
        """Capture a frame if one is due at ``data.time`` (at ``fps``)."""
        if data.time + 1e-9 >= self._next_t:
            self.renderer.update_scene(data, self.cam, self.opt)
            self.writer.append_data(np.asarray(self.renderer.render()))
            self.frames += 1
            self._next_t += 1.0 / self.params.fps

    def close(self) -> Path:
        self.writer.close()
        self.renderer.close()
        return self.path
