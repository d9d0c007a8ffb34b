"""The explorer's server: 127.0.0.1 only, no file outside what it generates, survives malformed
requests and parameter values; the design's own functions on bad input."""

import http.client
import socket
from urllib.parse import urlparse

import pytest

from airspring.explore.design import build, fields, from_query, from_suspension, to_data, to_query, MAX_QUERY_KEYS
from airspring.config import SCHEMA, load_config


def _get(url, path, headers=None):
    u = urlparse(url)
    c = http.client.HTTPConnection(u.hostname, u.port, timeout=30)
    c.request("GET", path, headers=headers or {})
    r = c.getresponse()
    body = r.read()
    c.close()
    return r.status, body


def _raw(url, data: bytes) -> bytes:
    u = urlparse(url)
    with socket.create_connection((u.hostname, u.port), timeout=5) as s:
        s.sendall(data)
        try:
            return s.recv(4096)
        except (ConnectionResetError, socket.timeout):
            return b""


def test_malformed_requests_and_values_leave_it_serving(explorer_url):
    for path in ("/../../etc/passwd", "/static/../../../../etc/passwd", "/static/%2e%2e/%2e%2e/etc/passwd",
                 "/etc/passwd", "/static/js/../../../pyproject.toml", "/nonexistent", "/ws", "//etc/passwd"):
        status, body = _get(explorer_url, path)
        assert status in (400, 403, 404, 405), (path, status)
        assert b"root:" not in body
    for raw in (b"GARBAGE\r\n\r\n", b"GET / HTTP/1.1\r\nHost: x\r\nContent-Length: -5\r\n\r\n", b"\x00\xff" * 500,
                b"GET /" + b"a" * 100_000 + b" HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n"):
        _raw(explorer_url, raw)
    # a websocket from another origin is refused
    status, _ = _get(explorer_url, "/ws", {"Origin": "http://evil.example", "Upgrade": "websocket",
                                           "Connection": "Upgrade", "Sec-WebSocket-Version": "13",
                                           "Sec-WebSocket-Key": "dGhlIHNhbXBsZSBub25jZQ=="})
    assert status in (400, 403)
    # malformed parameter values in the link: the page is served, the design says what is wrong
    for q in ("?spring.height=%00", "?spring.height=" + "9" * 5000, "?a=b&c", "?pipes..=1", "?spring=3",
              "?" + "&".join(f"k{i}=1" for i in range(600)), "?load.mass=1e999+kg", "?%ff%fe=1"):
        status, body = _get(explorer_url, "/" + q)
        assert status == 200, q[:80]
    status, body = _get(explorer_url, "/")
    assert status == 200 and b"Bokeh" in body


def test_it_binds_127_0_0_1_only(explorer_url):
    port = urlparse(explorer_url).port
    others = {a[4][0] for a in socket.getaddrinfo(socket.gethostname(), None, socket.AF_INET)} - {"127.0.0.1"}
    others = {a for a in others if not a.startswith("127.")}
    if not others:
        pytest.skip("this machine has no address but loopback")
    for addr in others:
        with pytest.raises(OSError):
            socket.create_connection((addr, port), timeout=3).close()


def test_fields_cover_every_schema_key():
    keys = {f.key for f in fields(to_data(from_suspension(load_config("nieto2008"))))}
    for section in ("spring", "reservoir", "gas", "load"):
        for k in SCHEMA[section]:
            if k != "characterization":
                assert f"{section}.{k}" in keys
    for k in SCHEMA["pipe"]:
        assert f"pipes.cr1e-8.{k}" in keys


def test_query_round_trip_and_limits():
    d = from_suspension(load_config("nieto2008"))
    from urllib.parse import parse_qs

    args = {k: [x.encode() for x in v] for k, v in parse_qs(to_query(d)).items()}
    back, msg = from_query({k: v for k, v in args.items()})
    assert msg is None and build(back)[0] == build(d)[0]
    many = {f"k{i}": [b"1"] for i in range(MAX_QUERY_KEYS + 5)}
    got, msg = from_query(many)
    assert len(got) == MAX_QUERY_KEYS and "ignored" in msg
    got, msg = from_query({"spring.height": [b"\xff\xfe"], "x": [b"1" * 1000]})
    assert got == {} and "UTF-8" in msg


@pytest.mark.parametrize("key,text", [("spring.height", "nan mm"), ("spring.height", "1e999 mm"),
                                      ("gas.gamma", "true"), ("pipes.cr1e-8.law", "nope"), ("spring.volume", "3 kg"),
                                      ("spring", "x"), ("pipes..", "1"), ("load.mass", "-1 kg"), ("spring.x", "1")])
def test_bad_values_give_a_message_naming_the_key(key, text):
    d = from_suspension(load_config("nieto2008"))
    d[key] = text
    s, msg, where = build(d)
    assert s is None and msg
    if key.count(".") == 1 and key != "spring.x":
        assert where == key, msg
