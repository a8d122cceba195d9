"""Fig. 5 of the paper (Fig. 4/5 in the issue): the stepping-stone course seen from above, commanded
(red) against executed (green) footholds, and a short video, per controller pair.

Each pair runs ``scenarios/stepping_stones.yaml`` once from the deterministic reset (seed 0, no
reset noise), as ``strider-plan run … --plot … --video …`` does (the runner's own ``--plot`` and
offscreen video), in a fresh process through :func:`strider_plan.jobs.run_jobs`. A video larger
than ``max_video_mb`` is re-encoded at a lower bit rate with the ffmpeg that imageio-ffmpeg ships.
"""

from __future__ import annotations

import subprocess
from dataclasses import dataclass
from pathlib import Path

from strider_plan.experts.sweep import PRELOAD
from strider_plan.jobs import PoolConfig, run_jobs

from .evaluate import scenario_file

__all__ = ["Fig5Job", "run_fig5_job", "run_fig5", "DEFAULT_PAIRS", "shrink_video", "markdown"]

#: (lower, upper, file stem): the shipped student with the shipped upper policy, and the experts.
DEFAULT_PAIRS = (("policies/student_g1", "policies/upper_g1", "student"), ("expert", "expert", "expert"))


@dataclass(frozen=True)
class Fig5Job:
    scenario: str  #: scenario file
    lower: str  #: lower policy (name or folder)
    upper: str  #: upper policy (name or folder)
    stem: str  #: output files are <out_dir>/fig5_<stem>.png, .mp4, .json
    out_dir: str
    seed: int = 0
    video: bool = True
    max_video_mb: float = 2.0  #: re-encode a larger video at a lower bit rate


def shrink_video(path: Path, max_mb: float) -> Path:
    """Re-encode ``path`` (H.264) at the bit rate that fits ``max_mb`` over its duration, if it is larger."""
    if path.stat().st_size <= max_mb * 1e6:
        return path
    import imageio.v2 as imageio
    import imageio_ffmpeg

    with imageio.get_reader(str(path)) as r:
        seconds = max(float(r.get_meta_data().get("duration") or 1.0), 1.0)
    kbps = int(0.9 * max_mb * 8e3 / seconds)
    tmp = path.with_suffix(".small.mp4")
    subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-loglevel", "error", "-i", str(path), "-c:v", "libx264", "-b:v", f"{kbps}k", "-pix_fmt", "yuv420p", str(tmp)], check=True)
    tmp.replace(path)
    return path


def run_fig5_job(job: Fig5Job) -> dict:
    """One run with the plot (and the video); its fall, foothold figures and files."""
    from strider_plan.sim.runner import RunOptions, run

    out = Path(job.out_dir)
    files = {"plot": out / f"fig5_{job.stem}.png", "json": out / f"fig5_{job.stem}.json"}
    if job.video:
        files["video"] = out / f"fig5_{job.stem}.mp4"
    res = run(Path(job.scenario), RunOptions(lower=job.lower, upper=job.upper, seed=job.seed, progress=False, plot=files["plot"], json=files["json"], video=files.get("video")))
    if job.video:
        shrink_video(files["video"], job.max_video_mb)
    rep = res.report
    return {
        "stem": job.stem,
        "fell": rep["fell"],
        "fall_time_s": rep["fall_time_s"],
        "fall_reason": rep.get("fall_reason"),
        "sim_time_s": rep["sim_time_s"],
        "summary": rep["summary"],
        "steps": [{k: s.get(k) for k in ("index", "side", "touched", "t_touchdown", "e2d_mm", "e3d_mm")} for s in rep["steps"]],
        "files": {k: str(v) for k, v in files.items()},
        "video_mb": files["video"].stat().st_size / 1e6 if job.video else None,
    }


def run_fig5(pairs: list[tuple[str, str, str]], out_dir: Path, scenario: str = "stepping_stones", video: bool = True, workers: int = 1) -> list[dict]:
    """One run per pair (fresh processes); a run that raises is ``{"stem", "error"}``."""
    from .table2 import _policy

    f = str(scenario_file(scenario))
    jobs = [Fig5Job(f, _policy(lo), _policy(up), stem, str(out_dir), video=video) for lo, up, stem in pairs]
    results = run_jobs(run_fig5_job, jobs, PoolConfig(workers=workers, preload=PRELOAD))
    return [r.value if r.ok else {"stem": jobs[r.index].stem, "error": r.error} for r in results]


def markdown(results: list[dict], pairs: list[tuple[str, str, str]]) -> str:
    """The per-pair figures and the images, for docs/reproduction/fig5.md."""
    names = {stem: f"{lo} / {up}" for lo, up, stem in pairs}
    lines = ["| lower / upper | fell | steps touched / commanded | e_2D (mm) | e_3D (mm) | yaw (deg) | video |", "|---|---|---|---|---|---|---|"]
    for r in results:
        if "error" in r:
            lines.append(f"| {names[r['stem']]} | run failed: {r['error']} | | | | | |")
            continue
        s = r["summary"]
        fell = f"at {r['fall_time_s']:.1f} s ({r['fall_reason']})" if r["fell"] else "no"

        def f(v: float | None) -> str:
            return "–" if v is None else f"{v:.1f}"

        vid = f"[fig5_{r['stem']}.mp4](fig5_{r['stem']}.mp4) ({r['video_mb']:.2f} MB)" if r.get("video_mb") else "–"
        lines.append(f"| {names[r['stem']]} | {fell} | {s['steps_touched']} / {s['steps_commanded']} | {f(s['e2d_mm_mean'])} | {f(s['e3d_mm_mean'])} | {f(s['yaw_err_deg_mean'])} | {vid} |")
    lines.append('| paper (LD-PPO, TianGong Omni in MuJoCo) | no | – | – | – | – | (figure only: "closely aligned in both position and yaw") |')
    for r in results:
        if "error" not in r:
            lines += ["", f"![{names[r['stem']]}](fig5_{r['stem']}.png)"]
    return "\n".join(lines)
