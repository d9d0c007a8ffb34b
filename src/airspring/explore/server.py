"""Serving the explorer: a Bokeh server on 127.0.0.1 only, at port 5006 or the next free one.

The server serves the app's page, its websocket and Bokeh's own JavaScript (from the installed
package, not from a CDN); nothing else: no directory of the user's files is mounted. Websocket
connections are accepted from the page's own origin only.
"""

from __future__ import annotations

import errno
import socket

from ..errors import InputError
from ..model.suspension import Suspension

__all__ = ["HOST", "DEFAULT_PORT", "free_port", "make_server", "warm_up", "serve"]

#: The only address the explorer binds.
HOST = "127.0.0.1"
#: The first port tried.
DEFAULT_PORT = 5006
#: Ports tried after the first.
PORT_TRIES = 50
#: The largest websocket message accepted [bytes]: a sweep file of the allowed size, base64-encoded.
MAX_MESSAGE_BYTES = 80 * 1024 * 1024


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


def make_server(base: Suspension, port: int = DEFAULT_PORT):
    """A Bokeh server of the explorer for ``base`` on 127.0.0.1 (not started)."""
    from bokeh.application import Application
    from bokeh.application.handlers.function import FunctionHandler
    from bokeh.server.server import Server

    from .app import make_document

    port = free_port(port)
    app = Application(FunctionHandler(lambda doc: make_document(doc, base)))
    origins = [f"{HOST}:{port}", f"localhost:{port}"]
    return Server({"/": app}, address=HOST, port=port, allow_websocket_origin=origins, num_procs=1,
                  websocket_max_message_size=MAX_MESSAGE_BYTES, use_xheaders=False,
                  unused_session_lifetime_milliseconds=60_000, check_unused_sessions_milliseconds=30_000)


def warm_up(base: Suspension) -> None:
    """Build one document before serving, so the first page does not wait for the imports of the
    engines (SciPy, the model core) and the first computation."""
    from bokeh.document import Document

    from .app import make_document

    make_document(Document(), base)


def serve(base: Suspension, port: int = DEFAULT_PORT, *, open_browser: bool = True, announce=print) -> None:
    """Serve until interrupted; open the page in the browser unless ``open_browser`` is False
    (``announce`` gets the URL either way)."""
    server = make_server(base, port)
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
