"""``telewing identify MODEL.toml`` on the sliding plate example with a small swarm (docs/
structure.md, "telewing contact and telewing identify"): the identified rods against the
chain's ``identify_structure`` run here with the same settings and seed, every file, the
verdict at a second position against its own contact reference, bound warnings; the wing's
flags, bad values, unsupported cards and a file without ``[model]`` exit 2."""

import csv
import dataclasses
import json

import meshio
import numpy as np
import pytest

from telewing.cli import main as cli_main

from .test_contact_structure_cli import EXAMPLE, example_copy

FILES = ("parameters.json", "convergence.csv", "frequencies.csv", "mac.csv", "correlation.json",
         "static_error.csv", "identify.vtu", "states.json", "convergence.png", "mac.png",
         "error_map.png")
#: The small swarm of these tests (the example's file says 8 x 6).
SWARM = {"n_particles": 6, "n_iterations": 4, "seed": 3}

#: Two solves of the same chain agree in the maximum static error only to round-off of a
#: difference of two nearly equal fields: threaded MKL does not sum in the same order twice
#: (the command against the in-process chain: 2.1e-9 points apart on 1.035 % in one suite run;
#: tests/commands/test_run_structure_outputs.py measured 2.2e-9). Absolute, in percentage
#: points; the other figures are compared relatively, to 1e-9.
STATIC_ERROR_ATOL_PERCENT = 1e-7


def _close(key: str) -> dict:
    """assert_allclose tolerances of a correlation summary figure between two solves."""
    return ({"rtol": 0.0, "atol": STATIC_ERROR_ATOL_PERCENT}
            if key == "max_static_error_percent" else {"rtol": 1e-9})

pytestmark = pytest.mark.optional("pynastran")


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _settings(path, **identification):
    """The file's settings with the swarm's values replaced, as the Python API takes them."""
    from telewing.structure import load_structure_settings

    s = load_structure_settings(path)
    ident = s.identification
    pso = dataclasses.replace(ident.pso, **{k: v for k, v in identification.items()
                                            if k in ("n_particles", "n_iterations", "seed")})
    return dataclasses.replace(s, identification=dataclasses.replace(ident, pso=pso))


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """The command once on the example: 6 x 4 swarm, seed 3, a second position at 40 mm."""
    import contextlib
    import io

    out = tmp_path_factory.mktemp("identify") / "run"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = cli_main(["identify", str(EXAMPLE / "study.toml"), "--population", "6",
                         "--iterations", "4", "--seed", "3", "--position", "40",
                         "--out", str(out)])
    return code, out, buf.getvalue()


@pytest.fixture(scope="module")
def in_process():
    """The same chain through the Python API: reference, swarm, rod model, correlation at 0 mm
    and the rods' correlation at 40 mm against the contact reference solved there."""
    from telewing.equivalence.states import ACCURACY_BOUNDS
    from telewing.structure import read_structure
    from telewing.structure.chain import (
        contact_reference,
        correlate_structure,
        equivalent_solution,
        identify_structure,
    )

    settings = _settings(EXAMPLE / "study.toml", **SWARM)
    structure = read_structure(settings)
    state = structure.at_position(0.0)
    ref = contact_reference(state)
    ident = identify_structure(state, ref, settings.identification)
    eq = equivalent_solution(state, ident.parameters)
    corr = correlate_structure(state, ref, eq)
    state40 = structure.at_position(0.04)
    ref40 = contact_reference(state40)
    corr40 = correlate_structure(state40, ref40, equivalent_solution(state40, ident.parameters))
    return {"ident": ident, "corr": corr, "eq": eq, "structure": structure,
            "corr40": corr40, "misses40": ACCURACY_BOUNDS.misses(corr40),
            "closed40": [float(s.closed.mean()) for s in ref40.static.interfaces]}


