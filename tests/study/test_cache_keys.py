"""Cache keys of the study (issue 15): every stage is keyed by exactly the settings it reads, so
a changed ``[flutter]`` setting never reruns the swarm nor the morph states' modes.

One small run (module fixture: coarsened mesh, 8 x 6 swarm, 2 extensions, 2 conditions); each
changed run starts from a copy of its run folder and recomputes only the aerodynamic set-ups
(for the settings that the spline or the panels read) and the flutter points.
"""

import dataclasses
import math
import shutil

import numpy as np
import pytest

from small_wing import MESH
from telewing.config import SECTIONS, FlutterConfig, config_from_dict
from telewing.equivalence.wing import build_equivalent_model, equivalent_modes
from telewing.flutter.wing import spline_nodes, wing_modal_basis
from telewing.study import run_study
from telewing.study.flutter_stage import flutter_point
from telewing.study.runner import (
    aero_key,
    check_key,
    flutter_state,
    point_key,
    stage_keys,
    state_key,
)
from telewing.study.stages import state_basis

SMALL = {
    "mesh": MESH,
    "identification": {"n_particles": 8, "n_iterations": 6},
    "modes": {"n_modes": 10},
    "flutter": {"n_speeds": 40},
    "study": {"extensions_mm": [1000, 1500], "aoa_sweep_deg": [5], "altitude_sweep_km": []},
}
EXTENSIONS_MM = (1000, 1500)
N_POINTS = 2 * 2  # extensions x conditions (20 km at 0 and 5 deg)

#: A changed value of every [flutter] setting (none of them changes the modes).
FLUTTER_CHANGES = {
    "n_modes": 8,
    "method": "p",
    "tracking": "mac_pole",
    "n_span_panels": 30,
    "n_chord_panels": 10,
    "spline_max_points": 200,  # thins the exposed upper skin's 289 / 425 nodes
    "chordwise_spacing": "uniform",
    "faces": "upper",
    "coefficients": "van_dyke",
    "aero_damping": False,
    "structural_damping_g": 0.02,
    "speed_min_mps": 400.0,
    "speed_max_mps": 5000.0,
    "n_speeds": 30,
    "refine": False,
    "hump_peak_g": 0.02,
}
#: The flutter settings that the spline, the panels or piston theory read (the aero stage).
AERO_SETTINGS = {"n_modes", "spline_max_points", "n_span_panels", "n_chord_panels",
                 "chordwise_spacing", "faces", "coefficients", "aero_damping"}


def _changed(config, name, value):
    return dataclasses.replace(config, flutter=dataclasses.replace(config.flutter,
                                                                   **{name: value}))


def _files(run, stage):
    return sorted(p.name for p in (run / "cache").glob(f"{stage}-*.pkl"))


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    run = tmp_path_factory.mktemp("keys") / "base"
    config = config_from_dict(SMALL)
    result = run_study(config, run, workers=1)
    return {"config": config, "run": run, "result": result}


def test_every_flutter_setting_is_covered_and_changed():
    defaults = config_from_dict(SMALL).flutter
    assert set(FLUTTER_CHANGES) == {f.name for f in dataclasses.fields(FlutterConfig)}
    for name, value in FLUTTER_CHANGES.items():
        assert getattr(defaults, name) != value, name


def _all_keys(config) -> dict[str, str]:
    """Every key of one state (e = 1500 mm) and one point of it (20 km, 0 deg)."""
    keys = stage_keys(config)
    s = state_key(config, keys["identification"], 1.5)
    return {**keys, "state": s, "check": check_key(config, keys["identification"], 1.5),
            "aero": aero_key(config, s), "point": point_key(config, s, 20e3, 0.0)}


