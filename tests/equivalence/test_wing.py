"""The rod-equivalent model of the telescopic wing (coarse preset): build at e = 1000 and 2000 mm,
fast path against the assembled model (issue 5: 1e-8), identification, correlation."""

from dataclasses import replace

import numpy as np
import pytest

from telewing.contact.reference import (
    build_reference_model,
    contact_layout,
    reference_modes,
    reference_static,
)
from telewing.equivalence.fast import CholeskyUpdate
from telewing.equivalence.fitness import focus_dofs
from telewing.equivalence.pso import PSOSettings
from telewing.equivalence.rods import LENGTH_TOLERANCE, RodParameters
from telewing.equivalence.wing import (
    IdentificationSettings,
    build_equivalent_model,
    correlate,
    equivalent_modes,
    equivalent_static,
    identify_wing,
    prepare_wing_fitness,
)
from telewing.geometry.settings import preset
from telewing.geometry.wing_mesh import build_wing_mesh

MM = 1e-3
#: The published parameters (docs/method.md §5) and two corners of the search box.
PARAMS = np.array([
    [7412.85e6, 0.25 * MM, 4.14],
    [1.0e11, 1.0 * MM, 10.0],
    [1.0e12, 0.05 * MM, 10.0],
])


def _backward_error(eq, u: np.ndarray) -> float:
    """Normwise backward error of ``u`` in the reduced system of the rod model ``eq`` (1 Pa)."""
    import scipy.sparse.linalg as spla

    red = eq.reduction()
    f = eq.lower_skin_pressure(1.0)
    r = red.t.T @ (eq.k @ u - f)
    k_r = red.reduce_matrix(eq.k)
    return float(np.abs(r).sum() / (spla.norm(k_r, 1) * np.abs(u).sum()
                                    + np.abs(red.t.T @ f).sum()))


@pytest.fixture(scope="module")
def wing_mesh():
    return build_wing_mesh(preset("coarse"))


@pytest.fixture(scope="module")
def reference(wing_mesh):
    ref = build_reference_model(wing_mesh.at_extension(1.0))
    return ref, reference_static(ref).u


@pytest.fixture(scope="module")
def fitness(reference):
    ref, u = reference
    return prepare_wing_fitness(ref, u, IdentificationSettings())


@pytest.mark.parametrize("extension_m", [1.0, 2.0])
def test_rod_model_builds_at_any_extension(wing_mesh, extension_m):
    model = wing_mesh.at_extension(extension_m)
    lo, hi = model.overlap_range_m
    eq = build_equivalent_model(model, RodParameters.from_array(PARAMS[1]))
    assert eq.n_rods > 0
    nodes = model.mesh.nodes_m
    for itf, rods in zip(eq.interfaces, eq.rod_sets, strict=True):
        # rods only inside the overlap, no longer than alpha h, wing end moved by h along n
        y = nodes[rods.node_pairs.ravel(), 1]
        assert np.all((y >= lo - 1e-9) & (y <= hi + 1e-9))
        assert np.all(rods.length_m <= 10.0 * MM * (1 + LENGTH_TOLERANCE))
        d = eq.rod_nodes_m[rods.node_pairs[:, 0]] - nodes[rods.node_pairs[:, 0]]
        np.testing.assert_allclose(d, np.tile(1.0 * MM * itf.normal, (rods.n_rods, 1)),
                                   atol=1e-15)
        assert abs(itf.normal[2]) == pytest.approx(1.0)
    # the wing-side parts move up for the upper interface, down for the lower one
    assert eq.interfaces[0].normal[2] > 0 > eq.interfaces[1].normal[2]
    stats = eq.rod_statistics()
    outside = sum(s.n_wing_nodes_outside_overlap for s in stats.values())
    assert (outside == 0) if extension_m == 1.0 else (outside > 0)
    # the continuum is the reference's (offset rods): same coordinates, no distortion
    np.testing.assert_array_equal(eq.mesh.nodes_m, nodes)
    u = equivalent_static(eq)
    uz = eq.dofmap.nodal_field(u)[model.mesh.node_sets["focus"], 2]
    assert np.all(np.isfinite(u)) and uz.mean() > 0.0  # 1 Pa on the lower skin lifts the wing


