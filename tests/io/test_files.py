"""io/files: the one reader of text inputs and the one atomic writer (issue 8)."""

from __future__ import annotations

import errno
import os
import threading

import pytest

from airspring.errors import ConfigError, InputError, OutputError
from airspring.io import files
from airspring.config import load_config
from airspring.io.files import atomic_path, atomic_write, read_csv_table, read_text

SPRING = '[spring]\nheight = "130 mm"\nvolume = "1 L"\narea_slope = "-0.1 m^2/m"\n[load]\npressure = "1 bar"\nmass = "100 kg"\n'


# --- reading ------------------------------------------------------------------------------------
def test_binary_and_latin1_configs_name_the_byte_and_offset(tmp_path):
    (tmp_path / "config.toml").write_bytes(b"\x89PNG\r\n")
    with pytest.raises(ConfigError, match=r"config.toml: not UTF-8 text \(byte 0x89 at offset 0\)"):
        load_config(tmp_path / "config.toml")
    (tmp_path / "l1.toml").write_bytes('title = "Ressort à air"\n'.encode("latin-1"))
    with pytest.raises(ConfigError, match=r"l1.toml: not UTF-8 text \(byte 0xe0 at offset 17\)"):
        load_config(tmp_path / "l1.toml")


def test_nul_byte_is_not_text_and_a_bom_is_allowed(tmp_path):
    (tmp_path / "n.toml").write_bytes(b"a = 1\n\0")
    with pytest.raises(ConfigError, match=r"byte 0x00 at offset 6"):
        load_config(tmp_path / "n.toml")
    (tmp_path / "bom.toml").write_bytes(b"\xef\xbb\xbf" + SPRING.encode())
    assert load_config(tmp_path / "bom.toml").spring.height == pytest.approx(0.13)


@pytest.mark.parametrize("text", ["", "# only a comment\n", "\n\n"])
def test_an_empty_config_is_refused(tmp_path, text):
    (tmp_path / "config.toml").write_text(text)
    with pytest.raises(ConfigError, match=r"config.toml is empty: give at least \[spring\]"):
        load_config(tmp_path / "config.toml")


def test_dev_null_is_an_empty_config():
    with pytest.raises(ConfigError, match=r"/dev/null is empty: give at least \[spring\]"):
        load_config("/dev/null")


def test_dev_zero_a_folder_and_a_fifo_are_refused_without_reading(tmp_path):
    with pytest.raises(ConfigError, match="/dev/zero: is a character device, not a file"):
        load_config("/dev/zero")
    with pytest.raises(ConfigError, match="is a folder, not a file"):
        load_config(tmp_path)
    fifo = tmp_path / "f.toml"
    os.mkfifo(fifo)  # nobody writes to it: reading would block forever
    with pytest.raises(ConfigError, match=r"is a named pipe \(FIFO\), not a file"):
        load_config(fifo)


def test_characterization_dev_zero_is_refused(tmp_path):
    (tmp_path / "c.toml").write_text('[spring]\nheight = "130 mm"\ncharacterization = "/dev/zero"\n'
                                     '[load]\npressure = "1 bar"\n')
    with pytest.raises(ConfigError, match="spring.characterization: '/dev/zero': is a character device"):
        load_config(tmp_path / "c.toml")


def test_a_5000_character_path_is_a_config_error():
    with pytest.raises(ConfigError, match="file name too long"):
        load_config("a" * 5000 + ".toml")


def test_size_limits(tmp_path, monkeypatch):
    p = tmp_path / "big.csv"
    p.write_text("time [s],height [mm]\n" + "0,0\n" * 100)
    monkeypatch.setattr(files, "MAX_CSV_BYTES", 200)
    with pytest.raises(InputError, match="larger than the limit of 200 bytes"):
        read_csv_table(p, ("time", "length"))
    with pytest.raises(InputError, match="larger than the limit"):
        read_text(p, limit=10)
    assert files.MAX_CSV_BYTES == 200 and read_text(p).startswith("time")


