"""The ``explore`` command: the design explorer in the browser (:mod:`airspring.explore`)."""

from __future__ import annotations

import sys

from ..errors import InputError

__all__ = ["add_cli", "cmd_explore"]

#: What to install when Bokeh is missing.
INSTALL_HINT = 'pip install "airspring[explore]"'


def cmd_explore(args) -> int:
    """``airspring explore [CONFIG] [--port N] [--no-browser] [--max-sessions N]``: serve until Ctrl-C."""
    from ..config.reader import load_config

    base = load_config(args.config)
    try:
        import bokeh  # noqa: F401 - the explorer's one extra dependency
    except ImportError:
        raise InputError(f"explore needs Bokeh: {INSTALL_HINT}") from None
    from ..explore.server import serve

    serve(base, args.port, open_browser=not args.no_browser, announce=lambda m: print(m, flush=True),
          max_sessions=args.max_sessions)
    return 0


def add_cli(subparsers) -> None:
    """Register ``explore`` on the CLI's subparsers object."""
    p = subparsers.add_parser("explore", help="the design explorer in the browser (every key a control, live curves)")
    p.add_argument("config", nargs="?", default="nieto2008", metavar="CONFIG",
                   help="TOML file or preset to start from (default nieto2008)")
    p.add_argument("--port", type=int, default=5006,
                   help="first port tried on 127.0.0.1 (default 5006; the next free one is used)")
    p.add_argument("--no-browser", action="store_true", help="do not open a browser; print the URL")
    p.add_argument("--max-sessions", type=int, default=10, metavar="N",
                   help="most open pages (sessions) at once, 1-200 (default 10); beyond them a page load gets 503")
    p.set_defaults(func=cmd_explore)


if __name__ == "__main__":  # pragma: no cover
    sys.exit("run `airspring explore`")
