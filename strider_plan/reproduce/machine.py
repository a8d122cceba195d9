"""What machine a reproduction ran on, and when (written at the head of every page)."""

from __future__ import annotations

import os
import platform
import subprocess
import time
from pathlib import Path

__all__ = ["machine", "revision", "stamp"]


def machine() -> str:
    """CPU model, logical cores, the load when it started and the OS, in one line."""
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = f", load average {os.getloadavg()[0]:.1f}" if hasattr(os, "getloadavg") else ""
    return f"{model}, {os.cpu_count()} logical cores{load}; {platform.system()} {platform.release()}; Python {platform.python_version()}; CPU only"


def revision() -> str:
    """The commit the code ran at, and the paths with uncommitted changes (other work in the same tree)."""
    root = Path(__file__).resolve().parents[2]
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", "strider_plan"], cwd=root, capture_output=True, text=True, check=True).stdout.split("\n")
    except (OSError, subprocess.CalledProcessError):
        return "unknown (not a git checkout)"
    changed = [line[3:] for line in dirty if line.strip()]
    return head + (f" with uncommitted changes in {', '.join(changed)}" if changed else "")


def stamp(command: str, wall_s: float | None = None, code: str | None = None) -> str:
    """The page's provenance lines: the command, the machine, the code (``code``: the
    :func:`revision` taken when the command started; default now), the date and the wall time."""
    when = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    took = "" if wall_s is None else f", {wall_s:.0f} s wall" if wall_s < 60 else f", {wall_s / 60:.1f} min wall"
    return f"Command: `{command}`  \nMachine: {machine()}  \nCode: {code or revision()}  \nDate: {when}{took}"
