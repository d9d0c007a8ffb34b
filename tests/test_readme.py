"""The README is the front door (issue 19 item 7): short, and its examples run as written.

The blocks marked ``<!-- readme-test: sh -->`` and ``<!-- readme-test: python -->`` are extracted
and run in a temporary folder: each command line through :func:`airspring.cli.main` in this process
(``> FILE`` redirects its standard output), the Python block with :func:`exec`.
"""

import contextlib
import io
import re
import shlex
from pathlib import Path

import pytest

from airspring.cli import main

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def block(kind):
    """The fenced block right after the marker ``<!-- readme-test: KIND -->``."""
    m = re.search(rf"<!-- readme-test: {kind} -->\n```\w*\n(.*?)\n```", README, re.S)
    assert m, f"README.md has no block marked readme-test: {kind}"
    return m.group(1)


def test_readme_is_short():
    assert len(README.splitlines()) < 200


def test_readme_says_the_two_commands_as_the_makefile_has_them():
    targets = set(re.findall(r"^([a-z]+):", (ROOT / "Makefile").read_text(), re.M))
    said = set(re.findall(r"^make (\w+)", README, re.M)) | set(re.findall(r"`make (\w+)`", README))
    assert {"demo", "test"} <= said and said <= targets


def test_readme_links_resolve():
    for target in re.findall(r"\]\(([^)#]+)\)", README):
        if "://" not in target:
            assert (ROOT / target).exists(), f"README.md links to {target}, which does not exist"


def test_readme_cli_example_runs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    lines = [line for line in block("sh").splitlines() if line.strip()]
    assert 5 <= len(lines) <= 12
    for line in lines:
        words = shlex.split(line, comments=True)
        assert words[0] == "airspring", line
        target = None
        if ">" in words:
            i = words.index(">")
            words, target = words[:i], words[i + 1]
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            try:
                code = main(words[1:])
            except SystemExit as stop:  # --help
                code = stop.code
        assert code == 0, f"{line!r} exited {code}"
        if "-o" in words:  # a command that writes the file it is given (export)
            assert Path(words[words.index("-o") + 1]).is_file(), f"{line!r} wrote no file"
        else:
            assert out.getvalue().strip(), f"{line!r} printed nothing"
        if target:
            Path(target).write_text(out.getvalue())
    assert (tmp_path / "t.csv").is_file() and (tmp_path / "loops.png").is_file() and (tmp_path / "run.png").is_file()


@pytest.mark.filterwarnings("ignore::airspring.errors.ValidityWarning")  # the paper's isothermal rig
def test_readme_python_example_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    code = block("python")
    assert len(code.splitlines()) <= 12
    exec(compile(code, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert re.search(r"f_n = 2\.260 Hz, damping ratio 0\.102", out)
    assert (tmp_path / "t.csv").is_file() and (tmp_path / "k.png").is_file()
