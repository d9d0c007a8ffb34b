"""The design chart (airspring.plotting.design) and the layout of airspring.design: the best grid point
stays visible under the optimum's star, the contour labels stay inside the axes, and the package
re-exports its public names."""

from __future__ import annotations

import dataclasses
import inspect
from pathlib import Path

import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

import airspring
import airspring.design
from airspring import plotting
from airspring.design import design, load_design_spec
from airspring.errors import InputError

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "design" / "mass_range.toml"


@pytest.fixture(scope="module")
def example():
    return design(EXAMPLE)


def _line(ax, start):
    (line,) = [ln for ln in ax.get_lines() if ln.get_label().startswith(start)]
    return line


def test_best_grid_point_shows_inside_the_optimum(example):
    ax = example.plot()[1][0]
    best, optimum = _line(ax, "best grid point"), _line(ax, "optimum")
    # in the example the refinement stays on the grid point (to a few ulps): the two markers coincide
    assert best.get_xydata()[0] == pytest.approx(optimum.get_xydata()[0], rel=1e-12)
    assert optimum.get_markerfacecolor() == "none"             # a hollow star ...
    assert best.get_zorder() > optimum.get_zorder()            # ... with the grid point drawn over it
    assert best.get_markersize() < optimum.get_markersize()
    assert not best.get_clip_on() and not optimum.get_clip_on()  # whole, on the axes' corner


@pytest.mark.parametrize("spacing", ["log", "linear"])
def test_contour_labels_stay_inside_the_axes(spacing):
    spec = load_design_spec(EXAMPLE)
    res = design(dataclasses.replace(spec, spacing=spacing, refine=False))
    fig, axes = res.plot()
    ax = axes[0]
    fig.set_dpi(120)  # as plotting.save writes it
    FigureCanvasAgg(fig).draw()
    renderer = fig.canvas.get_renderer()
    frame = ax.get_window_extent(renderer)
    labels = [t for t in ax.texts if t.get_text()]
    assert len(labels) >= 6  # of the 8 levels, all but those squeezed into a corner
    for t in labels:
        box = t.get_window_extent(renderer)
        # clear of the frame by a few pixels (before, the corner label "10" touched it: 1.6 px)
        gap = min(box.x0 - frame.x0, frame.x1 - box.x1, box.y0 - frame.y0, frame.y1 - box.y1)
        assert gap >= 4.0, (t.get_text(), box, frame)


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
