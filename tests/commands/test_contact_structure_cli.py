"""``telewing contact MODEL.toml`` on the sliding plate example (docs/structure.md, "telewing
contact and telewing identify"): the command's figures against the chain's own
``contact_reference`` solved here and against the example's ``expected.json``; every file; the
wing's flags, unsupported cards, a file without ``[model]`` and bad values exit 2; an active
set that does not settle exits 1 with the last state written."""

import csv
import json
import shutil
from pathlib import Path

import meshio
import numpy as np
import pytest

from telewing.cli import main as cli_main
from telewing.io.contact_files import FREQUENCY_COLUMNS, INTERFACE_COLUMNS

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "sliding_plate"
#: The example's reference at 0 mm (docs/structure.md, "Example"; expected.json).
EXPECTED = json.loads((EXAMPLE / "expected.json").read_text())["reference"]
FILES = ("contact_static.vtu", "contact_modes.vtu", "contact_summary.json",
         "contact_frequencies.csv", "contact_interfaces.csv")

pytestmark = pytest.mark.optional("pynastran")


def example_copy(folder: Path, extra_cards: str = "") -> Path:
    """The example's deck and TOML in ``folder`` (cards added before ENDDATA); the TOML."""
    folder.mkdir(parents=True, exist_ok=True)
    for name in ("plate_in_channel.bdf", "study.toml"):
        shutil.copy(EXAMPLE / name, folder / name)
    if extra_cards:
        deck = folder / "plate_in_channel.bdf"
        deck.write_text(deck.read_text().replace("ENDDATA", extra_cards + "ENDDATA"))
    return folder / "study.toml"


