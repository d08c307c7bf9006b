"""The whole study end to end on a small setting (issue 7): summary structure, physics that must
hold, resume after the process is killed in the middle of the sweep, parallel processes and a
local Dask cluster giving the same points.

One run (module fixture): ``telewing run`` in a subprocess on a coarsened mesh with a tiny
swarm, killed once a few sweep points are stored, then resumed in this process.
"""

import json
import math
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from telewing.config import load_config
from telewing.fem.dofs import build_dof_map
from telewing.io.study_files import FLUTTER_COLUMNS, NO_FLUTTER, read_flutter_csv
from telewing.modal.classes import MODE_CLASSES
from telewing.study import run_study, write_outputs

SMALL = """
[mesh]
shell_element_size_mm = 80
span_element_size_mm = 80
actuator_element_size_mm = 30
middle_element_size_mm = 25
middle_span_element_size_mm = 90

[identification]
n_particles = 8
n_iterations = 6

[modes]
n_modes = 10

[flutter]
n_speeds = 40

[study]
extensions_mm = [1000, 1500, 2000]
aoa_sweep_deg = [0, 5]
altitude_sweep_km = [18, 20, 22]

[output]
vtu = true
"""
N_POINTS = 3 * 4  # extensions x distinct conditions (20 km / 0 deg shared)


def _point_files(run: Path) -> dict[str, int]:
    return {p.name: p.stat().st_mtime_ns for p in (run / "cache").glob("point-*.pkl")}


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    folder = tmp_path_factory.mktemp("study")
    cfg = folder / "small.toml"
    cfg.write_text(SMALL)
    run = folder / "run"
    env = dict(os.environ, OMP_NUM_THREADS="1")
    # The child kills itself hard (SIGKILL, no clean-up) from the progress callback as soon as
    # two sweep points are stored: a deterministic kill in the middle of the sweep, whatever
    # the machine's speed.
    child = (
        "import os, signal, sys\n"
        "from pathlib import Path\n"
        "from telewing.config import load_config\n"
        "from telewing.study import run_study\n"
        "run = Path(sys.argv[2])\n"
        "def progress(message):\n"
        "    if len(list((run / 'cache').glob('point-*.pkl'))) >= 2:\n"
        "        os.kill(os.getpid(), signal.SIGKILL)\n"
        "run_study(load_config(sys.argv[1]), run, workers=1, progress=progress)\n"
    )
    proc = subprocess.run([sys.executable, "-c", child, str(cfg), str(run)],
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env,
                          timeout=600)
    assert proc.returncode == -signal.SIGKILL, proc.stderr.decode()[-2000:]
    before = _point_files(run)
    messages = []
    config = load_config(cfg)
    result = run_study(config, run, workers=1, progress=messages.append)
    written = write_outputs(result)
    return {"config": config, "run": run, "before": before, "result": result,
            "written": written, "messages": messages, "cfg": cfg}


def test_killed_run_resumes_without_recomputing_finished_points(study):
    before, result = study["before"], study["result"]
    assert 2 <= len(before) < N_POINTS, "the run must be killed in the middle of the sweep"
    after = _point_files(study["run"])
    assert len(after) == N_POINTS
    for name, mtime in before.items():
        assert after[name] == mtime, f"{name} was recomputed"
    keys = {f"point-{k}.pkl": k for k in result.point_keys}
    for name in before:
        assert result.reused[f"point {keys[name]}"] is True
    assert sum(not result.reused[f"point {k}"] for k in result.point_keys) \
        == N_POINTS - len(before)
    for stage in ("mesh", "reference", "identification"):
        assert result.reused[stage] is True
    # the mode classes come back from the cache with the stage results
    assert len(result.reference.classes.classes) == result.reference.modes.n_modes
    for s in result.states:
        assert len(s.classes.classes) == len(s.frequencies_hz)
    assert result.states[0].classes.classes == \
        result.identification.reference_state.classes.classes


