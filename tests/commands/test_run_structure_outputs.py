"""``telewing run MODEL.toml``'s run folder (docs/structure.md, "telewing run"): every output
file against the in-process chain (:func:`telewing.structure.chain.run_chain`), the reuse of
the stored stages on a rerun, the swarm resumed after an interrupt with the uninterrupted
run's result, and a changed setting or deck recomputing what depends on it.

On the sliding-plate example (examples/sliding_plate) with a 6 x 4 swarm."""

import contextlib
import csv
import io
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from telewing.cli import main as cli_main
from telewing.io.structure_files import deck_digest
from telewing.structure import chain as chain_module
from telewing.structure import load_structure_settings, read_structure
from telewing.structure.chain import run_chain
from telewing.study.cache import StageStore
from telewing.study.structure_runner import stage_keys

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "sliding_plate"

pytestmark = pytest.mark.optional("pynastran")

#: How closely two runs of the chain agree in the maximum static error [percentage points of
#: the largest reference displacement]. Threaded MKL does not sum in the same order from run to
#: run: two in-process chains on this example gave F 0.99486873262 and ...264 (2e-11 apart) and
#: the maximum error 0.4915393791 % and 0.4915393769 % (2.2e-9 points apart, 4.5e-9 of the
#: value: a difference of two nearly equal fields). The files' other figures are compared
#: relatively, to 1e-9.
STATIC_ERROR_ATOL_PERCENT = 1e-7

#: U.S. Standard Atmosphere 1976 at 12 000 m geometric altitude (NOAA-S/T 76-1562, Table I):
#: density [kg/m^3] and speed of sound [m/s], five digits.
USSA_12KM = (0.31194, 295.07)


def _copy(folder: Path, **replace: str) -> Path:
    """The example's deck and a TOML with a 6 x 4 swarm in ``folder`` (``replace``: more
    ``old=new`` text replacements of the TOML)."""
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copy(EXAMPLE / "plate_in_channel.bdf", folder / "plate_in_channel.bdf")
    text = (EXAMPLE / "study.toml").read_text()
    small = text.replace("n_particles = 8\nn_iterations = 6", "n_particles = 6\nn_iterations = 4")
    assert small != text
    for old, new in replace.values():
        assert old in small
        small = small.replace(old, new)
    (folder / "study.toml").write_text(small)
    return folder / "study.toml"


def _run(toml: Path, out: Path, *flags: str) -> tuple[int, str, str]:
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = cli_main(["run", str(toml), "--out", str(out), *flags])
    return code, stdout.getvalue(), stderr.getvalue()


def _csv(path: Path) -> list[dict]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def _translations(dofmap, u):
    field = dofmap.nodal_field(np.asarray(u))[:, :3]
    return field if field.ndim == 2 else np.moveaxis(field, -1, 0)


@pytest.fixture(scope="module")
def example(tmp_path_factory):
    return _copy(tmp_path_factory.mktemp("example"))


@pytest.fixture(scope="module")
def structure(example):
    return read_structure(load_structure_settings(example))


@pytest.fixture(scope="module")
def chain(structure):
    """The in-process chain: what every file must agree with."""
    return run_chain(structure)


