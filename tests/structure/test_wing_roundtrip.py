"""The round trip of issue 17 (docs/structure.md, "Round trip of the built-in wing"): the coarse
wing at the reference extension (Config()'s extension_min, 1000 mm), written by telewing's deck
writer with its sets (add_set_cards), read back and described as a user's structure — its
contact pairs (with the chordwise tie as the pairs' tangential tie), its moving part (node set
"wing", along +Y), the deck's supports (SPC: clamp and the mid-plane guide; MPC: the mean
spanwise lock), the 1 Pa lower-skin pressure on the written BSURF and the focus SET1 — goes
through telewing.structure and gives the built-in path's contact reference (static and loaded
modes), the same identified rods with the same seed, and the same flutter point."""

import warnings

import numpy as np
import pytest

from telewing.config import Config, FlutterConfig
from telewing.contact.reference import build_reference_model, reference_modes, reference_static
from telewing.equivalence.pso import PSOSettings
from telewing.equivalence.rods import RodParameters, generate_rods, shifted_nodes
from telewing.equivalence.wing import (
    IdentificationSettings,
    build_equivalent_model,
    equivalent_modes,
    identify_wing,
)
from telewing.flutter.wing import exposed_planform, wing_modal_basis
from telewing.geometry.model import MIDPLANE_TOL_M
from telewing.geometry.wing_mesh import build_wing_mesh
from telewing.io.nastran import (
    MPC_SID,
    SPC_SID,
    StructuralModel,
    add_set_cards,
    build_bdf,
    deck_text,
    read_bulk_data,
)
from telewing.structure import (
    build_structure,
    contact_reference,
    equivalent_solution,
    identify_structure,
    model_settings_from_toml,
    rod_interfaces,
    structure_flutter,
)
from telewing.study.flutter_stage import flutter_point

pytestmark = [pytest.mark.optional("pynastran"), pytest.mark.slow]

N_MODES = 10
# large enough that the best point is not the box corner, which any path reaches (a 6 x 3 swarm
# stopped there): with h and alpha inside the box, equal parameters test the fitness values
# along the whole swarm (measured: E on its upper bound, h = 0.992 mm, alpha = 7.25)
SWARM = PSOSettings(n_particles=20, n_iterations=10, seed=0)
FLUTTER = FlutterConfig(n_modes=6, n_span_panels=20, n_chord_panels=8, speed_min_mps=600.0,
                        speed_max_mps=3000.0, n_speeds=25)
ALTITUDE_M = 10000.0


def _wing_table(faces, nodes, positions_mm):
    """The [model] table of the wing's deck (its written face and node set keys)."""
    return {
        "bdf": "wing.bdf", "units": "mm-t-s-N-MPa", "ignore": ["EIGRL"],
        "spc": SPC_SID, "mpc": MPC_SID, "positions_mm": positions_mm,
        "load": {"pressure_pa": 1.0, "surface": faces["lower_skin"]},
        "focus": nodes["focus"], "n_modes": N_MODES, "base_state": "loaded",
        "contact": [{"name": key, "slave": faces[f"contact_{key}_wing"],
                     "master": faces[f"contact_{key}_middle"], "moving_side": "slave",
                     "tie": [[1.0, 0.0, 0.0]]} for key in ("upper", "lower")],
        "moving": [{"nodes": nodes["wing"], "direction": [0.0, 1.0, 0.0]}],
    }


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    config = Config()
    e = config.geometry.extension_min_m
    wing = build_wing_mesh(config.wing_settings()).at_extension(e)
    ref = build_reference_model(wing, config.supports.support_settings())
    # the supports the deck carries: clamp + guide (SPC), the mean spanwise lock (MPC); the
    # chordwise tie is built on the contact pairing, so the user settings carry it (tie)
    lock = ref.supports.constraints[-1]
    assert lock.n_rows == 1 and len(ref.supports.constraints) == 3
    model = StructuralModel(wing.mesh, ref.dofmap, tuple(ref.supports.prescribed), (lock,))
    bdf, _ = build_bdf(model, N_MODES)
    written = add_set_cards(bdf, model, wing.mesh.node_sets, wing.face_sets)
    folder = tmp_path_factory.mktemp("wing_user")
    (folder / "wing.bdf").write_text(deck_text(bdf, ["units: mm, t, s, N, MPa"]))
    f, n = written.face_sets, written.node_sets
    table = {**_wing_table(f, n, [0.0]),
             "identification": {"n_particles": SWARM.n_particles,
                                "n_iterations": SWARM.n_iterations, "seed": SWARM.seed}}
    planform = exposed_planform(config.geometry, e)
    corners = [[planform.x_le_m, planform.span_start_m, 0.0],
               [planform.x_le_m + planform.chord_m, planform.span_start_m, 0.0],
               [planform.x_le_m + planform.chord_m, planform.span_end_m, 0.0],
               [planform.x_le_m, planform.span_end_m, 0.0]]
    table["aero"] = {"corners_mm": (1e3 * np.array(corners)).tolist(), "airfoil": "0012",
                     "n_chord": FLUTTER.n_chord_panels, "n_span": FLUTTER.n_span_panels,
                     "spline_nodes": n["outside_fuselage_upper_skin"],
                     "altitude_m": ALTITUDE_M}
    table["flutter"] = {k: getattr(FLUTTER, k) for k in (
        "n_modes", "speed_min_mps", "speed_max_mps", "n_speeds")}
    settings = model_settings_from_toml(table, folder)
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        bulk = read_bulk_data(settings.bdf_path, settings.units, ignore=settings.ignore)
    state = build_structure(bulk, settings).at_position(0.0)
    return wing, ref, state, planform


