"""``airspring vehicle``: the modes and the road run of the examples, as text, JSON, CSV and a figure."""

import csv
import json
from pathlib import Path

from airspring.cli import main

EX = Path(__file__).resolve().parents[2] / "examples"


def run(capsys, *args):
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_full_car_json(capsys):
    code, out, _ = run(capsys, "vehicle", str(EX / "full_car.toml"), "--road-class", "C", "--speed", "25m/s", "--json")
    assert code == 0
    d = json.loads(out)
    assert d["result"] == "vehicle" and d["kind"] == "full_car"
    names = [m["mode"] for m in d["modes"]]
    assert names[:3] == ["heave", "pitch", "roll"] and "wheel hop 4" in names
    assert d["road_class"] == "C" and d["speed_m_per_s"] == 25.0
    assert set(d["seats"]) == {"driver", "rear_right"} and d["seats"]["driver"]["n_mv"] > 0
    assert set(d["pipes"]) == {"FL", "FR", "RL", "RR"} and d["pipes"]["RL"]["corner_x_m"] == -1.2
    assert d["units"]["travel_rms_m"] == "m" and d["units"]["tyre_load_rms_n"] == "N"


def test_linked_car_json_reports_its_links_and_the_road_coherence(capsys, tmp_path):
    """``[vehicle.links.*]`` and ``[vehicle.road] coherence`` are in the linear vehicle's JSON (and
    its keys in the glossary: the result protocol)."""
    from airspring.io.results import check_result_dict

    text = (EX / "full_car_linked.toml").read_text().replace('duration = "300 s"', 'duration = "300 s"\ncoherence = "full"')
    text = text.replace('[vehicle.links.rear]', '[vehicle.links.rear]\nvalve = 0.25', 1).replace(
        'valve = 0.25\nfrom = "RL.spring"\nto = "RR.spring"\nlaw = "pipe"\ndiameter = "6 mm"\nlength = "1.5 m"\nvalve = "open"',
        'valve = 0.25\nfrom = "RL.spring"\nto = "RR.spring"\nlaw = "pipe"\ndiameter = "6 mm"\nlength = "1.5 m"')
    cfg = tmp_path / "linked.toml"
    cfg.write_text(text.replace('config = "quarter_car.toml"', f'config = "{(EX / "quarter_car.toml").as_posix()}"'))
    code, out, err = run(capsys, "vehicle", str(cfg), "--json")
    assert code == 0, err
    d = json.loads(out)
    assert check_result_dict(d) == []
    assert d["coherence"] == "full"
    front, rear = d["links"]
    assert (front["link"], front["from"], front["to"], front["valve"], front["open_factor"]) == \
        ("front", "FL.spring", "FR.spring", "open", 1.0)
    assert front["law"] == "pipe" and front["diameter_m"] == 6e-3 and front["length_m"] == 1.5
    assert (rear["valve"], rear["open_factor"]) == ("proportional", 0.25)
    from airspring.io.glossary import GLOSSARY

    assert GLOSSARY["open_factor"].unit == "1"


def test_marched_linked_car_json_reports_its_links(capsys):
    """The nonlinear march's JSON names the links too (the same entries as the linear report's)."""
    from airspring.io.results import check_result_dict

    code, out, err = run(capsys, "vehicle", str(EX / "full_car_linked.toml"), "--march", "0.5s", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert check_result_dict(d) == []
    assert [(k["link"], k["from"], k["to"]) for k in d["links"]] == [("front", "FL.spring", "FR.spring"),
                                                                      ("rear", "RL.spring", "RR.spring")]


def test_half_car_table_csv_and_plot(capsys, tmp_path):
    png, folder = tmp_path / "half.png", tmp_path / "out"
    code, out, err = run(capsys, "vehicle", str(EX / "half_car.toml"), "--csv", str(folder), "--plot", str(png))
    assert code == 0
    assert "modes (linear" in out and "pitch" in out and "N_MV" in out
    assert png.stat().st_size > 10000
    rows = list(csv.DictReader(open(folder / "modes.csv")))
    assert rows[0]["mode"] == "heave" and float(rows[0]["mode_f_hz"]) > 0
    psd = list(csv.DictReader(open(folder / "psd.csv")))
    assert "a_z_driver_psd" in psd[0] and "travel_R_psd" in psd[0]
    assert {r["name"] for r in csv.DictReader(open(folder / "measures.csv"))} == {"driver", "F", "R"}


def test_bad_config_is_one_line(capsys, tmp_path):
    bad = tmp_path / "v.toml"
    bad.write_text('[vehicle]\nkind = "full_car"\n')
    code, _, err = run(capsys, "vehicle", str(bad))
    assert code == 2 and "vehicle.wheelbase is missing" in err and "Traceback" not in err


def test_rail_car_notes_and_no_stops(capsys):
    code, out, _ = run(capsys, "vehicle", str(EX / "rail_car.toml"), "--json")
    d = json.loads(out)
    # the `pipe` law, once, and its air columns in Wk's band (docs/full_car.md, linear and marched)
    assert code == 0 and [n["kind"] for n in d["validity"]] == ["small_amplitude_limit", "amplitude_mode"]
    assert d["pipes"]["FL"]["stop_probability"] is None  # the spring gives no stroke limits
    helm = [m for m in d["modes"] if m["mode"].startswith("pneumatic") and m["mode_f_hz"]]
    assert len(helm) == 4 and all(4.0 < m["mode_f_hz"] < 5.5 for m in helm)  # the pipes' air columns


def test_march_writes_measures_series_summary_and_figure(capsys, tmp_path):
    """``--march``: the nonlinear road run instead of the linear report; --csv DIR gets the measures,
    the series and the summary JSON (with its units), --plot the figure."""
    png, folder = tmp_path / "march.png", tmp_path / "out"
    code, out, err = run(capsys, "vehicle", str(EX / "full_car_linked.toml"), "--march", "0.5s", "--seed", "3",
                         "--csv", str(folder), "--plot", str(png))
    assert code == 0 and "nonlinear, marched" in out and "modes (linear" not in out
    assert "isotropic coherence" in out and "air mass of each corner group conserved" in out
    assert png.stat().st_size > 10000
    names = {r["name"] for r in csv.DictReader(open(folder / "measures.csv"))}
    assert names == {"driver", "rear_right", "FL", "FR", "RL", "RR"}
    series = list(csv.DictReader(open(folder / "series.csv")))
    assert len(series) == 101 and "travel_RR_m" in series[0] and "a_y_driver_m_per_s2" in series[0]
    d = json.loads((folder / "summary.json").read_text())
    assert d["result"] == "vehicle_march" and d["seed"] == 3 and d["units"]["tyre_lift_fraction"] == "1"
    assert d["duration_s"] == 0.5 and d["coherence"] == "isotropic"


def test_equivalent_option_in_text_and_json(capsys):
    code, out, _ = run(capsys, "vehicle", str(EX / "rail_car.toml"), "--equivalent", "1", "--json")
    d = json.loads(out)
    assert code == 0 and [r["corner"] for r in d["equivalent"]] == ["FL", "FR", "RL", "RR"]
    assert d["seats"]["floor_end"]["n_mv"] < 3.0  # linear at rest: 5.51; marched (302 s): 2.41
    code, out, _ = run(capsys, "vehicle", str(EX / "rail_car.toml"), "--equivalent")
    assert code == 0 and "equivalent linearization: corner FL pipe at" in out
