"""``airspring linear CONFIG --mass ...``: the load range on the command line (issue 10, item 6)."""

from __future__ import annotations

import csv
import json

import pytest

import airspring as air
from airspring.cli import main


def run(capsys, *args):
    try:
        code = main(list(args))
    except SystemExit as exc:  # argparse's usage errors exit through SystemExit(2)
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def test_table_per_pipe(capsys):
    code, out, err = run(capsys, "linear", "nieto2008", "--mass", "80kg,200kg", "--mass-points", "5")
    assert code == 0 and err == ""
    blocks = out.strip().split("\n\n")
    assert [b.splitlines()[0] for b in blocks] == ["pipe cr1e-8:", "pipe cr1e-7:", "pipe cr1e-6:", "pipe cr1e-5:"]
    head = blocks[0].splitlines()[1].split("  ")
    for col in ("mass [kg]", "p_g [Pa]", "f_n [Hz]", "damping ratio", "peak |X/Y|", "f_transition [Hz]"):
        assert col in [h.strip() for h in head]
    masses = [float(line.split()[0]) for line in blocks[3].splitlines()[2:]]
    assert masses == [80.0, 110.0, 140.0, 170.0, 200.0]
    # the default is 9 masses; one mass is that load: the preset's own gives Table 1
    code, out, _ = run(capsys, "linear", "nieto2008", "--mass", "80kg,200kg", "--pipe", "cr1e-8")
    assert code == 0 and len(out.strip().splitlines()) == 2 + 9
    code, out, _ = run(capsys, "linear", "nieto2008", "--mass", "120 kg", "--pipe", "cr1e-5")
    row = out.strip().splitlines()[2].split()
    assert float(row[0]) == 120.0 and float(row[1]) == pytest.approx(1e5) and float(row[2]) == pytest.approx(2.26)


def test_json_against_the_api(capsys):
    code, out, _ = run(capsys, "linear", "nieto2008", "--mass", "80,140,200", "--json")
    d = json.loads(out)
    want = air.load_range(air.load_config("nieto2008"), [80.0, 140.0, 200.0]).to_dict()
    assert code == 0 and d == json.loads(json.dumps(want))
    assert d["mass_kg"] == [80.0, 140.0, 200.0] and list(d["pipes"]) == ["cr1e-8", "cr1e-7", "cr1e-6", "cr1e-5"]
    assert len(d["pipes"]["cr1e-5"]["f_n_hz"]) == 3


def test_csv_and_plot(capsys, tmp_path):
    out_csv, png = tmp_path / "load.csv", tmp_path / "load.png"
    code, out, err = run(capsys, "linear", "nieto2008", "--mass", "80kg,200kg", "--mass-points", "3",
                         "--csv", str(out_csv), "--plot", str(png))
    # the table is printed as well (issue 17: the files written are no reason to hide the results)
    assert code == 0 and "pipe cr1e-8:" in out and f"wrote {out_csv}" in err and f"wrote {png}" in err
    with open(out_csv, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 12 and {r["pipe"] for r in rows} == {"cr1e-8", "cr1e-7", "cr1e-6", "cr1e-5"}
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("argv, message", [
    (["--mass=-80kg,200kg"], "argument --mass: -80 kg: must be > 0"),
    (["--mass", "80 parsec"], "argument --mass: '80 parsec': wrong units; expected a mass"),
    (["--mass", "80 m"], "argument --mass: '80 m': wrong units"),
    (["--mass", "80kg,20000kg"], "--mass = 20000 kg: the spring would need the static gauge pressure"),
    (["--mass", "80kg,80kg"], "a range needs two different masses"),
    (["--mass", "80,100,120", "--mass-points", "4"], "--mass-points 4: only for a range"),
    (["--mass", "80,100", "--amplitude", "1mm"], "--amplitude cannot be combined with --mass"),
    (["--plot", "x.png"], "--plot x.png: only with --mass"),
    (["--csv", "x.csv"], "--csv x.csv: only with --mass"),
    (["--mass-points", "3"], "--mass-points 3: only with --mass"),
])
def test_bad_input_exits_2_naming_the_option(capsys, tmp_path, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, "linear", "nieto2008", *argv)
    assert code == 2 and out == "" and message in err
    assert len(err.strip().splitlines()) == 1 and not list(tmp_path.iterdir())


def test_plain_linear_is_unchanged(capsys):
    code, out, _ = run(capsys, "linear", "nieto2008", "--json")
    assert code == 0 and list(json.loads(out)["pipes"]) == ["cr1e-8", "cr1e-7", "cr1e-6", "cr1e-5"]
