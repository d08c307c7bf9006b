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


def test_a_swarm_still_improving_at_its_end_is_reported():
    """The last 11 values of two measured 50 x 50 convergence curves (the studies' summary.json,
    docs/equivalence.md): medium seed 1's best kept rising until iteration 47, 1 - F falling by
    64 % over iterations 40-50; the default coarse run's had not moved since iteration 35."""
    from telewing.equivalence.identify import STALL_TOLERANCE, stall_notes

    medium_seed1 = np.r_[np.full(39, 0.99), 0.99929113, 0.99929113, 0.99961670, 0.99961670,
                         0.99963902, 0.99971294, 0.99971294, 0.99974627, 0.99974627,
                         0.99974627, 0.99974627]
    notes = stall_notes(medium_seed1)
    assert len(notes) == 1
    assert "last 10 of 50 iterations" in notes[0]
    assert "1 - F from 0.0007089 to 0.0002537, 64 % lower" in notes[0]
    assert "[identification] n_iterations" in notes[0]
    assert stall_notes(np.r_[np.linspace(0.9, 0.99854778, 35), np.full(15, 0.99854778)]) == ()
    # the tolerance: a fall of 1 - F by just under / over 1 % over the window
    start = 1.0 - 1e-3
    for share, expected in ((0.99 * STALL_TOLERANCE, 0), (1.01 * STALL_TOLERANCE, 1)):
        h = np.r_[np.full(40, start), np.full(10, 1.0 - 1e-3 * (1.0 - share))]
        assert len(stall_notes(h)) == expected
    # a single iteration, a perfect fit and non-finite values say nothing
    assert stall_notes([0.5]) == ()
    assert stall_notes([0.5, 1.0, 1.0, 1.0, 1.0]) == ()
    assert stall_notes([-np.inf, -np.inf, 0.9, 0.95, 0.99]) != ()
    assert stall_notes([-np.inf, -np.inf, -np.inf, -np.inf, -np.inf]) == ()


def test_identification_notes_carry_bounds_and_stall(problem):
    """``identification_notes`` of real swarms on the two blocks: 12 x 10 is still rising at
    its end (1 - F 1.597e-4 -> 1.225e-4 over iterations 8-10, measured 23 % lower) and gets
    the stall note; 12 x 30 has settled (1 - F = 9.97e-5 over its last 7 iterations) with h
    on its upper bound, and gets the bound note only."""
    from telewing.equivalence.identify import bound_notes, identification_notes

    mdl, ref, itf, out, fm = problem
    short, long = (identify(lambda p: fm.fitness(p, ref.u[out]), settings=PSOSettings(12, n))
                   for n in (10, 30))
    notes = identification_notes(short)
    assert len(notes) == 1 + len(bound_notes(short.parameters, short.bounds))
    assert "last 2 of 10 iterations" in notes[-1] and "% lower" in notes[-1]
    notes = identification_notes(long)
    assert notes == bound_notes(long.parameters, long.bounds)
    assert len(notes) == 1 and "h = 1 mm lies on the upper bound" in notes[0]