def test_summary_structure_and_files(study, optional_available):
    run = study["run"]
    # pyNastran is optional (docs/nastran.md): without it the decks are skipped, and said so
    decks = optional_available("pynastran")
    summary = json.loads((run / "summary.json").read_text())
    for key in ("software", "settings", "mesh", "reference", "identification", "correlation",
                "states", "flutter", "warnings", "timings_s"):
        assert key in summary
    assert summary["software"]["version"]
    assert summary["settings"]["study"]["extensions_mm"] == [1000.0, 1500.0, 2000.0]
    ident = summary["identification"]
    for key in ("youngs_modulus_mpa", "gap_mm", "length_coefficient", "fitness",
                "history_best_fitness"):
        assert key in ident
    assert len(ident["history_best_fitness"]) == 6
    corr = summary["correlation"]
    assert len(corr["reference_hz"]) == 4 and len(corr["mac"]) == 4
    # every mode of the reference (about the loaded state, the default) and of each state with
    # its class; the correlation compares the first 4 out-of-plane wing modes of each model
    ref = summary["reference"]
    assert ref["modal_base_state"] == "loaded"
    assert "static solution" in ref["modal_base_state_definition"]
    ref_classes = [m["class"] for m in ref["mode_classes"]]
    assert len(ref_classes) == 10 and set(ref_classes) <= set(MODE_CLASSES)
    assert [m["frequency_hz"] for m in ref["mode_classes"]] == ref["frequencies_hz"]
    assert ref_classes[0] == "bending"
    state0 = summary["states"][0]
    eq_classes = [m["class"] for m in state0["mode_classes"]]
    assert len(eq_classes) == len(state0["frequencies_hz"]) == 10
    oop_ref = [i + 1 for i, c in enumerate(ref_classes) if c in ("bending", "torsion")][:4]
    oop_eq = [i + 1 for i, c in enumerate(eq_classes) if c in ("bending", "torsion")][:4]
    assert corr["mode_selection"] == "out-of-plane"
    assert corr["reference_modes"] == oop_ref and corr["equivalent_modes"] == oop_eq
    assert corr["reference_classes"] == [ref_classes[i - 1] for i in oop_ref]
    assert sorted(corr["paired_reference_modes"]) == oop_ref
    assert sorted(corr["paired_equivalent_modes"]) == oop_eq
    for k, (i, j) in enumerate(zip(corr["paired_reference_modes"],
                                   corr["paired_equivalent_modes"], strict=True)):
        assert corr["paired_reference_classes"][k] == ref_classes[i - 1]
        assert corr["paired_equivalent_classes"][k] == eq_classes[j - 1]
        assert corr["paired_reference_hz"][k] == ref["frequencies_hz"][i - 1]
        assert corr["paired_equivalent_hz"][k] == state0["frequencies_hz"][j - 1]
    rows = summary["flutter"]
    assert len(rows) == N_POINTS
    for r in rows:
        for c in FLUTTER_COLUMNS:
            assert c in r
        assert (r["flutter_speed_mps"] is not None) == (r["status"] == "flutter")
        if r["status"] == NO_FLUTTER:
            assert r["max_speed_mps"] == pytest.approx(6000.0)
        else:
            assert r["flutter_mach"] > 0 and r["flutter_frequency_hz"] > 0
            assert r["coupled_modes"]
        assert isinstance(r["valid"], bool)
    # flutter.csv: the summary's warnings list as one field joined by "; "
    assert read_flutter_csv(run / "flutter.csv") == [
        {**{c: r[c] for c in FLUTTER_COLUMNS}, "warnings": "; ".join(r["warnings"])}
        for r in rows]
    for name in ("report.md", "static_maps.png", "pso_convergence.png", "mac.png",
                 "vg_e1000.png", "vf_e2000.png", "flutter_vs_extension_aoa.png",
                 "flutter_vs_extension_altitude.png", "vtu/reference_e1000.vtu",
                 "vtu/equivalent_e1500.vtu",
                 *(("nastran/equivalent_e1000.bdf", "nastran/equivalent_e2000.bdf")
                   if decks else ())):
        assert (run / name).is_file(), name
    if decks:
        deck = (run / "nastran/equivalent_e2000.bdf").read_text()
        assert "SOL 145" in deck and "FLUTTER" in deck and "CROD" in deck
    else:
        assert not (run / "nastran").exists()
        assert any(w.startswith("Nastran bulk-data decks") for w in summary["warnings"])
    report = (run / "report.md").read_text()
    assert "linearised about the **loaded** state" in report and "| 2000 | 22 | 0 |" in report
    assert "## Modes and their classes" in report
    assert f"| 1 | {ref['frequencies_hz'][0]:.3f} {ref_classes[0]} |" in report
    assert f"reference modes {', '.join(map(str, oop_ref))}" in report
    i, j = corr["paired_reference_modes"][0], corr["paired_equivalent_modes"][0]
    assert (f"| {i} / {j} | {corr['paired_reference_classes'][0]} / "
            f"{corr['paired_equivalent_classes'][0]} | "
            f"{corr['paired_reference_hz'][0]:.3f} | {corr['paired_equivalent_hz'][0]:.3f} |"
            ) in report
    assert not list(run.rglob("*.tmp"))


