"""URDF reading and derived copies (never editing the installed package).

* :class:`UrdfInfo`: the kinematic tree (links, joints, origins, limits) of a URDF file;
* :func:`urdf_text_with_frames`: the same URDF with absolute mesh paths and extra fixed
  frames, as needed by placo (``left_foot``, ``right_foot``, ``trunk``, ...);
* :func:`cached_urdf_path`: writes such a text into ``$XDG_CACHE_HOME/strider_plan`` keyed
  by its content hash.
"""

from __future__ import annotations

import hashlib
import os
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from strider_plan.frames import mat_from_rpy
from strider_plan.robots.config import FrameConfig, RobotConfig, RobotConfigError, resolve_package_share

__all__ = ["UrdfJoint", "UrdfInfo", "resolve_mesh_uri", "urdf_text_with_frames", "cache_dir", "cached_urdf_path"]


def _vec(text: str | None) -> np.ndarray:
    return np.zeros(3) if not text else np.array([float(x) for x in text.split()])


def _float_attr(el: ET.Element | None, attr: str) -> float | None:
    """The attribute as a float, None where the element or the attribute is absent."""
    text = None if el is None else el.get(attr)
    return None if text is None else float(text)


def _link_of(path: str | Path, joint: ET.Element, tag: str) -> str:
    """The ``link`` of a joint's ``<parent>`` or ``<child>``; a joint without one is a broken URDF."""
    el = joint.find(tag)
    if el is None:
        raise RobotConfigError(f"{path}: joint {joint.get('name', '')!r} has no <{tag}> element")
    return el.get("link", "")