@pytest.fixture(scope="module")
def run(example, tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "run"
    code, printed, err = _run(example, out)
    assert code == 0, err
    return out, printed


def test_every_file_is_written_listed_and_readable(run, optional_available):
    import matplotlib.image

    out, printed = run
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["complete"] is True
    on_disk = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()
               and p.parts[len(out.parts)] != "cache" and p.name != "manifest.json"}
    assert set(manifest["files"]) == on_disk
    tags = ("p0", "p40", "p80")
    want = {"summary.json", "report.md", "flutter.csv", "frequencies.csv", "correlation.json",
            "mac.csv", "convergence.csv", "static_error.csv", "pso_convergence.png", "mac.png",
            "static_error.png", "flutter_vs_position.png", "vtu/reference_p0.vtu",
            *(f"{kind}_{t}.png" for kind in ("vg", "vf") for t in tags),
            *(f"vtu/equivalent_{t}.vtu" for t in tags)}
    if optional_available("pynastran"):  # the rod model's Nastran decks (docs/nastran.md)
        want |= {f"nastran/equivalent_{t}.bdf" for t in tags}
    assert on_disk == want
    for name in on_disk:
        if name.endswith(".png"):
            image = matplotlib.image.imread(out / name)
            assert image.shape[0] > 300 and image.shape[1] > 500, name
        elif name.endswith(".json"):
            json.loads((out / name).read_text())
    # the console: the table per position and the files written
    assert "position [mm]" in printed and "coupled modes" in printed
    assert "flutter.csv" in printed and "vtu/equivalent_p80.vtu" in printed
    summary = json.loads((out / "summary.json").read_text())
    assert summary["files"] == sorted(on_disk | {"manifest.json"})
    assert not any(summary["stages"]["reused"].values())


def test_flutter_csv_is_the_chains_flutter_point_per_position(run, chain):
    out, _ = run
    rows = _csv(out / "flutter.csv")
    assert [float(r["position_mm"]) for r in rows] == [0.0, 40.0, 80.0]
    for r, fl in zip(rows, chain.flutter, strict=True):
        p = fl.points
        assert r["status"] == "flutter" and r["valid"] == "true"
        np.testing.assert_allclose(float(r["flutter_speed_mps"]), p.flutter_speed_mps,
                                   rtol=1e-9)
        np.testing.assert_allclose(float(r["flutter_mach"]), p.flutter_mach, rtol=1e-9)
        np.testing.assert_allclose(float(r["flutter_frequency_hz"]), p.flutter_frequency_hz,
                                   rtol=1e-9)
        # Mach = V / a, the speed of sound of the 1976 standard atmosphere at 12 km
        np.testing.assert_allclose(float(r["flutter_mach"]),
                                   float(r["flutter_speed_mps"]) / USSA_12KM[1], rtol=1e-4)
        np.testing.assert_allclose((float(r["density_kgm3"]), float(r["sound_speed_mps"])),
                                   USSA_12KM, rtol=1e-4)
        assert float(r["altitude_m"]) == 12000.0 and float(r["max_speed_mps"]) == 3000.0
        assert [int(m) for m in r["coupled_modes"].split()] == \
            [m + 1 for m in p.participating_modes()]
        assert int(r["flutter_mode"]) == p.flutter_mode + 1
    summary = json.loads((out / "summary.json").read_text())
    for pos, fl in zip(summary["positions"], chain.flutter, strict=True):
        np.testing.assert_allclose(pos["flutter_speed_mps"], fl.points.flutter_speed_mps,
                                   rtol=1e-9)


def test_frequencies_mac_convergence_and_correlation_files(run, chain):
    out, _ = run
    rows = _csv(out / "frequencies.csv")
    models = [("reference", chain.reference.position_m, chain.reference.modes,
               chain.reference.classes)]
    models += [("rod model", s.position_m, s.modes, s.classes) for s in chain.states]
    n = chain.reference.modes.frequencies_hz.size
    assert len(rows) == n * len(models)
    for k, (model, position_m, modes, classes) in enumerate(models):
        block = rows[k * n:(k + 1) * n]
        assert {r["model"] for r in block} == {model}
        assert {float(r["position_mm"]) for r in block} == {1e3 * position_m}
        assert [int(r["mode"]) for r in block] == list(range(1, n + 1))
        np.testing.assert_allclose([float(r["frequency_hz"]) for r in block],
                                   modes.frequencies_hz, rtol=1e-9)
        assert tuple(r["class"] for r in block) == classes.classes
    corr = chain.correlation
    mac = np.array([[float(v) for v in list(r.values())[1:]] for r in _csv(out / "mac.csv")])
    np.testing.assert_allclose(mac, corr.modal.mac, rtol=1e-9, atol=1e-12)
    conv = _csv(out / "convergence.csv")
    np.testing.assert_allclose([float(r["best_fitness"]) for r in conv],
                               chain.identification.swarm.history_best, rtol=1e-9)
    record = json.loads((out / "correlation.json").read_text())
    for key, value in corr.summary().items():
        tolerance = ({"rtol": 0.0, "atol": STATIC_ERROR_ATOL_PERCENT}
                     if key == "max_static_error_percent" else {"rtol": 1e-9})
        np.testing.assert_allclose(record["summary"][key], value, err_msg=key, **tolerance)
    static = _csv(out / "static_error.csv")
    assert len(static) == chain.correlation.focus_nodes.size
    np.testing.assert_allclose(max(float(r["error_percent"]) for r in static),
                               100 * corr.static.max_abs_error, rtol=0.0,
                               atol=STATIC_ERROR_ATOL_PERCENT)
    # within the run folder the two files give the same number (the CSV to its 10 digits)
    np.testing.assert_allclose(max(float(r["error_percent"]) for r in static),
                               record["summary"]["max_static_error_percent"], rtol=1e-9)


