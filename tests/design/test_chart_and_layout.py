"""The layout of airspring.design: the package re-exports its public names; DesignSpec's stroke floor."""

from __future__ import annotations

import dataclasses
import inspect
from pathlib import Path

import pytest

import airspring
import airspring.design
from airspring import plotting
from airspring.design import design, load_design_spec
from airspring.errors import InputError

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "design" / "mass_range.toml"


@pytest.fixture(scope="module")
def example():
    return design(EXAMPLE)


def test_spring_volume_floor(example):
    spec = example.spec
    sp = spec.base.spring
    floor = spec.spring_volume_floor
    assert 0 < floor < spec.spring_volume[0]
    # the spring itself refuses that volume (none left at min_height) and takes a hair more
    with pytest.raises(InputError, match="V_s = 0 m"):
        dataclasses.replace(sp, volume=floor)
    assert dataclasses.replace(sp, volume=floor * (1 + 1e-9)).physical_range[0] == pytest.approx(sp.min_height,
                                                                                                  rel=1e-6)
    no_stroke = dataclasses.replace(spec, base=spec.base.replace(spring=dataclasses.replace(sp, min_height=None)))
    assert no_stroke.spring_volume_floor is None


def test_package_reexports_the_public_names():
    for name in airspring.design.__all__:
        assert getattr(airspring.design, name) is not None, name
    assert inspect.isfunction(airspring.design.design)  # the function, not a submodule
    assert airspring.DesignResult is airspring.design.DesignResult
    assert airspring.load_design_spec is airspring.design.load_design_spec
    assert plotting.plot_design is plotting.design.plot_design
    assert set(airspring.design.REASONS) == {1, 2, 4, 8}
