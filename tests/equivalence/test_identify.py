"""Identification of (E, h, alpha) on the two-layer cantilever against the contact reference."""

import numpy as np
import pytest

from telewing.equivalence.fast import prepare_fast_model
from telewing.equivalence.fitness import focus_dofs, focus_fitness
from telewing.equivalence.identify import ParameterBounds, identify, to_parameters
from telewing.equivalence.pso import PSOSettings
from telewing.equivalence.rods import equivalent_model, rod_interface
from telewing.fem.assembly import assemble
from telewing.fem.constraints import build_reduction
from telewing.fem.static import solve_static

from .models import contact_reference, two_layer_cantilever


@pytest.fixture(scope="module")
def problem():
    mdl = two_layer_cantilever()
    ref = contact_reference(mdl)
    gl, gu = mdl.grids["lower"], mdl.grids["upper"]
    itf = rod_interface(mdl.mesh.nodes_m, gu[:, :, 0].ravel(), gl[:, :, -1].ravel(), [0, 0, 1],
                        wing_faces=mdl.faces["upper_bottom"], middle_faces=mdl.faces["lower_top"],
                        moved_nodes=gu.ravel())
    out = focus_dofs(mdl.dofmap, mdl.focus_nodes)
    fm = prepare_fast_model(mdl.mesh, mdl.dofmap, [itf], mdl.f, out, mdl.prescribed,
                            mdl.constraints)
    return mdl, ref, itf, out, fm


def test_search_box_is_log_e_and_the_spec_bounds():
    lo, hi = ParameterBounds().search_box()
    np.testing.assert_allclose(lo, [7.0, 5e-5, 1.0])
    np.testing.assert_allclose(hi, [12.0, 1e-3, 10.0])
    np.testing.assert_allclose(to_parameters([[9.5, 2e-4, 3.0]]), [[10**9.5, 2e-4, 3.0]])


def test_small_swarm_identifies_the_rod_model_of_the_two_blocks(problem):
    mdl, ref, itf, out, fm = problem
    u_ref = ref.u[out]
    seen = []
    res = identify(lambda p: fm.fitness(p, u_ref), settings=PSOSettings(12, 10, seed=0),
                   callback=lambda it, best, p: seen.append((it, best, p)))
    # measured: F = 0.99988 at E = 124 GPa, h = 0.91 mm, alpha = 1.10 (25 % of the reference
    # interface is open at the clamped end, which bilateral rods cannot reproduce)
    assert res.fitness > 0.99
    assert res.swarm.n_evaluations == 120 and len(seen) == 10
    assert np.all(np.diff(res.swarm.history_best) >= 0.0)
    assert seen[-1][2] == res.parameters
    p = res.parameters
    assert 1e7 <= p.youngs_modulus_pa <= 1e12 and 5e-5 <= p.gap_m <= 1e-3
    assert 1.0 <= p.length_coefficient <= 10.0
    # the reported fitness is that of the assembled rod model with these parameters
    model = equivalent_model(mdl.mesh, [itf], p)
    k, _ = assemble(model.mesh, mdl.dofmap)
    u = solve_static(k, mdl.f, build_reduction(mdl.dofmap.n_dofs, mdl.prescribed,
                                               mdl.constraints)).u
    assert focus_fitness(ref.u, u, mdl.dofmap, mdl.focus_nodes) == pytest.approx(res.fitness,
                                                                                 abs=1e-10)
    again = identify(lambda p: fm.fitness(p, u_ref), settings=PSOSettings(12, 10, seed=0))
    assert again.parameters == res.parameters and again.fitness == res.fitness


def test_parameters_on_a_bound_of_the_search_box_are_reported():
    """The paper swarm ended on E = 10 MPa and h = 1 mm (docs/equivalence.md): such a result is
    the box's best point, and the identification says so with the bound."""
    from telewing.equivalence.identify import bound_notes
    from telewing.equivalence.rods import RodParameters

    box = ParameterBounds()
    inside = RodParameters(7412.85e6, 0.25e-3, 4.14)
    assert bound_notes(inside, box) == ()
    corner = RodParameters(1.0e7, 1.0e-3, 4.0593)
    notes = bound_notes(corner, box)
    assert len(notes) == 2
    assert "E = 10 MPa lies on the lower bound of the search box (10 MPa)" in notes[0]
    assert "h = 1 mm lies on the upper bound of the search box (1 mm)" in notes[1]
    # E within 0.1 % of its log10 range of the bound counts (10^(0.005) = 1.0116 x 10 MPa)
    near = RodParameters(1.0e7 * 10 ** 0.0049, 0.5e-3, 1.0)
    notes = bound_notes(near, box)
    assert len(notes) == 2 and "E = 10.11" in notes[0] and "alpha = 1 lies on the lower" in notes[1]
    assert bound_notes(RodParameters(1.0e7 * 10 ** 0.006, 0.5e-3, 5.0), box) == ()