def test_rod_model_has_the_reference_supports(reference):
    ref, _ = reference
    eq = build_equivalent_model(ref.model, RodParameters.from_array(PARAMS[0]))
    assert len(eq.supports.constraints) == len(ref.supports.constraints) == 3
    for a, b in zip(eq.supports.constraints, ref.supports.constraints, strict=True):
        assert abs(a.matrix - b.matrix).max() == 0.0
        np.testing.assert_array_equal(a.slave_dofs, b.slave_dofs)
    # the chordwise limiter ties the X of every wing-side overlap node to the middle part
    x_slaves = np.concatenate([c.slave_dofs for c in eq.supports.constraints[:2]])
    wing_nodes = np.concatenate([i.wing_nodes for i in eq.interfaces])
    np.testing.assert_array_equal(np.sort(x_slaves), np.sort(eq.dofmap.dofs(wing_nodes, [0])))
    for a, b in zip(eq.supports.prescribed, ref.supports.prescribed, strict=True):
        np.testing.assert_array_equal(a.dofs, b.dofs)


def test_fast_path_equals_the_assembled_rod_model(reference, fitness, monkeypatch):
    import telewing.equivalence.rod_fit as rod_fit

    monkeypatch.setattr(rod_fit, "SWARM_KRYLOV_TOL", 1e-8)  # the exact path (default 1e-5)
    ref, _ = reference
    fast = fitness.fast
    assert fast.update == "woodbury" and not fast.distorted_blocks
    assert fast.output == "dense"
    schur = replace(fast, _solver=CholeskyUpdate())  # the same set-up, dense Cholesky solve
    # the paper-size path: PARDISO Schur complement, no Q_oJ, back-substitution per batch;
    # prepared from the layout alone, as the study does (no reference K and M in memory)
    layout = contact_layout(ref.model)
    assert not hasattr(layout, "k") and not hasattr(layout, "m")
    big = prepare_wing_fitness(layout, reference[1], IdentificationSettings(output="solve")).fast
    assert (big.output, big.condensation, big.krylov) == ("solve", "pardiso", True)
    u_wood = fast.displacements(PARAMS)
    u_schur = schur.displacements(PARAMS)
    u_big = big.displacements(PARAMS)
    out = focus_dofs(ref.dofmap, ref.model.mesh.node_sets["focus"])
    for p, uw, us, ub in zip(PARAMS, u_wood, u_schur, u_big, strict=True):
        eq = build_equivalent_model(ref.model, RodParameters.from_array(p))
        # each path solves the assembled rod model's system: its normwise backward error
        # there is at round-off (measured 8e-18, the assembled solve's own 6e-18). The forward
        # difference between two such solutions is the conditioning times round-off (measured
        # 1e-9 ... 1.3e-8 with the mid-plane guide; it moved with the MKL code path), so it is
        # not what this test asserts.
        for u_path in (uw, us, ub):
            assert _backward_error(eq, u_path) <= 1e-14
        u = equivalent_static(eq)
        assert np.linalg.norm(uw - u) <= 1e-6 * np.linalg.norm(u)  # same solution
    np.testing.assert_allclose(big.output_displacements(PARAMS), u_big[:, out], rtol=0,
                               atol=1e-12 * np.abs(u_big[:, out]).max())
    np.testing.assert_allclose(fast.output_displacements(PARAMS), u_wood[:, out], rtol=0,
                               atol=1e-10 * np.abs(u_wood[:, out]).max())
    with pytest.raises(ValueError, match="max_length_m"):
        fast.output_displacements([[1e9, 1.0 * MM, 10.5]])


