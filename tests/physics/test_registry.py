"""The law registries: names only, entry points for installed packages, clear errors."""

from __future__ import annotations

import pytest

import airspring as air
from airspring.physics import chambers, flow
from airspring.physics.registry import Registry


def test_builtin_laws_are_registered():
    assert "nieto2008" in air.FLOW_LAWS.names()
    assert {"isothermal", "polytropic"} <= set(air.CHAMBER_LAWS.names())
    # issue 9: a pipe naming no law and given by diameter and length is "pipe" (was eq. 13, nieto2008)
    assert air.flow_law(None) is flow.PipeFlow
    assert {"laminar", "pipe"} <= set(air.FLOW_LAWS.names())
    assert air.chamber_law("polytropic") is chambers.Polytropic


def test_unknown_name_lists_the_registered_ones():
    with pytest.raises(air.InputError, match=r"flow law 'turbulent-x': not registered; registered: .*nieto2008"):
        air.flow_law("turbulent-x")
    with pytest.raises(air.InputError, match="chamber law"):
        air.Gas(thermal="no-such-law")


def test_register_refuses_non_laws_and_taken_names():
    with pytest.raises(air.InputError, match="subclass of FlowLaw"):
        air.register_flow_law("not-a-law", dict)
    with pytest.raises(air.InputError, match="already registered"):
        air.register_flow_law("nieto2008", type("Other", (air.FlowLaw,), {}))
    with pytest.raises(air.InputError, match="name"):
        air.register_flow_law("bad name!", type("Other", (air.FlowLaw,), {}))


def test_decorator_form_and_unregister():
    @air.register_chamber_law("test-decorated")
    class Decorated(air.ChamberLaw):
        pass

    try:
        assert air.chamber_law("test-decorated") is Decorated
        assert Decorated.name == "test-decorated"
    finally:
        air.CHAMBER_LAWS.unregister("test-decorated")
    assert "test-decorated" not in air.CHAMBER_LAWS


def test_entry_points_are_read_once(monkeypatch):
    class FromPlugin(air.FlowLaw):
        pass

    class EP:
        name, value = "plugin-law", "pkg.module:FromPlugin"

        def load(self):
            return FromPlugin

    calls = []

    def fake_entry_points(group):
        calls.append(group)
        return [EP()]

    import importlib.metadata

    monkeypatch.setattr(importlib.metadata, "entry_points", fake_entry_points)
    reg = Registry("flow law", "airspring.flow_laws", air.FlowLaw)
    assert reg.get("plugin-law") is FromPlugin
    reg.names()
    assert calls == ["airspring.flow_laws"]


def test_a_broken_plugin_warns_and_the_rest_works(monkeypatch):
    class EP:
        name, value = "broken", "pkg:missing"

        def load(self):
            raise ImportError("no module pkg")

    import importlib.metadata

    monkeypatch.setattr(importlib.metadata, "entry_points", lambda group: [EP()])
    reg = Registry("flow law", "airspring.flow_laws", air.FlowLaw)
    reg.register("ok", flow.Nieto2008Flow)
    with pytest.warns(RuntimeWarning, match="broken"):
        assert reg.names() == ["ok"]