def test_the_rods_equal_the_chain_s_identification_with_the_same_seed(run, in_process):
    code, out, text = run
    assert code == 0
    ident = in_process["ident"]
    params = json.loads((out / "parameters.json").read_text())
    p = ident.parameters
    np.testing.assert_allclose([params["youngs_modulus_mpa"], params["gap_mm"],
                                params["length_coefficient"], params["fitness"]],
                               [1e-6 * p.youngs_modulus_pa, 1e3 * p.gap_m,
                                p.length_coefficient, ident.fitness], rtol=1e-9)
    assert params["swarm"]["n_particles"] == 6 and params["swarm"]["n_iterations"] == 4
    assert params["swarm"]["seed"] == 3 and params["fitness_measure"] == "relative_error"
    assert params["bdf"] == str((EXAMPLE / "plate_in_channel.bdf").resolve())
    assert params["units"] == "mm-t-s-N-MPa" and params["position_mm"] == 0.0
    assert params["notes"] == []
    # rods of the rod model at the identified set, per interface
    eq = in_process["eq"]
    assert [params["rods"][k]["n_rods"] for k in ("upper", "lower")] == \
        [r.n_rods for r in eq.rod_sets]
    conv = _rows(out / "convergence.csv")
    np.testing.assert_allclose([float(r["best_fitness"]) for r in conv],
                               ident.swarm.history_best, rtol=1e-9)
    # the swarm's progress every iteration, then the identified set
    for i in range(1, 5):
        assert f"telewing identify: iteration {i}/4: best F = " in text
    assert f"identified E = {1e-6 * p.youngs_modulus_pa:.6g} MPa" in text
    assert "reference modes (loaded base state" in text
    assert "22.688 Hz bending, 77.069 Hz torsion, 134.169 Hz bending" in text


