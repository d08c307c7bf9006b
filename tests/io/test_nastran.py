"""Nastran deck of the equivalent model: round trip of the structure (cards read back with
pyNastran, rebuilt and assembled by telewing: same frequencies, same reduced K and M), card
counts and values in the deck units (mm, t, s, N, MPa), and the flutter cards of docs/method.md §7
(panel corners, USSA76 density, speeds, Mach numbers, thickness integrals)."""

import math

import numpy as np
import pytest
import scipy.sparse as sp

from telewing.aero.atmosphere import standard_atmosphere
from telewing.config import Config
from telewing.equivalence.rods import RodParameters
from telewing.equivalence.wing import build_equivalent_model
from telewing.fem.assembly import assemble, scatter
from telewing.fem.constraints import LinearConstraints, build_reduction, fix, fix_existing
from telewing.fem.dofs import build_dof_map
from telewing.fem.elements.rod import stiffness_mass as rod_stiffness_mass
from telewing.fem.materials import IsotropicMaterial
from telewing.fem.mesh import ElementBlock, Mesh
from telewing.fem.modal import solve_modes
from telewing.fem.structured import box_hexes, grid_quads
from telewing.flutter.wing import wing_planform
from telewing.geometry.settings import preset
from telewing.geometry.wing_mesh import build_wing_mesh
from telewing.io import nastran
from telewing.io.nastran import (
    RodSet,
    StructuralModel,
    build_bdf,
    deck_text,
    equivalent_structure,
    read_deck_structure,
    write_equivalent_deck,
)
from telewing.study.flutter_stage import SPLINE_NODE_SET

# pyNastran is optional (docs/nastran.md): without it the module skips (tests/conftest.py)
pytestmark = pytest.mark.optional("pynastran")

MM = 1e-3
STEEL = IsotropicMaterial(206e9, 0.3, 7850.0, "steel")
ALU = IsotropicMaterial(71e9, 0.33, 2800.0, "aluminium")
RODS = IsotropicMaterial(2.0e10, 0.0, 1000.0, "rods")


def read_bdf(path):
    bdf = nastran._bdf_class()(debug=None)
    bdf.read_bdf(str(path))
    return bdf


# --------------------------------------------------------------------- a model with every kind
@pytest.fixture(scope="module")
def small():
    """Body A (4 hexes, 2 wedges, quad and triangle shells on top) on body B (3 hexes, clamped
    at x = 0) through offset rods (A's end moved 1 mm down) and one plain rod element, a
    chordwise tie (coefficients 2, -2) and a mean u_x lock of A's x = 0 face."""
    xa = np.linspace(0.0, 50.0, 6) * MM
    na, hexa, ga = box_hexes(xa, np.array([0.0, 10.0]) * MM, np.array([0.0, 10.0]) * MM)
    nb, hexb, gb = box_hexes(np.linspace(0.0, 50.0, 4) * MM, np.array([0.0, 10.0]) * MM,
                             np.array([-12.0, -2.0]) * MM, offset=na.shape[0])
    nodes = np.vstack([na, nb])
    solid_a, cell = hexa[:4], hexa[4]
    wedges = np.array([cell[[0, 1, 2, 4, 5, 6]], cell[[0, 2, 3, 4, 6, 7]]])
    top = ga[:, :, 1]
    quads = grid_quads(top[:5])
    tris = np.array([[top[4, 0], top[5, 0], top[5, 1]], [top[4, 0], top[5, 1], top[4, 1]]])
    blocks = (ElementBlock("hex8", solid_a, STEEL, name="A"),
              ElementBlock("wedge6", wedges, STEEL, name="A wedges"),
              ElementBlock("quad4_shell", quads, ALU, thickness_m=np.r_[2, 2, 3, 3] * MM,
                           name="skin"),
              ElementBlock("tri3_shell", tris, ALU, thickness_m=2 * MM, name="skin tris"),
              ElementBlock("hex8", hexb, STEEL, name="B"),
              ElementBlock("rod2", [[ga[5, 1, 1], gb[3, 0, 0]]], RODS, area_m2=4 * MM**2,
                           name="diagonal rod"))
    mesh = Mesh(nodes, blocks)
    dofmap = build_dof_map(mesh)
    bottom_a = ga[:, :, 0].ravel()
    top_b = gb[:, :, 1].ravel()
    pairs = np.array([(a, b) for a in bottom_a for b in top_b
                      if np.linalg.norm(nodes[a, :2] - nodes[b, :2]) <= 12 * MM])
    ends = nodes[pairs].copy()
    ends[:, 0, 2] -= 1.0 * MM  # wing end at x + h n, h = 1 mm, n = -z
    rods = (RodSet(pairs, ends, 1.0 * MM**2, RODS, "offset rods"),)
    # chordwise tie: u_y(A bottom node) = u_y(nearest B top node), row scaled by 2
    nearest = top_b[np.argmin(np.linalg.norm(nodes[bottom_a, None, :2]
                                             - nodes[None, top_b, :2], axis=2), axis=1)]
    slave = dofmap.dofs(bottom_a, [1])
    rows = np.arange(bottom_a.size)
    tie = sp.csr_matrix((np.r_[np.full(rows.size, 2.0), np.full(rows.size, -2.0)],
                         (np.r_[rows, rows], np.r_[slave, dofmap.dofs(nearest, [1])])),
                        shape=(rows.size, dofmap.n_dofs))
    face = ga[0].ravel()
    lock = sp.csr_matrix((np.full(face.size, 1.0 / face.size),
                          (np.zeros(face.size, int), dofmap.dofs(face, [0]))),
                         shape=(1, dofmap.n_dofs))
    constraints = (LinearConstraints(tie, slave), LinearConstraints(lock, dofmap.dofs(face[:1],
                                                                                      [0])))
    prescribed = (fix(dofmap, gb[0].ravel(), (0, 1, 2)),
                  fix_existing(dofmap, np.array([top[0, 0]]), (3, 4, 5)))
    model = StructuralModel(mesh, dofmap, prescribed, constraints, rods, ("clamp", "drill"),
                            ("tie", "lock"))
    k, m = assemble(mesh, dofmap)
    kr, mr = rod_stiffness_mass(ends, np.full(pairs.shape[0], MM**2), RODS)
    edofs = dofmap.element_dofs(pairs, 3)
    k = (k + scatter(dofmap.n_dofs, [edofs], [kr])).tocsr()
    m = (m + scatter(dofmap.n_dofs, [edofs], [mr])).tocsr()
    return model, k, m


