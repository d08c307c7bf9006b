"""The flutter of a user's structure at one morph position (docs/structure.md, docs/method.md §7).

The aerodynamic surface is a rectangular planform in the XY plane (flow along +X; the panels
flat, zero thickness and camber slopes, or with a NACA 4-digit section's slopes), given by four
corner points or taken from the deck's CAERO5;
with ``moves`` it travels with the first moving part. The modes enter through the flutter API
for any modal model (docs/aero_flutter.md, "Flutter of any modal model"): a
:class:`telewing.flutter.ModalBasis` of the Z displacements at the spline points (the moving
part's shell nodes over the planform, coincident (x, y) merged; the infinite plate spline of
:func:`telewing.aero.gaf.piston_aerodynamics` carries them to the panels), the air state of
:func:`telewing.aero.flight.flight_condition`, :func:`telewing.flutter.flutter_system`, the
method of ``[model.flutter]`` and the flutter points with their refinement.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..aero.flight import FlightCondition, flight_condition
from ..aero.panels import AeroPanels, build_panels
from ..aero.piston import PistonTheory
from ..aero.spline import spread_subset
from ..fem.modal import ModalSolution
from ..flutter import (
    FlutterPoints,
    FlutterResult,
    ModalBasis,
    find_flutter_points,
    flutter_method,
    flutter_system,
    merge_coincident_points,
    refine_flutter_points,
)
from .model import StructureState, UserStructure

#: Tolerance of the planform's rectangle checks and of "over the planform" [m].
PLANFORM_TOL_M = 1e-9


@dataclass(frozen=True, eq=False)
class StructureFlutter:
    """The flutter analysis of one position.

    Attributes
    ----------
    position_m : float
    basis : ModalBasis
        Points (n_points, 3) [m], w (n_points, n_modes) [m per unit modal coordinate].
    panels : AeroPanels
    condition : FlightCondition
    result : FlutterResult
        The speed sweep.
    points : FlutterPoints
        Crossings and the flutter point (``points.flutter_speed_mps`` [m/s], None if none).
    warnings : tuple of str
        Validity warnings of the aerodynamics and of the solvers, reported not raised.
    """

    position_m: float
    basis: ModalBasis
    panels: AeroPanels
    condition: FlightCondition
    result: FlutterResult
    points: FlutterPoints
    warnings: tuple[str, ...]


def _flat(x_c):
    """A flat plate's slopes: zero thickness and camber slope at every chord station."""
    z = np.zeros_like(np.asarray(x_c, dtype=float))
    return z, z


def planform_corners(structure: UserStructure, position_m: float) -> np.ndarray:
    """The aerodynamic surface's corner points 1-4 at a morph position [m], shape (4, 3).

    Raises
    ------
    ValueError
        Without ``[model.aero]``, for a deck without the CAERO5 asked, or a planform that is not
        a rectangle with its chord along X in a plane Z = const (sweep, taper, dihedral are not
        supported).
    """
    a = structure.settings.aero
    if a is None:
        raise ValueError("the structure has no [model.aero] surface")
    if a.use_deck:
        strips = {s.eid: s for s in structure.bulk.aero}
        if not strips or (a.caero_id is None and len(strips) > 1):
            raise ValueError(f"[model.aero] use_deck: the deck has CAERO5 {sorted(strips)}; "
                             f"name one with caero_id" if strips else
                             "[model.aero] use_deck: the deck has no CAERO5")
        eid = next(iter(strips)) if a.caero_id is None else a.caero_id
        if eid not in strips:
            raise ValueError(f"[model.aero] caero_id = {eid}: no such CAERO5 "
                             f"(the deck has {sorted(strips)})")
        corners = np.array(strips[eid].corners_m, dtype=float)
    else:
        corners = np.array(a.corners_m, dtype=float)
    p1, p2, p3, p4 = corners
    rect = (abs(p1[0] - p4[0]) <= PLANFORM_TOL_M and abs(p2[0] - p3[0]) <= PLANFORM_TOL_M
            and abs(p1[1] - p2[1]) <= PLANFORM_TOL_M and abs(p3[1] - p4[1]) <= PLANFORM_TOL_M
            and np.ptp(corners[:, 2]) <= PLANFORM_TOL_M and p2[0] > p1[0]
            and abs(p4[1] - p1[1]) > PLANFORM_TOL_M)
    if not rect:
        raise ValueError("[model.aero]: the planform must be a rectangle in a plane Z = const "
                         "with points 1-2 and 4-3 along +X (chord) and 1-4 along Y (span); "
                         f"got corners {np.round(1e3 * corners, 6).tolist()} mm")
    if a.moves:
        corners = corners + float(position_m) * np.asarray(structure.settings.moving[0].direction)
    return corners


