"""The map editor's HTTP server: the page's static files and the JSON API, on 127.0.0.1 only.

Routes: ``GET /`` (the page), ``GET /static/NAME`` (a file shipped in ``ark/editor/static``),
``GET /api/world``, ``POST /api/validate``, ``POST /api/save``, ``POST /api/plan``, and for the text view
``GET /api/source``, ``POST /api/parse``, ``POST /api/source``. Everything else is 404,
and a path with a ``..`` or ``.`` segment, a backslash, a NUL or a doubled slash (raw or percent-encoded)
is refused with 403 before routing. Static names are looked up among the files the package ships, never
joined onto a filesystem path, so no request can read outside them.

Requests are accepted only with a ``Host`` of this server (127.0.0.1 or localhost at its port), which
defeats DNS rebinding; ``POST`` bodies must be ``application/json`` (which a foreign page cannot send
without a CORS preflight this server never grants) from no ``Origin`` or this server's own.
"""

from __future__ import annotations

import json
import re
import threading
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from typing import Any
from urllib.parse import unquote, urlsplit

from ark.editor.api import MapDocument, Reply
from ark.style import editor_css

__all__ = ["MAX_BODY", "EditorServer", "start_server", "static_files"]

MAX_BODY = 32 * 1024 * 1024  # bytes; far above any real map's JSON
_TYPES = {
    ".html": "text/html; charset=utf-8",
    ".js": "text/javascript; charset=utf-8",
    ".css": "text/css; charset=utf-8",
    ".png": "image/png",
    ".svg": "image/svg+xml",
}
# The page needs nothing from elsewhere; this also keeps it working offline.
_CSP = "default-src 'self'; img-src 'self' data:; style-src 'self'; script-src 'self'; connect-src 'self'"
_BAD_SEGMENT = re.compile(r"(^|/)\.{1,2}(/|$)")


def static_files() -> dict[str, bytes]:
    """The page files by name (``index.html``, ``editor.js``, ``editor.css``, ``palette.css``, ...)."""
    folder = resources.files("ark.editor").joinpath("static")
    files = {
        entry.name: entry.read_bytes()
        for entry in folder.iterdir()
        if entry.is_file() and entry.name.rsplit(".", 1)[-1] in {t[1:] for t in _TYPES}
    }
    files["palette.css"] = editor_css().encode("utf-8")  # the colours of every other ark picture (ark.style)
    return files


def _is_traversal(raw_path: str) -> bool:
    """True for a request path that tries to leave its folder, before or after percent-decoding."""
    for candidate in (raw_path, unquote(raw_path), unquote(unquote(raw_path))):
        if "\\" in candidate or "\x00" in candidate or "//" in candidate:
            return True
        if _BAD_SEGMENT.search(candidate):
            return True
    return False


class EditorServer(ThreadingHTTPServer):
    """A threading HTTP server for one ``MapDocument``, bound to 127.0.0.1."""

    daemon_threads = True
    allow_reuse_address = True

    def __init__(self, document: MapDocument, port: int = 0, *, quiet: bool = True) -> None:
        self.document = document
        self.quiet = quiet
        self.files = static_files()
        super().__init__(("127.0.0.1", port), _Handler)

    @property
    def port(self) -> int:
        """The TCP port the server listens on (useful with ``port=0``)."""
        return int(self.server_address[1])

    @property
    def url(self) -> str:
        """The page's address."""
        return f"http://127.0.0.1:{self.port}/"

    def allowed_hosts(self) -> set[str]:
        """The ``Host`` header values this server answers to."""
        return {f"127.0.0.1:{self.port}", f"localhost:{self.port}"}