def test_small_model_round_trip_frequencies(small, tmp_path):
    model, k, m = small
    n_modes = 6
    reference = solve_modes(k, m, build_reduction(model.dofmap.n_dofs, model.prescribed,
                                                  model.constraints), n_modes)
    bdf, counts = build_bdf(model, n_modes)
    path = tmp_path / "small.bdf"
    path.write_text(deck_text(bdf, ["units: mm, t, s, N, MPa"]))

    deck = read_deck_structure(path)
    dofmap = build_dof_map(deck.mesh)
    k2, m2 = assemble(deck.mesh, dofmap)
    spc, mpc = deck.supports(dofmap)
    rebuilt = solve_modes(k2, m2, build_reduction(dofmap.n_dofs, [spc], [mpc]), n_modes)
    rel = np.abs(rebuilt.frequencies_hz / reference.frequencies_hz - 1.0)
    assert reference.frequencies_hz[0] > 1.0
    assert rel.max() < 1e-8, (reference.frequencies_hz, rebuilt.frequencies_hz)

    # counts: every node + one GRID per offset rod end; every element and rod; one MPC per row
    # plus three per offset end
    n_offset = np.unique(model.rods[0].node_pairs[:, 0]).size
    n_elements = sum(b.n_elements for b in model.mesh.blocks) + model.rods[0].n_rods
    n_rows = sum(c.n_rows for c in model.constraints)
    read = read_bdf(path)
    assert counts["offset_grids"] == n_offset
    assert len(read.nodes) == model.mesh.n_nodes + n_offset == counts["grids"]
    assert len(read.elements) == n_elements == counts["elements"]
    assert len(read.mpcs[nastran.MPC_SID]) == n_rows + 3 * n_offset == counts["mpc"]
    assert {e.type for e in read.elements.values()} == {"CHEXA", "CPENTA", "CQUAD4",
                                                          "CTRIA3", "CROD"}


