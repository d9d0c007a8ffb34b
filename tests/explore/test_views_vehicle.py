"""The explorer's load-range and quarter-car views against the functions they draw."""

from pathlib import Path

import numpy as np
import pytest

import airspring as air
from airspring.explore.views import VIEWS, Settings, Unavailable
from airspring.model.linear_quarter_car import QuarterCarLinear

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "quarter_car.toml"


def test_load_range_views_are_the_load_range():
    s = air.load_config("nieto2008")
    st = Settings(mass_range=(80.0, 200.0))
    r = air.load_range(s, (80.0, 200.0))
    v = VIEWS["load_range"].compute(s, st)
    for c, fn in zip(v.curves, r.f_n):
        np.testing.assert_allclose(c.y, fn, rtol=1e-12)
    band = VIEWS["load_band"].compute(s, st)
    T = np.abs(air.load_range(s, (80.0, 200.0), frequencies=st.frequencies).transmissibility)
    np.testing.assert_allclose(band.curves[0].y, T[0].min(axis=0), rtol=1e-12)
    np.testing.assert_allclose(band.curves[1].y, T[0].max(axis=0), rtol=1e-12)
    with pytest.raises(Unavailable, match="sprung mass"):
        VIEWS["load_range"].compute(s.without_mass(), st)


def test_quarter_car_view_is_the_linear_quarter_car():
    s = air.load_config(EXAMPLE)
    st = Settings(fmin=0.5, fmax=30.0)
    q = QuarterCarLinear.from_suspension(s.with_pipe("cr1e-6"))
    for name, want in (("transmissibility", q.transmissibility), ("quarter_car", q.travel)):
        v = VIEWS[name].compute(s, st)
        assert [c.label for c in v.curves] == [p.name for p in s.pipes]
        c = v.curves[[p.name for p in s.pipes].index("cr1e-6")]
        np.testing.assert_allclose(c.y, np.abs(want(st.frequencies)), rtol=1e-12)
        marks = [m for m in v.marks if m.group == "cr1e-6"]
        assert sorted(m.x for m in marks) == pytest.approx(sorted([q.body_frequency, q.wheel_frequency]), rel=1e-12)
    with pytest.raises(Unavailable, match=r"\[wheel\]"):
        VIEWS["quarter_car"].compute(air.load_config("nieto2008"), st)
