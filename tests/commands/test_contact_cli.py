"""``telewing contact`` on the coarse wing: files, summary, progress, mode classes; bad input
exits 2."""

import argparse
import csv
import json

import meshio
import numpy as np
import pytest

from telewing.commands import contact as contact_command
from telewing.io.contact_files import FREQUENCY_COLUMNS
from telewing.modal.classes import MODE_CLASSES

#: The first three modes of the coarse wing's reference at e = 1000 mm about the loaded base
#: state (the default since the modal base state and the chordwise limiter changed to loaded
#: and relative_guide), and their classes; computed with this command.
# the calibrated default wing, coarse, e = 1000 mm, loaded base state (docs/calibration.md)
LOADED_HZ = (8.852, 54.673, 59.501)
LOADED_CLASSES = ("bending", "torsion", "bending")


def _run(argv):
    parser = argparse.ArgumentParser(prog="telewing")
    contact_command.register(parser.add_subparsers())
    args = parser.parse_args(["contact", *argv])
    return args.func(args)


def test_contact_command_writes_fields_summary_and_tables(tmp_path, capsys):
    out = tmp_path / "run"
    assert _run(["--preset", "coarse", "--extension", "1000", "--modes", "3",
                 "--out", str(out)]) == 0
    text = capsys.readouterr().out
    for stage in range(1, 6):
        assert f"[{stage}/5]" in text
    assert "iteration  1:" in text
    record = json.loads((out / "contact_summary.json").read_text())
    # the defaults: loaded base state, relative_guide chordwise limiter
    assert record["base_state"] == "loaded" and record["extension_mm"] == 1000.0
    assert record["modes"]["base_state"] == "loaded"
    assert "static solution" in record["modes"]["base_state_definition"]
    assert record["supports"] == {"chordwise_limiter": "relative_guide", "spanwise_lock": "mean",
                                  "slave_side": "wing"}
    static = record["static"]
    assert static["converged"] and static["iterations"] == len(static["history"]) >= 2
    assert static["history"][-1]["n_changed"] == 0
    assert static["solver_backend"] and static["method"] == "condensed"
    assert static["max_displacement_mm"] > 0.0
    for row in static["interfaces"]:
        assert 0.0 < row["closed_fraction"] < 1.0 and row["max_pressure_pa"] > 0.0
    freqs = record["modes"]["frequencies_hz"]
    assert len(freqs) == 3 and 0.0 < freqs[0] < freqs[1] < freqs[2]
    np.testing.assert_allclose(freqs, LOADED_HZ, rtol=0, atol=5e-4)
    for key in ("mesh", "assembly", "pairing", "static", "modes"):
        assert record["timings_s"][key] >= 0.0
    # every mode's class and kinetic-energy fractions, on the console, in the JSON and the CSV
    classes = record["mode_classes"]
    assert [c["mode"] for c in classes] == [1, 2, 3]
    assert tuple(c["class"] for c in classes) == LOADED_CLASSES
    np.testing.assert_allclose([c["frequency_hz"] for c in classes], freqs, rtol=1e-12)
    for c in classes:
        total = c["normal_fraction"] + c["inplane_fraction"] + c["rotation_fraction"]
        assert total == pytest.approx(1.0, abs=1e-9)
        assert c["normal_fraction"] > 0.9 and c["section_fraction"] > 0.9
        assert c["local_fraction"] < 0.5
    assert classes[1]["torsion_fraction"] > 0.5 * classes[1]["section_fraction"]
    assert classes[0]["torsion_fraction"] < 0.5 * classes[0]["section_fraction"]
    for f, c in zip(freqs, LOADED_CLASSES, strict=True):
        assert f"{f:.3f} Hz {c}" in text
    assert "modes (loaded base state" in text

    with open(out / "contact_frequencies.csv") as fh:
        reader = csv.DictReader(fh)
        assert tuple(reader.fieldnames) == FREQUENCY_COLUMNS
        rows = list(reader)
    np.testing.assert_allclose([float(r["frequency_hz"]) for r in rows], freqs, rtol=1e-9)
    assert [r["class"] for r in rows] == list(LOADED_CLASSES)
    assert {r["base_state"] for r in rows} == {"loaded"}
    for r, c in zip(rows, classes, strict=True):
        for key in ("normal_fraction", "inplane_fraction", "local_fraction",
                    "torsion_fraction", "section_fraction"):
            assert float(r[key]) == pytest.approx(c[key], rel=1e-9, abs=1e-12)
    with open(out / "contact_interfaces.csv") as fh:
        assert [r["interface"] for r in csv.DictReader(fh)] == ["upper", "lower"]

    st = meshio.read(out / "contact_static.vtu")
    status = st.point_data["contact_status"]
    pressure, gap = st.point_data["contact_pressure_pa"], st.point_data["contact_gap_m"]
    n_slave = sum(r["n_slave_nodes"] for r in static["interfaces"])
    n_closed = sum(r["n_closed"] for r in static["interfaces"])
    assert np.sum(status >= 0) == n_slave and np.sum(status == 1) == n_closed
    assert np.all(pressure[status == 0] == 0.0) and np.all(gap[status == 1] == 0.0)
    assert np.all(pressure[status == 1] >= 0.0)
    assert st.point_data["displacement_m"].shape == (len(st.points), 3)
    modes = meshio.read(out / "contact_modes.vtu")
    assert {"mode_01", "mode_02", "mode_03"} <= set(modes.point_data)
    # no temporary files are left behind (atomic writes)
    assert sorted(p.name for p in out.iterdir()) == sorted([
        "contact_static.vtu", "contact_modes.vtu", "contact_summary.json",
        "contact_frequencies.csv", "contact_interfaces.csv"])


def test_touching_base_state_and_other_support_forms(tmp_path, capsys):
    out = tmp_path / "touching"
    assert _run(["--extension", "2000", "--modes", "2", "--base-state", "touching",
                 "--spanwise-lock", "every_node", "--out", str(out)]) == 0
    record = json.loads((out / "contact_summary.json").read_text())
    assert record["base_state"] == "touching" and record["extension_mm"] == 2000.0
    assert record["modes"]["base_state"] == "touching"
    assert record["supports"]["spanwise_lock"] == "every_node"
    assert record["static"]["converged"] and len(record["modes"]["frequencies_hz"]) == 2
    assert [c["class"] in MODE_CLASSES for c in record["mode_classes"]] == [True, True]
    assert "touching base state" in capsys.readouterr().out
    with open(out / "contact_frequencies.csv") as fh:
        assert {r["base_state"] for r in csv.DictReader(fh)} == {"touching"}


@pytest.mark.parametrize("argv, message", [
    (["--extension", "500"], "--extension: extension = 500 mm is outside the allowed range "
                             "[1000, 2000] mm"),
    (["--extension", "2500"], "[1000, 2000] mm"),
    (["--modes", "0"], "--modes must be >= 1; got 0"),
])
def test_bad_input_exits_2_with_a_message(tmp_path, capsys, argv, message):
    assert _run([*argv, "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not (tmp_path / "x").exists()


def test_out_is_a_file_exits_2(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert _run(["--out", str(f)]) == 2
    assert "not a directory" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [["--preset", "huge"], ["--base-state", "hot"],
                                  ["--chordwise-limiter", "none"]])
def test_unknown_choices_are_argparse_errors(tmp_path, capsys, argv):
    with pytest.raises(SystemExit) as exc:
        _run([*argv, "--out", str(tmp_path)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "invalid choice" in err and "Traceback" not in err