def aero_panels(structure: UserStructure, position_m: float) -> AeroPanels:
    """The piston-theory panels of the planform at a position (``n_span`` x ``n_chord``, the
    chordwise spacing of ``[model.flutter]``, the section of ``[model.aero] airfoil``)."""
    a = structure.settings.aero
    c = planform_corners(structure, position_m)
    n_span = a.n_span
    if n_span is None:
        strips = {s.eid: s for s in structure.bulk.aero}
        strip = strips[a.caero_id] if a.caero_id is not None else next(iter(strips.values()))
        n_span = strip.n_strips
    y0, y1 = sorted((c[0, 1], c[3, 1]))
    airfoil = _flat if a.airfoil == "flat" else a.airfoil
    return build_panels(y0, y1, c[1, 0] - c[0, 0], airfoil, n_span, a.n_chord,
                        structure.settings.flutter.chordwise_spacing, x_le_m=c[0, 0])


def spline_points(state: StructureState) -> np.ndarray:
    """Nodes of the spline at a position: the ``spline_nodes`` set, or the moving part's shell
    nodes (all its nodes without shells), that lie over the planform; ascending."""
    s = state.structure
    a = s.settings.aero
    if a.spline_nodes is not None:
        nodes = np.asarray(s.bulk.mesh.node_sets[a.spline_nodes], np.int64)
    else:
        shells = np.intersect1d(s.shell_nodes(), s.moving_nodes)
        nodes = shells if shells.size else s.moving_nodes
    c = planform_corners(s, state.position_m)
    xy = state.mesh.nodes_m[nodes, :2]
    lo, hi = c[:, :2].min(axis=0) - PLANFORM_TOL_M, c[:, :2].max(axis=0) + PLANFORM_TOL_M
    inside = np.all((xy >= lo) & (xy <= hi), axis=1)
    return nodes[inside]


def flutter_basis(state: StructureState, modes: ModalSolution) -> ModalBasis:
    """The modal basis of a position: Z displacements of the modes at the spline points
    (coincident (x, y) merged), negative frequencies set to 0, the structural damping g of
    ``[model.flutter]``.

    Parameters
    ----------
    state : StructureState
    modes : ModalSolution
        Mass-normalised modes, ``phi`` shape (n_dofs, n_modes).

    Returns
    -------
    ModalBasis
        ``points_m`` (n_points, 3) [m], ``w_modes_m`` (n_points, n_modes).
    """
    nodes = spline_points(state)
    cap = state.structure.settings.flutter.spline_max_points
    dofs = state.dofmap.index[nodes, 2]
    points, w = merge_coincident_points(state.mesh.nodes_m[nodes], modes.phi[dofs])
    if points.shape[0] < 3:
        raise ValueError(f"[model.aero]: only {points.shape[0]} spline point(s) over the "
                         f"planform at position {1e3 * state.position_m:g} mm")
    if points.shape[0] > cap:
        keep = spread_subset(points, cap)
        points, w = points[keep], w[keep]
    freqs = np.maximum(np.asarray(modes.frequencies_hz, float), 0.0)
    g = float(state.structure.settings.flutter.structural_damping_g)
    return ModalBasis(points, np.ascontiguousarray(w), freqs, np.full(freqs.size, g))


def air_state(structure: UserStructure) -> FlightCondition:
    """The air state of ``[model.aero]`` (an altitude or a density and speed of sound)."""
    a = structure.settings.aero
    if a.altitude_m is not None:
        return flight_condition(a.altitude_m)
    return flight_condition(density_kgm3=a.density_kgm3, sound_speed_mps=a.sound_speed_mps)


def structure_flutter(state: StructureState, modes: ModalSolution) -> StructureFlutter:
    """The flutter point of a position's modes (docs/structure.md).

    Parameters
    ----------
    state : StructureState
    modes : ModalSolution
        The position's modes (the rod model's in the chain).

    Returns
    -------
    StructureFlutter
    """
    cfg = state.structure.settings.flutter
    basis = flutter_basis(state, modes)
    panels = aero_panels(state.structure, state.position_m)
    air = air_state(state.structure)
    theory = PistonTheory(faces=cfg.faces, coefficients=cfg.coefficients,
                          include_damping=cfg.aero_damping)
    speeds = np.linspace(cfg.speed_min_mps, cfg.speed_max_mps, cfg.n_speeds)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        system = flutter_system(basis, panels, theory=theory,
                                n_modes=min(cfg.n_modes, basis.n_modes),
                                density_kgm3=air.density_kgm3,
                                sound_speed_mps=air.sound_speed_mps)
        result = flutter_method(cfg.method).solve(system, speeds, tracking=cfg.tracking)
        points = find_flutter_points(result, hump_peak_g=cfg.hump_peak_g)
        if cfg.refine:
            points = refine_flutter_points(points, result, system, tracking=cfg.tracking)
    messages = tuple(dict.fromkeys(str(w.message) for w in caught))
    return StructureFlutter(state.position_m, basis, panels, air, result, points, messages)