def test_the_vtu_files_hold_both_models_the_contact_state_and_the_rods(run, chain, structure):
    import meshio

    out, _ = run
    dofmap = structure.dofmap
    ref = meshio.read(out / "vtu" / "reference_p0.vtu")
    np.testing.assert_allclose(ref.point_data["u_reference_m"],
                               _translations(dofmap, chain.reference.static.u), atol=1e-15)
    np.testing.assert_allclose(ref.point_data["u_equivalent_m"],
                               _translations(dofmap, chain.states[0].u), atol=1e-15)
    closed = [int(ref.point_data[f"contact_closed_{name}"].sum()) for name in ("upper", "lower")]
    assert closed == [int(s.closed.sum()) for s in chain.reference.static.interfaces]
    phi = _translations(dofmap, chain.reference.modes.phi)
    f1 = chain.reference.modes.frequencies_hz[0]
    got = ref.point_data[f"mode_1_{f1:.3f}Hz"]
    sign = np.sign(np.sum(got * phi[0]))  # a mode has no sign (Lanczos start vector)
    np.testing.assert_allclose(got, sign * phi[0], atol=1e-9 * np.abs(phi[0]).max())
    for s in chain.states:
        tag = f"p{1e3 * s.position_m:g}"
        eq = meshio.read(out / "vtu" / f"equivalent_{tag}.vtu")
        # the moving part at the position: the plate's tip at 300 mm + p along +Y
        np.testing.assert_allclose(eq.points[:, 1].max(), 0.3 + s.position_m, atol=1e-12)
        np.testing.assert_allclose(eq.points, structure.nodes_at(s.position_m), atol=1e-15)
        lines = sum(len(c.data) for c in eq.cells if c.type == "line")
        assert lines == s.n_rods > 0
        pairs = np.concatenate([r.node_pairs for r in s.rod_sets])
        got = np.concatenate([c.data for c in eq.cells if c.type == "line"])
        assert {tuple(p) for p in got} == {tuple(p) for p in pairs}
        np.testing.assert_allclose(eq.point_data["u_static_m"], _translations(dofmap, s.u),
                                   atol=1e-15)


def test_the_report_has_every_stage_and_lists_every_file(run, chain):
    out, _ = run
    text = (out / "report.md").read_text()
    p = chain.identification.parameters
    for needle in (f"E = {p.youngs_modulus_pa / 1e6:.6g} MPa", f"h = {1e3 * p.gap_m:.4g} mm",
                   f"F = {chain.identification.fitness:.9f}", "3414 DOFs", "| upper | 121 | ",
                   "## Correlation", "## Every position", "## Flutter",
                   f"{chain.flutter[1].points.flutter_speed_mps:.1f}"):
        assert needle in text, needle
    for k, s in enumerate(chain.reference.static.interfaces):
        name = ("upper", "lower")[k]
        assert f"| {name} | 121 | {int(s.closed.sum())} |" in text
    for name in json.loads((out / "manifest.json").read_text())["files"]:
        assert f"`{name}`" in text, name
    assert text.count("![") == 10  # every figure embedded


