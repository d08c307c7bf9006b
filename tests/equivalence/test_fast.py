"""Fast fitness path against assembling and solving the full rod model (issue 5: 1e-8)."""

import numpy as np
import pytest

from telewing.equivalence.fast import prepare_fast_model
from telewing.equivalence.fitness import fitness, focus_dofs
from telewing.equivalence.rods import RodParameters, equivalent_model, rod_interface
from telewing.fem.assembly import assemble
from telewing.fem.constraints import build_reduction, fix
from telewing.fem.static import solve_static

from .models import MM, two_layer_cantilever

PARAMS = np.array([
    [7.4e9, 0.25 * MM, 4.14],
    [1.0e11, 0.1 * MM, 1.5],
    [3.0e7, 0.7 * MM, 9.0],
    [1.0e12, 0.05 * MM, 10.0],
])


def _interface(mdl, rigid):
    gl, gu = mdl.grids["lower"], mdl.grids["upper"]
    return rod_interface(mdl.mesh.nodes_m, gu[:, :, 0].ravel(), gl[:, :, -1].ravel(), [0, 0, 1],
                         wing_faces=mdl.faces["upper_bottom"], middle_faces=mdl.faces["lower_top"],
                         moved_nodes=gu.ravel() if rigid else None)


def _full_solution(mdl, itf, p, prescribed, constraints):
    model = equivalent_model(mdl.mesh, [itf], RodParameters.from_array(p))
    k, _ = assemble(model.mesh, mdl.dofmap)
    red = build_reduction(mdl.dofmap.n_dofs, prescribed, constraints)
    return solve_static(k, mdl.f, red).u


#: (update, output, condensation, krylov) of the fast path.
PATHS = [
    ("schur", "dense", "solves", "off"),
    ("schur", "solve", "solves", "off"),
    ("schur", "solve", "pardiso", "off"),
    ("woodbury", "dense", "solves", "off"),
    ("woodbury", "solve", "pardiso", "off"),
    ("woodbury", "solve", "pardiso", "on"),
    ("woodbury", "dense", "solves", "on"),
]
#: (rigid, path) cases: the Woodbury update needs rods-only parameters, so it runs on the
#: rigidly moved part only (with a distorted layer it is an error, tested below).
CASES = [(rigid, path) for rigid in (True, False) for path in PATHS
         if rigid or path[0] == "schur"]


@pytest.mark.parametrize(("rigid", "path"), CASES,
                         ids=[("rigid-part-" if r else "surface-nodes-") + "-".join(p)
                              for r, p in CASES])
def test_fast_path_equals_the_assembled_rod_model(rigid, path):
    update, output, condensation, krylov = path
    mdl = two_layer_cantilever()
    itf = _interface(mdl, rigid)
    out = focus_dofs(mdl.dofmap, mdl.focus_nodes)
    fm = prepare_fast_model(mdl.mesh, mdl.dofmap, [itf], mdl.f, out, mdl.prescribed,
                            mdl.constraints, max_gap_m=0.7 * MM, update=update, output=output,
                            condensation=condensation, krylov=krylov)
    assert (fm.update, fm.output, fm.condensation, fm.krylov) == (*path[:3], krylov == "on")
    assert (fm.schur_jj is None) == (path == ("woodbury", "solve", "pardiso", "off"))
    assert len(fm.distorted_blocks) == (0 if rigid else 1)
    u_fast = fm.displacements(PARAMS)
    u_out = fm.output_displacements(PARAMS)
    for p, uf, uo in zip(PARAMS, u_fast, u_out, strict=True):
        u = _full_solution(mdl, itf, p, mdl.prescribed, mdl.constraints)
        assert np.linalg.norm(uf - u) <= 1e-8 * np.linalg.norm(u)
        assert np.linalg.norm(uo - u[out]) <= 1e-8 * np.linalg.norm(u[out])
    f = fm.fitness(PARAMS, u_fast[0][out])
    assert f[0] == pytest.approx(1.0, abs=1e-14)
    np.testing.assert_allclose(f, fitness(u_fast[0][out], u_out), rtol=1e-14)


