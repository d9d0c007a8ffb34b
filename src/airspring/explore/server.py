"""Serving the explorer: a Bokeh server on 127.0.0.1 only, at port 5006 or the next free one.

The server serves the app's page, its websocket and Bokeh's own JavaScript (from the installed
package, not from a CDN); nothing else: no directory of the user's files is mounted, and Bokeh's
``/autoload.js`` (embedding the app in another site's page) is refused. Its security model:

- **Host check** (DNS rebinding): a request whose ``Host`` is not ``127.0.0.1:PORT``,
  ``localhost:PORT`` or ``[::1]:PORT`` gets 403; websocket connections are accepted from the
  page's own origins only (:func:`allowed_hosts`), whatever ``BOKEH_ALLOW_WS_ORIGIN`` says.
- **Headers** on every response (:func:`security_headers`): a Content-Security-Policy whose
  scripts are the server's files and the page's two inline bootstrapping scripts, allowed by a
  nonce made per page (so markup slipped into a Div, such as ``<img onerror=...>``, does not run
  even if it were not escaped), ``frame-ancestors 'none'``, ``X-Frame-Options: DENY``,
  ``X-Content-Type-Options: nosniff``, ``Referrer-Policy: no-referrer``.
- **Bounded sessions**: a page load builds no session; the page's websocket does (Bokeh creates
  the session its token names), so a request that only fetches the page costs a token, not a
  document. At most :data:`MAX_SESSIONS` sessions live at once: beyond them a page load gets a
  short 503 page and a websocket is closed (1013, try again later). A session whose page closed
  is freed after :data:`UNUSED_SESSION_MS`. The page answers only a top-level page load
  (``Sec-Fetch-Dest: document`` where the browser sends it), not an image, script or frame of
  another site's page.
"""

from __future__ import annotations

import errno
import re
import secrets
import socket

from ..errors import InputError
from ..model.suspension import Suspension

__all__ = ["HOST", "DEFAULT_PORT", "MAX_SESSIONS", "free_port", "allowed_hosts", "security_headers", "make_server",
           "warm_up", "serve"]

#: The only address the explorer binds.
HOST = "127.0.0.1"
#: The first port tried.
DEFAULT_PORT = 5006
#: Ports tried after the first.
PORT_TRIES = 50
#: The largest websocket message accepted [bytes]: a sweep file of the allowed size, base64-encoded.
MAX_MESSAGE_BYTES = 80 * 1024 * 1024
#: The most live sessions (browser tabs, and pages loaded but not yet connected).
MAX_SESSIONS = 10
#: The largest cap allowed (``--max-sessions``).
MAX_SESSIONS_LIMIT = 200
#: A session with no open page is freed after this long [ms] (checked every CHECK_UNUSED_MS).
UNUSED_SESSION_MS = 15_000
CHECK_UNUSED_MS = 3_000
#: Websocket pings [ms]: a page gone without closing its connection is noticed.
KEEP_ALIVE_MS = 20_000
#: Where a page of its own is loaded (``Sec-Fetch-Dest``; absent from clients that do not send it).
PAGE_DESTINATIONS = ("document",)
_SCRIPT_TAG = re.compile(r"<script(?=[\s>])")


def free_port(start: int = DEFAULT_PORT, tries: int = PORT_TRIES) -> int:
    """The first port from ``start`` on which 127.0.0.1 can be bound.

    Raises
    ------
    InputError
        ``start`` outside 1-65535, or no free port among ``tries``.
    """
    if not 1 <= start <= 65535:
        raise InputError(f"--port {start}: must be in 1-65535")
    for port in range(start, min(start + tries, 65536)):
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
            try:
                s.bind((HOST, port))
            except OSError as exc:
                if exc.errno in (errno.EADDRINUSE, errno.EACCES):
                    continue
                raise
            return port
    raise InputError(f"--port {start}: no free port in {start}-{min(start + tries, 65536) - 1} on {HOST}")


def allowed_hosts(port: int) -> tuple[str, ...]:
    """The ``Host`` headers the explorer on ``port`` answers (lower case)."""
    return (f"{HOST}:{port}", f"localhost:{port}", f"[::1]:{port}")


def security_headers(port: int, nonce: str | None = None) -> dict:
    """The headers of every response of the explorer on ``port``.

    The Content-Security-Policy allows scripts from the server itself and, on the page, the inline
    scripts carrying ``nonce`` (Bokeh's bootstrapping); no other inline script or event handler
    attribute runs. ``'unsafe-eval'`` is there because BokehJS compiles the page's own CustomJS
    callbacks (the downloads, the link in the address bar) with ``new Function``; it lets no
    inline markup run. Styles may be inline: BokehJS styles its elements that way.
    """
    ws = " ".join(f"ws://{h}" for h in allowed_hosts(port) if not h.startswith("["))  # CSP has no IPv6 literals
    scripts = "'self' 'unsafe-eval'" + (f" 'nonce-{nonce}'" if nonce else "")
    csp = (f"default-src 'none'; script-src {scripts}; style-src 'self' 'unsafe-inline'; "
           f"img-src 'self' data: blob:; font-src 'self' data:; connect-src 'self' {ws}; "
           "frame-ancestors 'none'; base-uri 'none'; form-action 'none'; object-src 'none'")
    return {"Content-Security-Policy": csp, "X-Frame-Options": "DENY", "X-Content-Type-Options": "nosniff",
            "Referrer-Policy": "no-referrer", "Cross-Origin-Opener-Policy": "same-origin",
            "Cross-Origin-Resource-Policy": "same-origin"}