def _other_values(value, field):
    """Different values of a setting of this type (its choices, a flip, small steps)."""
    choices = field.metadata.get("choices")
    if choices:
        return [c for c in choices if c != value][:1]
    if isinstance(value, bool):
        return [not value]
    if isinstance(value, int):
        return [value + 1, value - 1]
    if isinstance(value, float):
        return [value * 1.001, value * 0.999] if value else [1e-3]
    if isinstance(value, str) and value.isdigit():  # a NACA designation
        return [value[:-1] + str((int(value[-1]) + 1) % 10)]
    return []


def _changed_table(config, table, name, values):
    """``config`` with ``[table] name`` set to the first of ``values`` that is valid."""
    for other in values:
        try:
            return dataclasses.replace(config, **{table: dataclasses.replace(
                getattr(config, table), **{name: other})})
        except ValueError:
            continue
    return None


def test_every_setting_of_a_cached_stage_moves_a_key():
    """Keys are derived from the settings objects the stages take: a setting of the cached
    tables that no stage reads would move no key, and changing it would reuse stale results.
    [study] enters the keys as extensions and flight conditions; [output] is not cached; the
    mesh overrides (a mapping) reach the mesh key through the mesh settings they resolve to."""
    config = config_from_dict(SMALL)
    base = _all_keys(config)
    checked = 0
    for table, cls in SECTIONS.items():
        if table in ("study", "output"):
            continue
        for f in dataclasses.fields(cls):
            values = _other_values(getattr(getattr(config, table), f.name), f)
            start, ref = config, base
            if table == "identification" and f.name.startswith("given_"):
                start = dataclasses.replace(config, identification=dataclasses.replace(
                    config.identification, method="given"))
                ref = _all_keys(start)
            changed = _changed_table(start, table, f.name, values)
            if changed is None:
                continue
            if table == "mesh" and changed.wing_settings() == config.wing_settings():
                continue  # the preset under SMALL's overrides resolves to the same mesh
            moved = {k for k, v in _all_keys(changed).items() if v != ref[k]}
            assert moved, f"[{table}] {f.name} is read by no stage"
            checked += 1
    assert checked > 50


@pytest.mark.parametrize("name", sorted(FLUTTER_CHANGES))
def test_a_flutter_setting_changes_only_the_aero_and_point_keys(name):
    config = config_from_dict(SMALL)
    changed = _changed(config, name, FLUTTER_CHANGES[name])
    keys = stage_keys(config)
    assert stage_keys(changed) == keys
    s = state_key(config, keys["identification"], 1.5)
    assert state_key(changed, keys["identification"], 1.5) == s
    assert (aero_key(changed, s) != aero_key(config, s)) == (name in AERO_SETTINGS)
    assert point_key(changed, s, 20e3, 0.0) != point_key(config, s, 20e3, 0.0)


def test_identification_key_reads_only_the_settings_of_its_method():
    config = config_from_dict(SMALL)
    ident = config.identification

    def key(**changes):
        return stage_keys(dataclasses.replace(
            config, identification=dataclasses.replace(ident, **changes)))

    k0 = key()
    assert key(given_gap_m=3e-4) == k0  # the swarm does not read the given rods
    assert key(seed=1)["identification"] != k0["identification"]
    given = key(method="given")
    assert key(method="given", seed=1) == given  # the given rods do not read the swarm's
    assert key(method="given", given_gap_m=3e-4)["identification"] \
        != given["identification"]
    modes = stage_keys(dataclasses.replace(
        config, modes=dataclasses.replace(config.modes, n_correlation_modes=3)))
    assert modes["reference"] == k0["reference"]
    assert modes["identification"] != k0["identification"]