def test_fast_path_with_prescribed_values_on_interface_dofs():
    mdl = two_layer_cantilever()
    itf = _interface(mdl, rigid=True)
    gl = mdl.grids["lower"]
    prescribed = [*mdl.prescribed,
                  fix(mdl.dofmap, [gl[-1, 0, -1]], [0, 2], [[2e-6, -1e-6]]),  # an interface node
                  fix(mdl.dofmap, [gl[-1, -1, 0]], [1], 3e-7)]
    out = focus_dofs(mdl.dofmap, mdl.focus_nodes)
    fm = prepare_fast_model(mdl.mesh, mdl.dofmap, [itf], mdl.f, out, prescribed, mdl.constraints)
    for p, uf in zip(PARAMS[:2], fm.displacements(PARAMS[:2]), strict=True):
        u = _full_solution(mdl, itf, p, prescribed, mdl.constraints)
        assert np.linalg.norm(uf - u) <= 1e-8 * np.linalg.norm(u)


def test_auto_output_switches_to_back_substitution_beyond_the_dense_limit(monkeypatch):
    import telewing.equivalence.fast as fast

    mdl = two_layer_cantilever()
    out = focus_dofs(mdl.dofmap, mdl.focus_nodes)
    args = (mdl.mesh, mdl.dofmap, [_interface(mdl, True)], mdl.f, out, mdl.prescribed,
            mdl.constraints)
    small = prepare_fast_model(*args, update="woodbury")
    assert (small.output, small.condensation) == ("dense", "solves")
    monkeypatch.setattr(fast, "DENSE_OUTPUT_MAX_ENTRIES", out.size * small.n_interface_dofs - 1)
    big = prepare_fast_model(*args, update="woodbury")
    assert (big.output, big.condensation, big.krylov) == ("solve", "pardiso", True)
    a, b = small.output_displacements(PARAMS), big.output_displacements(PARAMS)
    assert np.linalg.norm(a - b) <= 1e-9 * np.linalg.norm(a)
    with pytest.raises(ValueError, match="needs condensation"):
        prepare_fast_model(*args, output="dense", condensation="pardiso")
    with pytest.raises(ValueError, match="output must be one of"):
        prepare_fast_model(*args, output="sparse")


def test_woodbury_batch_in_groups_gives_the_same_as_one_group(monkeypatch):
    import telewing.equivalence.fast as fast

    mdl = two_layer_cantilever()
    out = focus_dofs(mdl.dofmap, mdl.focus_nodes)
    fm = prepare_fast_model(mdl.mesh, mdl.dofmap, [_interface(mdl, True)], mdl.f, out,
                            mdl.prescribed, mdl.constraints, update="woodbury", output="solve")
    whole = fm.output_displacements(PARAMS)
    monkeypatch.setattr(fast, "CAPACITANCE_BATCH_BYTES", 1)  # one set per group
    np.testing.assert_allclose(fm.output_displacements(PARAMS), whole, rtol=0, atol=1e-12 *
                               np.abs(whole).max())


@pytest.mark.parametrize("path", [("schur", "dense"), ("woodbury", "solve")])
def test_equal_parameter_sets_of_a_batch_are_solved_once(monkeypatch, path):
    import telewing.equivalence.fast as fast

    mdl = two_layer_cantilever()
    out = focus_dofs(mdl.dofmap, mdl.focus_nodes)
    fm = prepare_fast_model(mdl.mesh, mdl.dofmap, [_interface(mdl, True)], mdl.f, out,
                            mdl.prescribed, mdl.constraints, update=path[0], output=path[1])
    distinct = fm.output_displacements(PARAMS)
    solver = type(fm._solver)
    widths = []
    solve = solver.solve

    def spy(self, model, p):
        widths.append(p.shape[0])
        return solve(self, model, p)

    monkeypatch.setattr(solver, "solve", spy)
    # a swarm on a corner of the box: most rows equal
    rows = [0, 1, 0, 2, 3, 3, 1, 0]
    batch = fm.output_displacements(PARAMS[rows])
    assert widths == [len(PARAMS)]           # the four distinct sets, once each
    np.testing.assert_array_equal(batch, distinct[rows])
    assert np.all(np.diff(fast.distinct_rows(PARAMS[rows])[0]) > 0)


