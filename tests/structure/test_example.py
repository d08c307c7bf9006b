"""The sliding-plate example (examples/sliding_plate, docs/structure.md "Example"): the chain
end to end against expected.json, and the physics of its contact reference — the static
solution in equilibrium with its contact pressures and supports, the slider sliding freely along
its travel (only the actuator, an MPC, holds it along Y; the frictionless contact transmits
nothing tangential to the clamped channel)."""

import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from telewing.contact.reference import loaded_static
from telewing.structure import contact_reference, load_structure_settings, read_structure
from telewing.structure.chain import run_chain

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "sliding_plate"


@pytest.fixture(scope="module")
def structure():
    return read_structure(load_structure_settings(EXAMPLE / "study.toml"))


@pytest.fixture(scope="module")
def chain(structure):
    t0 = time.perf_counter()
    result = run_chain(structure)
    return result, time.perf_counter() - t0


def test_the_example_is_small(structure):
    assert 2000 < structure.dofmap.n_dofs < 5000  # 3414


def test_the_deck_is_what_make_deck_writes(tmp_path, monkeypatch):
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_deck", EXAMPLE / "make_deck.py")
    make_deck = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(make_deck)
    monkeypatch.setattr(make_deck, "DECK", tmp_path / "deck.bdf")
    assert make_deck.main().read_text() == (EXAMPLE / "plate_in_channel.bdf").read_text()


def test_the_chain_gives_the_expected_figures(chain):
    result, seconds = chain
    got = result.summary()
    want = json.loads((EXAMPLE / "expected.json").read_text())
    print(f"chain {seconds:.1f} s")
    # exact: contact states, classes, rod counts, notes
    assert got["reference"]["n_closed"] == want["reference"]["n_closed"]
    assert got["reference"]["classes"] == want["reference"]["classes"]
    assert got["notes"] == want["notes"]
    # the contact reference and the modes: direct and Lanczos solves, round-off only
    np.testing.assert_allclose(got["reference"]["max_displacement_mm"],
                               want["reference"]["max_displacement_mm"], rtol=1e-6)
    np.testing.assert_allclose(got["reference"]["frequencies_hz"],
                               want["reference"]["frequencies_hz"], rtol=1e-6)
    # the swarm with the same seed: the same particles, the same best
    for key in ("youngs_modulus_mpa", "gap_mm", "length_coefficient"):
        np.testing.assert_allclose(got["identification"][key], want["identification"][key],
                                   rtol=1e-6, err_msg=key)
    np.testing.assert_allclose(got["identification"]["fitness"],
                               want["identification"]["fitness"], rtol=1e-9)
    for key, value in want["correlation"].items():
        np.testing.assert_allclose(got["correlation"][key], value, rtol=1e-6, err_msg=key)
    assert len(got["positions"]) == len(want["positions"]) == 3
    for g, w in zip(got["positions"], want["positions"], strict=True):
        assert g["position_mm"] == w["position_mm"]
        assert g["n_rods"] == w["n_rods"] and g["classes"] == w["classes"]
        np.testing.assert_allclose(g["frequencies_hz"], w["frequencies_hz"], rtol=1e-6)
        # the refined crossing (bisection on the damping, docs/aero_flutter.md)
        assert w["flutter_speed_mps"] is not None
        np.testing.assert_allclose(g["flutter_speed_mps"], w["flutter_speed_mps"], rtol=1e-6)
        np.testing.assert_allclose(g["flutter_frequency_hz"], w["flutter_frequency_hz"],
                                   rtol=1e-6)


def test_the_rods_checked_against_the_contact_at_every_other_position(chain, structure):
    """The rods identified at 0 mm against the contact reference solved at 40 and 80 mm
    (expected.json ``checks``): the static case holds (0.22 / 0.26 %), the second bending
    drifts away (+2.20 / +4.52 %, 1.36 % at 0 mm) as the slider's overlap shortens."""
    from telewing.structure.chain import check_position

    result, _ = chain
    got = result.summary()["checks"]
    want = json.loads((EXAMPLE / "expected.json").read_text())["checks"]
    assert [c["position_mm"] for c in got] == [c["position_mm"] for c in want] == [40.0, 80.0]
    for g, w in zip(got, want, strict=True):
        assert g["n_rods"] == w["n_rods"] and g["bounds_missed"] == w["bounds_missed"]
        for key, value in w.items():
            if isinstance(value, float) or key == "closed_fraction":
                np.testing.assert_allclose(g[key], value, rtol=1e-6, err_msg=key)
    # the check at the identified position is the identification's own correlation: the same
    # contact solve, the same rod model
    state0 = structure.at_position(0.0)
    at0 = check_position(state0, result.states[0])
    for key, value in result.correlation.summary().items():
        np.testing.assert_allclose(at0.correlation.summary()[key], value, rtol=1e-9,
                                   atol=1e-12, err_msg=key)
    assert at0.closed_fraction == tuple(float(np.mean(s.closed))
                                        for s in result.reference.static.interfaces)
    # the contact reference's own modes flown: 1776.3 / 1728.0 / 1697.0 m/s (the rods:
    # 1764.0 / 1707.1 / 1684.5, -0.70 / -1.21 / -0.74 %; 12 modes of each)
    flown = result.summary()["reference_flutter"]
    wanted = json.loads((EXAMPLE / "expected.json").read_text())["reference_flutter"]
    assert [f["position_mm"] for f in flown] == [0.0, 40.0, 80.0]
    for g, w in zip(flown, wanted, strict=True):
        for key in ("flutter_speed_mps", "flutter_frequency_hz"):
            np.testing.assert_allclose(g[key], w[key], rtol=1e-6, err_msg=key)
    # what it shows: the static case holds everywhere, the modes drift with the position
    errors = [result.correlation.summary()["max_abs_frequency_error_percent"]]
    errors += [c["max_abs_frequency_error_percent"] for c in got]
    assert np.all(np.diff(errors) > 0.0) and max(c["max_static_error_percent"]
                                                  for c in got) < 1.0