@pytest.mark.parametrize("name", sorted(FLUTTER_CHANGES))
def test_a_changed_flutter_setting_reuses_the_swarm_and_the_modes(base, tmp_path, name):
    run = tmp_path / "run"
    shutil.copytree(base["run"], run)
    changed = _changed(base["config"], name, FLUTTER_CHANGES[name])
    result = run_study(changed, run, workers=1)
    for stage in ("mesh", "reference", "identification"):
        assert result.reused[stage] is True, stage
    for e in EXTENSIONS_MM:
        assert result.reused[f"state {e}"] is True
        assert result.reused[f"aero {e}"] is (name not in AERO_SETTINGS)
    assert not any(result.reused[f"point {k}"] for k in result.point_keys)
    assert len(result.points) == N_POINTS
    for stage in ("mesh", "reference", "identification", "state"):
        assert _files(run, stage) == _files(base["run"], stage), stage
    for new, old in zip(result.states, base["result"].states, strict=True):
        assert np.array_equal(new.frequencies_hz, old.frequencies_hz)
        assert np.array_equal(new.mode_shapes_m, old.mode_shapes_m)
        # the basis follows the changed settings, not the one stored with the state
        model = result.wing.at_extension(new.extension_m)
        assert np.array_equal(new.basis.damping_g,
                              np.full(new.frequencies_hz.size,
                                      changed.flutter.structural_damping_g))
        assert np.array_equal(new.basis.points_m, model.mesh.nodes_m[
            spline_nodes(model, changed.flutter.spline_max_points)])


def test_recomputed_points_use_the_basis_of_the_changed_settings(base, tmp_path):
    """Structural damping and a thinned spline cloud together: every point of the changed run
    is the flutter point of the stored modes' basis rebuilt for the new settings."""
    run = tmp_path / "run"
    shutil.copytree(base["run"], run)
    changed = _changed(_changed(base["config"], "structural_damping_g", 0.02),
                       "spline_max_points", 200)
    result = run_study(changed, run, workers=1)
    assert result.reused["identification"] and result.reused["state 1500"]
    conditions = changed.study.conditions()
    for k, p in enumerate(result.points):
        state = base["result"].states[k // len(conditions)]  # basis of g = 0, all points
        model = result.wing.at_extension(state.extension_m)
        basis = state_basis(model, state.mode_shapes_m, state.frequencies_hz, changed.flutter)
        h, a = conditions[k % len(conditions)]
        expected = flutter_point(basis, state.planform, h, a, changed.flutter)  # the table
        assert _speed(p) == pytest.approx(_speed(expected), rel=1e-12)
        assert np.allclose(p.result.eigenvalues, expected.result.eigenvalues, rtol=1e-12)
    assert [_speed(p) for p in result.points] != [_speed(p) for p in base["result"].points]


def _speed(point) -> float:
    """Flutter speed [m/s] of a point (inf: no flutter in the sweep)."""
    v = point.points.flutter_speed_mps
    return math.inf if v is None else float(v)


def test_state_basis_from_stored_modes_equals_the_basis_of_the_dof_modes(base):
    config = _changed(base["config"], "structural_damping_g", 0.02)
    wing, params = base["result"].wing, base["result"].identification.parameters
    model = wing.at_extension(1.5)
    eq = build_equivalent_model(model, params, config.supports.support_settings(),
                                area_m2=config.identification.rod_area_m2)
    modes = equivalent_modes(eq, config.modes.n_modes)
    for cap in (200, config.flutter.spline_max_points):
        flutter = dataclasses.replace(config.flutter, spline_max_points=cap)
        new = state_basis(model, eq.dofmap.translations(modes.phi), modes.frequencies_hz,
                          flutter)
        old = wing_modal_basis(model, eq.dofmap, modes, None, 0.02, cap)
        for field in ("points_m", "w_modes_m", "frequencies_hz", "damping_g"):
            assert np.array_equal(getattr(new, field), getattr(old, field)), field


def test_a_cached_state_with_too_few_modes_for_the_flutter_stage_is_an_error(base):
    state = base["result"].states[1]
    few = dataclasses.replace(state, frequencies_hz=state.frequencies_hz[:6],
                              mode_shapes_m=state.mode_shapes_m[:6])
    with pytest.raises(RuntimeError, match="only 6 modes converged, the flutter stage needs 10"):
        flutter_state(few, base["result"].wing, base["config"])
    assert flutter_state(state, base["result"].wing, base["config"]).basis.n_modes == 10