@pytest.fixture(scope="module")
def structure():
    from telewing.structure import load_structure_settings, read_structure

    return read_structure(load_structure_settings(EXAMPLE / "study.toml"))


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_the_example_s_contact_reference_through_the_command(tmp_path, capsys, structure):
    from telewing.structure.chain import contact_reference

    out = tmp_path / "run"
    assert cli_main(["contact", str(EXAMPLE / "study.toml"), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert sorted(p.name for p in out.iterdir()) == sorted(FILES)  # no temporaries left

    ref = contact_reference(structure.at_position(0.0))  # the chain, in this process
    record = json.loads((out / "contact_summary.json").read_text())
    assert record["bdf"] == str((EXAMPLE / "plate_in_channel.bdf").resolve())
    assert record["units"] == "mm-t-s-N-MPa" and record["position_mm"] == 0.0
    assert record["base_state"] == "loaded" == record["modes"]["base_state"]
    assert record["load"] == {"load_set": 10}
    assert record["n_dofs"] == 3414 == structure.dofmap.n_dofs
    freqs = record["modes"]["frequencies_hz"]
    assert len(freqs) == 12  # [model] n_modes
    np.testing.assert_allclose(freqs, ref.modes.frequencies_hz, rtol=1e-9)
    np.testing.assert_allclose(freqs[:4], EXPECTED["frequencies_hz"], rtol=1e-6)
    np.testing.assert_allclose(freqs[:4], (22.688, 77.069, 134.169, 207.871), atol=5e-4)
    u_max = record["static"]["max_displacement_mm"]
    np.testing.assert_allclose(u_max, 1e3 * ref.max_displacement_m, rtol=1e-9)
    np.testing.assert_allclose(u_max, EXPECTED["max_displacement_mm"], rtol=1e-6)
    assert round(u_max, 3) == 11.329
    static = record["static"]
    assert static["converged"] and static["iterations"] == len(ref.static.history)
    assert static["history"][-1]["n_changed"] == 0
    closed = [r["n_closed"] for r in static["interfaces"]]
    assert closed == EXPECTED["n_closed"] == [int(s.closed.sum()) for s in
                                              ref.static.interfaces]
    classes = [c["class"] for c in record["mode_classes"]]
    assert classes == list(ref.classes.classes) and classes[:4] == EXPECTED["classes"]
    for key in ("deck", "position", "static", "modes", "writing"):
        assert record["timings_s"][key] >= 0.0

    # the console: stages, active-set iterations, interfaces, modes with classes
    for i in range(1, 5):
        assert f"[{i}/4]" in text
    assert "iteration 18: 45 closed, 0 changed" in text
    assert "interface upper: 16 of 121 slave nodes closed (13.2 %)" in text
    assert "interface lower: 29 of 121 slave nodes closed (24.0 %)" in text
    assert "22.688 Hz bending, 77.069 Hz torsion, 134.169 Hz bending" in text
    assert "largest displacement 11.33 mm" in text

    rows = _rows(out / "contact_frequencies.csv")
    assert tuple(rows[0]) == FREQUENCY_COLUMNS
    np.testing.assert_allclose([float(r["frequency_hz"]) for r in rows], freqs, rtol=1e-9)
    assert [r["class"] for r in rows] == classes and {r["base_state"] for r in rows} == {"loaded"}
    rows = _rows(out / "contact_interfaces.csv")
    assert tuple(rows[0]) == INTERFACE_COLUMNS
    assert [r["interface"] for r in rows] == ["upper", "lower"]
    assert [int(r["n_closed"]) for r in rows] == closed
    # 200 x 200 mm of each slider face overlaps its jaw at 0 mm (docs/structure.md, "Tests")
    np.testing.assert_allclose([float(r["contact_area_mm2"]) for r in rows], 40000.0,
                               rtol=1e-9)

    st = meshio.read(out / "contact_static.vtu")
    u = st.point_data["displacement_m"]
    np.testing.assert_allclose(1e3 * np.linalg.norm(u, axis=1).max(), u_max, rtol=1e-9)
    status, which = st.point_data["contact_status"], st.point_data["contact_interface"]
    assert np.sum(status == 1) == sum(closed) and np.sum(status >= 0) == 242
    assert [np.sum((status == 1) & (which == i)) for i in (0, 1)] == closed
    modes = meshio.read(out / "contact_modes.vtu")
    assert {f"mode_{j:02d}" for j in range(1, 9)} <= set(modes.point_data)
    phi = structure.dofmap.nodal_field(ref.modes.phi)[:, :3, 0]
    np.testing.assert_allclose(np.abs(modes.point_data["mode_01"]), np.abs(phi), atol=1e-9)


def test_another_position_and_the_touching_state(tmp_path, capsys, structure):
    from telewing.structure.chain import contact_reference

    out = tmp_path / "p40"
    assert cli_main(["contact", str(EXAMPLE / "study.toml"), "--position", "40", "--modes", "3",
                     "--base-state", "touching", "--out", str(out)]) == 0
    assert "touching base state" in capsys.readouterr().out
    record = json.loads((out / "contact_summary.json").read_text())
    assert record["position_mm"] == 40.0 and record["base_state"] == "touching"
    state = structure.at_position(0.04)
    ref = contact_reference(state, n_modes=3, base_state="touching")
    freqs = record["modes"]["frequencies_hz"]
    np.testing.assert_allclose(freqs, ref.modes.frequencies_hz, rtol=1e-9)
    np.testing.assert_allclose(record["static"]["max_displacement_mm"],
                               1e3 * ref.max_displacement_m, rtol=1e-9)
    # touching: every overlap point tied, a superset of the loaded state's closed points, so
    # no frequency is lower (Rayleigh's constraint theorem)
    loaded = contact_reference(state, n_modes=3, base_state="loaded").modes.frequencies_hz
    assert np.all(np.asarray(freqs) >= loaded * (1 - 1e-9)) and freqs[0] > loaded[0]
    # the plate is 40 mm further out: it bends more than at 0 mm, 160 mm of each face overlaps
    assert record["static"]["max_displacement_mm"] > EXPECTED["max_displacement_mm"]
    np.testing.assert_allclose([float(r["contact_area_mm2"]) for r in
                                _rows(out / "contact_interfaces.csv")], 200.0 * 160.0,
                               rtol=1e-9)


def test_an_active_set_that_does_not_settle_exits_1_and_writes_the_last_state(
        tmp_path, capsys, monkeypatch):
    import telewing.structure.chain as chain

    solve = chain.contact_reference
    monkeypatch.setattr(chain, "contact_reference",
                        lambda state, **kw: solve(state, max_iterations=3, **kw))
    out = tmp_path / "run"
    assert cli_main(["contact", str(EXAMPLE / "study.toml"), "--modes", "2",
                     "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "did not converge in 3 iterations; writing the last state" in err
    record = json.loads((out / "contact_summary.json").read_text())
    assert record["static"]["converged"] is False and record["static"]["iterations"] == 3
    assert sorted(p.name for p in out.iterdir()) == sorted(FILES)


@pytest.mark.parametrize("argv, flag", [
    (["--preset", "coarse"], "--preset"),
    (["--extension", "1000"], "--extension"),
    (["--chordwise-limiter", "absolute"], "--chordwise-limiter"),
    (["--spanwise-lock", "every_node"], "--spanwise-lock"),
])
def test_the_wing_s_flags_are_refused_with_a_model_file(tmp_path, capsys, argv, flag):
    out = tmp_path / "x"
    assert cli_main(["contact", str(EXAMPLE / "study.toml"), *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"telewing contact: error: {flag} applies to the built-in wing only" in err
    assert "Traceback" not in err and not out.exists()


@pytest.mark.parametrize("argv, message", [
    (["--modes", "0"], "--modes: [model] n_modes = 0 is outside the allowed range [1, 200]"),
    (["--position", "2e6"], "--position: [model] positions_mm = 2e+06 mm is outside the "
                            "allowed range [-1e+06, 1e+06] mm"),
])
def test_bad_values_name_the_flag_and_the_file_s_range(tmp_path, capsys, argv, message):
    out = tmp_path / "x"
    assert cli_main(["contact", str(EXAMPLE / "study.toml"), *argv, "--out", str(out)]) == 2
    assert message in capsys.readouterr().err and not out.exists()


def test_unsupported_cards_exit_2_with_the_ignore_line(tmp_path, capsys):
    cfg = example_copy(tmp_path / "case", "CBAR,9001,9001,1,2,0.,0.,1.\nPBAR,9001,1,10.,1.,1.,"
                                          "1.\n")
    out = tmp_path / "x"
    assert cli_main(["contact", str(cfg), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"{cfg}: [model] bdf: the bulk data has cards telewing cannot represent" in err
    assert "CBAR (telewing has no beam element): 9001" in err
    assert 'add to [model]: ignore = ["CBAR", "PBAR"]' in err
    assert "Traceback" not in err and not out.exists()


def test_a_file_without_a_model_table_and_position_without_a_file_exit_2(tmp_path, capsys):
    cfg = tmp_path / "wing.toml"
    cfg.write_text("[identification]\nn_particles = 4\n")
    assert cli_main(["contact", str(cfg), "--out", str(tmp_path / "x")]) == 2
    assert f"{cfg} has no [model] table" in capsys.readouterr().err
    assert cli_main(["contact", "--position", "40", "--out", str(tmp_path / "x")]) == 2
    assert "--position is the morph position of a MODEL.toml structure" in \
        capsys.readouterr().err
    assert not (tmp_path / "x").exists()
