"""The Nastran deck of a user's structure (docs/nastran.md, "Nastran deck of the rod model"):
the deck of a position read back by telewing's own bulk data reader (read_bulk_data, which
interprets the cards itself, independent of the writer) gives the rod model's K and M and its
modes; the CAERO5 strips are telewing's panels of a swept, tapered planform; the SET1 holds the
spline points; FLFACT the run's air state and speeds; the card counts.

The structure is examples/sliding_plate with, written into tmp_path: a CONM2 with an offset
and a full inertia tensor on a plate tip node (the example deck has none), an RBE2 at the tip
(its rows mix translations and rotations: the lever arms), a ``[[model.guide]]`` (u_z of the
plate's leading-edge nodes inside y < -100 mm, fewer of them at 80 mm), a tangential tie on
the upper pair and a swept, tapered planform. The rods are the example's identified ones
(expected.json: E = 757.06 MPa, h = 0.7848 mm, alpha = 1.5222)."""

import dataclasses
import warnings
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp

from telewing.equivalence.rods import RodParameters, rod_stiffness, shifted_nodes
from telewing.fem.assembly import assemble
from telewing.fem.constraints import LinearConstraints, Prescribed, build_reduction
from telewing.fem.dofs import DofMap
from telewing.fem.mesh import Mesh
from telewing.fem.modal import solve_modes
from telewing.io import nastran
from telewing.io.nastran import SOLUTION_CARDS, build_bdf, read_bulk_data
from telewing.io.nastran.structure_deck import (
    DECK_UNITS,
    deck_constraints,
    spline_nodes,
    structural_model,
    structure_deck,
    write_structure_deck,
)
from telewing.structure import load_structure_settings, read_structure
from telewing.structure.chain import equivalent_solution, rod_interfaces
from telewing.structure.flutter import (
    aero_panels,
    flutter_basis,
    spline_points,
    structure_flutter,
)
from telewing.study.structure_outputs import write_structure_decks

from .bulk_decks import card, relative_difference

pytestmark = pytest.mark.optional("pynastran")

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "sliding_plate"
#: The example's identified rods (expected.json).
RODS = RodParameters(757.06e6, 0.7848e-3, 1.5222)
#: The CONM2 of the test deck (mm-t-s-N-MPa): mass [t], offset [mm], I11 I21 I22 I31 I32 I33
#: [t mm^2], on GRID 286 (the plate's trailing-edge tip corner).
CONM2 = (5e-5, (10.0, 5.0, 2.0), (4e-3, 3e-4, 5e-3, 2e-4, 1e-4, 6e-3))
#: A swept (40 mm) and tapered (tip chord 140 mm) planform over the plate, points 1-4.
TRAPEZOID_MM = [[0.0, 0.0, 0.0], [200.0, 0.0, 0.0], [180.0, 300.0, 0.0], [40.0, 300.0, 0.0]]
#: U.S. Standard Atmosphere 1976 at 12 000 m (NOAA-S/T 76-1562, Table I): density [kg/m^3] and
#: speed of sound [m/s], five digits.
USSA_12KM = (0.31194, 295.07)
N_MODES = 12