def test_the_plate_softens_and_flutters_earlier_as_it_slides_out(chain):
    result, _ = chain
    first = [s.modes.frequencies_hz[0] for s in result.states]
    speeds = [f.points.flutter_speed_mps for f in result.flutter]
    assert np.all(np.diff(first) < 0.0) and np.all(np.diff(speeds) < 0.0)
    # the identified rods reproduce the reference: static and modes
    c = result.correlation.summary()
    assert c["max_static_error_percent"] < 1.0 and c["min_paired_mac"] > 0.99


def _contact_forces(state, solution) -> np.ndarray:
    """Global contact forces (n_dofs,) [N] from the solution's pressures: -p_j D_j n on the
    slave node j, + sum_j p_j M_jl n on the master node l."""
    f = np.zeros(state.dofmap.n_dofs)
    idx = state.dofmap.index
    for c, s in zip(state.couplings.values(), solution.interfaces, strict=True):
        on_slave = s.pressure_pa * c.d  # [N]
        on_master = c.m.T @ s.pressure_pa  # [N]
        for k in range(3):
            np.add.at(f, idx[c.slave_nodes, k], -on_slave * c.normal[k])
            np.add.at(f, idx[c.master_nodes, k], on_master * c.normal[k])
    return f


def _support_dofs(state) -> np.ndarray:
    """DOFs that a support acts on: prescribed DOFs and every DOF of the deck's MPC rows."""
    fixed = np.concatenate([p.dofs for p in state.prescribed])
    deck_rows = state.constraints[0]  # the deck's MPC and RBE rows (the ties follow)
    return np.unique(np.concatenate([fixed, deck_rows.matrix.tocoo().col]))


def test_static_contact_solution_is_in_equilibrium(structure):
    state = structure.at_position(0.0)
    ref = contact_reference(state)
    u, f = ref.static.u, state.f
    r = state.k @ u - f - _contact_forces(state, ref.static)
    support = np.zeros(state.dofmap.n_dofs, bool)
    support[_support_dofs(state)] = True
    scale = np.abs(f).max()
    # every DOF without a support: internal forces = load + contact forces
    assert np.abs(r[~support]).max() < 1e-8 * scale, np.abs(r[~support]).max() / scale
    # the supports' reactions balance the load, per direction
    idx = state.dofmap.index
    for k in range(3):
        dofs = idx[:, k][idx[:, k] >= 0]
        total = f[dofs].sum()
        reaction = r[dofs][support[dofs]].sum()
        assert abs(reaction + total) < 1e-8 * np.abs(f).sum(), (k, reaction, total)
    assert f[idx[:, 2][idx[:, 2] >= 0]].sum() > 0.0  # the pressure pushes up
    pressures = np.concatenate([s.pressure_pa for s in ref.static.interfaces])
    assert pressures.min() >= 0.0 and pressures.max() > 0.0  # no tension, some contact


@pytest.mark.parametrize("position_mm", [0.0, 80.0])
def test_the_slider_slides_freely_along_its_travel(structure, position_mm):
    state = structure.at_position(1e-3 * position_mm)
    idx = state.dofmap.index
    tip = np.flatnonzero(np.isclose(state.mesh.nodes_m[:, 1],
                                    state.mesh.nodes_m[:, 1].max()))
    pull = np.zeros(state.dofmap.n_dofs)
    pull[idx[tip, 1]] = 10.0  # 10 N per tip node along the travel (+Y)
    # with the pressure that keeps the slider pressed on the jaws (a pure pull opens every
    # contact point: the slider would float across the channel, nothing holds it along Z)
    f = state.f + pull
    sol = loaded_static(state.k, f, state.dofmap, list(state.couplings.values()),
                        state.prescribed, state.constraints, nodes_m=state.mesh.nodes_m)
    r = state.k @ sol.u - f - _contact_forces(state, sol)
    load = pull.sum()
    assert abs(f[idx[:, 1]].sum() - load) < 1e-12 * load
    channel = structure.fixed_nodes
    clamp_y = r[idx[channel, 1]].sum()
    lock_y = r[idx[structure.moving_nodes, 1]].sum()
    # nothing along Y reaches the channel (frictionless); the actuator takes all of it
    assert abs(clamp_y) < 1e-8 * load, clamp_y
    assert abs(lock_y + load) < 1e-8 * load, lock_y
    # without the actuator nothing holds the slider along Y
    settings = replace(structure.settings, mpc_id=None)
    free = replace(structure, settings=settings).at_position(1e-3 * position_mm)
    with pytest.raises(ValueError, match="not held by its supports"):
        loaded_static(free.k, f, free.dofmap, list(free.couplings.values()), free.prescribed,
                      free.constraints, nodes_m=free.mesh.nodes_m)