@pytest.mark.parametrize("path", [("schur", "dense"), ("woodbury", "solve")])
def test_too_thin_interface_layer_is_an_error_and_singular_rod_sets_are_nan(path):
    update, output = path
    mdl = two_layer_cantilever()
    out = focus_dofs(mdl.dofmap, mdl.focus_nodes)
    with pytest.raises(ValueError, match="thicker element layer"):
        prepare_fast_model(mdl.mesh, mdl.dofmap, [_interface(mdl, False)], mdl.f, out,
                           mdl.prescribed, mdl.constraints, max_gap_m=1.0 * MM)
    # without the in-plane locks, normal rods (alpha = 1) leave the wing side free to slide
    fm = prepare_fast_model(mdl.mesh, mdl.dofmap, [_interface(mdl, True)], mdl.f, out,
                            mdl.prescribed, [], update=update, output=output)
    u = fm.output_displacements([[1e9, 0.2 * MM, 1.0], [1e9, 0.2 * MM, 5.0]])
    assert np.all(np.isnan(u[0])) and np.all(np.isfinite(u[1]))
    assert np.isnan(fm.fitness([[1e9, 0.2 * MM, 1.0]], u[1]))[0]
    with pytest.raises(ValueError, match="invalid rod parameters"):
        fm.fitness([[1e9, 0.2 * MM, 0.9]], u[1])


