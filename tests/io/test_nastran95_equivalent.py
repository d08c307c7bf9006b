"""The NASTRAN-95 deck of a morph state, without the executable (telewing.io.nastran.equivalent;
docs/nastran.md, "The study's NASTRAN-95 deck"): the two routes (the exact modal reduction of
the flutter basis, telewing's assembled matrices), the K method about telewing's flutter point
or over the whole sweep (then more than 100 loops and the rigid format's loop alter), the tape
beside the deck, and the errors."""

import dataclasses

import numpy as np
import pytest

from small_wing import MESH
from telewing.aero.atmosphere import standard_atmosphere
from telewing.config import config_from_dict
from telewing.equivalence.rods import RodParameters
from telewing.equivalence.wing import build_equivalent_model, equivalent_modes
from telewing.flutter.wing import spline_nodes, wing_modal_basis
from telewing.study.stages import mesh_stage

pytestmark = pytest.mark.optional("pynastran")

#: The tests' coarsened wing (tests/small_wing.py) with few spline points: the deck is small.
SMALL = {"mesh": MESH,
         "modes": {"n_modes": 10}, "flutter": {"n_speeds": 20, "spline_max_points": 60}}


@pytest.fixture(scope="module")
def state():
    config = config_from_dict(SMALL)
    model = mesh_stage(config.wing_settings()).at_extension(1.0)
    eq = build_equivalent_model(model, RodParameters(7412.85e6, 0.25e-3, 4.14),
                                config.supports.support_settings())
    modes = equivalent_modes(eq, config.modes.n_modes)
    fc = config.flutter
    basis = wing_modal_basis(eq.model, eq.dofmap, modes, fc.n_modes, 0.0, fc.spline_max_points)
    return config, eq, basis


def fields(lines, name):
    """The small-field (8-column) values of the card ``name`` with its continuations."""
    i = next(i for i, line in enumerate(lines) if line.startswith(name))

    def split(line):
        return [line[c:c + 8].strip() for c in range(8, 72, 8) if line[c:c + 8].strip()]

    values = split(lines[i])
    for line in lines[i + 1:]:
        if line[:1] != "+":
            break
        values += split(line)
    return values


def test_modal_route_about_telewings_flutter_point(state, tmp_path):
    from telewing.io.nastran import write_equivalent_deck
    from telewing.io.nastran.equivalent import (
        MACH_SPREAD,
        N_REDUCED_FREQUENCIES,
        TAPE_SUFFIX,
    )
    from telewing.io.nastran.matrices import read_output4

    config, eq, basis = state
    path = write_equivalent_deck(tmp_path / "reference_e1000.dat", eq, config,
                                 dialect="nastran95", structure="modal", basis=basis,
                                 flutter_point=(3100.0, 29.0))
    tape = path.with_suffix(TAPE_SUFFIX)
    lines = path.read_text().splitlines()
    assert lines[:5] == ["NASTRAN BANDIT=-1", "ID    TELEWING,DECK", "APP   AERO", "SOL   10,0",
                         "TIME  600"]
    assert "INPUTT4  /KGG,MGG,,,/-1/15 $" in lines and "REPT" not in "\n".join(lines)
    assert any(f"on {tape.name} (INPUTT4, unit 15" in line for line in lines)
    assert any(line.startswith("EIGR*") and " INV " in line for line in lines)
    # the K method about the point: Mach V/a x (1 -+ 6 %), 33 reduced frequencies
    a = float(standard_atmosphere(20000.0).speed_of_sound_mps)
    machs = [float(v) for v in fields(lines, "FLFACT        32")[1:]]
    # (printed in eight columns: six or seven digits)
    assert machs == pytest.approx(3100.0 / a * np.array([1 - MACH_SPREAD, 1, 1 + MACH_SPREAD]),
                                  rel=1e-6)
    ks = [float(v) for v in fields(lines, "FLFACT        33")[1:]]
    k_f = 2 * np.pi * 29.0 * 0.5 * config.geometry.chord_m / 3100.0
    assert len(ks) == N_REDUCED_FREQUENCIES
    assert ks[0] == pytest.approx(1.5 * k_f, rel=1e-4) and ks[-1] == pytest.approx(0.7 * k_f,
                                                                                   rel=1e-4)
    # the spline on every point of the reduction: GRIDs 1 ... n, the basis's points
    n = basis.points_m.shape[0]
    assert n == spline_nodes(eq.model, 60).size
    set1 = [int(v) for v in fields(lines, "SET1")[1:] if v != "THRU"]
    assert set1 in ([1, n], list(range(1, n + 1)))
    # the tape: K and M on the points' u_z (six g-set rows per GRID)
    mats = read_output4(tape)
    assert mats["KGG"].shape == mats["MGG"].shape == (6 * n, 6 * n)


def test_whole_sweep_without_a_flutter_point_has_more_than_100_loops(state):
    from telewing.io.nastran import equivalent_nastran95_deck
    from telewing.io.nastran.flutter_cards import K_METHOD_DEFAULT_VALUES

    config, eq, basis = state
    deck = equivalent_nastran95_deck(eq, config, structure="modal", basis=basis,
                                     frequencies_hz=basis.frequencies_hz)
    assert deck.n_loops == config.flutter.n_speeds * K_METHOD_DEFAULT_VALUES > 100
    a = float(standard_atmosphere(20000.0).speed_of_sound_mps)
    speeds = np.linspace(config.flutter.speed_min_mps, config.flutter.speed_max_mps, 20)
    assert deck.machs == pytest.approx(speeds / a)
    lines = deck.text.splitlines()
    assert lines[lines.index("CEND") - 3:lines.index("CEND")] == [
        "DELETE   REPT $", f"REPT     LOOPTOP,{deck.n_loops} $", "ENDALTER"]


def test_matrix_route_and_the_errors(state):
    from telewing.io.nastran import equivalent_nastran95_deck

    config, eq, basis = state
    deck = equivalent_nastran95_deck(eq, config, structure="matrices",
                                     flutter_point=(3100.0, 29.0))
    lines = deck.text.splitlines()
    assert "DIAG  43" in lines and any(line.startswith("EIGR*") and " FEER " in line
                                       for line in lines)
    assert sum(line.startswith("MPC*") for line in lines) > 0
    assert deck.n_spline_points == basis.points_m.shape[0] and deck.n_loops == 99
    with pytest.raises(ValueError, match="needs the state's flutter basis"):
        equivalent_nastran95_deck(eq, config, structure="modal")
    with pytest.raises(ValueError, match="needs the equivalent model with its matrices"):
        equivalent_nastran95_deck(dataclasses.replace(eq, k=None), config,
                                  structure="matrices")
    with pytest.raises(ValueError, match="structure must be one of"):
        equivalent_nastran95_deck(eq, config, structure="elements")
