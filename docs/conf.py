"""Sphinx configuration of airspring's documentation (``make docs``: ``sphinx-build -W`` into docs/_build).

The pages are Markdown (MyST); the API reference is generated from the numpydoc docstrings
(autodoc + napoleon, autosummary). The list of modules is found by walking the package, so a new
module appears in the reference without editing this file.
"""

import pkgutil
import re
from pathlib import Path

import airspring

project = "airspring"
author = "airspring developers"
copyright = "2026, airspring developers"
release = "0.1.0"

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = ["_build", "api/generated/*.rst.tmp"]
templates_path = ["_templates"]
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3

napoleon_numpy_docstring = True
napoleon_google_docstring = False
napoleon_use_rtype = False
napoleon_use_ivar = True  # "Attributes" as fields of the class: a NamedTuple's fields are not documented twice
autosummary_generate = True
autodoc_member_order = "bysource"
autodoc_typehints = "none"  # the docstrings give every argument's type and unit
add_module_names = False
# a name that several rooms re-export (e.g. ``Suspension`` in the top level and in model/) is
# documented once, at its defining module; the short names in docstrings are prose, not links
suppress_warnings = ["ref.python"]

html_theme = "furo"
html_title = "airspring"
html_static_path = []

HERE = Path(__file__).parent
SKIP = {"__main__"}


def _modules():
    """Every module of the package (dotted names), packages first, ``__main__`` left out."""
    names = ["airspring"]
    for info in pkgutil.walk_packages(airspring.__path__, "airspring."):
        if info.name.rsplit(".", 1)[-1] in SKIP:
            continue
        names.append(info.name)
    return sorted(names)


def _write_module_list():
    """docs/api/modules.rst: one autosummary table per room (generated at each build, gitignored)."""
    rooms = {}
    for name in _modules():
        parts = name.split(".")
        room = "airspring" if len(parts) <= 2 and not _is_package(name) else ".".join(parts[:2])
        rooms.setdefault(room, []).append(name)
    out = ["Modules", "=======", "", ".. This file is written by docs/conf.py at each build.", ""]
    for room, names in rooms.items():
        title = "Top level" if room == "airspring" else room
        out += [title, "-" * len(title), "", ".. autosummary::", "   :toctree: generated", ""]
        out += [f"   {n}" for n in names] + [""]
    text = "\n".join(out)
    target = HERE / "api" / "modules.rst"
    if not target.exists() or target.read_text() != text:
        target.write_text(text)


def _is_package(name):
    import importlib.util

    spec = importlib.util.find_spec(name)
    return spec is not None and spec.submodule_search_locations is not None


_write_module_list()

# --- plain-text moduli in docstrings ------------------------------------------------------------
# The docstrings write a modulus as |X/Y| (plain text, as in the code's comments); reST reads
# |...| as a substitution. Escape the bars outside inline literals, roles and math/literal blocks.
_LITERAL = re.compile(r"(``.+?``|:[a-z:]+:`[^`]*`|`[^`]*`_?)")


def _escape_bars(line):
    parts = _LITERAL.split(line)
    return "".join(p if i % 2 else p.replace("|", r"\|") for i, p in enumerate(parts))


def _process_docstring(app, what, name, obj, options, lines):
    block_indent = None  # inside a math or literal block: the indentation of its directive
    for i, line in enumerate(lines):
        stripped = line.lstrip()
        indent = len(line) - len(stripped)
        if block_indent is not None:
            if not stripped or indent > block_indent:
                continue
            block_indent = None
        if stripped.startswith(".. math::") or stripped.startswith(".. code") or line.rstrip().endswith("::"):
            block_indent = indent
            if stripped.startswith(".. math::") and stripped[len(".. math::"):].strip():
                continue
            if line.rstrip().endswith("::") and not stripped.startswith(".."):
                lines[i] = _escape_bars(line)
            continue
        if stripped.startswith("| ") or stripped.startswith("+-"):
            continue  # a line block or a grid table
        lines[i] = _escape_bars(line)


def setup(app):
    app.connect("autodoc-process-docstring", _process_docstring, priority=600)
