"""The explorer's security model (issue 17): no script from a link runs, every response carries the
headers, a foreign Host is refused (DNS rebinding), page loads are bounded in sessions, time and
memory."""

import http.client
import re
import threading
import time
import urllib.error
import urllib.request
from urllib.parse import urlparse

import pytest

from airspring.explore.design import from_suspension, to_query
from airspring.explore.markup import esc
from airspring.explore.server import MAX_SESSIONS, allowed_hosts
from airspring.config import load_config

from conftest import start_explorer, stop

#: A pipe name that runs a script where it is put into HTML unescaped.
PAYLOAD = '<b><img src=x onerror="pwned=1">'


def _get(url, path, headers=None):
    u = urlparse(url)
    c = http.client.HTTPConnection(u.hostname, u.port, timeout=60)
    c.request("GET", path, headers=headers or {})
    r = c.getresponse()
    body = r.read()
    c.close()
    return r.status, r.headers, body


def _payload_link(url):
    d = from_suspension(load_config("nieto2008"))
    d = {k.replace("pipes.cr1e-8.", f"pipes.{PAYLOAD}."): v for k, v in d.items()}
    return url + "?" + to_query(d)


def test_every_response_sends_the_security_headers(explorer_url):
    for path in ("/", "/static/js/bokeh.min.js", "/favicon.ico", "/nonexistent", "/autoload.js"):
        status, h, body = _get(explorer_url, path)
        assert status in (200, 404), (path, status)
        csp = h["Content-Security-Policy"]
        assert "frame-ancestors 'none'" in csp and "default-src 'none'" in csp, path
        script_src = re.search(r"script-src ([^;]*)", csp).group(1)
        assert "'unsafe-inline'" not in script_src and "*" not in script_src, csp
        assert h["X-Frame-Options"] == "DENY" and h["X-Content-Type-Options"] == "nosniff", path
        assert h["Referrer-Policy"] == "no-referrer", path
        if path == "/":  # each inline script of Bokeh's page carries the response's nonce, and only it
            nonce = re.search(r"'nonce-([A-Za-z0-9_-]+)'", script_src).group(1)
            tags = re.findall(rb"<script[^>]*>", body)
            assert tags and all(f'nonce="{nonce}"'.encode() in t for t in tags), tags
            assert _get(explorer_url, "/")[1]["Content-Security-Policy"] != csp  # a nonce per page
    assert _get(explorer_url, "/autoload.js")[0] == 404  # no embedding in another site's page


def test_a_foreign_host_is_refused(explorer_url):
    port = urlparse(explorer_url).port
    for host in (f"evil.example:{port}", f"127.0.0.1:{port}.evil.example", "127.0.0.1", f"localhost:{port + 1}",
                 f"127.0.0.2:{port}", ""):
        for path in ("/", "/static/js/bokeh.min.js", "/ws"):
            status, h, body = _get(explorer_url, path, {"Host": host})
            assert status == 403, (host, path, status)
            assert b"Bokeh" not in body and h["X-Frame-Options"] == "DENY"
    for host in allowed_hosts(port) + (f"LOCALHOST:{port}",):
        assert _get(explorer_url, "/static/js/bokeh.min.js", {"Host": host})[0] == 200, host


def test_only_a_page_load_builds_a_session(explorer_url):
    for dest in ("image", "script", "iframe", "empty", "style"):
        status, _, body = _get(explorer_url, "/", {"Sec-Fetch-Dest": dest, "Sec-Fetch-Site": "cross-site"})
        assert status == 403 and b"Bokeh" not in body, dest
    status, _, body = _get(explorer_url, "/", {"Sec-Fetch-Dest": "document", "Sec-Fetch-Site": "cross-site",
                                               "Sec-Fetch-Mode": "navigate"})
    assert status == 200 and b"Bokeh" in body  # a link followed from elsewhere opens the page


def test_max_sessions_is_checked():
    from airspring.errors import InputError
    from airspring.explore.server import make_server

    for bad in (0, -1, 10_000, 2.5):
        with pytest.raises(InputError, match="--max-sessions"):
            make_server(load_config("nieto2008"), max_sessions=bad)


def _rss(proc):
    psutil = pytest.importorskip("psutil")
    return psutil.Process(proc.pid).memory_info().rss