def test_the_swarm_tolerance_moves_the_fitness_by_little(reference):
    """The large-interface route's PCG to 1e-5 (the swarm's, rod_fit.SWARM_KRYLOV_TOL) against
    1e-8: the fitness of random sets in the search box and of stiff long-rod sets agrees to
    1e-8 (measured at most 2.7e-9 over 50 sets here, 1.6e-9 on medium; docs/equivalence.md,
    "Accuracy the swarm needs"), with about half the products with S_JJ."""
    import telewing.equivalence.rod_fit as rod_fit

    ref, u = reference
    loose = prepare_wing_fitness(ref, u, IdentificationSettings(output="solve"))
    assert loose.fast.krylov and loose.fast._solver.krylov_tol == rod_fit.SWARM_KRYLOV_TOL
    tight = replace(loose.fast, _solver=replace(loose.fast._solver, krylov_tol=1e-8))
    rng = np.random.default_rng(1)
    b = IdentificationSettings().bounds
    params = np.column_stack([10.0 ** rng.uniform(*np.log10(b.youngs_modulus_pa), 12),
                              rng.uniform(*b.gap_m, 12), rng.uniform(*b.length_coefficient, 12)])
    params = np.vstack([PARAMS, params, [[263e9, 1e-3, 7.82], [1e12, 1e-3, 10.0]]])
    f_loose = loose(params)
    f_tight = np.array(replace(loose, fast=tight)(params))
    assert np.all(np.isfinite(f_tight))
    np.testing.assert_allclose(f_loose, f_tight, rtol=0, atol=1e-8)
    assert np.max(np.abs(f_loose - f_tight)) > 0.0  # the tolerance does act


def test_identification_improves_fitness_and_is_repeatable(reference, fitness):
    ref, u = reference
    settings = IdentificationSettings(pso=PSOSettings(n_particles=10, n_iterations=6, seed=1))
    seen = []
    res = identify_wing(ref, u, settings, lambda it, best, p: seen.append(it), fitness=fitness)
    hist = res.history
    assert seen == list(range(1, 7))
    assert np.all(np.diff(hist) >= 0.0) and hist[-1] > hist[0]
    assert res.fitness == hist[-1] >= 0.99  # issue 5: F >= 0.99 on the coarse wing
    assert fitness(res.parameters.as_array()[None])[0] == pytest.approx(res.fitness, abs=1e-12)
    again = identify_wing(ref, u, settings, fitness=fitness)
    assert again.parameters == res.parameters and again.fitness == res.fitness
    assert res.timings_s["n_evaluations"] == 60 and res.timings_s["per_evaluation_s"] > 0.0


