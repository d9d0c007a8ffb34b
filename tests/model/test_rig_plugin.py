"""The rig owns what the analyses branch on: no rig-name string comparisons outside the rig
classes, and a rig defined here gets a frequency response through the engines unchanged."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import airspring as air
from airspring.model.rigs import MassRig, QuarterCarRig, StiffnessRig, rig_class
from airspring.solvers.steady import steady_states

SRC = Path(air.__file__).resolve().parent

#: Modules being rewritten by the linear-layer work (issue 19 item 3): their rig branches go with
#: it. Remove each from here when that work lands.
KNOWN: set[str] = set()  # none left (the linear layer branched on names until issue 19 item 3 landed)

#: A comparison of a rig (its name, a record's or result's rig) with a string, or a membership test
#: of it in a literal tuple/list/set (a ``for ... in`` loop is not one).
BRANCH = re.compile(r"""rig[\w.()\[\]]*\s*(==|!=)\s*["']"""
                    r"""|["'][\w ]*["']\s*(==|!=)\s*[\w.]*rig\b"""
                    r"""|(?<!for )\b[\w.]*rig[\w.()]*\s+(not\s+)?in\s+[(\[{]\s*["']""")


def branches(root: Path = SRC) -> list[str]:
    out = []
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root).as_posix()
        if rel == "model/rigs.py" or rel in KNOWN:
            continue
        for i, line in enumerate(path.read_text().splitlines(), 1):
            code = line.split("#", 1)[0]
            if BRANCH.search(code) and not code.lstrip().startswith("for "):
                out.append(f"{rel}:{i}: {line.strip()}")
    return out


def test_no_rig_name_branches_outside_the_rig_classes():
    found = branches()
    assert not found, "rig-name string branches (give the Rig the decision):\n" + "\n".join(found)


def test_the_grep_sees_the_branches_it_forbids(tmp_path):
    (tmp_path / "m.py").write_text('if rig == "mass":\n    pass\nq = r.rig != "quarter"\n'
                                   'ok = s.rig.name in ("mass", "quarter")\nfor name, rig in (("a", "b"),):\n'
                                   '    pass\n')
    assert [x.split(":")[1] for x in branches(tmp_path)] == ["1", "3", "4"]


def test_the_known_exceptions_exist():  # a stale entry: the linear work has landed, drop it here
    assert all((SRC / k).is_file() for k in KNOWN)


def test_the_rigs_own_their_response():
    h = {"excitation": np.array([2.0 + 0j]), "z": np.array([1.0 + 0j]), "force": np.array([-3.0 + 1j]),
         "x": np.array([1.0 + 1j]), "a": np.array([4.0 + 0j])}
    assert StiffnessRig.response(h)[0] == 3.0 - 1j
    assert MassRig.response(h)[0] == 0.5 + 0.5j
    assert QuarterCarRig.response(h)[0] == 0.5 + 0.5j
    assert QuarterCarRig.extra_responses(h) == {"a": 2.0}
    assert (MassRig.requires_mass, StiffnessRig.requires_mass, QuarterCarRig.requires_mass) == (True, False, True)
    assert StiffnessRig.drives_height and not MassRig.drives_height
    assert rig_class("stiffness").response_kind == "stiffness"
    assert rig_class("mass").response_kind == "transmissibility"


class HalfBaseRig(MassRig):
    """A test rig: the mass rig with the spring's lower end moved by half the input,
    ``z = z0 + x - e/2`` (a lever): at low frequency X/Y tends to 1/2."""

    name = "half-base"

    def height(self, ur, e):
        return self.z0 + ur[0] - 0.5 * e, {0: 1.0}, -0.5

    def height_rate(self, ur, e, edot):
        return ur[1] - 0.5 * edot, {1: 1.0}, -0.5


@pytest.mark.filterwarnings("ignore::airspring.errors.ValidityWarning")
def test_a_rig_defined_here_gets_a_frequency_response():
    s = air.load_config("nieto2008").with_pipe("cr1e-5")
    f = np.array([0.3, 10.0])
    h = steady_states([s], f, 1e-3, rig=HalfBaseRig).harmonics
    k = HalfBaseRig.response(h)[0]
    ref = MassRig.response(steady_states([s], f, 0.5e-3, rig="mass").harmonics)[0]
    assert abs(k[0]) == pytest.approx(0.5, rel=0.03)  # the lever halves the input at low frequency
    assert np.allclose(k, 0.5 * ref, rtol=1e-4)  # the mass rig driven by a/2: the same run
