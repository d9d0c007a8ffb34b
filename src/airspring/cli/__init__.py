"""The command line, the only room that parses arguments and prints: :mod:`.commands` holds the
parser and the analysis commands, :mod:`.strategy`, :mod:`.sweep` and :mod:`.design` register the
commands of those rooms, :mod:`.args` the argument types (units at the edge) and :mod:`.output`
the printing helpers. Nothing outside this room imports it; ``airspring.cli:main`` is the console
script."""

from .commands import build_parser, main

__all__ = ["main", "build_parser"]