def test_correlation_outputs(reference, fitness):
    ref, u = reference
    n = 4
    ref_modes = reference_modes(ref, n)
    p = RodParameters.from_array(PARAMS[1])
    eq = build_equivalent_model(ref.model, p)
    eq_modes = equivalent_modes(eq, n)
    corr = correlate(ref, u, ref_modes, eq, n, eq_modes=eq_modes)
    focus = ref.model.mesh.node_sets["focus"]
    out = focus_dofs(ref.dofmap, focus)
    # static: the error map per focus node with the focus_max normalisation
    err = np.linalg.norm((corr.u_equivalent[out] - u[out]).reshape(-1, 3), axis=1)
    ref_max = np.linalg.norm(u[out].reshape(-1, 3), axis=1).max()
    np.testing.assert_allclose(corr.static.error, err / ref_max, rtol=1e-12)
    assert corr.static.max_abs_error == pytest.approx(np.abs(err).max() / ref_max, rel=1e-12)
    assert corr.fitness == pytest.approx(fitness(p.as_array()[None])[0], abs=1e-9)
    # modal: MAC in [0, 1], one-to-one pairs, errors of the paired frequencies
    mac, pr = corr.modal.mac, corr.modal.pairing
    assert mac.shape == (n, n) and np.all((mac >= 0.0) & (mac <= 1.0))
    assert sorted(pr.reference_modes) == list(range(n))
    assert sorted(pr.equivalent_modes) == list(range(n))
    np.testing.assert_allclose(pr.paired_mac, mac[pr.reference_modes, pr.equivalent_modes])
    f_ref = ref_modes.frequencies_hz[pr.reference_modes]
    f_eq = eq_modes.frequencies_hz[pr.equivalent_modes]
    np.testing.assert_allclose(corr.modal.relative_error, (f_eq - f_ref) / f_ref, rtol=1e-12)
    assert pr.min_paired_mac == pytest.approx(pr.paired_mac.min())
    assert 0.0 <= pr.max_off_pair_mac <= 1.0
    assert set(corr.summary()) == {"fitness", "max_static_error_percent",
                                   "max_abs_frequency_error_percent", "min_paired_mac",
                                   "max_off_pair_mac", "fitness_cosine",
                                   "fitness_cosine_magnitude", "fitness_relative_error"}
    # every criterion is reported; ``fitness`` is the identification's own
    assert corr.criterion == fitness.measure
    assert corr.criteria[corr.criterion] == corr.fitness
    u_ref_o, u_eq_o = u[out], corr.u_equivalent[out]
    assert corr.criteria["relative_error"] == pytest.approx(
        1.0 - np.linalg.norm(u_eq_o - u_ref_o) / np.linalg.norm(u_ref_o), rel=1e-12)


def test_the_cosine_cannot_tell_the_open_interface_from_the_touching_one(reference):
    """Evidence for issue 5's unmet correlation bounds (docs/equivalence.md): the 1 Pa contact
    solution (most of the overlap open) and the bilateral touching-state solution have the same
    shape to 1e-6 in the article's fitness, while the open interface makes the focus region
    7 % more flexible (50 % with the section before the calibration). A static cosine fitness
    therefore cannot fix the rods' stiffness, whichever of the two states is the target."""
    from telewing.contact.solve import contact_reduction
    from telewing.fem.static import solve_static

    ref, u_contact = reference
    couplings = list(ref.couplings.values())
    closed = [np.ones(c.slave_nodes.size, dtype=bool) for c in couplings]
    red = contact_reduction(ref.dofmap, couplings, closed, ref.supports.prescribed,
                            ref.supports.constraints)
    u_touching = solve_static(ref.k, ref.lower_skin_pressure(1.0), red).u
    out = focus_dofs(ref.dofmap, ref.model.mesh.node_sets["focus"])
    a, b = u_contact[out], u_touching[out]
    cosine = a @ b / (np.linalg.norm(a) * np.linalg.norm(b))
    assert cosine > 0.99999  # measured 0.9999990 (calibrated defaults)
    # measured 1.0712 on the calibrated defaults (1.491 before the calibration)
    assert np.linalg.norm(a) / np.linalg.norm(b) == pytest.approx(1.071, abs=0.01)