def homogeneous(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """4x4 transform from rotation and translation."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def frame_transform(frame: FrameConfig) -> np.ndarray:
    """``T_link_frame`` of a config frame."""
    return homogeneous(mat_from_rpy(frame.rpy), np.asarray(frame.offset, dtype=float))


@dataclass(frozen=True)
class UrdfJoint:
    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray  # 4x4 T_parent_child at q = 0
    axis: np.ndarray
    lower: float | None
    upper: float | None
    effort: float | None
    velocity: float | None


@dataclass
class UrdfInfo:
    """Kinematic tree of a URDF file."""

    path: Path
    links: list[str] = field(default_factory=list)
    joints: dict[str, UrdfJoint] = field(default_factory=dict)

    @classmethod
    def read(cls, path: str | Path) -> UrdfInfo:
        root = ET.parse(path).getroot()
        info = cls(path=Path(path))
        info.links = [ln.get("name", "") for ln in root.findall("link")]
        for j in root.findall("joint"):
            o = j.find("origin")
            lim = j.find("limit")
            ax = j.find("axis")
            info.joints[j.get("name", "")] = UrdfJoint(
                name=j.get("name", ""),
                type=j.get("type", ""),
                parent=_link_of(path, j, "parent"),
                child=_link_of(path, j, "child"),
                origin=homogeneous(
                    mat_from_rpy(_vec(None if o is None else o.get("rpy"))),
                    _vec(None if o is None else o.get("xyz")),
                ),
                axis=_vec(ax.get("xyz")) if ax is not None else np.array([1.0, 0.0, 0.0]),
                lower=_float_attr(lim, "lower"),
                upper=_float_attr(lim, "upper"),
                effort=_float_attr(lim, "effort"),
                velocity=_float_attr(lim, "velocity"),
            )
        return info

    @property
    def root_link(self) -> str:
        children = {j.child for j in self.joints.values()}
        roots = [ln for ln in self.links if ln not in children]
        return roots[0]

    def parent_joint(self, link: str) -> UrdfJoint | None:
        for j in self.joints.values():
            if j.child == link:
                return j
        return None

    def rigid_ancestor(self, link: str, is_body: Callable[[str], bool]) -> tuple[str, np.ndarray]:
        """Walk up fixed joints from ``link`` to the first link for which ``is_body`` holds.

        Returns that link and ``T_ancestor_link`` (used to place MuJoCo sites on links that
        MuJoCo's URDF import fused into their parent).
        """
        T = np.eye(4)
        cur = link
        while not is_body(cur):
            j = self.parent_joint(cur)
            if j is None or j.type != "fixed":
                raise RobotConfigError(f"link {link!r} is not rigidly attached to a model body")
            T = j.origin @ T
            cur = j.parent
        return cur, T

    def check_config(self, cfg: RobotConfig) -> None:
        """Raise :class:`RobotConfigError` if the config names joints/links absent from this URDF."""
        bad_j = [j for j in cfg.joints if j not in self.joints or self.joints[j].type in ("fixed", "floating")]
        if bad_j:
            raise RobotConfigError(f"{self.path}: config joints not movable joints of the URDF: {bad_j}")
        links = [f.link for f in cfg.operational_frames().values()] + [cfg.base.link]
        bad_l = [ln for ln in links if ln not in self.links]
        if bad_l:
            raise RobotConfigError(f"{self.path}: config links absent from the URDF: {bad_l}")
        movable = {n for n, j in self.joints.items() if j.type not in ("fixed",)}
        unlisted = sorted(movable - set(cfg.joints))
        if unlisted:
            raise RobotConfigError(f"{self.path}: URDF joints in no config group: {unlisted}")
        if self.root_link != cfg.base.link:
            raise RobotConfigError(f"{self.path}: base.link is {cfg.base.link!r} but the URDF root is {self.root_link!r}")


def resolve_mesh_uri(uri: str, urdf_dir: Path) -> str:
    """Absolute path of a URDF mesh ``filename`` (``package://pkg/rel``, ``file://``, relative)."""
    if uri.startswith("package://"):
        pkg, _, rel = uri[len("package://") :].partition("/")
        return str(resolve_package_share(pkg) / rel)
    if uri.startswith("file://"):
        return uri[len("file://") :]
    p = Path(uri)
    return str(p if p.is_absolute() else (urdf_dir / p).resolve())


def urdf_tree_with_frames(urdf_path: Path, frames: dict[str, FrameConfig] | None = None) -> ET.ElementTree:
    """The URDF as an element tree with absolute mesh paths and ``frames`` added as fixed links."""
    tree = ET.parse(urdf_path)
    root = tree.getroot()
    for mesh in root.iter("mesh"):
        if mesh.get("filename"):
            mesh.set("filename", resolve_mesh_uri(mesh.get("filename", ""), urdf_path.parent))
    existing = {ln.get("name") for ln in root.findall("link")}
    for name, fr in (frames or {}).items():
        if name in existing:
            raise RobotConfigError(f"{urdf_path}: cannot add frame {name!r}: the URDF already has that link")
        ET.SubElement(root, "link", {"name": name})
        j = ET.SubElement(root, "joint", {"name": f"{name}_frame_joint", "type": "fixed"})
        ET.SubElement(
            j,
            "origin",
            {"xyz": " ".join(repr(float(x)) for x in fr.offset), "rpy": " ".join(repr(float(x)) for x in fr.rpy)},
        )
        ET.SubElement(j, "parent", {"link": fr.link})
        ET.SubElement(j, "child", {"link": name})
    return tree


def urdf_text_with_frames(urdf_path: Path, frames: dict[str, FrameConfig] | None = None) -> str:
    """:func:`urdf_tree_with_frames` serialised to a string."""
    return ET.tostring(urdf_tree_with_frames(urdf_path, frames).getroot(), encoding="unicode")


def cache_dir() -> Path:
    """``$XDG_CACHE_HOME/strider_plan`` (default ``~/.cache/strider_plan``), created on demand."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    d = Path(base) / "strider_plan"
    d.mkdir(parents=True, exist_ok=True)
    return d


def cached_urdf_path(text: str, stem: str) -> Path:
    """Write ``text`` to ``<cache>/<stem>-<sha256[:16]>.urdf`` (once) and return its path."""
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    path = cache_dir() / f"{stem}-{digest}.urdf"
    if not path.is_file() or path.read_text() != text:
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        tmp.write_text(text)
        tmp.replace(path)
    return path
