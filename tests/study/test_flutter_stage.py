"""One flutter point of the default study where a crossing's branch cannot be continued across
its bracket: the refinement must still refine it (not fall back to the speed grid)."""

import numpy as np
import pytest

from telewing.config import Config
from telewing.equivalence.rods import RodParameters
from telewing.flutter.pk import solve_pk
from telewing.study.flutter_stage import condition_system, flutter_point, state_aerodynamics
from telewing.study.settings import (
    IdentificationStageSettings,
    ReferenceSettings,
    StateSettings,
)
from telewing.study.stages import mesh_stage, state_stage, with_flutter_basis

#: The default study's identified rods (coarse preset, 50 x 50 swarm, seed 0; summary.json).
IDENTIFIED = RodParameters(153922.5625e6, 1.0e-3, 6.400707193)


@pytest.fixture(scope="module")
def state_1750():
    config = Config()
    wing = mesh_stage(config.wing_settings())
    state = state_stage(wing, 1.75, IDENTIFIED, StateSettings.of(config))
    return config, with_flutter_basis(state, wing, config.flutter)


def test_crossing_next_to_a_real_root_is_refined(state_1750):
    """At e = 1750 mm, 18 km, 0 deg the one-step continuation from the bracket's lower speed
    to its upper one lands on a real root (g undefined): Brent's method used to stop there and
    the point was interpolated on the grid (993.3 m/s)."""
    config, state = state_1750
    s = config.flutter
    aero = state_aerodynamics(state.basis, state.planform, s)
    res = flutter_point(state.basis, state.planform, 18e3, 0.0, s, extension_m=1.75, aero=aero)
    assert not any("refinement" in m for m in res.warnings), res.warnings
    v = float(res.points.speed_mps[0])
    grid = np.linspace(s.speed_min_mps, s.speed_max_mps, s.n_speeds)
    k = int(np.searchsorted(grid, v))
    assert grid[k - 1] < v < grid[k]  # inside its bracket
    system = condition_system(state.basis, aero, state.planform.chord_m, 18e3, 0.0)
    # just below / above the refined speed: one root more is unstable above
    g = [2 * r.real / r.imag for r in
         (solve_pk(system, np.array([v * (1 - 1e-6), v * (1 + 1e-6)]))
          .eigenvalues[:, res.points.mode[0]])]
    assert g[0] <= 1e-6 and g[1] >= -1e-6


def test_given_rod_parameters_skip_the_swarm_and_are_correlated():
    """[identification] method = "given": the stage takes the given (E, h, alpha), runs no
    swarm, and reports the correlation (F = the cosine of docs/method.md §5 at those values)."""
    from dataclasses import replace

    from telewing.config import config_from_dict
    from telewing.equivalence.fitness import focus_dofs
    from telewing.equivalence.wing import build_equivalent_model, equivalent_static
    from telewing.study.stages import identification_stage, reference_stage

    config = config_from_dict({"identification": {
        "method": "given", "given_youngs_modulus_mpa": 153922.5625, "given_gap_mm": 1.0,
        "given_length_coefficient": 6.400707193}})
    assert config.identification.given_youngs_modulus_pa == pytest.approx(153922.5625e6)
    config = replace(config, modes=replace(config.modes, n_modes=10))
    wing = mesh_stage(config.wing_settings())
    ref = reference_stage(wing, ReferenceSettings.of(config))
    res = identification_stage(wing, ref, IdentificationStageSettings.of(config))
    assert res.parameters == IDENTIFIED and res.n_evaluations == 0
    eq = build_equivalent_model(wing.at_extension(ref.extension_m), IDENTIFIED)
    out = focus_dofs(eq.dofmap, wing.at_extension(1.0).mesh.node_sets["focus"])
    a, b = ref.u_m[out], equivalent_static(eq)[out]
    assert res.correlation.criteria["cosine"] == pytest.approx(
        a @ b / np.linalg.norm(a) / np.linalg.norm(b), abs=1e-12)
    # ``fitness`` is the default criterion's (relative_error)
    assert res.fitness == pytest.approx(1 - np.linalg.norm(b - a) / np.linalg.norm(a), abs=1e-12)
    # the cosine at these parameters, recomputed for the current defaults (the calibrated
    # wing, relative_guide chordwise limiter): 0.9999993818 (0.9999998074, the swarm's value
    # at these parameters, with the section before the calibration and the relative tie);
    # relative_error 0.97358 (the rods are 2.6 % too stiff for the static case)
    assert res.correlation.criteria["cosine"] == pytest.approx(0.9999993818, abs=2e-9)
    assert res.fitness == pytest.approx(0.97358, abs=2e-5)
    assert res.history_best.tolist() == [res.fitness]