@pytest.fixture(scope="module")
def references(both):
    wing, ref, state, _ = both
    static = reference_static(ref)
    modes = reference_modes(ref, N_MODES, base_state=static)
    return static, modes, contact_reference(state)


def test_user_path_gives_the_built_in_contact_reference(both, references):
    _, ref, state, _ = both
    static, modes, user = references
    assert state.dofmap.n_dofs == ref.dofmap.n_dofs
    # the same contact state: closed points per interface
    closed = [int(s.closed.sum()) for s in static.interfaces]
    assert [int(s.closed.sum()) for s in user.static.interfaces] == closed
    assert min(closed) > 0
    u0 = np.abs(static.u[ref.dofmap.index[:, :3]]).max()
    u1 = np.abs(user.static.u[state.dofmap.index[:, :3]]).max()
    assert abs(u1 / u0 - 1.0) < 1e-9, (u0, u1)  # measured 1.9e-12
    assert 5.0 < modes.frequencies_hz[0] < modes.frequencies_hz[-1] < 500.0
    np.testing.assert_allclose(user.modes.frequencies_hz, modes.frequencies_hz, rtol=1e-9)
    print("max rel. frequency difference",
          np.abs(user.modes.frequencies_hz / modes.frequencies_hz - 1).max())


def test_user_path_identifies_the_same_rods(both, references):
    _, ref, state, _ = both
    static, _, user = references
    built_in = identify_wing(ref, static.u, IdentificationSettings(pso=SWARM))
    mine = identify_structure(state, user)
    a, b = built_in.parameters, mine.parameters
    print("identified", a, b)
    np.testing.assert_allclose([b.youngs_modulus_pa, b.gap_m], [a.youngs_modulus_pa, a.gap_m],
                               rtol=1e-9)
    assert abs(mine.fitness - built_in.fitness) < 1e-9
    # alpha only sets the longest rod: between two node distances the fitness is flat in it
    # (docs/equivalence.md), and which particle on that plateau is the best is decided by the
    # last bits (a full test run gave alpha = 7.2321 on one path and 7.2531 on the other). The
    # same rods: both parameter sets select the same node pairs on the user structure.
    interfaces = rod_interfaces(state)
    nodes = shifted_nodes(state.mesh.nodes_m, interfaces, b.gap_m)
    for itf in interfaces:
        pairs = [generate_rods(nodes, itf, p.gap_m, p.length_coefficient).node_pairs
                 for p in (a, b)]
        assert pairs[0].shape[0] > 0
        assert sorted(map(tuple, pairs[0].tolist())) == sorted(map(tuple, pairs[1].tolist()))
    box = IdentificationSettings().bounds
    for value, (lo, hi) in ((a.gap_m, box.gap_m), (a.length_coefficient, box.length_coefficient)):
        assert lo + 1e-3 * (hi - lo) < value < hi - 1e-3 * (hi - lo), a  # inside the box
    assert np.all(np.diff(mine.history) >= 0.0) and mine.history[-1] > mine.history[0]


