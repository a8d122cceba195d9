"""Command: `view` — the interactive foothold-clicking page (meshcat + JSON API on one origin)."""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from pathlib import Path

from ..scenario import load_scenario


def make_server(
    scenario: str | Path, *, host: str = "127.0.0.1", port: int = 0, save: Path | None = None, robot: bool = True, policies: tuple[str, str] = ("replay", "hold"), full_meshes: bool = False
):
    """A started-on-demand `ViewServer` for a scenario file (validated before anything starts)."""
    from ..draw.scene import SceneStyle
    from .app import ViewApp
    from .server import ViewServer
    from .session import FootstepSession

    scen = load_scenario(scenario)
    session = FootstepSession(scen, save_path=save)
    style = SceneStyle(robot_mesh_cell=None, ghost_mesh_cell=None) if full_meshes else SceneStyle()
    return ViewServer(lambda zmq_url: ViewApp(session, zmq_url, robot=robot, policies=policies, style=style), host=host, port=port)


def check_policies(robot: str, lower: str, upper: str) -> None:
    """Resolve Execute's policies now, so a bad name fails at start with the runner's message."""
    from ..errors import UserError
    from ..robots import load_robot_config
    from ..sim.card import CardError
    from ..sim.registry import resolve_policy

    cfg = load_robot_config(robot)
    for spec, role in ((lower, "lower"), (upper, "upper")):
        try:
            resolve_policy(spec, role, cfg)
        except (CardError, FileNotFoundError, ValueError) as e:
            raise UserError(f"--{role} {spec!r}: {e}") from None


def _view(args: argparse.Namespace) -> int:
    from ..errors import UserError

    if args.port is not None and not (0 <= args.port < 65536):
        raise UserError(f"--port must be in [0, 65535], got {args.port}")
    if args.save is not None and args.save.suffix not in (".yaml", ".yml"):
        raise UserError(f"--save must name a .yaml file, got {args.save}")
    check_policies(load_scenario(args.scenario).robot, args.lower, args.upper)
    server = make_server(args.scenario, host=args.host, port=args.port or 0, save=args.save, robot=not args.no_robot, policies=(args.lower, args.upper), full_meshes=args.full_meshes)
    try:
        server.start()
    except OSError as e:
        raise UserError(f"cannot listen on {args.host}:{args.port}: {e.strerror or e}") from None
    print(f"strider-plan view: {server.url}", flush=True)
    if args.host not in ("127.0.0.1", "localhost", "::1"):
        print(f"warning: listening on {args.host}: anyone who can reach it can drive the viewer and write {args.save or 'no file'}", file=sys.stderr, flush=True)
    if args.save is not None:
        print(f"save writes {args.save}", flush=True)
    done = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: done.set())
    try:
        done.wait()
    except KeyboardInterrupt:
        pass
    finally:
        server.stop()
    return 0


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    p = commands.add_parser("view", help="serve the foothold-clicking page (meshcat) on 127.0.0.1 and print its URL")
    p.add_argument("scenario")
    p.add_argument("--port", type=int, default=None, help="HTTP port (default: a free one)")
    p.add_argument("--host", default="127.0.0.1", help="interface to bind (default 127.0.0.1; anything else exposes the page)")
    p.add_argument("--save", type=Path, default=None, help="scenario YAML that the page's Save button writes")
    p.add_argument("--no-robot", action="store_true", help="do not load the robot meshes (faster start)")
    p.add_argument("--full-meshes", action="store_true", help="send the URDF meshes unsimplified (for a browser with a GPU)")
    p.add_argument("--lower", default="replay", help="lower-body policy Execute runs (as `strider-plan run --lower`; default replay)")
    p.add_argument("--upper", default="hold", help="upper-body policy Execute runs (default hold)")
    p.set_defaults(func=_view)