def test_every_other_position_is_checked_against_its_own_contact_reference(run, chain,
                                                                           structure):
    """summary.json, report.md, the flutter points and the console carry the rods' check
    against the contact reference solved at 40 and 80 mm (docs/structure.md, "The rods at
    every position"), with the in-process chain's figures."""
    from telewing.equivalence.states import ACCURACY_BOUNDS
    from telewing.structure.chain import contact_reference

    out, printed = run
    summary = json.loads((out / "summary.json").read_text())
    assert summary["correlate_positions"] is True and "checks" not in summary
    first = summary["positions"][0]["check"]
    assert first["identified_here"] is True
    assert first["bounds_missed"] == summary["bounds_missed"]
    assert [c.position_m for c in chain.checks] == [0.04, 0.08]
    text = (out / "report.md").read_text()
    assert "## The rods at every position, against that position's contact reference" in text
    for row, check in zip(summary["positions"][1:], chain.checks, strict=True):
        rec = row["check"]
        assert rec["identified_here"] is False and rec["n_rods"] == row["n_rods"]
        assert rec["bounds_missed"] == list(check.misses)
        assert list(check.misses) == list(ACCURACY_BOUNDS.misses(check.correlation))
        np.testing.assert_allclose(rec["paired_frequency_error_percent"],
                                   100 * check.correlation.modal.relative_error, rtol=1e-9)
        np.testing.assert_allclose(rec["static_error_percent"],
                                   100 * check.correlation.static.max_abs_error, rtol=0.0,
                                   atol=STATIC_ERROR_ATOL_PERCENT)
        # the reference of the check is the contact solved at that position: its modes
        ref = contact_reference(structure.at_position(check.position_m))
        oop = ref.classes.out_of_plane[:summary["n_correlation_modes"]]
        np.testing.assert_allclose(rec["reference_hz"], ref.modes.frequencies_hz[oop],
                                   rtol=1e-9)
        assert rec["closed_fraction"] == pytest.approx(
            [float(np.mean(s.closed)) for s in ref.static.interfaces])
        flutter = next(r for r in summary["flutter"]
                       if r["position_mm"] == row["position_mm"])
        carried = [w for w in flutter["warnings"] if "contact reference there" in w]
        assert len(carried) == (1 if check.misses else 0)
        csv_row = next(r for r in _csv(out / "flutter.csv")
                       if float(r["position_mm"]) == row["position_mm"])
        assert ("contact reference there" in csv_row["warnings"]) == bool(check.misses)
        assert f"| {row['position_mm']:g} | {rec['n_rods']} | " in text
        assert f"check at {row['position_mm']:g} mm (contact reference solved there)" in printed
    # on this example the rods miss the bounds at both (the second bending drifts away)
    assert all(row["check"]["bounds_missed"] for row in summary["positions"][1:])