def _test_structure(folder: Path) -> Path:
    """The example's deck and TOML with the additions of the module notes, in ``folder``."""
    deck = (EXAMPLE / "plate_in_channel.bdf").read_text()
    mass, x, inertia = CONM2
    extra = [card("CONM2", 9001, 286, 0, mass, *x, None, *inertia),
             card("RBE2", 9002, 281, 123456, 280, 282),
             card("SET1", 30, *[1 + 11 * j for j in range(26)]),  # the plate's x = 0 nodes
             card("SET1", 31, *range(1, 122), *range(1001, 1243))]  # the slider's nodes
    assert deck.count("ENDDATA") == 1 and "CONM2" not in deck and "RBE2" not in deck
    (folder / "plate_in_channel.bdf").write_text(deck.replace("ENDDATA",
                                                              "\n".join(extra) + "\nENDDATA"))
    toml = (EXAMPLE / "study.toml").read_text()
    edits = (('moving_side = "slave"\n', 'moving_side = "slave"\ntie = [[1.0, 0.0, 0.0]]\n'),
             ("[[model.moving]]", '[[model.guide]]\nnodes = "SET1 30"\ncomponents = "3"\n'
                                  'axis = "y"\nmax_mm = -100.0\n\n[[model.moving]]'),
             ("corners_mm = [[0.0, 0.0, 0.0], [200.0, 0.0, 0.0], [200.0, 300.0, 0.0], "
              "[0.0, 300.0, 0.0]]", f"corners_mm = {TRAPEZOID_MM}"))
    for old, new in edits:
        assert old in toml
        toml = toml.replace(old, new, 1)
    (folder / "study.toml").write_text(toml)
    return folder / "study.toml"


@pytest.fixture(scope="module")
def structure(tmp_path_factory):
    return read_structure(load_structure_settings(_test_structure(
        tmp_path_factory.mktemp("structure"))))