@pytest.mark.acceptance
def test_fifty_concurrent_page_loads_are_bounded():
    """50 parallel `GET /` (as any page elsewhere could send): a page load builds no session, so all
    are answered, each within its timeout, and the server's memory grows by less than 50 MB (before:
    202 s for the 50, +290 MB)."""
    import os

    proc, url = start_explorer("nieto2008", "--port", str(5850 + os.getpid() % 100))
    try:
        assert urlparse(url).hostname == "127.0.0.1"
        rss0 = peak = _rss(proc)
        statuses, lock = [], threading.Lock()

        def load():
            try:
                with urllib.request.urlopen(url, timeout=120) as r:
                    s = r.status if b"Bokeh" in r.read() else "no page"
            except urllib.error.HTTPError as e:
                s = e.code
            except OSError as e:  # a timeout or a refused connection: counted as a failure
                s = type(e).__name__
            with lock:
                statuses.append(s)

        threads = [threading.Thread(target=load, daemon=True) for _ in range(50)]
        started = time.monotonic()
        for t in threads:
            t.start()
        while any(t.is_alive() for t in threads) and time.monotonic() - started < 300:
            peak = max(peak, _rss(proc))
            time.sleep(0.1)
        assert not any(t.is_alive() for t in threads), "page loads still open after 300 s"
        peak = max(peak, _rss(proc))
        print(f"50 page loads: {time.monotonic() - started:.1f} s; RSS {rss0 / 2**20:.0f} -> {peak / 2**20:.0f} MB")
        assert statuses == [200] * 50, statuses
        assert peak - rss0 < 50 * 2**20, (rss0, peak)
    finally:
        stop(proc)


def _connect(port, token):
    """A websocket to the explorer as its page opens it: (connection, first message or None)."""
    import asyncio

    from tornado.httpclient import HTTPRequest
    from tornado.websocket import websocket_connect

    async def run():
        req = HTTPRequest(f"ws://127.0.0.1:{port}/ws", headers={"Origin": f"http://127.0.0.1:{port}"},
                          request_timeout=120)
        ws = await websocket_connect(req, subprotocols=["bokeh", token])
        return ws, await asyncio.wait_for(ws.read_message(), 180)

    return run


@pytest.mark.acceptance
def test_live_sessions_are_capped_and_freed():
    """With --max-sessions 2: two pages' websockets get their sessions; then a page load gets 503 and
    a third page's websocket is closed (1013); a session whose page closed is freed, and a page
    loads again."""
    import asyncio
    import os

    proc, url = start_explorer("nieto2008", "--port", str(5950 + os.getpid() % 40), "--max-sessions", "2")
    port = urlparse(url).port

    def token():
        status, _, body = _get(url, "/")
        assert status == 200
        return re.search(rb'"token":"([^"]+)"', body).group(1).decode()

    async def scenario():
        tokens = [token() for _ in range(3)]  # three pages loaded: no session yet
        first, msg = await _connect(port, tokens[0])()
        assert msg is not None  # the session's first message (Bokeh's ACK)
        second, msg = await _connect(port, tokens[1])()
        assert msg is not None
        status, h, body = _get(url, "/")
        assert status == 503 and b"too many open sessions" in body and h["X-Frame-Options"] == "DENY"
        third, msg = await _connect(port, tokens[2])()
        assert msg is None and third.close_code == 1013
        first.close()
        for _ in range(60):  # freed after UNUSED_SESSION_MS (15 s), checked every 3 s
            await asyncio.sleep(1.0)
            if _get(url, "/")[0] == 200:
                break
        else:
            raise AssertionError("the closed page's session was not freed within 60 s")
        second.close()

    def in_own_thread():  # Playwright's sync API may hold this thread's event loop (same worker)
        import threading

        errors = []

        def body():
            try:
                asyncio.run(scenario())
            except BaseException as exc:  # re-raised in the test's thread
                errors.append(exc)
        t = threading.Thread(target=body)
        t.start()
        t.join(180)
        assert not t.is_alive(), "the session scenario did not finish within 180 s"
        if errors:
            raise errors[0]

    try:
        in_own_thread()
    finally:
        stop(proc)


@pytest.mark.acceptance
def test_a_link_with_markup_in_a_pipe_name_runs_no_script(page, explorer_url):
    fetched = []
    page.on("request", lambda r: fetched.append(r.url) if urlparse(r.url).path == "/x" else None)
    page.goto(_payload_link(explorer_url))
    page.wait_for_selector(".design-ok")
    page.wait_for_function("() => Bokeh.documents[0].get_model_by_name('note:step').text.length > 0")
    note = page.evaluate("() => Bokeh.documents[0].get_model_by_name('note:step').text")
    assert esc(PAYLOAD) in note  # the step note names the pipe (added by the link), as text
    page.wait_for_timeout(500)
    assert page.evaluate("() => typeof window.pwned") == "undefined"
    assert fetched == []  # the <img> was never made


@pytest.mark.acceptance
def test_the_policy_stops_markup_that_escaping_missed(page, explorer_url):
    """Even markup put into a Div unescaped (here by the page's own script) runs no handler: the
    Content-Security-Policy allows no inline script but Bokeh's own, by nonce."""
    page.goto(explorer_url)
    page.wait_for_selector(".design-ok")
    page.evaluate("() => { window.violations = []; document.addEventListener('securitypolicyviolation', "
                  "e => window.violations.push(e.effectiveDirective)); "
                  "Bokeh.documents[0].get_model_by_name('summary').text = '<img src=x onerror=\"pwned2=1\">'; }")
    page.wait_for_function("() => window.violations.length > 0")
    assert page.evaluate("() => typeof window.pwned2") == "undefined"
    assert any(v.startswith("script-src") for v in page.evaluate("() => window.violations"))