def test_the_contact_reference_s_own_modes_are_flown_at_every_position(run, chain, structure):
    """positions[].reference_flutter: the rod model's flutter analysis on the contact
    reference's modes at each position, against that analysis run here on a contact reference
    solved in the test; report.md and the console give the difference."""
    from telewing.structure.chain import contact_reference, reference_flutter

    out, printed = run
    summary = json.loads((out / "summary.json").read_text())
    text = (out / "report.md").read_text()
    assert "## Flutter on the contact reference's own modes" in text
    assert [f.position_m for f in chain.reference_flutter] == [0.0, 0.04, 0.08]
    for row, rods, mine in zip(summary["positions"], chain.flutter, chain.reference_flutter,
                               strict=True):
        rec = row["reference_flutter"]
        state = structure.at_position(1e-3 * row["position_mm"])
        fresh = reference_flutter(state, contact_reference(state).modes).points
        assert fresh.has_flutter and mine.points.has_flutter
        # a separate contact solve and Lanczos run: round-off only
        np.testing.assert_allclose(rec["flutter_speed_mps"], fresh.flutter_speed_mps,
                                   rtol=1e-7)
        np.testing.assert_allclose(rec["flutter_speed_mps"], mine.points.flutter_speed_mps,
                                   rtol=1e-9)
        np.testing.assert_allclose(rec["flutter_frequency_hz"], fresh.flutter_frequency_hz,
                                   rtol=1e-7)
        assert rec["coupled_modes"] == [m + 1 for m in fresh.participating_modes()]
        v = rods.points.flutter_speed_mps
        assert rec["rod_model_flutter_speed_mps"] == pytest.approx(v, rel=1e-9)
        assert rec["difference_percent"] == pytest.approx(
            100 * (v / fresh.flutter_speed_mps - 1), rel=1e-6)
        assert f"| {row['position_mm']:g} | {v:.1f} | {rec['flutter_speed_mps']:.1f} | " in text
        assert (f"flutter at {row['position_mm']:g} mm: rods {v:.1f} m/s, contact reference's "
                f"own modes {rec['flutter_speed_mps']:.1f} m/s") in printed
    # flutter_vs_position.png draws both: the rods' points and the contact's squares
    from telewing.report.structure_plots import flutter_position_figure

    fig = flutter_position_figure(summary["flutter"],
                                  [p["reference_flutter"] for p in summary["positions"]])
    speed_axis = fig.axes[0]
    squares = [line for line in speed_axis.lines if line.get_marker() == "s"]
    assert len(squares) == 1
    np.testing.assert_allclose(squares[0].get_ydata(),
                               [p["reference_flutter"]["flutter_speed_mps"]
                                for p in summary["positions"]])
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels == ["rod model", "contact reference's own modes"]


def test_the_identification_s_warnings_go_with_every_flutter_point(chain, structure):
    """A note on the identified rods (on a bound of the box, a swarm not settled) reaches every
    flutter point that uses them, and the summary's warnings once."""
    import dataclasses

    from telewing.io.structure_files import structure_record

    note = "identification: h = 1 mm lies on the upper bound of the search box (1 mm); ..."
    record = structure_record(dataclasses.replace(chain, notes=(note,)), structure,
                              deck_sha256="0" * 64, seconds=1.0)
    assert len(record["flutter"]) == 3
    assert all(r["warnings"][0] == note for r in record["flutter"])
    assert record["warnings"].count(note) == 1
    plain = structure_record(chain, structure, deck_sha256="0" * 64, seconds=1.0)
    for r in plain["flutter"]:  # the 6 x 4 swarm's own notes (it is still rising at its end)
        assert [w for w in r["warnings"] if w.startswith("identification: ")] == \
            list(chain.notes)