def test_a_thinned_spline_cloud_gives_the_same_flutter_point(state_1750):
    """The spline points are capped (`[flutter] spline_max_points`) because the plate spline is
    a dense solve of their order (the paper mesh has up to 41,485). Thinning the coarse cloud
    of this state (1,600 points, 40 mm apart spanwise) to half leaves the flutter point where
    it was (measured: +0.05 %); thinned to a third or less (about 60 mm apart) the in-plane
    mode 2 picks up spline noise and becomes a spurious flutter mode, so the cap must keep
    the cloud at least as fine as the coarse mesh (the default 8,000 points give about 16 mm on
    the paper mesh)."""
    from dataclasses import replace

    from telewing.aero.spline import spread_subset

    config, state = state_1750
    s = config.flutter
    full = flutter_point(state.basis, state.planform, 18e3, 0.0, s, extension_m=1.75)
    b = state.basis
    keep = spread_subset(b.points_m, b.points_m.shape[0] // 2)
    assert b.points_m.shape[0] // 3 < keep.size <= b.points_m.shape[0] // 2
    thin = replace(b, points_m=b.points_m[keep], w_modes_m=b.w_modes_m[keep])
    few = flutter_point(thin, state.planform, 18e3, 0.0, s, extension_m=1.75)
    v_full, v_few = float(full.points.speed_mps[0]), float(few.points.speed_mps[0])
    assert v_few == pytest.approx(v_full, rel=2e-3), (v_full, v_few)
    assert float(few.points.frequency_hz[0]) == pytest.approx(
        float(full.points.frequency_hz[0]), rel=2e-3)
    assert few.coupled_modes == full.coupled_modes


def test_every_crossing_has_its_kind_and_the_similarity_is_checked_at_the_flutter_mach(
        state_1750):
    """Issue 15: each crossing of g = 0 from below is a hump (the branch is stable again on the
    speed grid) or unstable (up to V_max), with its peak g; the flutter point is the lowest that
    stays unstable or peaks above hump_peak_g; the similarity parameter M |delta_0| is
    evaluated at the flutter Mach (10 deg: M |aoa| = 0.1745 M)."""
    from telewing.study.flutter_stage import flutter_similarity

    config, state = state_1750
    s = config.flutter
    aero = state_aerodynamics(state.basis, state.planform, s)
    aoa = np.radians(10.0)
    res = flutter_point(state.basis, state.planform, 20e3, aoa, s, extension_m=1.75, aero=aero)
    pts, vg = res.points, res.result
    g = np.where(np.abs(vg.damping_g) <= 1e-9, 0.0, vg.damping_g)
    for c in range(pts.speed_mps.size):
        j, k = int(pts.mode[c]), int(pts.bracket[c])
        after = g[k + 1:, j]
        stable = np.flatnonzero(np.nan_to_num(after, nan=1.0) <= 0.0)
        assert pts.kind[c] == ("hump" if stable.size else "unstable")
        end = stable[0] if stable.size else after.size
        assert pts.peak_g[c] == pytest.approx(np.nanmax(after[:end]))
    assert pts.has_flutter
    c = pts.flutter_index
    assert pts.kind[c] == "unstable" or pts.peak_g[c] > s.hump_peak_g
    assert all(pts.kind[i] == "hump" and pts.peak_g[i] <= s.hump_peak_g for i in range(c))
    sim = res.similarity
    assert sim is not None and sim.mach == pytest.approx(pts.flutter_mach)
    assert sim.aoa_similarity == pytest.approx(pts.flutter_mach * aoa)
    assert sim.max_similarity >= sim.aoa_similarity  # |g'| + |aoa| on one of the faces
    assert 0.0 < sim.area_fraction <= 1.0 and sim.n_panels_over > 0
    assert any(w.startswith(f"piston theory at the flutter Mach {pts.flutter_mach:.3g}")
               for w in res.warnings)
    flat = flutter_similarity(aero, 0.0, pts.flutter_mach)
    assert flat.aoa_similarity == 0.0 and flat.area_fraction < sim.area_fraction
