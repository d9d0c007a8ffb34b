"""The command line's errors (issue 8): exit codes, one line and no traceback for any input,
--debug, '-' for standard output, outputs that are not regular files."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from airspring.cli import main

SRC = Path(__file__).resolve().parents[2] / "src"
LIN = ["stiffness", "nieto2008-rig", "--pipe", "cr1e-8", "--frequencies", "1,2", "--model", "linear"]


def run(capsys, *args):
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def cli(*args):
    e = dict(os.environ, PYTHONPATH=str(SRC), MPLBACKEND="Agg")
    e.pop("AIRSPRING_DEBUG", None)
    return subprocess.run([sys.executable, "-m", "airspring", *args], capture_output=True, text=True, env=e,
                          timeout=120)


def test_csv_dash_prints_the_table(capsys):
    code, out, err = run(capsys, *LIN, "--csv", "-")
    assert code == 0 and out.startswith("pipe,frequency_hz,magnitude_n_per_m,phase_deg")
    assert len(out.splitlines()) == 3 and "wrote" not in err


def test_csv_to_dev_stdout_prints_and_is_not_replaced():
    r = cli(*LIN, "--csv", "/dev/stdout")
    assert r.returncode == 0 and r.stdout.startswith("pipe,frequency_hz") and os.path.exists("/dev/stdout")


def test_csv_onto_a_folder_names_the_path(capsys, tmp_path):
    (tmp_path / "k.csv").mkdir()
    code, _, err = run(capsys, *LIN, "--csv", str(tmp_path / "k.csv"))
    assert code == 2 and f"{tmp_path / 'k.csv'}: cannot write: it is a folder" in err and ".part" not in err


def test_csv_through_a_link_to_a_device(capsys, tmp_path):
    link = tmp_path / "k.csv"
    link.symlink_to(os.devnull)
    code, _, _ = run(capsys, *LIN, "--csv", str(link))
    assert code == 0 and link.is_symlink()


def test_plot_with_an_unknown_suffix_is_a_usage_error(capsys, tmp_path):
    code, _, err = run(capsys, *LIN, "--plot", str(tmp_path / "out.xyz"))
    assert code == 2 and "cannot write a figure as 'xyz'" in err and ".png" in err


def test_empty_pipe_is_refused(capsys):
    code, _, err = run(capsys, "linear", "nieto2008", "--pipe", "")
    assert code == 2 and "--pipe ''" in err and "cr1e-8, cr1e-7, cr1e-6, cr1e-5" in err
    code, _, err = run(capsys, "linear", "nieto2008", "--pipe", "nope")
    assert code == 2 and "pipe = 'nope': no such pipe" in err


@pytest.mark.parametrize("lo,hi", [("130 mm", "130 mm"), ("150 mm", "110 mm")])
def test_an_empty_stroke_is_refused(capsys, tmp_path, lo, hi):
    (tmp_path / "c.toml").write_text(f'[spring]\nheight = "130 mm"\nvolume = "1 L"\narea_slope = "-0.1 m^2/m"\n'
                                     f'min_height = "{lo}"\nmax_height = "{hi}"\n[load]\nmass = "100 kg"\n'
                                     'pressure = "1 bar"\n')
    code, _, err = run(capsys, "linear", str(tmp_path / "c.toml"))
    assert code == 2 and "spring.min_height" in err and "spring.max_height" in err and "empty" in err


@pytest.mark.parametrize("make,expect", [
    (lambda d: "/dev/null", "is empty: give at least [spring]"),
    (lambda d: "/dev/zero", "is a character device"),
    (lambda d: str(d), "is a folder"),
    (lambda d: "a" * 5000, "file name too long"),
    (lambda d: (d / "b.toml").write_bytes(b"\x89PNG") and str(d / "b.toml"), "not UTF-8 text (byte 0x89 at offset 0)"),
])
def test_bad_config_files_exit_2_with_one_line(capsys, tmp_path, make, expect):
    code, _, err = run(capsys, "linear", make(tmp_path))
    assert code == 2 and expect in err and len(err.strip().splitlines()) == 1


def test_bad_spec_and_csv_files(capsys, tmp_path):
    (tmp_path / "s.toml").write_bytes(b"base = '\xff'\n")
    code, _, err = run(capsys, "sweep", str(tmp_path / "s.toml"), "--serial")
    assert code == 2 and "not UTF-8 text (byte 0xff at offset 8)" in err
    code, _, err = run(capsys, "design", "/dev/zero")
    assert code == 2 and "design spec '/dev/zero': is a character device" in err
    code, _, err = run(capsys, "characterize", "/dev/zero", str(tmp_path))
    assert code == 2 and "'/dev/zero': is a character device" in err


def test_an_internal_error_is_one_line_and_debug_shows_the_traceback(capsys, monkeypatch):
    from airspring.cli import commands

    def boom(args):
        raise ZeroDivisionError("float division by zero")

    monkeypatch.setattr(commands, "cmd_linear", boom)
    monkeypatch.delenv("AIRSPRING_DEBUG", raising=False)
    code, _, err = run(capsys, "linear", "nieto2008")
    assert code == 1 and err == ("airspring: internal error: ZeroDivisionError: float division by zero (run with "
                                 "--debug, or AIRSPRING_DEBUG=1, to see the traceback)\n")
    with pytest.raises(ZeroDivisionError):
        main(["--debug", "linear", "nieto2008"])
    with pytest.raises(ZeroDivisionError):
        main(["linear", "nieto2008", "--debug"])  # accepted anywhere on the line
    monkeypatch.setenv("AIRSPRING_DEBUG", "1")
    with pytest.raises(ZeroDivisionError):
        main(["linear", "nieto2008"])


def test_no_traceback_in_a_subprocess():
    r = cli("linear", "/dev/zero")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    r = cli(*LIN, "--csv", "/dev/full")
    assert r.returncode == 2 and "/dev/full: cannot write (No space left on device)" in r.stderr
    assert "Traceback" not in r.stderr


def test_a_note_repeated_by_many_runs_is_printed_once(capsys, monkeypatch):
    # a fit or design runs the model many times: each validity note reaches stderr once
    import warnings

    from airspring.cli import commands
    from airspring.errors import ValidityWarning

    def twice(args):
        for _ in range(3):
            warnings.warn("the same note", ValidityWarning)
        warnings.warn("another note", ValidityWarning)
        return 0

    parser = commands.build_parser()
    monkeypatch.setattr(commands, "build_parser", lambda: parser)
    args = parser.parse_args(["presets"])
    monkeypatch.setattr(parser, "parse_args", lambda argv: (setattr(args, "func", twice), args)[1])
    assert commands._run(["presets"], False) == 0
    err = capsys.readouterr().err
    assert err.count("the same note") == 1 and err.count("another note") == 1