def test_physics_of_the_study(study):
    result = study["result"]
    # this coarsened mesh and tiny swarm (8 x 6): the shape is right (cosine), the size not
    # (its few rods end on E's upper bound: relative_error, the default criterion, 0.913)
    ident = result.identification
    assert ident.correlation.criteria["cosine"] >= 0.99
    assert ident.fitness == pytest.approx(ident.correlation.criteria["relative_error"], abs=1e-9)
    assert ident.fitness > 0.85
    by_point = {(round(p.extension_m, 6), round(p.altitude_m), round(math.degrees(p.aoa_rad), 6)):
                p for p in result.points}
    assert len(by_point) == N_POINTS
    for e in (1.0, 1.5, 2.0):
        speeds = [by_point[(e, h, 0.0)].points.flutter_speed_mps for h in (18000, 20000, 22000)]
        assert all(v is not None for v in speeds), speeds
        assert speeds[0] < speeds[1] < speeds[2], f"e = {e}: flutter speed must fall with " \
                                                  f"lower altitude: {speeds}"
    # a longer exposed wing is more flexible: lower first frequency
    f1 = [s.frequencies_hz[0] for s in result.states]
    assert f1[0] > f1[1] > f1[2]


def _copy_cache(src: Path, dst: Path, stages: tuple[str, ...]) -> None:
    (dst / "cache").mkdir(parents=True)
    for stage in stages:
        for p in (src / "cache").glob(f"{stage}-*.pkl"):
            shutil.copy2(p, dst / "cache" / p.name)


def _speeds(result):
    return [p.points.flutter_speed_mps for p in result.points]


def test_worker_processes_give_the_same_points(study, tmp_path):
    run = tmp_path / "pool"
    _copy_cache(study["run"], run, ("mesh", "reference", "identification", "state"))
    result = run_study(study["config"], run, workers=2)
    assert not any(result.reused[f"point {k}"] for k in result.point_keys)
    assert _speeds(result) == pytest.approx(_speeds(study["result"]), rel=1e-9)


@pytest.mark.optional("dask")  # the dask extra (install.sh installs it; tests/conftest.py)
def test_local_dask_cluster_gives_the_same_states_and_points(study, tmp_path):
    import distributed

    run = tmp_path / "dask"
    _copy_cache(study["run"], run, ("mesh", "reference", "identification"))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        result = run_study(study["config"], run, scheduler=cluster.scheduler_address)
    assert result.reused["state 1500"] is False
    # the modes are recomputed (iterative eigensolver: agreement to its tolerance, ~1e-9)
    for a, b in zip(result.states, study["result"].states, strict=True):
        assert a.frequencies_hz == pytest.approx(b.frequencies_hz, rel=1e-7)
    # measured: modes equal to ~1e-9 move the refined flutter speeds by up to 6e-5 (crossings
    # where g leaves zero slowly); the identical-state comparison is the worker-process test
    assert _speeds(result) == pytest.approx(_speeds(study["result"]), rel=1e-3)