def test_two_interfaces_with_opposite_normals_sandwich():
    """A middle bar between an upper and a lower bar (the actuator stack of docs/method.md §2)."""
    import scipy.sparse as sp

    from telewing.fem.constraints import LinearConstraints, tie_nodes_to_faces
    from telewing.fem.dofs import build_dof_map
    from telewing.fem.loads import pressure_load
    from telewing.fem.mesh import ElementBlock, Mesh
    from telewing.fem.structured import box_hexes, grid_quads

    from .models import ALU, STEEL, mean_lock

    lin = lambda n, a, b: np.linspace(a * MM, b * MM, n + 1)  # noqa: E731
    nm, hm, gm = box_hexes(lin(8, 0, 16), lin(2, 0, 4), lin(2, 0, 2))
    nu, hu, gu = box_hexes(lin(5, 0, 16), lin(3, 0, 4), lin(1, 2, 4), offset=nm.shape[0])
    nl, hl, gl = box_hexes(lin(6, 0, 16), lin(3, 0, 4), lin(1, -2, 0),
                           offset=nm.shape[0] + nu.shape[0])
    mesh = Mesh(np.concatenate([nm, nu, nl]), (ElementBlock("hex8", hm, STEEL),
                                               ElementBlock("hex8", hu, ALU),
                                               ElementBlock("hex8", hl, ALU)))
    dm = build_dof_map(mesh)
    top_m, bot_m = grid_quads(gm[:, :, -1]), grid_quads(gm[:, :, 0], flip=True)
    upper_itf = rod_interface(mesh.nodes_m, gu[:, :, 0].ravel(), gm[:, :, -1].ravel(),
                              [0, 0, 1], wing_faces=grid_quads(gu[:, :, 0], flip=True),
                              middle_faces=top_m, moved_nodes=gu.ravel(), name="upper")
    lower_itf = rod_interface(mesh.nodes_m, gl[:, :, -1].ravel(), gm[:, :, 0].ravel(),
                              [0, 0, -1], wing_faces=grid_quads(gl[:, :, -1]),
                              middle_faces=bot_m, moved_nodes=gl.ravel(), name="lower")
    # the two wing-side bars move together in z at their tips (a rigid link of uz)
    a, b = dm.dofs(gu[-1, :, -1].ravel(), [2]), dm.dofs(gl[-1, :, 0].ravel(), [2])
    n = a.size
    link = LinearConstraints(sp.csr_matrix(
        (np.r_[np.ones(n), -np.ones(n)], (np.r_[np.arange(n), np.arange(n)], np.r_[a, b])),
        shape=(n, dm.n_dofs)), a)
    constraints = [
        mean_lock(dm, gu[0].ravel(), 0), mean_lock(dm, gl[0].ravel(), 0), link,
        tie_nodes_to_faces(mesh.nodes_m, dm, gu[:, :, 0].ravel(), top_m, components=(1,)),
        tie_nodes_to_faces(mesh.nodes_m, dm, gl[:, :, -1].ravel(), bot_m, components=(1,)),
    ]
    prescribed = [fix(dm, gm[0].ravel())]
    f = pressure_load(mesh.nodes_m, dm, grid_quads(gl[:, :, 0], flip=True), 1e5)  # pushes up
    focus = np.concatenate([gu[4:].ravel(), gl[4:].ravel()])
    out = focus_dofs(dm, focus)
    fm = prepare_fast_model(mesh, dm, [upper_itf, lower_itf], f, out, prescribed, constraints)
    fw = prepare_fast_model(mesh, dm, [upper_itf, lower_itf], f, out, prescribed, constraints,
                            update="woodbury", output="solve", condensation="pardiso")
    red = build_reduction(dm.n_dofs, prescribed, constraints)
    for p, uf, uw in zip(PARAMS, fm.displacements(PARAMS), fw.displacements(PARAMS), strict=True):
        assert np.linalg.norm(uw - uf) <= 1e-8 * np.linalg.norm(uf)
        model = equivalent_model(mesh, [upper_itf, lower_itf], RodParameters.from_array(p))
        assert model.rod_sets[0].n_rods > 0 and model.rod_sets[1].n_rods > 0
        z = model.mesh.nodes_m[:, 2] - mesh.nodes_m[:, 2]
        assert np.allclose(z[gu.ravel()], p[1]) and np.allclose(z[gl.ravel()], -p[1])
        k, _ = assemble(model.mesh, dm)
        u = solve_static(k, f, red).u
        assert np.linalg.norm(uf - u) <= 1e-8 * np.linalg.norm(u)


def test_deflated_pcg_path_solves_sets_and_agrees_with_woodbury(monkeypatch):
    from dataclasses import replace

    import telewing.equivalence.fast as fast_module
    from telewing.equivalence import deflated_cg

    mdl = two_layer_cantilever()
    out = focus_dofs(mdl.dofmap, mdl.focus_nodes)
    fm = prepare_fast_model(mdl.mesh, mdl.dofmap, [_interface(mdl, True)], mdl.f, out,
                            mdl.prescribed, mdl.constraints, update="woodbury", output="solve")
    assert fm.krylov and fm.schur_jj is not None
    assert fm._solver.direct_rods == fast_module.DIRECT_RODS > 0
    fm = replace(fm, _solver=replace(fm._solver, direct_rods=0))  # every set through PCG
    # the large-interface route keeps A^-1 in float32, the null-space part in float64
    inv = fm._solver.inverse
    assert inv.ainv.dtype == np.float32 and inv.null_part.dtype == np.float64
    seen = []
    solve = deflated_cg.solve

    def spy(*args, **kwargs):
        x, conv = solve(*args, **kwargs)
        seen.append(conv.copy())
        return x, conv

    monkeypatch.setattr(deflated_cg, "solve", spy)
    u_pcg = fm.output_displacements(PARAMS)
    assert len(seen) == 1 and seen[0].all()  # every set of PARAMS converges by PCG here
    u_wood = replace(fm, _solver=replace(fm._solver, start=None)).output_displacements(PARAMS)
    # both pass the 1e-8 residual check against the same system: they differ by at most 2e-8
    assert np.all(np.linalg.norm(u_pcg - u_wood, axis=1) <= 2e-8 * np.linalg.norm(u_wood, axis=1))
    # a PCG that reaches nothing hands every set to the Woodbury update: same answers
    import telewing.equivalence.fast as fast

    # K Z arrays over the memory cap: the sets go through PCG in chunks, one set each here,
    # with the same answers
    monkeypatch.setattr(fast, "KRYLOV_BATCH_BYTES", 1)
    seen.clear()
    u_chunks = fm.output_displacements(PARAMS)
    assert len(seen) == len(PARAMS) and all(c.all() for c in seen)
    # each column iterates on its own, but the products' rounding depends on the batch's
    # width, and a restart's inner solve stops at what the column still needs: a chunk may
    # take one step more or fewer than the batch (measured 1.1e-10), both within the check
    assert np.all(np.linalg.norm(u_chunks - u_pcg, axis=1) <= 2e-8 * np.linalg.norm(u_pcg, axis=1))
    seen.clear()
    u_fallback = replace(fm, _solver=replace(fm._solver, krylov_tol=0.0)).output_displacements(
        PARAMS)
    assert len(seen) == len(PARAMS) and not any(c.any() for c in seen)
    np.testing.assert_array_equal(u_fallback, u_wood)


