"""The design explorer in the browser (``airspring explore``): every key of a design a control
with units, the linear views updating as a control moves, the nonlinear model on demand, pins to
compare, sweeps, downloads. Bokeh (the ``explore`` extra) is imported only by :mod:`.app`,
:mod:`.sweep_tab` and :mod:`.server`.

- :mod:`.design`: the design as ``key -> text``, its fields from the config schemas, validation by
  the config reader, the URL's query string;
- :mod:`.views`: the view registry (:func:`register_view`) and the views' data;
- :mod:`.sweeps`: a sweep's NetCDF as a table; :mod:`.export`: TOML, CSV, PNG;
- :mod:`.app`, :mod:`.sweep_tab`: the Bokeh document; :mod:`.server`: serving it on 127.0.0.1.
- :mod:`.network`: a network's valve toggles and the table of its valve states;
- :mod:`.markup`: the one way of putting text into HTML, escaped (:func:`~.markup.esc`).
"""

from .views import VIEWS, View, ViewData, Unavailable, register_view

__all__ = ["VIEWS", "View", "ViewData", "Unavailable", "register_view"]