def test_added_condition_computes_only_the_new_points(study, tmp_path):
    run = tmp_path / "changed"
    _copy_cache(study["run"], run, ("mesh", "reference", "identification", "state", "point"))
    from dataclasses import replace

    config = study["config"]
    aoas = (*config.study.aoa_sweep_rad, math.radians(7.0))
    changed = replace(config, study=replace(config.study, aoa_sweep_rad=aoas))
    result = run_study(changed, run, workers=1)
    assert all(result.reused[f"state {e:g}"] for e in (1000, 1500, 2000))
    new = [p for p, k in zip(result.points, result.point_keys, strict=True)
           if not result.reused[f"point {k}"]]
    assert len(result.points) == N_POINTS + 3
    assert sorted(round(math.degrees(p.aoa_rad), 6) for p in new) == [7.0, 7.0, 7.0]


def test_a_bound_warning_of_the_identification_reaches_every_flutter_point(study):
    """When the swarm ends on a bound of the search box, or had not settled, every flutter point
    computed with those rods carries the warning in summary.json, and the summary lists it
    once."""
    import dataclasses

    from telewing.equivalence.identify import bound_notes, stall_notes
    from telewing.equivalence.rods import RodParameters
    from telewing.io.study_files import summary_record
    from telewing.study.settings import swarm_settings

    result = study["result"]
    notes = bound_notes(RodParameters(1.0e7, 1.0e-3, 4.0),
                        swarm_settings(study["config"]).bounds)
    assert len(notes) == 2
    stall = stall_notes([0.9, 0.99, 0.999])  # a swarm still rising at its end
    assert len(stall) == 1
    other = "the reference has 3 and the equivalent model 4 out-of-plane wing modes"
    ident = dataclasses.replace(result.identification, notes=notes + stall + (other,))
    summary = summary_record(dataclasses.replace(result, identification=ident))
    rows = summary["flutter"]
    # the notes on the rods reach every point; a note on the correlation only the summary
    assert rows and all(r["warnings"][:3] == list(notes + stall) for r in rows)
    assert not any(other in r["warnings"] for r in rows)
    assert [w for w in summary["warnings"] if "bound of the search box" in w] == list(notes)
    assert stall[0] in summary["warnings"] and other in summary["warnings"]
    # this small run's own swarm (8 x 6): its notes are checked against its parameters
    own = bound_notes(result.identification.parameters,
                      swarm_settings(study["config"]).bounds)
    assert set(own) <= set(result.identification.notes)
    plain = summary_record(result)
    assert all(r["warnings"][:len(own)] == list(own) for r in plain["flutter"])


def test_rods_of_every_state_are_reported_and_a_sparse_interface_is_flagged(study):
    """summary.json and report.md give the rods of every morph state per interface; a state on
    which most wing-side overlap nodes have no rod is warned about (this coarsened mesh:
    elements of 80 mm against alpha h of a few millimetres)."""
    from telewing.io.study_files import summary_record
    from telewing.report.study_report import report_markdown

    result = study["result"]
    summary = summary_record(result)
    for s, state in zip(summary["states"], result.states, strict=True):
        assert set(s["rods"]) == {"upper", "lower"}
        stats = state.rod_statistics
        assert sum(r["n_rods"] for r in s["rods"].values()) == s["n_rods"] == state.n_rods
        for name, rec in s["rods"].items():
            st = stats[name]
            assert rec["n_rods"] == st.n_rods
            n_overlap = round(st.n_rods / st.rods_per_wing_node_mean) if st.n_rods else 0
            sparse = st.n_wing_nodes_without_rod > 0.5 * (n_overlap or 1)
            assert any(f"interface {name}:" in w for w in s["warnings"]) == sparse
        for r in summary["flutter"]:
            if r["extension_mm"] == s["extension_mm"]:
                assert all(w in r["warnings"] for w in s["warnings"])
    assert any(s["warnings"] for s in summary["states"])  # this mesh is sparse somewhere
    report = report_markdown(summary, [])
    assert "## Rods per morph state" in report
    first = summary["states"][0]
    r = first["rods"]["upper"]
    assert f"| {first['extension_mm']:g} | upper | {r['n_rods']} | " in report