def test_every_file_exists_and_holds_the_correlation(run, in_process):
    code, out, text = run
    assert code == 0
    for name in FILES:
        assert (out / name).stat().st_size > 0, name
    assert not list(out.glob(".*.tmp"))  # atomic writes leave no temporaries
    for name in ("convergence.png", "mac.png", "error_map.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    corr = in_process["corr"]
    record = json.loads((out / "correlation.json").read_text())
    for key, value in corr.summary().items():
        np.testing.assert_allclose(record["summary"][key], value, err_msg=key, **_close(key))
    assert record["modal_base_state"] == "loaded"
    assert record["reference_modes"] == [1, 2, 3]  # [model] n_correlation_modes = 3
    assert record["reference_classes"] == ["bending", "torsion", "bending"]
    assert len(record["pairs"]) == 3 and np.array(record["mac"]).shape == (3, 3)
    np.testing.assert_allclose(record["mac"], corr.modal.mac, rtol=1e-9, atol=1e-12)
    freq = _rows(out / "frequencies.csv")
    np.testing.assert_allclose([float(r["error_percent"]) for r in freq],
                               100 * corr.modal.relative_error, rtol=1e-8, atol=1e-10)
    mac = _rows(out / "mac.csv")
    assert list(mac[0])[1:] == [f"equivalent_{m}" for m in record["equivalent_modes"]]
    static = _rows(out / "static_error.csv")
    assert len(static) == corr.focus_nodes.size == 176  # SET1 20: the exposed plate
    np.testing.assert_allclose(max(float(r["error_percent"]) for r in static),
                               record["summary"]["max_static_error_percent"], rtol=1e-9)
    vtu = meshio.read(out / "identify.vtu")
    assert {"u_reference_m", "u_equivalent_m", "static_error_percent"} <= set(vtu.point_data)
    np.testing.assert_allclose(vtu.point_data["static_error_percent"].max(),
                               record["summary"]["max_static_error_percent"], rtol=1e-9)
    u_ref = np.linalg.norm(vtu.point_data["u_reference_m"], axis=1).max()
    np.testing.assert_allclose(1e3 * u_ref, 11.328655708997534, rtol=1e-6)  # expected.json
    assert "accuracy bounds: " in text.split("position 40 mm")[0]


def test_the_verdict_at_a_second_position(run, in_process):
    code, out, text = run
    assert code == 0
    states = json.loads((out / "states.json").read_text())["states"]
    assert [s["position_mm"] for s in states] == [40.0]
    st = states[0]
    assert st["bounds_missed"] == list(in_process["misses40"])
    np.testing.assert_allclose(st["closed_fraction"], in_process["closed40"], rtol=1e-12)
    corr40 = in_process["corr40"]
    for key, value in corr40.summary().items():
        np.testing.assert_allclose(st["correlation"]["summary"][key], value, err_msg=key,
                                   **_close(key))
    assert st["correlation"]["reference_classes"] == ["bending", "torsion", "bending"]
    verdict = "all hold" if not st["bounds_missed"] else \
        "MISSED: " + "; ".join(st["bounds_missed"])
    assert f"position 40 mm accuracy bounds: {verdict}" in text


def test_a_parameter_on_a_bound_is_warned_and_recorded(tmp_path, capsys):
    from telewing.equivalence.identify import bound_notes
    from telewing.equivalence.rods import RodParameters

    cfg = example_copy(tmp_path / "case")
    # the rods' E is about 757 MPa (expected.json): a box up to 50 MPa ends on its walls
    cfg.write_text(cfg.read_text().replace("seed = 0", "seed = 0\nyoungs_modulus_max_mpa = 50.0"))
    out = tmp_path / "run"
    assert cli_main(["identify", str(cfg), "--population", "4", "--iterations", "3",
                     "--no-plots", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    params = json.loads((out / "parameters.json").read_text())
    assert params["swarm"]["bounds"]["youngs_modulus_mpa"] == [10.0, 50.0]
    assert params["notes"], "no parameter on a bound"
    p = RodParameters(1e6 * params["youngs_modulus_mpa"], 1e-3 * params["gap_mm"],
                      params["length_coefficient"])
    notes = bound_notes(p, _settings(cfg).identification.bounds)
    # then the note of a swarm still rising at its end: this 4 x 3 swarm is (measured: 1 - F
    # 98 % lower at its 3rd iteration than at its 2nd)
    assert params["notes"][:len(notes)] == list(notes)
    stall = params["notes"][len(notes):]
    assert len(stall) == 1 and "the swarm has not settled" in stall[0]
    assert "last 1 of 3 iterations" in stall[0]
    for note in params["notes"]:
        assert f"telewing identify: warning: {note}" in text
    assert not list(out.glob("*.png")) and not (out / "states.json").exists()


@pytest.mark.parametrize("argv, flag", [
    (["--preset", "coarse"], "--preset"),
    (["--extension", "1250"], "--extension"),
    (["--wing-side-move", "surface_nodes"], "--wing-side-move"),
    (["--grid", "3", "3", "3"], "--grid"),
])
def test_the_wing_s_flags_are_refused_with_a_model_file(tmp_path, capsys, argv, flag):
    out = tmp_path / "x"
    assert cli_main(["identify", str(EXAMPLE / "study.toml"), *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"telewing identify: error: {flag} applies to the built-in wing only" in err
    assert "Traceback" not in err and not out.exists()


@pytest.mark.parametrize("argv, message", [
    # each flag is validated as the file's key, with its range
    (["--population", "0"], "--population: [model.identification] n_particles = 0 is outside "
                            "the allowed range [1, 10000]"),
    (["--iterations", "0"], "--iterations: [model.identification] n_iterations = 0 is outside"),
    (["--seed", "-1"], "--seed: [model.identification] seed = -1 is outside"),
    (["--rod-area", "0"], "--rod-area: [model.identification] rod_area_mm2 = 0 mm^2 is outside "
                          "the allowed range (0, inf) mm^2"),
    (["--position", "0"], "--position: [model] positions_mm has repeated values: [0.0, 0.0]"),
    (["--modes-computed", "2"], "--modes-computed: [model] n_correlation_modes = 3 must not "
                                "exceed n_modes = 2"),
    (["--n-modes", "13"], "--n-modes: [model] n_correlation_modes = 13 must not exceed "
                          "n_modes = 12"),
])
def test_bad_values_name_the_flag_and_the_file_s_range(tmp_path, capsys, argv, message):
    out = tmp_path / "x"
    assert cli_main(["identify", str(EXAMPLE / "study.toml"), *argv, "--out", str(out)]) == 2
    assert message in capsys.readouterr().err and not out.exists()


def test_unsupported_cards_and_a_file_without_model_exit_2(tmp_path, capsys):
    cfg = example_copy(tmp_path / "case", "CBAR,9001,9001,1,2,0.,0.,1.\nPBAR,9001,1,10.,1.,1.,"
                                          "1.\n")
    out = tmp_path / "x"
    assert cli_main(["identify", str(cfg), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "CBAR (telewing has no beam element): 9001" in err
    assert 'add to [model]: ignore = ["CBAR", "PBAR"]' in err and "Traceback" not in err
    wing = tmp_path / "wing.toml"
    wing.write_text("[identification]\nn_particles = 4\n")
    assert cli_main(["identify", str(wing), "--out", str(out)]) == 2
    assert f"{wing} has no [model] table" in capsys.readouterr().err
    assert cli_main(["identify", "--position", "40", "--out", str(out)]) == 2
    assert "--position is a morph position of a MODEL.toml structure" in capsys.readouterr().err
    assert not out.exists()


def test_a_reference_that_does_not_converge_exits_1(tmp_path, capsys, monkeypatch):
    import telewing.structure.chain as chain

    solve = chain.contact_reference
    monkeypatch.setattr(chain, "contact_reference",
                        lambda state, **kw: solve(state, max_iterations=3, **kw))
    assert cli_main(["identify", str(EXAMPLE / "study.toml"), "--out",
                     str(tmp_path / "x")]) == 1
    err = capsys.readouterr().err
    assert "the contact reference at 0 mm did not converge" in err and "Traceback" not in err
    assert not (tmp_path / "x" / "parameters.json").exists()
