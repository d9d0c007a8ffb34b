"""The explorer's one escaping helper (:mod:`airspring.explore.markup`) and the places that use it:
text from a design is never markup, whatever it starts with."""

import pytest

from airspring.explore.markup import Html, esc, join, tag

PAYLOAD = '<b><img src=x onerror="pwned=1">'


def test_esc_escapes_every_markup_character():
    assert esc(PAYLOAD) == "&lt;b&gt;&lt;img src=x onerror=&quot;pwned=1&quot;&gt;"
    assert esc("a & 'b'") == "a &amp; &#x27;b&#x27;"
    assert esc(None) == "" and esc(3.5) == "3.5"
    assert isinstance(esc("x"), Html)
    assert esc(esc("<")) == "&lt;"  # escaped once, not twice


def test_tag_and_join_keep_only_the_pages_own_markup():
    assert tag("b", PAYLOAD, cls="unavailable") == f"<b class='unavailable'>{esc(PAYLOAD)}</b>"
    # a note that starts with "<b" (a pipe named so) is text, not markup
    assert join([PAYLOAD + ": f_n = 1 Hz", tag("b", "why"), "", None]) == \
        f"{esc(PAYLOAD)}: f_n = 1 Hz<br><b>why</b>"
    for name, cls in (("b onclick=x", None), ("b", "a' onclick='x")):
        with pytest.raises(ValueError, match="only letters"):
            tag(name, "t", cls=cls)


def test_the_explorers_notes_and_tables_escape_a_pipe_named_with_markup():
    pytest.importorskip("bokeh")
    from airspring.explore.app import Explorer, summary_html
    from airspring.explore.design import build, from_suspension, to_query
    from airspring.config import load_config

    d = from_suspension(load_config("nieto2008"))
    d = {k.replace("pipes.cr1e-8.", f"pipes.{PAYLOAD}."): v for k, v in d.items()}
    s, msg, _ = build(d)
    assert msg is None and s.variants()[0].name == PAYLOAD
    assert "<img" not in summary_html(s) and esc(PAYLOAD) in summary_html(s)
    from urllib.parse import parse_qs

    args = {k: [x.encode() for x in v] for k, v in parse_qs(to_query(d)).items()}
    ex = Explorer(load_config("nieto2008"), args)  # the session a link opens
    # a link changes only its keys on top of the starting design: the renamed pipe is added
    assert PAYLOAD in [v.name for v in ex.suspension.variants()]
    for name, (fig, src, note) in ex.figures["sources"].items():
        assert "<img" not in note.text, name
    assert esc(PAYLOAD) in ex.figures["sources"]["step"][2].text  # the step note starts with the pipe's name
    assert "<img" not in ex.summary.text and "<img" not in ex.status.text