def test_default_identification_and_the_bounds_that_hold(reference, fitness):
    """`telewing identify`'s default run (50 x 50, seed 0) on the coarse wing, with the defaults
    of the relative_guide chordwise limiter and the loaded modal base state: reference modes
    about the contact state of the 1 Pa solution, the first 4 out-of-plane wing modes of each
    model correlated, on the calibrated wing (docs/calibration.md): modes 1-4 of both,
    8.852 / 54.673 / 59.501 / 127.048 Hz bending, torsion, bending, bending against
    8.868 / 56.045 / 62.015 / 134.316 Hz, measured. The default fitness is relative_error
    (1 - |u_eq - u_ref| / |u_ref|). The accuracy bounds and which hold (measured;
    docs/equivalence.md):
    - fitness 0.998548 (E = 263,194 MPa, h = 1 mm on the box's upper bound, alpha = 7.82,
      256 rods); cosine 0.999999 there;
    - static error 0.25 % of the largest focus displacement (bound 3 %): holds;
    - frequencies within 1 %: mode 1 (+0.18 %); modes 2-4 +2.5 / +4.2 / +5.7 % (too stiff: the
      rods tie the whole overlap, the loaded state's contact only 10-19 % of it);
    - paired MAC >= 0.99: mode 1 (1.0000); modes 2-4 0.968 / 0.977 / 0.926."""
    from telewing.modal.classes import wing_mode_classes

    ref, u = reference
    res = identify_wing(ref, u, IdentificationSettings(), fitness=fitness)
    assert res.fitness == pytest.approx(0.998548, abs=2e-5)
    assert res.parameters.gap_m == pytest.approx(1e-3)  # on the upper bound
    eq = build_equivalent_model(ref.model, res.parameters)
    ref_modes = reference_modes(ref, 12, reference_static(ref))
    eq_modes = equivalent_modes(eq, 12)
    corr = correlate(ref, u, ref_modes, eq, 4, eq_modes=eq_modes,
                     ref_classes=wing_mode_classes(ref.model.mesh, ref.dofmap, ref.m,
                                                   ref_modes.phi),
                     eq_classes=wing_mode_classes(ref.model.mesh, eq.dofmap, eq.m,
                                                  eq_modes.phi))
    assert corr.reference_classes == ("bending", "torsion", "bending", "bending")
    err = corr.modal.relative_error
    mac = corr.modal.pairing.paired_mac
    assert mac[0] >= 0.999 and min(mac) > 0.9
    assert abs(err[0]) < 0.005
    np.testing.assert_allclose(err[1:], [0.0251, 0.0423, 0.0572], atol=0.003)
    assert corr.static.max_abs_error < 0.005