def _read_back(path: Path):
    """The deck through telewing's reader (its solution cards dropped, with the warning)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        bulk = read_bulk_data(path, DECK_UNITS, ignore=SOLUTION_CARDS)
    assert all(str(w.message).startswith("read_bulk_data: dropped") for w in caught)
    return bulk


def _read_pynastran(path: Path):
    bdf = nastran._bdf_class()(debug=None)
    bdf.read_bdf(str(path))
    return bdf


@pytest.fixture(scope="module", params=[0.0, 0.08], ids=["p0", "p80"])
def position(request, structure, tmp_path_factory):
    state = structure.at_position(request.param)
    eq = equivalent_solution(state, RODS)
    deck = structure_deck(state, eq)
    path = write_structure_deck(tmp_path_factory.mktemp("deck") / "equivalent.bdf", state, eq)
    assert path.read_text() == deck.text
    return state, eq, deck, path, _read_back(path)


def _dof_permutation(state, bulk, dofmap) -> np.ndarray:
    """The read-back DOF of every DOF of the state (same GRID id, same component)."""
    node, comp = state.dofmap.node_of_dof()
    grids = state.structure.bulk.grid_ids[node]
    perm = dofmap.index[bulk.node_index(grids), comp]
    assert np.all(perm >= 0)
    return perm


def test_the_test_structure_exercises_what_the_deck_must_carry(structure, position):
    state, eq, deck, _, _ = position
    assert structure.bulk.point_masses.n_masses == 1
    assert structure.bulk.point_masses.mass_kg[0] == pytest.approx(0.05, rel=1e-12)
    rows = state.constraints[0].matrix.tocsr()
    _, comp = state.dofmap.node_of_dof()
    mixed = [r for r in range(rows.shape[0])
             if {c < 3 for c in comp[rows.indices[rows.indptr[r]:rows.indptr[r + 1]]]}
             == {True, False}]
    assert len(mixed) >= 4  # the RBE2's translations with their lever-arm rotation terms
    assert sum(c.n_rows for c in state.constraints[1:]) > 0  # the tie
    assert state.prescribed[1].dofs.size > 0  # the guide
    assert eq.n_rods > 0 and deck.counts["offset_grids"] > 0
    # the deck is SOL 145 on the settings' modes: EIGRL n_modes, LMODES the flutter modes
    assert deck.text.count("\nSOL 145\n") == 1 and deck.flutter is not None
    assert deck.flutter.n_modes == 12 and deck.model.point_masses.n_masses == 1
    with pytest.raises(ValueError, match="NASTRAN-95 dialect writes no point masses"):
        build_bdf(deck.model, 4, dialect="nastran95")


def test_read_back_gives_the_rod_models_matrices_and_modes(position):
    state, eq, deck, _, bulk = position
    dofmap = bulk.dof_map()
    perm = _dof_permutation(state, bulk, dofmap)
    # the continuum with the CONM2 (the rods' blocks left out), DOF for DOF
    continuum = Mesh(bulk.mesh.nodes_m, tuple(b for b in bulk.mesh.blocks if b.kind != "rod2"))
    k_c, m_c = assemble(continuum, dofmap)
    m_c = m_c + bulk.point_mass_matrix(dofmap)
    assert relative_difference(k_c[perm][:, perm], state.k) < 1e-10
    assert relative_difference(m_c[perm][:, perm], state.m) < 1e-10
    # the whole deck reduced by its SPC and MPC sets against the rod model reduced by the
    # state's supports: the same unknowns, the same reduced K and M
    k, m = assemble(bulk.mesh, dofmap)
    m = m + bulk.point_mass_matrix(dofmap)
    prescribed, rows = bulk.supports(dofmap, spc_id=nastran.SPC_SID, mpc_id=nastran.MPC_SID)
    red = build_reduction(dofmap.n_dofs, [prescribed], [rows])
    s = state.structure.settings
    rod_nodes = shifted_nodes(state.mesh.nodes_m, rod_interfaces(state), RODS.gap_m)
    k0 = state.k + rod_stiffness(rod_nodes, eq.rod_sets, state.dofmap, RODS.youngs_modulus_pa,
                                 s.identification.area_m2)
    red0 = build_reduction(state.dofmap.n_dofs, state.prescribed, state.constraints)
    assert np.array_equal(np.sort(perm[red0.free_dofs]), red.free_dofs)
    order = np.searchsorted(red.free_dofs, perm[red0.free_dofs])
    for a, b, what in ((k, k0, "K"), (m, state.m, "M")):
        diff = relative_difference(red.reduce_matrix(a)[order][:, order], red0.reduce_matrix(b))
        assert diff < 1e-10, (what, diff)
    f = solve_modes(k, m, red, N_MODES).frequencies_hz
    assert f.size == N_MODES and 10.0 < f[0] < f[-1] < 1000.0
    np.testing.assert_allclose(f, eq.modes.frequencies_hz, rtol=1e-8)
    # the CONM2 matters: without it (0.05 kg at the tip) the first mode is other
    m_without = assemble(bulk.mesh, dofmap)[1]
    f_without = solve_modes(k, m_without, red, 1).frequencies_hz
    assert abs(f_without[0] / f[0] - 1.0) > 0.05


def test_card_counts_and_values(position):
    state, eq, deck, path, bulk = position
    read = _read_pynastran(path)
    n_nodes = state.mesh.n_nodes
    n_offset = np.unique(np.concatenate([r.node_pairs[:, 0] for r in eq.rod_sets])).size
    assert len(read.nodes) == deck.counts["grids"] == n_nodes + n_offset
    # the source's GRID ids, the offset rod ends after the largest
    ids = np.array(sorted(read.nodes))
    source = state.structure.bulk.grid_ids
    assert np.array_equal(ids[:n_nodes], source)
    assert np.array_equal(ids[n_nodes:], source.max() + 1 + np.arange(n_offset))
    np.testing.assert_allclose(bulk.mesh.nodes_m[:n_nodes], state.mesh.nodes_m, rtol=0.0,
                               atol=1e-12)  # the GRIDs at the position [m]
    types = [e.type for e in read.elements.values()]
    assert types.count("CQUAD4") == 250 and types.count("CHEXA") == 328
    assert types.count("CROD") == eq.n_rods == deck.counts["rods"]
    n_rows = sum(c.n_rows for c in state.constraints)
    assert len(read.mpcs[nastran.MPC_SID]) == deck.counts["mpc"] == n_rows + 3 * n_offset
    # the CONM2 in deck units, its EID kept
    (mass,) = read.masses.values()
    m, x, inertia = CONM2
    fields = mass.raw_fields()  # CONM2 EID G CID M X1 X2 X3 blank I11 I21 I22 I31 I32 I33
    assert fields[:4] == ["CONM2", 9001, 286, 0] and fields[4] == pytest.approx(m, rel=1e-12)
    np.testing.assert_allclose(fields[5:8], x, rtol=1e-12)
    np.testing.assert_allclose(fields[9:15], inertia, rtol=1e-12)
    n_chord, n_span = state.structure.settings.aero.n_chord, state.structure.settings.aero.n_span
    assert len(read.caeros) == deck.counts["caero5"] == n_chord
    assert len(read.splines) == deck.counts["spline1"] == n_chord
    assert deck.counts["strips"] == n_chord * n_span
    assert read.sol == 145 and read.methods[nastran.EIGRL_SID].nd == N_MODES
    assert read.params["LMODES"].values == [12]
    assert read.flutters[nastran.FLUTTER_SID].method == "PKNL"
    text = path.read_text()
    assert "Units: mm, tonne, s, N, MPa" in text and f"position {1e3 * state.position_m:g} mm" \
        in text.splitlines()[0]


def test_flutter_cards_are_the_runs(position):
    state, eq, deck, path, bulk = position
    structure = state.structure
    settings = structure.settings
    # CAERO5 strips (the reader's corners and divisions) = telewing's trapezoid panels
    panels = aero_panels(structure, state.position_m)
    n_span, n_chord = panels.n_span, panels.n_chord
    corners = panels.corners_m.reshape(n_span, n_chord, 4, 3) * 1e3
    assert not np.allclose(corners[0, :, 0, 0], corners[-1, :, 0, 0])  # swept and tapered
    assert len(bulk.aero) == n_chord
    for r, strip in enumerate(sorted(bulk.aero, key=lambda s: s.eid)):
        c = strip.corners_m * 1e3
        f = strip.span_fractions[:, None]
        lead = c[0] + f * (c[3] - c[0])
        trail = c[1] + f * (c[2] - c[1])
        box = np.stack([lead[:-1], trail[:-1], trail[1:], lead[1:]], axis=1)
        np.testing.assert_allclose(box, corners[:, r], rtol=0.0, atol=1e-9)
    # pyNastran's own boxes too (its order y0 x0, y1 x0, y1 x1, y0 x1)
    read = _read_pynastran(path)
    for r, caero in enumerate(sorted(read.caeros.values(), key=lambda c: c.eid)):
        points, boxes = caero.panel_points_elements()
        np.testing.assert_allclose(points[boxes][:, [0, 3, 2, 1]], corners[:, r], rtol=0.0,
                                   atol=1e-9)
    # the spline: SET1 = telewing's spline points, at the points of the flutter basis
    nodes = spline_points(state)
    grids = structure.bulk.grid_ids[nodes]
    assert sorted(read.sets[nastran.SPLINE_SET_SID].ids) == sorted(grids.tolist())
    assert bulk.mesh.node_sets[f"SET1 {nastran.SPLINE_SET_SID}"].size == nodes.size
    run = structure_flutter(state, eq.modes)
    xy = state.mesh.nodes_m[nodes, :2]
    basis = run.basis.points_m[:, :2]
    np.testing.assert_allclose(basis[np.lexsort(basis.T)], xy[np.lexsort(xy.T)], rtol=0.0,
                               atol=1e-12)
    # FLFACT: the run's density and speeds; Mach = V / a with the run's speed of sound
    rho = read.flfacts[nastran.FLFACT_DENSITY].factors
    speeds = np.asarray(read.flfacts[nastran.FLFACT_VELOCITY].factors) * 1e-3
    machs = np.asarray(read.flfacts[nastran.FLFACT_MACH].factors)
    np.testing.assert_allclose(rho, run.condition.density_kgm3 * 1e-12, rtol=1e-12)
    np.testing.assert_allclose(rho, USSA_12KM[0] * 1e-12, rtol=1e-4)
    np.testing.assert_allclose(speeds, run.result.speeds_mps, rtol=1e-12)
    assert speeds.size == settings.flutter.n_speeds and speeds[-1] == pytest.approx(3000.0)
    np.testing.assert_allclose(machs, run.result.speeds_mps / run.condition.sound_speed_mps,
                               rtol=1e-11)
    np.testing.assert_allclose(run.condition.sound_speed_mps, USSA_12KM[1], rtol=1e-4)
    # REFC: the mean chord (200 + 140) / 2
    assert read.aero.cref == pytest.approx(170.0, rel=1e-12)


def test_example_deck_rectangle_given_air_and_modes_only(tmp_path):
    """The example's own deck (no CONM2, a rectangle), an air state given by density and speed
    of sound, and without [model.aero] a SOL 103 deck without aerodynamic cards."""
    structure = read_structure(load_structure_settings(EXAMPLE / "study.toml"))
    state = structure.at_position(0.04)
    eq = equivalent_solution(state, RODS)
    deck = structure_deck(state, eq)
    assert deck.counts["conm2"] == 0 and "\nCONM2" not in deck.text
    path = tmp_path / "rectangle.bdf"
    path.write_text(deck.text)
    bulk = _read_back(path)
    corners = aero_panels(structure, 0.04).corners_m.reshape(12, 8, 4, 3)
    for r, strip in enumerate(sorted(bulk.aero, key=lambda s: s.eid)):
        np.testing.assert_allclose(strip.corners_m, corners[[0, 0, -1, -1], r, [0, 1, 2, 3]],
                                   rtol=0.0, atol=1e-12)
    s = structure.settings
    given = dataclasses.replace(s, aero=dataclasses.replace(
        s.aero, altitude_m=None, density_kgm3=0.5, sound_speed_mps=300.0))
    state = dataclasses.replace(structure, settings=given).at_position(0.04)
    read_path = tmp_path / "given.bdf"
    read_path.write_text(structure_deck(state, eq).text)
    read = _read_pynastran(read_path)
    np.testing.assert_allclose(read.flfacts[nastran.FLFACT_DENSITY].factors, 0.5e-12,
                               rtol=1e-12)
    np.testing.assert_allclose(read.flfacts[nastran.FLFACT_MACH].factors,
                               np.linspace(1200.0, 3000.0, 46) / 300.0, rtol=1e-12)
    assert "rho = 0.5 kg/m^3, a = 300 m/s (given)" in read_path.read_text()
    state = dataclasses.replace(structure, settings=dataclasses.replace(s, aero=None)) \
        .at_position(0.04)
    modes = structure_deck(state, eq)
    assert modes.flutter is None and "caero5" not in modes.counts
    read = _read_pynastran(_write(tmp_path / "modes.bdf", modes.text))
    assert read.sol == 103 and not read.caeros and not read.flfacts and read.aero is None
    assert len(read.elements) == deck.counts["elements"]


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def test_rotation_coefficients_are_per_mm():
    """deck_constraints: a row of translations is unchanged to the bit, rotation coefficients
    (lever arms [m]) become per mm: the row divided by the deck's length unit."""
    dofmap = DofMap(np.arange(12).reshape(2, 6), 12)  # two nodes with six DOFs each
    # u_z(1) - u_z(0) - 0.1 theta_y(0) = 0 and u_x(1) - 0.3 u_x(0) = 0
    matrix = sp.csr_matrix(([1.0, -1.0, -0.1, 1.0, -0.3], ([0, 0, 0, 1, 1], [8, 2, 4, 6, 0])),
                           shape=(2, 12))
    out = deck_constraints(LinearConstraints(matrix, np.array([8, 6])), dofmap)
    np.testing.assert_array_equal(out.matrix.toarray()[1], matrix.toarray()[1])
    np.testing.assert_allclose(out.matrix.toarray()[0, [8, 2, 4]], [1.0, -1.0, -100.0],
                               rtol=1e-15)


