"""Every command on a spring far from the paper's: a truck spring (250 mm, 3 L, 1500 kg at 5 bar,
20 L reservoir, two pipes, no stroke limits), as a config, a design spec and a sweep spec of its own.

The laminar pipe law is far outside its validity for these pipes (Reynolds numbers of 1e5 and
more): the commands must run and say so, not refuse or crash.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from airspring.cli import main

pytestmark = pytest.mark.acceptance  # long: run by `make acceptance` (and CI), not `make test`

TRUCK = Path(__file__).resolve().parents[2] / "examples" / "truck.toml"


@pytest.fixture(scope="module")
def truck2(tmp_path_factory):
    """examples/truck.toml with two pipes: a narrow one (4 mm x 1 m) and a wide one (12 mm x 0.5 m)."""
    text = TRUCK.read_text()
    head, _, tail = text.partition("[pipe]")
    pipe_block, _, rest = tail.partition("[load]")
    folder = tmp_path_factory.mktemp("truck")
    cfg = folder / "truck2.toml"
    cfg.write_text(head + '[pipes.narrow]\ndiameter = "4 mm"\nlength = "1 m"\n\n'
                   '[pipes.wide]\ndiameter = "12 mm"\nlength = "0.5 m"\n\n[load]' + rest)
    (folder / "design.toml").write_text('''title = "truck design"
base = "truck2.toml"
[mass]
range = ["1000 kg", "2000 kg"]
points = 5
[limits]
spring_volume = ["2 L", "5 L"]
reservoir_volume = ["5 L", "40 L"]
pressure = ["2 bar", "10 bar"]
transition_frequency = ["0.5 Hz", "4 Hz"]
[[pipes]]
name = "a"
diameter = "4 mm"
length = "1 m"
[[pipes]]
name = "b"
diameter = "12 mm"
length = "0.5 m"
''')
    (folder / "sweep.toml").write_text('''title = "truck sweep"
base = "truck2.toml"
[vary]
"reservoir.volume" = { range = ["5 L", "40 L"], points = 3, spacing = "log" }
[analyses]
linear = true
transmissibility = { model = "nonlinear", fmin = "0.5 Hz", fmax = "5 Hz", points = 4, amplitude = "2 mm" }
''')
    return folder


COMMANDS = [
    ["linear", "{cfg}", "--json"],
    ["stiffness", "{cfg}", "--frequencies", "0.5,2,8"],
    ["transmissibility", "{cfg}", "--pipe", "narrow", "--points", "5"],
    ["step", "{cfg}", "--size", "10mm", "--duration", "4s"],
    ["carding", "{cfg}", "--frequency", "1Hz", "--amplitude", "10mm"],
    ["strategy", "{cfg}", "--excitation", "chirp", "--duration", "8s", "--workers", "1"],
    ["design", "{dir}/design.toml"],
    ["sweep", "{dir}/sweep.toml", "--serial", "--out", "{dir}/s.nc"],
]


@pytest.mark.parametrize("command", COMMANDS, ids=[c[0] for c in COMMANDS])
def test_every_command_runs_on_a_truck_spring(capsys, truck2, command):
    args = [a.format(cfg=truck2 / "truck2.toml", dir=truck2) for a in command]
    code = main(args)
    out = capsys.readouterr()
    assert code == 0, out.err
    assert out.out.strip() or (truck2 / "s.nc").exists()
    if command[0] == "linear":
        pipes = json.loads(out.out)["pipes"]
        # about 1.4 Hz: sqrt(K / M) of a 1500 kg truck corner, far from the paper's 2-3 Hz
        assert pipes and all(1.0 < m["f_n_hz"] < 2.0 for m in pipes.values())