def test_user_path_gives_the_same_flutter_point(both):
    wing, _, state, planform = both
    params = RodParameters(7412.85e6, 0.25e-3, 4.14)  # the published rods (docs/method.md §5)
    eq = build_equivalent_model(wing, params)
    modes = equivalent_modes(eq, N_MODES)
    basis = wing_modal_basis(wing, eq.dofmap, modes)
    built_in = flutter_point(basis, planform, ALTITUDE_M, 0.0, FLUTTER)
    user_modes = equivalent_solution(state, params).modes
    np.testing.assert_allclose(user_modes.frequencies_hz, modes.frequencies_hz, rtol=1e-9)
    mine = structure_flutter(state, user_modes)
    assert built_in.points.has_flutter and mine.points.has_flutter
    print("flutter", built_in.points.flutter_speed_mps, mine.points.flutter_speed_mps)
    assert abs(mine.points.flutter_speed_mps / built_in.points.flutter_speed_mps - 1) < 1e-7
    assert abs(mine.points.flutter_frequency_hz / built_in.points.flutter_frequency_hz
               - 1) < 1e-7


@pytest.fixture(scope="module")
def guided(tmp_path_factory):
    """The wing's deck with only the clamp in its SPC set; the chordwise guide inside the
    fuselage as a [[model.guide]] (u_X = 0 on the wing's mid-plane nodes with Y < 0), so that it
    stays in place while the wing slides: the user structure at position 500 mm must be the
    built-in wing at e = 1500 mm."""
    config = Config()
    e0 = config.geometry.extension_min_m
    wing = build_wing_mesh(config.wing_settings())
    at0 = wing.at_extension(e0)
    ref0 = build_reference_model(at0, config.supports.support_settings())
    clamp, guide = ref0.supports.prescribed
    lock = ref0.supports.constraints[-1]
    model = StructuralModel(at0.mesh, ref0.dofmap, (clamp,), (lock,))
    bdf, _ = build_bdf(model, N_MODES)
    wing_nodes = at0.mesh.nodes_m[: at0.n_wing_nodes]
    midplane = np.flatnonzero(np.abs(wing_nodes[:, 2]) <= MIDPLANE_TOL_M)
    assert np.isin(ref0.dofmap.dofs(at0.mesh.node_sets["midplane_guide"], [0]), guide.dofs).all()
    written = add_set_cards(bdf, model, {**at0.mesh.node_sets, "wing_midplane": midplane},
                            at0.face_sets)
    folder = tmp_path_factory.mktemp("wing_guided")
    (folder / "wing.bdf").write_text(deck_text(bdf, ["units: mm, t, s, N, MPa"]))
    f, n = written.face_sets, written.node_sets
    table = {**_wing_table(f, n, [0.0, 500.0]),
             "guide": [{"nodes": n["wing_midplane"], "components": "1", "axis": "y",
                        "max_mm": 0.0}]}
    settings = model_settings_from_toml(table, folder)
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        bulk = read_bulk_data(settings.bdf_path, settings.units, ignore=settings.ignore)
    return wing, config, build_structure(bulk, settings)


def test_a_guide_stays_in_place_while_the_wing_slides(guided):
    wing, config, structure = guided
    e = config.geometry.extension_min_m + 0.5
    built = wing.at_extension(e)
    ref = build_reference_model(built, config.supports.support_settings())
    state = structure.at_position(0.5)
    # the guide holds exactly the built-in guide's DOFs at this extension (fewer than at 1000)
    expected = ref.dofmap.dofs(built.mesh.node_sets["midplane_guide"], [0])
    held = state.prescribed[1].dofs
    assert np.array_equal(np.sort(held), np.sort(expected)) and held.size > 0
    assert held.size < structure.at_position(0.0).prescribed[1].dofs.size
    static = reference_static(ref)
    modes = reference_modes(ref, N_MODES, base_state=static)
    user = contact_reference(state)
    assert [int(s.closed.sum()) for s in user.static.interfaces] == \
        [int(s.closed.sum()) for s in static.interfaces]
    # measured: 1.0e-9 of the largest displacement here (1.9e-12 at position 0, first test);
    # the frequencies agree to 1e-9
    np.testing.assert_allclose(user.static.u, static.u, rtol=0,
                               atol=1e-8 * np.abs(static.u).max())
    np.testing.assert_allclose(user.modes.frequencies_hz, modes.frequencies_hz, rtol=1e-9)