class _Handler(BaseHTTPRequestHandler):
    server: EditorServer
    server_version = "ark-edit"
    sys_version = ""
    protocol_version = "HTTP/1.1"

    # -- plumbing ----------------------------------------------------------------------------------

    def log_message(self, format: str, *args: Any) -> None:
        if not self.server.quiet:
            super().log_message(format, *args)

    def _send(self, status: int, body: bytes, content_type: str) -> None:
        self.send_response(status)
        self.send_header("Content-Type", content_type)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        self.send_header("Content-Security-Policy", _CSP)
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def _json(self, status: int, body: dict[str, Any]) -> None:
        self._send(status, json.dumps(body).encode("utf-8"), "application/json")

    def _error(self, status: HTTPStatus, reason: str) -> None:
        # A refused request's body may be unread: never parse it as the next request on this connection.
        self.close_connection = True
        self._json(status.value, {"ok": False, "reason": reason})

    def _refused(self) -> str | None:
        """Why this request is refused before routing, or None."""
        if self.headers.get("Host", "") not in self.server.allowed_hosts():
            return "unknown Host"
        if _is_traversal(self.path):
            return "path traversal"
        return None

    # -- methods -----------------------------------------------------------------------------------

    def do_GET(self) -> None:
        refusal = self._refused()
        if refusal is not None:
            self._error(HTTPStatus.FORBIDDEN, refusal)
            return
        path = urlsplit(self.path).path
        if path in ("/", "/index.html"):
            self._static("index.html")
        elif path.startswith("/static/"):
            self._static(unquote(path[len("/static/") :]))
        elif path == "/api/world":
            self._reply(self.server.document.get_world())
        elif path == "/api/source":
            self._reply(self.server.document.source())
        else:
            self._error(HTTPStatus.NOT_FOUND, "no such page")

    def do_HEAD(self) -> None:
        self.do_GET()

    def do_POST(self) -> None:
        refusal = self._refused()
        if refusal is not None:
            self._error(HTTPStatus.FORBIDDEN, refusal)
            return
        origin = self.headers.get("Origin")
        if origin is not None and origin.rstrip("/") + "/" not in {f"http://{h}/" for h in self.server.allowed_hosts()}:
            self._error(HTTPStatus.FORBIDDEN, "foreign Origin")
            return
        routes = {
            "/api/validate": self.server.document.validate,
            "/api/save": self.server.document.save,
            "/api/plan": self.server.document.plan,
            "/api/parse": self.server.document.parse,
            "/api/source": self.server.document.save_source,
        }
        action = routes.get(urlsplit(self.path).path)
        if action is None:
            self._error(HTTPStatus.NOT_FOUND, "no such endpoint")
            return
        content_type = self.headers.get("Content-Type", "").split(";")[0].strip().lower()
        if content_type != "application/json":
            self._error(HTTPStatus.UNSUPPORTED_MEDIA_TYPE, "send application/json")
            return
        try:
            length = int(self.headers.get("Content-Length", ""))
        except ValueError:
            self._error(HTTPStatus.LENGTH_REQUIRED, "Content-Length required")
            return
        if length < 0:
            self._error(HTTPStatus.BAD_REQUEST, "negative Content-Length")
            return
        if length > MAX_BODY:
            self._error(HTTPStatus.REQUEST_ENTITY_TOO_LARGE, f"body over {MAX_BODY} bytes")
            return
        try:
            body = json.loads(self.rfile.read(length).decode("utf-8"))
        except (UnicodeDecodeError, ValueError, RecursionError):
            self._error(HTTPStatus.BAD_REQUEST, "the body is not JSON")
            return
        try:
            reply = action(body)
        except Exception as err:  # a bug below must still give the page an answer, not a dropped connection
            self.log_error("internal error in %s: %r", self.path, err)
            self._error(HTTPStatus.INTERNAL_SERVER_ERROR, f"internal error: {type(err).__name__}: {err}")
            return
        self._reply(reply)

    def _refuse_method(self) -> None:
        self._error(HTTPStatus.METHOD_NOT_ALLOWED, f"{self.command} is not supported")

    do_PUT = do_DELETE = do_PATCH = _refuse_method

    # -- answers -----------------------------------------------------------------------------------

    def _static(self, name: str) -> None:
        data = self.server.files.get(name)
        if data is None:
            self._error(HTTPStatus.NOT_FOUND, "no such file")
            return
        self._send(200, data, _TYPES["." + name.rsplit(".", 1)[-1]])

    def _reply(self, reply: Reply) -> None:
        self._json(reply.status, reply.body)


def start_server(document: MapDocument, port: int = 0) -> tuple[EditorServer, threading.Thread]:
    """Serve ``document`` on 127.0.0.1:``port`` in a background thread (for tests and embedding)."""
    server = EditorServer(document, port)
    # A short poll interval makes shutdown() quick (it waits for the loop's next poll).
    thread = threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.05}, name="ark-edit", daemon=True)
    thread.start()
    return server, thread