def test_coincident_spline_nodes_and_enforced_values(structure):
    """Spline nodes at coincident (x, y), merged by telewing: one node per point in the SET1,
    with a warning; an enforced SPC value is written as 0, with a warning."""
    s = structure.settings
    # the slider's nodes (SET1 31: 3 over each (x, y)) under a planform over them
    aero = dataclasses.replace(s.aero, spline_nodes="SET1 31", corners_m=1e-3 * np.array(
        [[0.0, -210.0, 0.0], [200.0, -210.0, 0.0], [200.0, 300.0, 0.0], [0.0, 300.0, 0.0]]))
    state = dataclasses.replace(structure, settings=dataclasses.replace(s, aero=aero)) \
        .at_position(0.0)
    slider = structure.bulk.mesh.node_sets["SET1 31"]
    nodes, notes = spline_nodes(state)
    assert slider.size == 363 and nodes.size == 121
    assert np.isin(nodes, slider).all()
    assert np.unique(np.round(state.mesh.nodes_m[nodes, :2], 9), axis=0).shape[0] == 121
    assert notes and "363 nodes at 121 distinct (x, y)" in notes[0]
    eq = equivalent_solution(state, RODS)
    assert flutter_basis(state, eq.modes).points_m.shape[0] == 121
    # an enforced value: 1 mm on the first prescribed DOF of the deck's supports
    p = state.prescribed[0]
    values = np.zeros(p.dofs.size)
    values[0] = 1e-3
    moved = dataclasses.replace(state, prescribed=(Prescribed(p.dofs, values),
                                                   *state.prescribed[1:]))
    model, notes = structural_model(moved, eq)
    assert "1 enforced SPC value(s)" in notes[0]
    assert all(not np.any(x.values) for x in model.prescribed)


