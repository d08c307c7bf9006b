"""The Nastran deck of a user's structure at one morph position: its rod-equivalent model with
the modes (SOL 103), or with the SOL 145 flutter set-up of ``[model.aero]`` (docs/nastran.md,
"Nastran deck of the rod model"; docs/structure.md, "telewing run").

:func:`structural_model` turns a position (:class:`telewing.structure.model.StructureState`)
and its rod model (:class:`telewing.structure.chain.EquivalentSolution`) into a
:class:`~telewing.io.nastran.model.StructuralModel`: the continuum mesh at the position with
the deck's own GRID ids, the CONM2 masses, offset rods (extra GRIDs tied by MPC, as in the
wing's deck), and every support of the state: GRID PS and the SPC set, the MPC set, RBE2 and
RBE3 (as MPC rows, on the moved geometry), the pairs' ties and the ``[[model.guide]]`` DOFs
held at that position. :func:`flutter_set_up` gives the flutter set-up: the trapezoid's panels
(:func:`telewing.structure.flutter.aero_panels`), the spline points of
:func:`telewing.structure.flutter.flutter_basis`, the air state and the speeds and modes of
``[model.flutter]``. :func:`structure_deck` builds the deck with the wing's writer
(:func:`~telewing.io.nastran.deck.build_bdf`) and :func:`write_structure_deck` writes it
atomically.

Units: mm, t, s, N, MPa, whatever the source deck's ``units`` (the writer's cards are in that
system; stated in the deck's header).

The wing's strip cards take rectangular chordwise rows; a trapezoid's row is a CAERO5 too
(points 1 and 4 at the row's leading corners, chords X12 and X43 at the two ends), so the rows
are built on the planform mapped to chord fractions (:func:`chord_fraction_panels`: the same
strips, spline boxes, thickness integrals and angles) and each CAERO5 then gets its row's
points and chords (:func:`set_trapezoid_rows`).

Not exported by :mod:`telewing.io.nastran` (it reads :mod:`telewing.structure`, which reads
the bulk data through that package): ``from telewing.io.nastran.structure_deck import
write_structure_deck``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from ... import __version__
from ...aero.panels import AeroPanels, chordwise_stations
from ...aero.spline import spread_subset
from ...equivalence.rods import shifted_nodes
from ...fem.constraints import LinearConstraints, Prescribed
from ...flutter import merge_coincident_points
from ...structure.chain import EquivalentSolution, rod_interfaces
from ...structure.flutter import aero_panels, aero_planform, air_state, spline_points
from ...structure.model import StructureState
from ..files import write_atomic
from ..structure_files import position_tag
from .deck import build_bdf, deck_text
from .model import FLFACT_DENSITY, FlutterDeck, StructuralModel, offset_rod_sets, panel_flutter_deck
from .units import MM2_PER_M2, MM_PER_M, MPA_PER_PA, TMM3_PER_KGM3

#: The unit system of the deck (:data:`telewing.io.nastran.UNIT_SYSTEMS`): the writer's.
DECK_UNITS = "mm-t-s-N-MPa"
_COMPONENTS = "123456"


@dataclass(frozen=True)
class StructureDeck:
    """The deck of one position, in memory.

    Attributes
    ----------
    text : str
        The deck (MSC / NX Nastran SOL 145, or SOL 103 without ``[model.aero]``).
    model : StructuralModel
        What the deck's structure is (SI).
    flutter : FlutterDeck or None
        Its flutter set-up (SI; the trapezoid's panels).
    counts : dict of str to int
        Card counts of :func:`~telewing.io.nastran.deck.build_bdf` (``grids``,
        ``offset_grids``, ``elements``, ``rods``, ``spc1``, ``mpc``, ``conm2``; with flutter
        ``caero5``, ``strips``, ``spline1``).
    warnings : tuple of str
        What the deck does not represent of telewing's model (also in its header).
    """

    text: str
    model: StructuralModel
    flutter: FlutterDeck | None
    counts: dict
    warnings: tuple[str, ...]


def deck_constraints(constraints: LinearConstraints, dofmap) -> LinearConstraints:
    """A constraint's rows with the rotation coefficients per deck length unit (mm).

    Each row is homogeneous, sum a_i u_i = 0, with translations in m and rotations in rad
    (the lever arm of an RBE2 row is a coefficient of a rotation, in m). The writer writes the
    coefficients as they are and the deck's translations are in mm, so the row divided by the
    length unit (1e-3 m) is written: translation coefficients unchanged, rotation coefficients
    times 1000. A row of translations only (a tie, the wing's rows) is unchanged to the bit.

    Parameters
    ----------
    constraints : LinearConstraints
        Rows on ``dofmap``'s DOFs, SI.
    dofmap : DofMap

    Returns
    -------
    LinearConstraints
    """
    _, comp = dofmap.node_of_dof()
    scale = np.where(comp >= 3, MM_PER_M, 1.0)
    matrix = (sp.csr_matrix(constraints.matrix) @ sp.diags(scale)).tocsr()
    return LinearConstraints(matrix, np.asarray(constraints.slave_dofs, np.int64),
                             constraints.rhs)


def _support_names(state: StructureState) -> tuple[list[str], list[str]]:
    """Comment labels of the state's prescribed entries and constraints (their order in
    :meth:`telewing.structure.model.UserStructure.at_position`)."""
    s = state.structure.settings
    deck = "the source deck's supports: GRID PS" + (
        f", SPC set {s.spc_id}" if s.spc_id is not None else "")
    pnames = [deck]
    for i, g in enumerate(s.guides):
        lo = "" if not math.isfinite(g.min_m) else f"{1e3 * g.min_m:g} mm < "
        hi = "" if not math.isfinite(g.max_m) else f" < {1e3 * g.max_m:g} mm"
        comps = "".join(_COMPONENTS[c] for c in g.components)
        pnames.append(f"[[model.guide]] {i} ({g.node_set}): components {comps} of its nodes "
                      f"at {lo}{'xyz'[g.axis]}{hi} at this position")
    cnames = [("the source deck's " + (f"MPC set {s.mpc_id}, " if s.mpc_id is not None else "")
               + "RBE2 and RBE3 as MPC rows (dependent DOF first; rotation coefficients per mm)")]
    cnames += [f"tie of pair {p.name!r} along ({', '.join(f'{v:g}' for v in d)}): both sides "
               f"at every contact point of the overlap (mortar weighted)"
               for p in s.contact for d in p.tie_directions]
    return pnames, cnames


def structural_model(state: StructureState,
                     equivalent: EquivalentSolution) -> tuple[StructuralModel, tuple[str, ...]]:
    """The rod-equivalent model of a position as a :class:`StructuralModel` (module notes).

    Parameters
    ----------
    state : StructureState
        The structure at the position: mesh [m], DOF map, supports.
    equivalent : EquivalentSolution
        Its rod model at the same position: the rods of each pair and their parameters; the
        rod area is the identification's (``[model.identification] rod_area_mm2``).

    Returns
    -------
    (StructuralModel, tuple of str)
        The model and what it cannot carry (enforced SPC values, written as 0).

    Raises
    ------
    ValueError
        When ``equivalent`` belongs to another position.
    """
    if equivalent.position_m != state.position_m:
        raise ValueError(f"the rod model is at {1e3 * equivalent.position_m:g} mm, the state "
                         f"at {1e3 * state.position_m:g} mm")
    structure = state.structure
    s = structure.settings
    p = equivalent.parameters
    rod_nodes = shifted_nodes(state.mesh.nodes_m, rod_interfaces(state), p.gap_m)
    rods = offset_rod_sets(equivalent.rod_sets, [pair.name for pair in s.contact], rod_nodes,
                           p.youngs_modulus_pa, s.identification.area_m2)
    warnings = []
    enforced = sum(int(np.count_nonzero(np.asarray(x.values))) for x in state.prescribed)
    if enforced:
        warnings.append(f"{enforced} enforced SPC value(s) of the source deck are written as 0: "
                        f"modes and flutter (SOL 103 / 145) do not use them")
    prescribed = tuple(Prescribed(np.asarray(x.dofs, np.int64), np.zeros(np.size(x.dofs)))
                       for x in state.prescribed)
    constraints = tuple(deck_constraints(c, state.dofmap) for c in state.constraints)
    pnames, cnames = _support_names(state)
    masses = structure.bulk.point_masses
    return StructuralModel(
        state.mesh, state.dofmap, prescribed, constraints, rods, tuple(pnames), tuple(cnames),
        grid_ids=structure.bulk.grid_ids,
        point_masses=masses if masses.n_masses else None), tuple(warnings)


def spline_nodes(state: StructureState) -> tuple[np.ndarray, tuple[str, ...]]:
    """The nodes of the deck's SET1: the points of
    :func:`telewing.structure.flutter.flutter_basis` as structural nodes.

    ``spline_points(state)``, one node per point where telewing merges nodes of the same
    (x, y) (:func:`telewing.flutter.merge_coincident_points`: telewing takes their mean u_z,
    the deck the node nearest to the merged point), thinned to ``[model.flutter]
    spline_max_points`` as telewing thins them (:func:`telewing.aero.spline.spread_subset`).

    Returns
    -------
    (int ndarray, tuple of str)
        The nodes, ascending, and a warning when nodes were merged.
    """
    nodes = spline_points(state)
    xyz = state.mesh.nodes_m[nodes]
    points, _ = merge_coincident_points(xyz, np.zeros((nodes.size, 0)))
    _, nearest = cKDTree(xyz[:, :2]).query(points[:, :2])
    chosen = nodes[np.asarray(nearest, np.int64)]
    warnings = ()
    if points.shape[0] < nodes.size:
        warnings = (f"spline: {nodes.size} nodes at {points.shape[0]} distinct (x, y); telewing "
                    f"takes the mean u_z of the coincident ones, the SET1 one node of each",)
    cap = state.structure.settings.flutter.spline_max_points
    if points.shape[0] > cap:
        chosen = chosen[spread_subset(points, cap)]
    return np.sort(chosen), warnings


def mean_chord_m(planform) -> float:
    """The planform's mean geometric chord, area / span [m]: REFC of the deck (its reduced
    frequencies k = omega REFC / 2V)."""
    return float(planform.area_m2 / planform.span_m)


def flutter_set_up(state: StructureState,
                   equivalent: EquivalentSolution) -> tuple[FlutterDeck | None, tuple[str, ...]]:
    """The SOL 145 set-up of a position as telewing's flutter runs it
    (:func:`telewing.structure.flutter.structure_flutter`), or None without ``[model.aero]``.

    The panels of the planform at the position, the spline nodes of :func:`spline_nodes`, the
    air state of ``[model.aero]`` (altitude, or density and speed of sound), zero angle of
    attack, the speeds ``linspace(speed_min, speed_max, n_speeds)``, the first
    ``min([model.flutter] n_modes, modes computed)`` modes; REFC the mean geometric chord;
    MKAERO1 up to the rod model's highest frequency.

    Returns
    -------
    (FlutterDeck or None, tuple of str)
        The set-up and the spline's warning (:func:`spline_nodes`).
    """
    structure = state.structure
    s = structure.settings
    if s.aero is None:
        return None, ()
    cfg = s.flutter
    air = air_state(structure)
    nodes, warnings = spline_nodes(state)
    freqs = np.asarray(equivalent.modes.frequencies_hz, float)
    deck = panel_flutter_deck(
        cfg, aero_panels(structure, state.position_m), nodes,
        density_kgm3=air.density_kgm3, sound_speed_mps=air.sound_speed_mps,
        altitude_m=air.altitude_m, aoa_rad=0.0,
        reference_chord_m=mean_chord_m(aero_planform(structure, state.position_m)),
        n_modes=min(cfg.n_modes, freqs.size), max_frequency_hz=float(np.max(freqs)))
    return deck, warnings


def chord_fraction_panels(panels: AeroPanels, fractions, chord_m: float) -> AeroPanels:
    """The panels of a trapezoid mapped onto the rectangle x in [0, ``chord_m``]: panel (j, r)
    spans x from ``fractions[r]`` to ``fractions[r + 1]`` times ``chord_m`` between its own
    spanwise edges, on z = 0, with its own slopes (the rows the wing's strip cards take).

    Parameters
    ----------
    panels : AeroPanels
        ``n_span`` strips of ``n_chord`` panels
        (:func:`telewing.aero.panels.build_trapezoid_panels`).
    fractions : array_like, shape (n_chord + 1,)
        Chordwise panel edges as fractions of the local chord
        (:func:`telewing.aero.panels.chordwise_stations`).
    chord_m : float

    Returns
    -------
    AeroPanels
    """
    n_span, n_chord = panels.n_span, panels.n_chord
    xc = np.asarray(fractions, float)
    c = panels.corners_m.reshape(n_span, n_chord, 4, 3)
    x0 = np.broadcast_to(xc[:-1] * chord_m, (n_span, n_chord))
    x1 = np.broadcast_to(xc[1:] * chord_m, (n_span, n_chord))
    y0, y1 = c[:, :, 0, 1], c[:, :, 3, 1]
    z = np.zeros_like(y0)
    corners = np.stack([np.stack([x0, y0, z], -1), np.stack([x1, y0, z], -1),
                        np.stack([x1, y1, z], -1), np.stack([x0, y1, z], -1)], axis=2)
    return dataclasses.replace(
        panels, corners_m=corners.reshape(-1, 4, 3),
        centroids_m=corners.mean(axis=2).reshape(-1, 3),
        areas_m2=((x1 - x0) * (y1 - y0)).ravel())


def set_trapezoid_rows(bdf, panels: AeroPanels) -> int:
    """Give each CAERO5 of ``bdf`` (ascending ids: chordwise row 0, 1, ...) the points and
    chords of its row of ``panels`` [mm]: point 1 and X12 at the row's first strip edge, point
    4 and X43 at its last; the strips between follow linearly, as the panels do. Returns the
    number of rows."""
    n_span, n_chord = panels.n_span, panels.n_chord
    c = panels.corners_m.reshape(n_span, n_chord, 4, 3) * MM_PER_M
    cards = [bdf.caeros[eid] for eid in sorted(bdf.caeros)]
    if len(cards) != n_chord:
        raise ValueError(f"{len(cards)} CAERO5 cards for {n_chord} chordwise rows")
    for r, card in enumerate(cards):
        first, last = c[0, r], c[-1, r]
        card.p1 = np.array([float(v) for v in first[0]])
        card.x12 = float(first[1, 0] - first[0, 0])
        card.p4 = np.array([float(v) for v in last[3]])
        card.x43 = float(last[2, 0] - last[3, 0])
    return len(cards)


def _element_table(model: StructuralModel, structure) -> list[str]:
    """Header lines: the deck's element ids of each block (the writer numbers the elements
    from 1 in block order)."""
    lines = ["Element ids: the writer numbers the elements from 1 in block order (the source "
             "deck's EIDs per block below); GRID ids are the source deck's"]
    first = 1
    for block, eids in zip(model.mesh.blocks, structure.bulk.element_ids, strict=True):
        last = first + block.n_elements - 1
        ids = np.asarray(eids)
        source = (f"EIDs {ids[0]}-{ids[-1]}" if np.all(np.diff(ids) == 1)
                  else f"{ids.size} EIDs from {ids[0]} to {ids[-1]}, increasing")
        lines.append(f"  elements {first}-{last} = {block.name} ({block.kind}): the source's "
                     f"{source}")
        first = last + 1
    return lines


def _header(state: StructureState, equivalent: EquivalentSolution, model: StructuralModel,
            fdeck: FlutterDeck | None, warnings) -> list[str]:
    s = state.structure.settings
    p = equivalent.parameters
    n_offset = np.unique(np.concatenate([r.node_pairs[:, 0] for r in model.rods])).size \
        if model.rods else 0
    rods = ", ".join(f"{pair.name} {r.n_rods}" for pair, r in zip(s.contact,
                                                                    equivalent.rod_sets,
                                                                    strict=True))
    lines = [
        f"telewing {__version__}: rod-equivalent model of {s.bdf_path.name} at position "
        f"{1e3 * state.position_m:g} mm (docs/structure.md, docs/nastran.md 'Nastran deck of "
        f"the rod model')",
        f"Units: mm, tonne, s, N, MPa; density t/mm^3, velocity mm/s (PARAM VREF 1000: "
        f"velocities printed in m/s). The source deck is in {s.units}; this deck is in "
        f"{DECK_UNITS} (telewing's writer)",
        f"Rods identified at {1e3 * s.positions_m[0]:g} mm: E = "
        f"{p.youngs_modulus_pa * MPA_PER_PA:.9g} MPa, h = {p.gap_m * MM_PER_M:.9g} mm, alpha = "
        f"{p.length_coefficient:.9g}, A = {s.identification.area_m2 * MM2_PER_M2:g} mm^2, "
        f"massless; offset rods per pair: {rods}; their {n_offset} moving-side ends at x + h n "
        f"are GRIDs from {model.first_offset_id}, tied to their nodes by MPC",
        f"Point masses: {0 if model.point_masses is None else model.point_masses.n_masses} "
        f"CONM2 of the source deck",
        *_element_table(model, state.structure)]
    if fdeck is not None:
        a = s.aero
        air = (f"altitude {fdeck.altitude_m:g} m (USSA76 rho = {fdeck.density_kgm3:.6g} kg/m^3, "
               f"a = {fdeck.sound_speed_mps:.6g} m/s)" if math.isfinite(fdeck.altitude_m) else
               f"rho = {fdeck.density_kgm3:.6g} kg/m^3, a = {fdeck.sound_speed_mps:.6g} m/s "
               f"(given)")
        corners = np.round(aero_planform(state.structure, state.position_m).corners_m
                           * MM_PER_M, 6)
        lines += [f"Flutter: {air}, angle of attack 0, {fdeck.n_modes} modes, "
                  f"{fdeck.speeds_mps.size} speeds {fdeck.speeds_mps[0]:g}-"
                  f"{fdeck.speeds_mps[-1]:g} m/s, PK on matched points; planform points 1-4 "
                  f"{corners.tolist()} mm, {fdeck.panels.n_span} x {fdeck.panels.n_chord} "
                  f"panels ({a.airfoil}); REFC = mean chord {fdeck.reference_chord_m * MM_PER_M:g}"
                  f" mm", *[f"WARNING not represented: {w}" for w in fdeck.not_represented]]
    return lines + [f"WARNING: {w}" for w in warnings]


def structure_deck(state: StructureState, equivalent: EquivalentSolution) -> StructureDeck:
    """The deck of one position (module notes), in memory.

    Parameters
    ----------
    state : StructureState
    equivalent : EquivalentSolution
        The rod model at ``state``'s position.

    Returns
    -------
    StructureDeck
    """
    s = state.structure.settings
    model, warnings = structural_model(state, equivalent)
    fdeck, spline_warnings = flutter_set_up(state, equivalent)
    warnings += spline_warnings
    built = None
    if fdeck is not None:
        built = dataclasses.replace(fdeck, panels=chord_fraction_panels(
            fdeck.panels, chordwise_stations(fdeck.panels.n_chord, s.flutter.chordwise_spacing),
            fdeck.reference_chord_m))
    title = f"telewing rod model {s.bdf_path.stem} p = {1e3 * state.position_m:g} mm"
    bdf, counts = build_bdf(model, s.n_modes, built, title=title)
    if fdeck is not None:
        set_trapezoid_rows(bdf, fdeck.panels)
        air = (f"USSA76 at {fdeck.altitude_m:g} m" if math.isfinite(fdeck.altitude_m)
               else "given in [model.aero]")
        bdf.aero.comment = ("AERO: REFC = the planform's mean geometric chord [mm]; RHOREF = "
                            "1 t/mm^3, so the FLFACT densities are absolute [t/mm^3]")
        bdf.flfacts[FLFACT_DENSITY].comment = (
            f"density [t/mm^3] = {fdeck.density_kgm3:.9g} kg/m^3 x {TMM3_PER_KGM3:g}, {air}")
    header = _header(state, equivalent, model, fdeck, warnings)
    return StructureDeck(deck_text(bdf, header), model, fdeck, counts, tuple(warnings))


def structure_deck_name(position_m: float) -> str:
    """The file name of a position's deck: ``equivalent_p<mm>.bdf`` (the position tag of
    :func:`telewing.io.structure_files.position_tag`)."""
    return f"equivalent_{position_tag(position_m)}.bdf"


def write_structure_deck(path, state: StructureState, equivalent: EquivalentSolution) -> Path:
    """Write the deck of one position (:func:`structure_deck`) atomically; returns the path
    (its directory must exist)."""
    return write_atomic(Path(path), structure_deck(state, equivalent).text)
