"""Every package's docstring names each of its modules and subpackages, and no module it does not
hold (issue 19 item 5: eight package docstrings had drifted from their folders).

A module is named as ``:mod:`.name``` (relative) or ``:mod:`airspring.room.name```; ``__main__``
modules are the command line's entry points and need not be named.
"""

import ast
import re
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "airspring"
PACKAGES = sorted(p.parent for p in SRC.rglob("__init__.py") if "__pycache__" not in p.parts)
MOD_ROLE = re.compile(r":mod:`~?([\w.]+)`")


def members(package):
    """The modules and subpackages of a package folder, by name."""
    names = {p.stem for p in package.glob("*.py") if p.stem not in {"__init__", "__main__"}}
    names |= {p.name for p in package.iterdir() if (p / "__init__.py").is_file()}
    return names


def named(package, doc, root=SRC):
    """The names of this package's own members that the docstring cites with :mod:."""
    dotted = ".".join(("airspring",) + package.relative_to(root).parts)
    out = set()
    for ref in MOD_ROLE.findall(doc):
        if ref.startswith(".") and not ref.startswith(".."):
            out.add(ref[1:].split(".")[0])
        elif ref.startswith(dotted + "."):
            out.add(ref[len(dotted) + 1:].split(".")[0])
    return out


@pytest.mark.parametrize("package", PACKAGES, ids=lambda p: str(p.relative_to(SRC.parent)))
def test_package_docstring_names_its_modules(package):
    doc = ast.get_docstring(ast.parse((package / "__init__.py").read_text()))
    assert doc, f"{package}/__init__.py has no docstring"
    have, cited = members(package), named(package, doc)
    assert not have - cited, f"{package.name}: the docstring does not name {sorted(have - cited)}"
    assert not cited - have, f"{package.name}: the docstring names modules that do not exist: {sorted(cited - have)}"


def test_the_check_sees_a_stale_docstring(tmp_path):
    """The two failures the test is for: a module left out, and one named that does not exist."""
    pkg = tmp_path / "airspring" / "room"
    pkg.mkdir(parents=True)
    (pkg / "a.py").write_text("")
    (pkg / "b.py").write_text("")
    doc = "Names :mod:`.a` and :mod:`airspring.room.batch`."
    root = tmp_path / "airspring"
    assert members(pkg) - named(pkg, doc, root) == {"b"}
    assert named(pkg, doc, root) - members(pkg) == {"batch"}
