"""``telewing run`` with a ``[model]`` file (docs/structure.md, "telewing run"): the example
end to end through the command, the exit code 2 for cards telewing cannot represent, and the
``[model] ignore`` list that lets the run go on."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from telewing.cli import main as cli_main

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "sliding_plate"

pytestmark = pytest.mark.optional("pynastran")


def _example_copy(tmp_path: Path, extra_cards: str = "", ignore: str = "") -> Path:
    for name in ("plate_in_channel.bdf", "study.toml"):
        shutil.copy(EXAMPLE / name, tmp_path / name)
    deck = tmp_path / "plate_in_channel.bdf"
    if extra_cards:
        text = deck.read_text()
        deck.write_text(text.replace("ENDDATA", extra_cards + "ENDDATA"))
    if ignore:
        toml = tmp_path / "study.toml"
        toml.write_text(toml.read_text().replace('units = "mm-t-s-N-MPa"',
                                                 f'units = "mm-t-s-N-MPa"\nignore = {ignore}'))
    return tmp_path / "study.toml"


def test_the_example_runs_through_the_command(tmp_path, capsys):
    out = tmp_path / "run"
    assert cli_main(["run", str(_example_copy(tmp_path)), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "swarm iteration 6" in printed and "position [mm]" in printed
    got = json.loads((out / "summary.json").read_text())
    want = json.loads((EXAMPLE / "expected.json").read_text())
    assert got["kind"] == "user structure"
    for g, w in zip(got["positions"], want["positions"], strict=True):
        np.testing.assert_allclose(g["flutter_speed_mps"], w["flutter_speed_mps"], rtol=1e-6)
        np.testing.assert_allclose(g["frequencies_hz"], w["frequencies_hz"], rtol=1e-6)
    assert (out / "manifest.json").is_file()
    # the folder is a telewing run folder: the same command runs again into it
    assert cli_main(["run", str(tmp_path / "study.toml"), "--out", str(out), "--quiet"]) == 0


def test_a_card_telewing_cannot_represent_exits_2_unless_ignored(tmp_path, capsys):
    bar = "CBAR,9001,9001,1,2,0.,0.,1.\nPBAR,9001,1,10.,1.,1.,1.\n"
    cfg = _example_copy(tmp_path, extra_cards=bar)
    out = tmp_path / "run"
    assert cli_main(["run", str(cfg), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "CBAR" in err and "9001" in err and "ignore" in err and "Traceback" not in err
    assert not (out / "summary.json").exists()
    cfg = _example_copy(tmp_path, extra_cards="", ignore='["CBAR", "PBAR"]')
    shutil.copy(EXAMPLE / "plate_in_channel.bdf", tmp_path / "plate_in_channel.bdf")
    deck = tmp_path / "plate_in_channel.bdf"
    deck.write_text(deck.read_text().replace("ENDDATA", bar + "ENDDATA"))
    with pytest.warns(UserWarning, match="CBAR"):
        assert cli_main(["run", str(cfg), "--out", str(out), "--quiet"]) == 0
    assert (out / "summary.json").is_file()


def test_bad_model_settings_and_flags_exit_2(tmp_path, capsys):
    cfg = _example_copy(tmp_path)
    cfg.write_text(cfg.read_text().replace('units = "mm-t-s-N-MPa"', 'units = "cm"'))
    assert cli_main(["run", str(cfg), "--out", str(tmp_path / "r")]) == 2
    assert "[model] units" in capsys.readouterr().err
    cfg = _example_copy(tmp_path)
    assert cli_main(["run", str(cfg), "--out", str(tmp_path / "r"), "--workers", "2"]) == 2
    assert "--workers" in capsys.readouterr().err