def test_few_rod_sets_skip_pcg_and_agree_with_it(monkeypatch):
    """On the PCG route, sets of at most ``direct_rods`` rods go to the Woodbury update refined
    against the dense S_JJ (checked against the full system): no PCG, the same solutions as
    PCG to the tolerance, singular sets NaN without a solve."""
    from dataclasses import replace

    from telewing.equivalence import deflated_cg

    mdl = two_layer_cantilever()
    out = focus_dofs(mdl.dofmap, mdl.focus_nodes)
    fm = prepare_fast_model(mdl.mesh, mdl.dofmap, [_interface(mdl, True)], mdl.f, out,
                            mdl.prescribed, mdl.constraints, update="woodbury", output="solve")
    pcg = replace(fm, _solver=replace(fm._solver, direct_rods=0))
    direct = replace(fm, _solver=replace(fm._solver, direct_rods=10**6))
    u_pcg = pcg.output_displacements(PARAMS)
    calls = []
    solve = deflated_cg.solve
    monkeypatch.setattr(deflated_cg, "solve", lambda *a, **k: calls.append(1) or solve(*a, **k))
    u_direct = direct.output_displacements(PARAMS)
    assert not calls
    assert np.all(np.isfinite(u_direct))
    # both solve the same system to a relative residual of 1e-8 (KRYLOV_TOL): 2e-8 apart
    assert np.all(np.linalg.norm(u_direct - u_pcg, axis=1) <= 2e-8 * np.linalg.norm(u_pcg, axis=1))
    # without the in-plane locks, normal rods (alpha = 1) leave the upper layer free to slide:
    # NaN, as on the other routes; longer rods hold it
    unlocked = prepare_fast_model(mdl.mesh, mdl.dofmap, [_interface(mdl, True)], mdl.f, out,
                                  mdl.prescribed, [], update="woodbury", output="solve")
    sets = [[1e9, 0.2 * MM, 1.0], [1e9, 0.2 * MM, 5.0]]
    for n in (0, 10**6):
        u = replace(unlocked, _solver=replace(unlocked._solver, direct_rods=n)
                    ).output_displacements(sets)
        assert np.all(np.isnan(u[0])) and np.all(np.isfinite(u[1]))


def test_woodbury_with_a_distorted_element_layer_is_an_error():
    mdl = two_layer_cantilever()
    out = focus_dofs(mdl.dofmap, mdl.focus_nodes)
    with pytest.raises(ValueError, match="needs rods-only parameters"):
        prepare_fast_model(mdl.mesh, mdl.dofmap, [_interface(mdl, False)], mdl.f, out,
                           mdl.prescribed, mdl.constraints, max_gap_m=0.7 * MM,
                           update="woodbury")