def test_every_state_is_checked_against_its_own_contact_reference(study):
    """At every extension but the identified one the study solves the contact reference again
    and correlates that state's rod model with it; summary.json, report.md and the warnings
    say which accuracy bounds each state misses (docs/equivalence.md, "Every morph state")."""
    from telewing.equivalence.states import ACCURACY_BOUNDS
    from telewing.io.study_files import summary_record
    from telewing.report.study_report import report_markdown

    result = study["result"]
    checks = result.state_checks
    assert len(checks) == len(result.states)
    summary = summary_record(result)
    for s, c, rec in zip(result.states, checks, summary["states"], strict=True):
        if abs(s.extension_m - result.reference.extension_m) < 1e-12:
            assert c is None and rec["check"]["identified_here"]
            assert rec["check"]["bounds_missed"] == list(
                ACCURACY_BOUNDS.misses(result.identification.correlation))
            continue
        assert c.extension_m == s.extension_m and c.n_rods == s.n_rods
        # the state's rod model is the same in both: the same frequencies
        np.testing.assert_allclose(
            c.correlation.equivalent_hz,
            s.frequencies_hz[c.correlation.equivalent_mode_index], rtol=1e-6)
        assert rec["check"]["bounds_missed"] == list(c.misses)
        assert rec["check"]["static_error_percent"] == pytest.approx(
            100 * c.correlation.static.max_abs_error)
        for miss in c.misses:
            assert any(miss in w for w in rec["warnings"])
            assert any(miss in w for w in summary["warnings"])
    report = report_markdown(summary, [])
    # the verdict comes first in the identification section, F to 9 digits
    section = report.split("## Identification and correlation")[1]
    first = section.split("\n- ")[1]
    assert first.startswith("**Verdict against the accuracy bounds**")
    missed = summary["correlation"]["bounds_missed"]
    assert missed == list(ACCURACY_BOUNDS.misses(result.identification.correlation))
    assert ("all hold" in first) == (not missed) and all(m in first for m in missed)
    assert f"fitness F = {summary['identification']['fitness']:.9f}" in report
    assert "## The rod model at every state, against that state's contact reference" in report
    assert f"| {summary['states'][0]['extension_mm']:g} (identified) |" in report
    assert summary["identification"]["method"] == "swarm"
    assert "- Identified rods: E = " in report and "Rods given" not in report