def test_correlation_pairs_the_out_of_plane_wing_modes(reference):
    """With both models' mode classes the correlation compares the first n out-of-plane wing
    modes (bending, torsion) of each model, skipping the others, and records which ones. With
    the published rods (soft: E = 7413 MPa) the equivalent model's mode 4 (62.5 Hz, calibrated
    wing) is actuator-local: the middle part moving on its rods."""
    from telewing.equivalence.correlation import mac_matrix
    from telewing.modal.classes import wing_mode_classes

    ref, u = reference
    n, n_computed = 4, 8
    static = reference_static(ref)
    ref_modes = reference_modes(ref, n_computed, static)
    ref_classes = wing_mode_classes(ref.model.mesh, ref.dofmap, ref.m, ref_modes.phi)
    eq = build_equivalent_model(ref.model, RodParameters.from_array(PARAMS[0]))
    assert abs(eq.m - ref.m).max() == 0.0  # massless rods: the reference's mass matrix
    eq_modes = equivalent_modes(eq, n_computed)
    eq_classes = wing_mode_classes(ref.model.mesh, eq.dofmap, eq.m, eq_modes.phi)
    assert eq_classes.classes[3] == "actuator-local"
    oop_eq = eq_classes.out_of_plane
    assert list(oop_eq[:n]) == [0, 1, 2, 4]
    assert list(ref_classes.out_of_plane[:n]) == [0, 1, 2, 3]

    corr = correlate(ref, u, ref_modes, eq, n, eq_modes=eq_modes, ref_classes=ref_classes,
                     eq_classes=eq_classes)
    assert corr.selection == "out-of-plane"
    np.testing.assert_array_equal(corr.reference_mode_index, [0, 1, 2, 3])
    np.testing.assert_array_equal(corr.equivalent_mode_index, [0, 1, 2, 4])
    assert corr.reference_classes == ("bending", "torsion", "bending", "bending")
    assert corr.equivalent_classes == tuple(eq_classes.classes[i] for i in (0, 1, 2, 4))
    np.testing.assert_allclose(corr.equivalent_hz, eq_modes.frequencies_hz[[0, 1, 2, 4]])
    common = ref.dofmap.dofs(np.arange(ref.dofmap.index.shape[0]), (0, 1, 2))
    expected = mac_matrix(ref_modes.phi[common][:, :n], eq_modes.phi[common][:, [0, 1, 2, 4]])
    np.testing.assert_allclose(corr.modal.mac, expected, rtol=1e-12, atol=1e-15)
    pairs = corr.pairs()
    assert [p["reference_mode"] for p in pairs] == [1, 2, 3, 4]
    assert sorted(p["equivalent_mode"] for p in pairs) == [1, 2, 3, 5]
    for p, i, j in zip(pairs, corr.modal.pairing.reference_modes,
                       corr.modal.pairing.equivalent_modes, strict=True):
        assert p["equivalent_class"] == corr.equivalent_classes[j]
        assert p["equivalent_hz"] == eq_modes.frequencies_hz[corr.equivalent_mode_index[j]]
        assert p["reference_hz"] == ref_modes.frequencies_hz[i]
        assert p["mac"] == corr.modal.mac[i, j]

    # without the classes (or with one model's only): the first n modes, as before
    plain = correlate(ref, u, ref_modes, eq, n, eq_modes=eq_modes, ref_classes=ref_classes)
    assert plain.selection == "first"
    np.testing.assert_array_equal(plain.equivalent_mode_index, np.arange(n))
    assert plain.reference_classes == corr.reference_classes and plain.equivalent_classes == ()
    np.testing.assert_allclose(plain.modal.mac, mac_matrix(ref_modes.phi[common][:, :n],
                                                           eq_modes.phi[common][:, :n]))
    assert [p["equivalent_class"] for p in plain.pairs()] == [None] * n

    # the reference's modes 6-8 are skin panel modes: 5 out-of-plane wing modes among 8
    with pytest.raises(ValueError, match="6 out-of-plane wing modes asked, the reference model "
                                         "has 5 among its 8 modes"):
        correlate(ref, u, ref_modes, eq, 6, eq_modes=eq_modes, ref_classes=ref_classes,
                  eq_classes=eq_classes)
    with pytest.raises(ValueError, match="eq_classes given without the eq_modes"):
        correlate(ref, u, ref_modes, eq, n, ref_classes=ref_classes, eq_classes=eq_classes)


def test_given_interfaces_build_the_fast_path_and_the_model_alike(reference):
    """A caller's own candidate nodes (benchmarks/probe_closed_rods.py): the fast path and the
    assembled model both use them, and no rod starts elsewhere."""
    from telewing.equivalence.wing import wing_rod_interfaces

    ref, u_ref = reference
    y = ref.model.mesh.nodes_m[:, 1]
    inner = tuple(replace(i, wing_nodes=i.wing_nodes[y[i.wing_nodes] < -1.0],
                          middle_nodes=i.middle_nodes[y[i.middle_nodes] < -1.0])
                  for i in wing_rod_interfaces(ref.model))
    p = RodParameters.from_array(PARAMS[1])
    eq = build_equivalent_model(ref.model, p, interfaces=inner)
    full = build_equivalent_model(ref.model, p)
    assert 0 < eq.n_rods < full.n_rods
    for itf, rods in zip(inner, eq.rod_sets, strict=True):
        assert np.isin(rods.node_pairs[:, 0], itf.wing_nodes).all()
        assert np.isin(rods.node_pairs[:, 1], itf.middle_nodes).all()
    fast = prepare_wing_fitness(ref, u_ref, IdentificationSettings(), interfaces=inner).fast
    u = equivalent_static(eq)
    u_fast = fast.displacements(PARAMS[1:2])[0]
    assert np.linalg.norm(u_fast - u) <= 1e-6 * np.linalg.norm(u)
    assert np.linalg.norm(equivalent_static(full) - u) > 1e-3 * np.linalg.norm(u)