def _classes():
    """The tornado classes of the server (imported with Bokeh, only when serving)."""
    from bokeh.embed.bundle import bundle_for_objs_and_resources
    from bokeh.embed.elements import html_page_for_render_items
    from bokeh.embed.util import RenderItem
    from bokeh.server.server import BaseServer
    from bokeh.server.tornado import BokehTornado
    from bokeh.server.views.autoload_js_handler import AutoloadJsHandler
    from bokeh.server.views.doc_handler import DocHandler
    from bokeh.server.views.session_handler import SessionHandler
    from bokeh.server.views.ws import WSHandler
    from bokeh.util.serialization import make_globally_unique_css_safe_id
    from bokeh.util.token import generate_jwt_token, generate_session_id, get_session_id
    from tornado.web import OutputTransform, RequestHandler

    class Refused(RequestHandler):
        """Any request answered with ``status`` and a line of text."""

        def initialize(self, status: int = 403, text: str = "refused", **_) -> None:
            self.status, self.text = status, text

        def prepare(self) -> None:
            self.set_status(self.status)
            self.set_header("Content-Type", "text/plain; charset=utf-8")
            self.finish(self.text + "\n")

    class Headers(OutputTransform):
        """Puts :func:`security_headers` on a response (the page's nonce, if it has one)."""

        def __init__(self, request, port: int) -> None:
            self.request, self.port = request, port

        def transform_first_chunk(self, status_code, headers, chunk, finishing):
            for k, v in security_headers(self.port, getattr(self.request, "airspring_nonce", None)).items():
                headers[k] = v
            return status_code, headers, chunk

    class Page(SessionHandler):
        """The page: Bokeh's, with a session token but no session yet (the session, and its
        document, are built when the page's websocket connects: a request that only fetches the
        page costs no session); its inline scripts carry the response's nonce."""

        async def get(self, *args, **kwargs):
            app = self.application
            dest = self.request.headers.get("Sec-Fetch-Dest")
            if dest is not None and dest.lower() not in PAGE_DESTINATIONS:
                answer(self, 403, "the explorer opens as a page of its own, not inside another page")
                return
            live = app.live_sessions()
            if live >= app.max_sessions:
                self.set_header("Retry-After", str(UNUSED_SESSION_MS // 1000))
                answer(self, 503, too_many(live, app.max_sessions))
                return
            session_id = generate_session_id(secret_key=app.secret_key, signed=app.sign_sessions)
            # the token carries the link's arguments (the design), not the request's headers or cookies
            token = generate_jwt_token(session_id, secret_key=app.secret_key, signed=app.sign_sessions,
                                       expiration=app.session_token_expiration,
                                       extra_payload={"headers": {}, "cookies": {},
                                                      "arguments": dict(self.request.arguments or {})})
            item = RenderItem(token=token, elementid=make_globally_unique_css_safe_id(), use_for_title=True)
            page = html_page_for_render_items(bundle_for_objs_and_resources(None, app.resources()), {}, [item],
                                              "airspring explore")
            nonce = secrets.token_urlsafe(18)
            self.request.airspring_nonce = nonce
            self.set_header("Content-Type", "text/html; charset=utf-8")
            self.set_header("Cache-Control", "no-store")
            self.write(_SCRIPT_TAG.sub(f'<script nonce="{nonce}"', page))

    def too_many(live: int, cap: int) -> str:
        return (f"too many open sessions ({live}, at most {cap}): close a tab of the explorer or try again in "
                f"{UNUSED_SESSION_MS // 1000} s")

    def answer(handler, status: int, text: str) -> None:
        """Finish the response with ``status`` and a short page saying ``text``."""
        from .markup import esc

        handler.set_status(status)
        handler.set_header("Content-Type", "text/html; charset=utf-8")
        handler.set_header("Cache-Control", "no-store")
        handler.finish(f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>airspring explore"
                       f"</title></head><body><p>airspring explore: {esc(text)}</p></body></html>\n")

    class Socket(WSHandler):
        """Bokeh's websocket, from the page's own origins only; it builds the page's session
        (:func:`~.app.make_document`) unless :data:`MAX_SESSIONS` are live."""

        def check_origin(self, origin: str) -> bool:
            from urllib.parse import urlparse

            return urlparse(origin).netloc.lower() in self.application.websocket_origins

        def open(self):
            app = self.application
            token = getattr(self, "_token", None)
            if token is not None:
                try:
                    known = get_session_id(token) in app.session_ids()
                except Exception:  # a malformed token: Bokeh's open refuses it
                    known = True
                live = app.live_sessions()
                if not known and live >= app.max_sessions:
                    self.close(1013, too_many(live, app.max_sessions)[:120])  # 1013: try again later
                    return None
            return super().open()

        async def _async_open(self, token: str) -> None:
            sid = get_session_id(token)
            self.application.building.add(sid)  # counted while its session is built
            try:
                await super()._async_open(token)
            finally:
                self.application.building.discard(sid)

    class Tornado(BokehTornado):
        """Bokeh's tornado application with the Host check, the headers and the handlers above."""

        def __init__(self, *args, port: int, max_sessions: int, **kwargs) -> None:
            super().__init__(*args, **kwargs)
            self.port, self.max_sessions, self.building = port, max_sessions, set()
            self.hosts = allowed_hosts(port)
            replace = {DocHandler: Page, WSHandler: Socket, AutoloadJsHandler: Refused}
            for rule in self.wildcard_router.rules:
                if rule.target in replace:
                    if replace[rule.target] is Refused:
                        rule.target_kwargs = dict(status=404, text="not served")
                    rule.target = replace[rule.target]
            self.add_transform(lambda request: Headers(request, port))

        def session_ids(self) -> set:
            """The ids of the sessions alive or being built."""
            return {s.id for c in self.applications.values() for s in c.sessions} | self.building

        def live_sessions(self) -> int:
            return len(self.session_ids())

        def find_handler(self, request, **kwargs):
            if (request.headers.get("Host") or "").lower() not in self.hosts:
                return self.get_handler_delegate(request, Refused, dict(
                    status=403, text=f"airspring explore answers only Host {', '.join(self.hosts)}"))
            return super().find_handler(request, **kwargs)

    class Server(BaseServer):
        """The explorer's server: :class:`Tornado` on ``sockets`` (bound to 127.0.0.1)."""

        def __init__(self, tornado_app, sockets, port: int) -> None:
            from tornado.httpserver import HTTPServer
            from tornado.ioloop import IOLoop

            http = HTTPServer(tornado_app, xheaders=False)
            http.add_sockets(sockets)
            self._port = port
            super().__init__(IOLoop.current(), tornado_app, http)

        @property
        def port(self) -> int:
            return self._port

    return Tornado, Server


def make_server(base: Suspension, port: int = DEFAULT_PORT, *, max_sessions: int = MAX_SESSIONS):
    """A Bokeh server of the explorer for ``base`` on 127.0.0.1 (not started): the Host check,
    the headers and the session cap of this module's docstring."""
    from bokeh.application import Application
    from bokeh.application.handlers.function import FunctionHandler
    from tornado.netutil import bind_sockets

    from .app import make_document

    if not (isinstance(max_sessions, int) and 1 <= max_sessions <= MAX_SESSIONS_LIMIT):
        raise InputError(f"--max-sessions {max_sessions}: must be a whole number in 1-{MAX_SESSIONS_LIMIT}")

    def build(doc):
        with doc.models.freeze():  # the document's models are collected once, not per root
            make_document(doc, base)

    Tornado, Server = _classes()
    port = free_port(port)
    sockets = bind_sockets(port, address=HOST)
    try:
        app = Tornado({"/": Application(FunctionHandler(build))}, port=port, max_sessions=max_sessions,
                      extra_websocket_origins=list(allowed_hosts(port)), absolute_url=f"http://{HOST}:{port}/",
                      websocket_max_message_size_bytes=MAX_MESSAGE_BYTES,
                      unused_session_lifetime_milliseconds=UNUSED_SESSION_MS,
                      check_unused_sessions_milliseconds=CHECK_UNUSED_MS, keep_alive_milliseconds=KEEP_ALIVE_MS)
        return Server(app, sockets, port)
    except Exception:
        for s in sockets:
            s.close()
        raise


def warm_up(base: Suspension) -> None:
    """Build one document before serving, so the first page does not wait for the imports of the
    engines (SciPy, the model core) and the first computation."""
    from bokeh.document import Document

    from .app import make_document

    make_document(Document(), base)


def serve(base: Suspension, port: int = DEFAULT_PORT, *, open_browser: bool = True, announce=print,
          max_sessions: int = MAX_SESSIONS) -> None:
    """Serve until interrupted; open the page in the browser unless ``open_browser`` is False
    (``announce`` gets the URL either way); at most ``max_sessions`` live sessions."""
    server = make_server(base, port, max_sessions=max_sessions)
    warm_up(base)
    url = f"http://{HOST}:{server.port}/"
    server.start()
    announce(f"airspring explore: serving {url} (Ctrl-C to stop)")
    if open_browser:
        import webbrowser

        server.io_loop.add_callback(lambda: webbrowser.open(url))
    try:
        server.io_loop.start()
    except KeyboardInterrupt:
        pass
    finally:
        server.stop()