def test_small_model_card_values(small, tmp_path):
    model, _, _ = small
    bdf, _ = build_bdf(model, 4)
    path = tmp_path / "values.bdf"
    path.write_text(deck_text(bdf))
    read = read_bdf(path)
    # GRID [mm], node order of every element kind unpermuted (gmsh order = Nastran order)
    np.testing.assert_allclose(read.nodes[5].xyz, model.mesh.nodes_m[4] / MM, rtol=1e-12)
    eid = 1
    for block in model.mesh.blocks:
        for conn in block.connectivity:
            assert read.elements[eid].node_ids == list(conn + 1)
            eid += 1
    # materials in MPa and t/mm^3, sections in mm and mm^2
    mats = {m.e: (m.nu, m.rho) for m in read.materials.values()}
    assert sorted(mats) == [20000.0, 71000.0, 206000.0]
    np.testing.assert_allclose([mats[206000.0], mats[71000.0], mats[20000.0]],
                               [(0.3, 7.85e-9), (0.33, 2.8e-9), (0.0, 1.0e-9)], rtol=1e-12)
    shells = sorted(p.t for p in read.properties.values() if p.type == "PSHELL")
    assert shells == [2.0, 3.0]
    assert all(p.tst == pytest.approx(5.0 / 6.0, rel=1e-12) for p in read.properties.values()
               if p.type == "PSHELL")
    assert sorted(p.A for p in read.properties.values() if p.type == "PROD") == [1.0, 4.0]
    # the tie keeps its coefficients, slave (dependent) first; the lock has one term per node
    tie = read.mpcs[nastran.MPC_SID][0]
    assert tie.coefficients == [2.0, -2.0] and tie.components == ["2", "2"]
    n_tie = model.constraints[0].n_rows
    lock = read.mpcs[nastran.MPC_SID][n_tie]
    assert len(lock.nodes) == 4 and lock.coefficients == [0.25] * 4
    # offset rod ends 1 mm below their node, tied by u_end - u_node = 0
    n = model.mesh.n_nodes
    node = model.rods[0].node_pairs[0, 0]
    np.testing.assert_allclose(read.nodes[n + 1].xyz, model.mesh.nodes_m[node] / MM
                               - [0.0, 0.0, 1.0], atol=1e-12)
    offset_mpc = read.mpcs[nastran.MPC_SID][n_tie + 1]
    assert offset_mpc.nodes == [n + 1, node + 1] and offset_mpc.coefficients == [1.0, -1.0]
    # SPC1: the clamp (123 on B's x = 0 face), the drill rotations, 456 wherever telewing
    # has no rotation (solid-only nodes and offset ends)
    spcs = {c.components: set(c.nodes) for c in read.spcs[nastran.SPC_SID]}
    no_rot = set(np.nonzero(model.dofmap.index[:, 3] < 0)[0] + 1) | {n + 1 + i for i in range(
        len(read.nodes) - n)}
    assert spcs["456"] == no_rot
    assert len(spcs["123"]) == 4
    assert read.methods[nastran.EIGRL_SID].nd == 4
    assert read.sol == 103


# --------------------------------------------------------------------------- the coarse wing
@pytest.fixture(scope="module")
def wing(tmp_path_factory):
    wing_mesh = build_wing_mesh(preset("coarse"))
    eq = build_equivalent_model(wing_mesh.at_extension(1.5),
                                RodParameters(7412.85e6, 0.25 * MM, 4.14))
    config = Config()
    path = write_equivalent_deck(tmp_path_factory.mktemp("deck") / "equivalent_e1500.bdf", eq,
                                 config, frequencies_hz=[1.5, 190.0])
    return eq, config, path, read_bdf(path)


def test_wing_deck_is_the_equivalent_model(wing):
    eq, _, path, read = wing
    model = equivalent_structure(eq)
    n_offset = np.unique(np.concatenate([r.node_pairs[:, 0] for r in model.rods])).size
    n_rods = sum(r.n_rods for r in model.rods)
    n_rows = sum(c.n_rows for c in model.constraints)
    assert n_rods == eq.n_rods > 0 and n_offset > 0
    assert len(read.nodes) == eq.mesh.n_nodes + n_offset
    assert len(read.elements) == sum(b.n_elements for b in eq.mesh.blocks) + n_rods
    assert len(read.mpcs[nastran.MPC_SID]) == n_rows + 3 * n_offset
    assert read.sol == 145
    text = path.read_text()
    assert "Units: mm, tonne, s, N, MPa" in text.splitlines()[1]
    assert "about the 'loaded' base state" in text.splitlines()[2]
    assert "chordwise limiter 'relative_guide'" in text.splitlines()[2]

    # rebuild from the cards: the reduced stiffness and mass equal the equivalent model's
    deck = read_deck_structure(path)
    dofmap = build_dof_map(deck.mesh)
    k2, m2 = assemble(deck.mesh, dofmap)
    spc, mpc = deck.supports(dofmap)
    red2 = build_reduction(dofmap.n_dofs, [spc], [mpc])
    red = eq.reduction()
    node, comp = eq.dofmap.node_of_dof()
    key = node[red.free_dofs] * 6 + comp[red.free_dofs]
    node2, comp2 = dofmap.node_of_dof()
    key2 = node2[red2.free_dofs] * 6 + comp2[red2.free_dofs]
    assert np.array_equal(np.sort(key), np.sort(key2))  # same unknowns
    perm = np.argsort(key2)[np.argsort(np.argsort(key))]
    for a, b in ((eq.k, k2), (eq.m, m2)):
        ar = red.reduce_matrix(a)
        br = red2.reduce_matrix(b)[perm][:, perm]
        assert sp.linalg.norm(ar - br) / sp.linalg.norm(ar) < 1e-10