def test_stages_in_child_processes_give_the_same_results(study, tmp_path):
    """``isolate="always"``: the reference, the identification and the state checks run in
    child processes (the paper preset does so by default, docs/study.md "Memory at the paper
    size"); they are recomputed there, report their progress, and agree with the in-process
    run (separate computations: MKL's threaded sums differ at 1e-11)."""
    run = tmp_path / "isolated"
    _copy_cache(study["run"], run, ("mesh", "state", "aero", "point"))
    messages = []
    result = run_study(study["config"], run, workers=1, progress=messages.append,
                       isolate="always")
    base = study["result"]
    for stage in ("reference", "identification", "check 1500", "check 2000"):
        assert result.reused[stage] is False, stage
    assert any("run in child processes" in m for m in messages)
    assert sum("identification: iteration" in m for m in messages) >= 2  # from the child
    np.testing.assert_allclose(result.reference.u_m, base.reference.u_m, rtol=1e-9,
                               atol=1e-9 * np.abs(base.reference.u_m).max())
    a, b = result.identification, base.identification
    assert a.fitness == pytest.approx(b.fitness, rel=1e-9)
    for name in ("youngs_modulus_pa", "gap_m", "length_coefficient"):
        assert getattr(a.parameters, name) == pytest.approx(getattr(b.parameters, name),
                                                            rel=1e-9)
    for c, d in zip(result.state_checks, base.state_checks, strict=True):
        if d is None:
            assert c is None
            continue
        assert c.misses == d.misses
        assert c.correlation.static.max_abs_error == pytest.approx(
            d.correlation.static.max_abs_error, rel=1e-6)
        np.testing.assert_allclose(c.correlation.equivalent_hz, d.correlation.equivalent_hz,
                                   rtol=1e-7)
    assert all(result.reused[f"point {k}"] for k in result.point_keys)


def test_the_contact_reference_is_flown_at_every_state(study):
    """The study flies the contact reference's own modes at the reference flight condition at
    every extension (docs/study.md, "The contact reference's flutter point at every state"):
    at the identified extension the same point as the DOF-mode basis of the reference stage's
    modes with the spline set up inside the flutter point (an independent path); at the
    checked ones the modes are the check's own; summary.json, report.md and the figure carry
    the rods' difference."""
    from telewing.flutter.wing import exposed_planform, wing_modal_basis
    from telewing.io.study_files import summary_record
    from telewing.report.study_report import report_markdown
    from telewing.study.flutter_stage import flutter_point

    result, config = study["result"], study["config"]
    refs = result.reference_points
    assert len(refs) == len(result.states)
    f, st = config.flutter, config.study
    e0 = result.reference.extension_m
    model = result.wing.at_extension(e0)
    basis = wing_modal_basis(model, build_dof_map(model.mesh), result.reference.modes,
                             f.n_modes, f.structural_damping_g, f.spline_max_points)
    direct = flutter_point(basis, exposed_planform(config.geometry, e0),
                           st.reference_altitude_m, st.reference_aoa_rad, f, e0)
    assert direct.points.has_flutter
    assert refs[0].extension_m == pytest.approx(e0)
    assert refs[0].points.flutter_speed_mps == pytest.approx(
        direct.points.flutter_speed_mps, rel=1e-9)
    for c, r in zip(result.state_checks[1:], refs[1:], strict=True):
        assert r.extension_m == c.extension_m
        np.testing.assert_array_equal(
            c.reference_modes.frequencies_hz[c.correlation.reference_mode_index],
            c.correlation.reference_hz)
        assert c.reference_modes.translations_m.shape == (
            c.reference_modes.n_modes, result.wing.mesh.n_nodes, 3)
    summary = summary_record(result)
    rows = {(r["extension_mm"], r["altitude_km"], r["aoa_deg"]): r for r in summary["flutter"]}
    for s, r in zip(summary["states"], refs, strict=True):
        rec = s["reference_flutter"]
        assert rec["flutter_speed_mps"] == pytest.approx(r.points.flutter_speed_mps, rel=1e-9)
        rod = rows[(s["extension_mm"], 1e-3 * st.reference_altitude_m,
                    math.degrees(st.reference_aoa_rad))]
        assert rec["rod_model_flutter_speed_mps"] == rod["flutter_speed_mps"]
        assert rec["difference_percent"] == pytest.approx(
            100 * (rod["flutter_speed_mps"] / rec["flutter_speed_mps"] - 1), rel=1e-8)
    report = report_markdown(summary, [])
    assert "## Flutter on the contact reference's own modes" in report
    assert f"{summary['states'][1]['reference_flutter']['difference_percent']:+.2f} %" in report
    assert (study["run"] / "flutter_rods_vs_reference.png").stat().st_size > 10_000