def test_checks_switched_off_reuse_every_other_stage(run, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(run[0], out)
    toml = _copy(tmp_path / "off", c=("n_correlation_modes = 3",
                                      "n_correlation_modes = 3\ncorrelate_positions = false"))
    code, printed, err = _run(toml, out)
    assert code == 0, err
    assert ": done" not in printed and "check " not in printed
    summary = json.loads((out / "summary.json").read_text())
    assert summary["correlate_positions"] is False
    assert sorted(summary["stages"]["reused"]) == sorted(
        [*(f"{k} {p} mm" for k in ("state", "flutter") for p in (0, 40, 80)),
         "reference", "identification"])
    assert all(p["check"] is None and p["reference_flutter"] is None
               for p in summary["positions"])
    assert "against that position's contact reference" not in (out / "report.md").read_text()
    assert not any("contact reference there" in w for w in summary["warnings"])


def test_a_rerun_reuses_every_stage(run, chain, example):
    out, _ = run
    cache = sorted((out / "cache").glob("*.pkl"))
    stamps = [p.stat().st_mtime_ns for p in cache]
    before = json.loads((out / "summary.json").read_text())
    code, printed, err = _run(example, out)
    assert code == 0, err
    assert "reference: reused" in printed and "identification: reused" in printed
    assert "swarm iteration" not in printed and ": done" not in printed
    assert [p.stat().st_mtime_ns for p in sorted((out / "cache").glob("*.pkl"))] == stamps
    after = json.loads((out / "summary.json").read_text())
    # reference, identification, then per position a state, the rods' flutter point and the
    # contact reference's, and a check at 40 and 80 mm
    assert all(after["stages"]["reused"].values()) and len(after["stages"]["reused"]) == 13
    for key in ("reference", "identification", "correlation", "positions", "flutter"):
        assert after[key] == before[key], key


def test_an_interrupted_swarm_resumes_with_the_uninterrupted_result(tmp_path, monkeypatch,
                                                                    chain, example):
    out = tmp_path / "run"
    real = chain_module.run_identification

    def interrupted(fit, settings, callback=None, **kwargs):
        def stop_after_2(iteration, best, parameters):
            if callback is not None:
                callback(iteration, best, parameters)
            if iteration == 2:
                raise KeyboardInterrupt  # Ctrl-C after the checkpoint of iteration 2
        return real(fit, settings, stop_after_2, **kwargs)

    monkeypatch.setattr(chain_module, "run_identification", interrupted)
    code, printed, err = _run(example, out)
    assert code == 130 and "interrupted" in err and "resumes" in err
    assert "swarm iteration 2" in printed and "swarm iteration 3" not in printed
    assert not (out / "summary.json").exists()
    settings = load_structure_settings(example)
    keys = stage_keys(settings, deck_digest(settings.bdf_path))
    store = StageStore(out / "cache")
    assert store.load_checkpoint("identification", keys["identification"]).iteration == 2
    assert store.load("reference", keys["reference"]) is not None

    monkeypatch.setattr(chain_module, "run_identification", real)
    code, printed, err = _run(example, out)
    assert code == 0, err
    assert "reference: reused" in printed
    assert "resuming the swarm at iteration 2/4" in printed
    assert "swarm iteration 2:" not in printed and "swarm iteration 4:" in printed
    assert not store.checkpoint_path("identification", keys["identification"]).exists()
    resumed = store.load("identification", keys["identification"])
    want = chain.identification
    # the uninterrupted swarm's positions bit for bit (docs/equivalence.md, checkpoints); its
    # fitness values to round-off only: ``want`` is a separate computation of the same sets,
    # and MKL's threaded kernels need not sum in the same order twice (on a loaded machine
    # iteration 1 differed by 2e-11 before any interruption, the positions not at all)
    np.testing.assert_array_equal(resumed.swarm.positions, want.swarm.positions)
    np.testing.assert_allclose(resumed.swarm.history_best, want.swarm.history_best, rtol=1e-9)
    assert resumed.parameters == want.parameters
    assert resumed.fitness == pytest.approx(want.fitness, rel=1e-9)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["stages"]["resumed_swarm_at_iteration"] == 2
    for pos, fl in zip(summary["positions"], chain.flutter, strict=True):
        np.testing.assert_allclose(pos["flutter_speed_mps"], fl.points.flutter_speed_mps,
                                   rtol=1e-9)


def test_a_changed_setting_or_deck_recomputes_what_depends_on_it(run, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(run[0], out)

    def stages(printed: str) -> dict:
        lines = [line.split("] ", 1)[1] for line in printed.splitlines() if "] " in line]
        return {line.split(":")[0]: line.split(": ")[1].split(":")[0].split(" (")[0]
                for line in lines if ": reused" in line or ": done" in line}

    # a flutter setting: only the flutter points; V_max below every flutter speed
    toml = _copy(tmp_path / "a", v=("speed_max_mps = 3000.0", "speed_max_mps = 1500.0"),
                 n=("n_speeds = 46", "n_speeds = 16"))
    code, printed, err = _run(toml, out)
    assert code == 0, err
    done = stages(printed)
    assert {k for k, v in done.items() if v == "done"} == {
        f"{kind} {p} mm" for kind in ("flutter", "reference flutter") for p in (0, 40, 80)}
    rows = _csv(out / "flutter.csv")
    for r in rows:  # empty fields, not NaN, and the status that says so
        assert r["status"] == "no flutter below V_max" and float(r["max_speed_mps"]) == 1500
        assert r["flutter_speed_mps"] == r["flutter_mach"] == r["flutter_frequency_hz"] == ""
        assert r["coupled_modes"] == "" and r["density_kgm3"] != ""
    summary = json.loads((out / "summary.json").read_text())
    assert all(p["flutter_speed_mps"] is None for p in summary["positions"])
    assert "no flutter below V_max" in (out / "report.md").read_text()

    # a swarm setting and one position fewer: the identification and what follows; the
    # files of 80 mm are removed
    toml = _copy(tmp_path / "b", s=("seed = 0", "seed = 1"),
                 p=("positions_mm = [0.0, 40.0, 80.0]", "positions_mm = [0.0, 40.0]"))
    code, printed, err = _run(toml, out)
    assert code == 0, err
    done = stages(printed)
    assert done["reference"] == "reused" and done["identification"] == "done"
    assert done["state 40 mm"] == "done" and "state 80 mm" not in done
    assert "swarm iteration 1:" in printed
    assert not (out / "vg_p80.png").exists() and not (out / "vtu" / "equivalent_p80.vtu").exists()
    assert (out / "vg_p40.png").exists()
    assert "vg_p80.png" not in json.loads((out / "manifest.json").read_text())["files"]

    # the number of modes: the reference and the rod models, not the swarm
    toml = _copy(tmp_path / "c", s=("seed = 0", "seed = 1"),
                 p=("positions_mm = [0.0, 40.0, 80.0]", "positions_mm = [0.0, 40.0]"),
                 m=("n_modes = 12                 #", "n_modes = 11 #"))
    code, printed, err = _run(toml, out)
    assert code == 0, err
    done = stages(printed)
    assert done["identification"] == "reused" and "swarm iteration" not in printed
    assert {done[k] for k in ("reference", "state 0 mm", "state 40 mm", "flutter 40 mm")} == \
        {"done"}
    assert len(_csv(out / "frequencies.csv")) == 11 * 3

    # the deck's bytes: everything again
    deck = tmp_path / "c" / "plate_in_channel.bdf"
    deck.write_text(deck.read_text().replace("ENDDATA", "$ touched\nENDDATA"))
    code, printed, err = _run(toml, out)
    assert code == 0, err
    assert set(stages(printed).values()) == {"done"}


def test_a_folder_that_is_not_a_run_folder_needs_force(tmp_path, example):
    out = tmp_path / "notes"
    out.mkdir()
    (out / "mine.txt").write_text("keep me")
    code, _, err = _run(example, out)
    assert code == 2 and "--force" in err and "Traceback" not in err
    assert sorted(p.name for p in out.iterdir()) == ["mine.txt"]


def test_without_an_aero_surface_there_is_no_flutter_file(tmp_path):
    text = (EXAMPLE / "study.toml").read_text()
    aero = text[text.index("[model.aero]"):text.index("[model.identification]")]
    toml = _copy(tmp_path / "noaero", a=(aero, ""))
    out = tmp_path / "run"
    code, printed, err = _run(toml, out, "--quiet")
    assert code == 0, err
    files = set(json.loads((out / "manifest.json").read_text())["files"])
    assert "flutter.csv" not in files and not any(n.startswith(("vg_", "vf_", "flutter_"))
                                                  for n in files)
    assert {"report.md", "frequencies.csv", "mac.png", "vtu/equivalent_p80.vtu"} <= files
    summary = json.loads((out / "summary.json").read_text())
    assert summary["flutter"] == [] and summary["flutter_settings"] is None
    assert "no flutter: the model has no [model.aero]" in (out / "report.md").read_text()
    assert "position [mm]" in printed and "flutter " not in printed