def test_wing_flutter_cards(wing):
    eq, config, _, read = wing
    fc = config.flutter
    panels = wing_planform(eq.model).panels(fc.n_span_panels, fc.n_chord_panels,
                                            fc.chordwise_spacing)
    corners = panels.corners_m.reshape(fc.n_span_panels, fc.n_chord_panels, 4, 3) / MM
    caeros = sorted(read.caeros.values(), key=lambda c: c.eid)
    assert len(caeros) == fc.n_chord_panels and all(c.type == "CAERO5" for c in caeros)
    for r, caero in enumerate(caeros):
        points, boxes = caero.panel_points_elements()
        assert boxes.shape == (fc.n_span_panels, 4)
        # pyNastran's box order (y0 x0, y1 x0, y1 x1, y0 x1) -> telewing's corner order
        box_corners = points[boxes][:, [0, 3, 2, 1]]
        np.testing.assert_allclose(box_corners, corners[:, r], rtol=1e-11, atol=1e-9)
        # thickness integrals of the row's half-thickness slope g'
        g = panels.thickness_slope.reshape(fc.n_span_panels, fc.n_chord_panels)[0, r]
        integrals = read.aefacts[caero.nthick].fractions
        np.testing.assert_allclose(integrals, [g, g / 2, g / 3, g**2, g**2 / 2, g**2 / 3],
                                   rtol=1e-10, atol=1e-15)
        spline = read.splines[caero.eid]
        assert (spline.box1, spline.box2) == (caero.eid, caero.eid + fc.n_span_panels - 1)
    spline_nodes = eq.model.mesh.node_sets[SPLINE_NODE_SET]
    assert nastran.SPLINE_NODE_SET == SPLINE_NODE_SET
    assert sorted(read.sets[nastran.SPLINE_SET_SID].ids) == sorted(spline_nodes + 1)

    atmosphere = standard_atmosphere(config.study.reference_altitude_m)
    rho_tmm3 = float(atmosphere.density_kgm3) * 1e-12
    speeds = np.linspace(fc.speed_min_mps, fc.speed_max_mps, fc.n_speeds)
    flutter = read.flutters[nastran.FLUTTER_SID]
    assert flutter.method == "PKNL"
    density = read.flfacts[flutter.density_id if hasattr(flutter, "density_id")
                           else nastran.FLFACT_DENSITY].factors
    np.testing.assert_allclose(density, rho_tmm3, rtol=1e-10)
    np.testing.assert_allclose(density, 0.0889099e-12, rtol=1e-6)  # docs/method.md §7, 20 km
    velocity = read.flfacts[nastran.FLFACT_VELOCITY].factors
    np.testing.assert_allclose(velocity, speeds / MM, rtol=1e-12)
    mach = np.asarray(read.flfacts[nastran.FLFACT_MACH].factors)
    np.testing.assert_allclose(mach, speeds / float(atmosphere.speed_of_sound_mps), rtol=1e-11)
    mkaero = np.concatenate([mk.machs for mk in read.mkaeros])
    assert np.array_equal(mkaero, mach)  # FLFACT Mach numbers are MKAERO1's, exactly
    paero = read.paeros[caeros[0].pid]
    pairs = np.asarray(read.aefacts[paero.lalpha].fractions).reshape(-1, 2)
    assert np.array_equal(pairs[:, 0], mach) and np.all(pairs[:, 1] == 0.0)
    aero = read.aero
    assert aero.cref == pytest.approx(config.geometry.chord_m / MM) and aero.rho_ref == 1.0
    assert read.params["LMODES"].values == [fc.n_modes]
    assert read.methods[nastran.EIGRL_SID].nd == config.modes.n_modes


def test_angle_of_attack_and_structure_only(wing, tmp_path):
    eq, config, _, _ = wing
    path = write_equivalent_deck(tmp_path / "aoa.bdf", eq, config, altitude_m=18000.0,
                                 aoa_rad=math.radians(4.0))
    read = read_bdf(path)
    paero = next(iter(read.paeros.values()))
    alphas = np.asarray(read.aefacts[paero.lalpha].fractions).reshape(-1, 2)[:, 1]
    np.testing.assert_allclose(alphas, 4.0)
    rho = read.flfacts[nastran.FLFACT_DENSITY].factors[0]
    assert rho == pytest.approx(float(standard_atmosphere(18000.0).density_kgm3) * 1e-12,
                                rel=1e-10)
    structure = write_equivalent_deck(tmp_path / "modes.bdf", eq, config, flutter=False)
    text = structure.read_text()
    assert "SOL 103" in text and "CAERO5" not in text and "FLUTTER" not in text
