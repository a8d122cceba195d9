"""One origin for the meshcat viewer, the clicking page and its JSON API.

meshcat 0.3.2's server (`meshcat.servers.zmqserver.ZMQWebSocketBridge`) is a tornado application:
the viewer's files under ``/static/``, the scene websocket at ``/`` and a ZMQ socket the Python
client (`meshcat.Visualizer`) sends drawing commands to. `ViewServer` runs that bridge in a
background thread with extra routes on the same application, so the page can reach the websocket
and the API without crossing origins:

* ``GET /strider`` — the page (``viz/static/view.html``), which embeds meshcat's viewer JS from
  ``/static/main.min.js``; ``GET /`` without a websocket upgrade redirects there;
* ``GET /strider/static/<file>`` — the page's JS and CSS;
* ``GET /api/state``, ``POST /api/<action>`` — `strider_plan.viz.app.ViewApp` actions
  (``foothold``, ``undo``, ``clear``, ``plan``, ``execute``, ``save``).

Safety: the HTTP socket binds 127.0.0.1 unless another host is given; ZMQ uses a Unix socket in
a private temporary folder, never a TCP port; POSTs must be ``application/json`` from the same
origin (a page elsewhere cannot post without a CORS preflight, which is never granted); every
body is schema-checked (`strider_plan.viz.requests`) and a bad one gets HTTP 400 with the reason
while the server keeps running. The client never names a file: save writes the path given on
the command line.

Threads: the tornado IO loop runs in the server thread; the meshcat client and the session live
in one worker thread, and handlers await it, so a request never blocks the loop that relays the
drawing commands it causes.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import json
import shutil
import tempfile
import threading
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

import tornado.httpserver
import tornado.ioloop
import tornado.netutil
import tornado.web
from meshcat.servers.tree import SceneTree
from meshcat.servers.zmqserver import VIEWER_ROOT, StaticFileHandlerNoCache, WebSocketHandler, ZMQWebSocketBridge

from .capabilities import Unavailable
from .requests import RequestError, parse_json_object

STATIC_DIR = Path(__file__).resolve().parent / "static"
PAGE = "view.html"


class _SceneSocket(WebSocketHandler):
    """meshcat's websocket; a plain GET of ``/`` (a person typing the address) goes to the page."""

    async def get(self, *args: Any, **kwargs: Any) -> None:
        if self.request.headers.get("Upgrade", "").lower() != "websocket":
            self.redirect("/strider")
            return
        await super().get(*args, **kwargs)


class _Bridge(ZMQWebSocketBridge):
    """meshcat's bridge listening on one host only, with the viewer's extra routes.

    `ZMQWebSocketBridge.__init__` listens on every interface, so this sets the same fields itself
    and binds the HTTP socket to `host`.
    """

    def __init__(self, host: str, port: int, zmq_url: str, routes: list) -> None:
        self.host = host
        self.websocket_pool = set()
        self._routes = routes
        self.app = self.make_app()
        self.ioloop = tornado.ioloop.IOLoop.current()
        self.zmq_socket, self.zmq_stream, self.zmq_url = self.setup_zmq(zmq_url)
        self.sockets = tornado.netutil.bind_sockets(port, address=host)
        self.http = tornado.httpserver.HTTPServer(self.app, max_body_size=1 << 20)
        self.http.add_sockets(self.sockets)
        self.fileserver_port = self.sockets[0].getsockname()[1]
        self.web_url = f"http://{_url_host(host)}:{self.fileserver_port}/static/"
        self.tree = SceneTree()

    def make_app(self) -> tornado.web.Application:
        return tornado.web.Application(
            self._routes
            + [
                (r"/static/(.*)", StaticFileHandlerNoCache, {"path": VIEWER_ROOT, "default_filename": "index.html"}),
                (r"/", _SceneSocket, {"bridge": self}),
            ]
        )


def _url_host(host: str) -> str:
    return f"[{host}]" if ":" in host else host


class _Page(tornado.web.RequestHandler):
    def get(self) -> None:
        self.set_header("Content-Type", "text/html; charset=utf-8")
        self.set_header("Cache-Control", "no-store")
        self.write((STATIC_DIR / PAGE).read_bytes())