def test_run_folder_decks(structure, tmp_path):
    """write_structure_decks (telewing run): nastran/equivalent_p<mm>.bdf per position."""
    states = [equivalent_solution(structure.at_position(p), RODS) for p in (0.0, 0.08)]
    written = write_structure_decks(tmp_path, structure, states)
    assert [p.relative_to(tmp_path).as_posix() for p in written] == \
        ["nastran/equivalent_p0.bdf", "nastran/equivalent_p80.bdf"]
    text = structure_deck(structure.at_position(0.08), states[1]).text
    assert written[1].read_text() == text


def test_run_folder_lists_the_decks_and_skips_them_without_pynastran(tmp_path, monkeypatch):
    """write_structure_outputs: the decks in the manifest and report.md's file table; without
    pyNastran none is written (the previous ones removed as stale) and a warning says why."""
    import json

    import telewing.io.nastran as nastran_package
    from telewing.study.structure_outputs import write_structure_outputs
    from telewing.study.structure_runner import run_structure_chain

    settings = load_structure_settings(EXAMPLE / "study.toml")
    ident = settings.identification
    tiny = dataclasses.replace(ident, pso=dataclasses.replace(ident.pso, n_particles=3,
                                                              n_iterations=1))
    structure = read_structure(dataclasses.replace(settings, identification=tiny))
    out = tmp_path / "run"
    run = run_structure_chain(structure, out, "digest")
    write_structure_outputs(run, structure, out, seconds=1.0)
    decks = [f"nastran/equivalent_p{p:g}.bdf" for p in (0, 40, 80)]
    files = json.loads((out / "manifest.json").read_text())["files"]
    assert set(decks) <= set(files)
    report = (out / "report.md").read_text()
    assert all(f"| `{d}` | Nastran deck of the rod model" in report for d in decks)
    state = structure.at_position(0.04)
    assert (out / decks[1]).read_text() == structure_deck(state, run.result.states[1]).text
    monkeypatch.setattr(nastran_package, "pynastran_missing", lambda: "no pyNastran (test)")
    said = []
    write_structure_outputs(run, structure, out, seconds=1.0, progress=said.append)
    assert not any((out / d).exists() for d in decks)
    summary = json.loads((out / "summary.json").read_text())
    assert any("not written: no pyNastran (test)" in w for w in summary["warnings"])
    assert any("not written: no pyNastran (test)" in m for m in said)