def test_csv_not_utf8(tmp_path):
    p = tmp_path / "a.csv"
    p.write_bytes("height [mm],area [cm²]\n".encode("latin-1"))
    with pytest.raises(InputError, match=r"'.*a.csv': not UTF-8 text \(byte 0xb2 at offset 20\)"):
        read_csv_table(p, ("length", "area"))


# --- writing ------------------------------------------------------------------------------------
def test_dash_is_standard_output(capsys):
    with atomic_write("-") as fh:
        fh.write("a,b\n")
    with atomic_write("-", "wb") as fh:
        fh.write(b"c\n")
    assert capsys.readouterr().out == "a,b\nc\n"


def test_a_fifo_is_written_in_place(tmp_path):
    fifo = tmp_path / "out.csv"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(open(fifo).read()))
    reader.start()
    with atomic_write(fifo) as fh:
        fh.write("x\n")
    reader.join(10)
    assert got == ["x\n"] and fifo.is_fifo()


def test_a_link_to_a_device_is_kept_and_a_link_to_a_file_stays_a_link(tmp_path):
    dev = tmp_path / "null.csv"
    dev.symlink_to(os.devnull)
    with atomic_write(dev) as fh:
        fh.write("x\n")
    assert dev.is_symlink() and os.readlink(dev) == os.devnull
    (tmp_path / "real.csv").write_text("old\n")
    link = tmp_path / "link.csv"
    link.symlink_to("real.csv")
    with atomic_write(link) as fh:
        fh.write("new\n")
    assert link.is_symlink() and (tmp_path / "real.csv").read_text() == "new\n"
    with atomic_path(dev) as tmp:  # a library writing a path (NetCDF): copied onto the device
        tmp.write_bytes(b"y")


def test_a_folder_as_target_names_the_path(tmp_path):
    (tmp_path / "k.csv").mkdir()
    with pytest.raises(OutputError, match=r"k.csv: cannot write: it is a folder") as err:
        with atomic_write(tmp_path / "k.csv") as fh:
            fh.write("x")
    assert ".part" not in str(err.value)
    assert list(tmp_path.iterdir()) == [tmp_path / "k.csv"]


def test_a_read_only_folder_names_the_path_not_the_temporary_file(tmp_path, monkeypatch):
    def refuse(*a, **k):
        raise OSError(errno.EROFS, "Read-only file system", str(tmp_path / ".k.csv.smzszztm.part"))

    monkeypatch.setattr(files.tempfile, "mkstemp", refuse)
    with pytest.raises(OutputError) as err:
        with atomic_write(tmp_path / "k.csv") as fh:
            fh.write("x")
    msg = str(err.value)
    assert msg.startswith(str(tmp_path / "k.csv")) and "Read-only file system" in msg and ".part" not in msg


def test_a_missing_folder_is_made_or_named(tmp_path):
    with atomic_write(tmp_path / "new" / "k.csv") as fh:
        fh.write("x")
    assert (tmp_path / "new" / "k.csv").read_text() == "x"
    (tmp_path / "file").write_text("")
    with pytest.raises(OutputError, match=r"file/k.csv: cannot write"):
        with atomic_write(tmp_path / "file" / "k.csv") as fh:
            fh.write("x")


def test_a_full_device_names_the_path():
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    with pytest.raises(OutputError, match=r"/dev/full: cannot write \(No space left on device\)"):
        with atomic_write("/dev/full") as fh:
            fh.write("x" * 100000)


def test_an_interrupted_write_leaves_the_old_file(tmp_path):
    p = tmp_path / "k.csv"
    p.write_text("old")
    with pytest.raises(KeyboardInterrupt):
        with atomic_write(p) as fh:
            fh.write("half")
            raise KeyboardInterrupt
    assert p.read_text() == "old" and os.listdir(tmp_path) == ["k.csv"]