class _Api(tornado.web.RequestHandler):
    """``/api/<action>``: JSON in, JSON out; 400 for a bad request, 503 for a missing component."""

    def initialize(self, server: ViewServer) -> None:
        self.server = server

    def _send(self, status: int, payload: dict) -> None:
        self.set_status(status)
        self.set_header("Content-Type", "application/json")
        self.set_header("Cache-Control", "no-store")
        self.finish(json.dumps(payload, allow_nan=False))

    def _same_origin(self) -> bool:
        origin = self.request.headers.get("Origin")
        if origin is None:  # not a browser page (curl, tests, scripts)
            return True
        return origin.split("://", 1)[-1] == self.request.host

    async def get(self, action: str) -> None:
        if action != "state":
            self._send(405, {"error": f"GET is only for /api/state; use POST for /api/{action}"})
            return
        await self._run(action, {})

    async def post(self, action: str) -> None:
        if not self._same_origin():
            self._send(403, {"error": "cross-origin request refused"})
            return
        ctype = self.request.headers.get("Content-Type", "").split(";")[0].strip().lower()
        if ctype != "application/json":
            self._send(415, {"error": f"Content-Type must be application/json, got {ctype or 'none'!r}"})
            return
        try:
            body = parse_json_object(self.request.body)
        except RequestError as e:
            self._send(400, {"error": str(e)})
            return
        await self._run(action, body)

    async def _run(self, action: str, body: dict) -> None:
        try:
            result = await self.server.call(self.server.app.handle, action, body)
        except RequestError as e:
            self._send(400, {"error": str(e)})
        except Unavailable as e:
            self._send(503, {"error": str(e), "unavailable": True})
        except Exception as e:  # a bug: report it, keep serving
            traceback.print_exc()
            self._send(500, {"error": f"{type(e).__name__}: {e}"})
        else:
            self._send(200, result)


class ViewServer:
    """The viewer: start() returns once the page is served and the scene drawn; stop() ends it.

    `app_factory(zmq_url)` builds the `ViewApp` in the worker thread (it must own the meshcat client).
    """

    def __init__(self, app_factory: Callable[[str], Any], host: str = "127.0.0.1", port: int = 0) -> None:
        self.host = host
        self.port = port
        self._factory = app_factory
        self._tmp = Path(tempfile.mkdtemp(prefix="strider-view-"))
        self.zmq_url = f"ipc://{self._tmp / 'meshcat.zmq'}"
        self.worker = concurrent.futures.ThreadPoolExecutor(max_workers=1, thread_name_prefix="strider-view-worker")
        self._thread: threading.Thread | None = None
        self._ready = threading.Event()
        self._error: BaseException | None = None
        self.bridge: _Bridge | None = None
        self.loop: tornado.ioloop.IOLoop | None = None
        self.app: Any = None

    @property
    def url(self) -> str:
        assert self.bridge is not None, "server not started"
        return f"http://{_url_host(self.host)}:{self.bridge.fileserver_port}/strider"

    def routes(self) -> list:
        return [
            (r"/strider/?", _Page),
            (r"/strider/static/(.*)", StaticFileHandlerNoCache, {"path": str(STATIC_DIR)}),
            (r"/api/([a-z_]+)", _Api, {"server": self}),
        ]

    def _serve(self) -> None:
        asyncio.set_event_loop(asyncio.new_event_loop())
        try:
            self.bridge = _Bridge(self.host, self.port, self.zmq_url, self.routes())
            self.loop = self.bridge.ioloop
        except BaseException as e:  # bind failure etc.: report it to start()
            self._error = e
            self._ready.set()
            return
        self._ready.set()
        self.loop.start()
        self.bridge.http.stop()
        self.bridge.zmq_stream.close()
        self.bridge.zmq_socket.close(linger=0)
        self.loop.close(all_fds=False)

    async def call(self, fn: Callable, *args: Any) -> Any:
        """Run `fn(*args)` in the worker thread and await it (from a handler)."""
        return await asyncio.wrap_future(self.worker.submit(fn, *args))

    def start(self) -> ViewServer:
        self._thread = threading.Thread(target=self._serve, name="strider-view-server", daemon=True)
        self._thread.start()
        self._ready.wait()
        if self._error is not None:
            self.close_worker()
            raise self._error
        self.app = self.worker.submit(self._factory, self.zmq_url).result()
        self.worker.submit(self.app.setup).result()
        return self

    def stop(self) -> None:
        if self.app is not None and hasattr(self.app, "close"):
            self.worker.submit(self.app.close).result()
            self.app = None
        if self.loop is not None and self._thread is not None and self._thread.is_alive():
            self.loop.add_callback(self.loop.stop)
            self._thread.join(timeout=10)
        self.close_worker()

    def close_worker(self) -> None:
        self.worker.shutdown(wait=True, cancel_futures=True)
        shutil.rmtree(self._tmp, ignore_errors=True)

    def __enter__(self) -> ViewServer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()
