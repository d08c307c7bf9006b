"""The flutter of a user's structure at one morph position (docs/structure.md, docs/method.md §7).

The aerodynamic surface is a trapezoidal planform in a plane Z = const with both chords along
the flow +X (:class:`telewing.aero.panels.TrapezoidPlanform`: sweep and taper allowed, dihedral
not), given by four corner points or taken from the deck's CAERO5 (its LSPAN strips too); with
``moves`` it travels with the first moving part. Its panels
(:func:`telewing.aero.panels.build_trapezoid_panels`) are flat, with zero thickness and camber
slopes or a NACA 4-digit section's, streamwise and scaled with the local chord. Piston theory
is applied strip-wise in the flow direction: each panel's pressure takes the spline's dw/dx
along +X at the panel's area centroid, where its force acts; the Mach number is the free
stream's (no sweep correction: piston theory's pressure is local and depends on the streamwise
slope only; docs/structure.md, "[model.aero]"). The modes enter through the flutter API for
any modal model (docs/aero_flutter.md, "Flutter of any modal model"): a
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
from ..aero.panels import PLANFORM_TOL_M, AeroPanels, TrapezoidPlanform, build_trapezoid_panels
from ..aero.piston import PistonTheory
from ..aero.spline import spread_subset
from ..config import ConfigError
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
from ..io.nastran import AeroStrips
from .model import StructureState, UserStructure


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


def _deck_strips(structure: UserStructure) -> AeroStrips:
    """The CAERO5 of ``[model.aero] use_deck`` (``caero_id``, or the deck's only one)."""
    a = structure.settings.aero
    strips = {s.eid: s for s in structure.bulk.aero}
    if not strips or (a.caero_id is None and len(strips) > 1):
        raise ValueError(f"[model.aero] use_deck: the deck has CAERO5 {sorted(strips)}; "
                         f"name one with caero_id" if strips else
                         "[model.aero] use_deck: the deck has no CAERO5")
    eid = next(iter(strips)) if a.caero_id is None else a.caero_id
    if eid not in strips:
        raise ValueError(f"[model.aero] caero_id = {eid}: no such CAERO5 "
                         f"(the deck has {sorted(strips)})")
    return strips[eid]


def aero_planform(structure: UserStructure, position_m: float) -> TrapezoidPlanform:
    """The aerodynamic surface at a morph position (moved with the first moving part when
    ``[model.aero] moves``).

    Raises
    ------
    ValueError
        Without ``[model.aero]``, for a deck without the CAERO5 asked; a
        :class:`telewing.config.ConfigError` naming ``corners_mm`` or the CAERO5, the points and
        the rule for a planform that is not a trapezoid with both chords along +X in a plane
        Z = const (:func:`telewing.aero.panels.planform_problems`).
    """
    a = structure.settings.aero
    if a is None:
        raise ValueError("the structure has no [model.aero] surface")
    if a.use_deck:
        strip = _deck_strips(structure)
        corners, where = strip.corners_m, f"[model.aero] use_deck: CAERO5 {strip.eid}"
    else:
        corners, where = a.corners_m, "[model.aero] corners_mm"
    try:
        planform = TrapezoidPlanform(corners)
    except ValueError as exc:
        raise ConfigError(f"{where}: {exc}") from None
    if a.moves:
        step = float(position_m) * np.asarray(structure.settings.moving[0].direction)
        planform = TrapezoidPlanform(planform.corners_m + step)
    return planform


def planform_corners(structure: UserStructure, position_m: float) -> np.ndarray:
    """The aerodynamic surface's corner points 1-4 at a morph position [m], shape (4, 3)
    (:func:`aero_planform`'s; the same errors)."""
    return np.array(aero_planform(structure, position_m).corners_m)


def aero_panels(structure: UserStructure, position_m: float) -> AeroPanels:
    """The piston-theory panels of the planform at a position: ``n_span`` uniform strips (without
    ``n_span``, the CAERO5's strips, LSPAN's too) of ``n_chord`` panels each on the chordwise
    spacing of ``[model.flutter]``, fractions of the local chord, with the section of
    ``[model.aero] airfoil`` (:func:`telewing.aero.panels.build_trapezoid_panels`)."""
    a = structure.settings.aero
    planform = aero_planform(structure, position_m)
    airfoil = _flat if a.airfoil == "flat" else a.airfoil
    spacing = structure.settings.flutter.chordwise_spacing
    if a.n_span is not None:
        return build_trapezoid_panels(planform, airfoil, a.n_span, a.n_chord, spacing)
    strip = _deck_strips(structure)
    try:
        return build_trapezoid_panels(planform, airfoil, strip.n_strips, a.n_chord, spacing,
                                      span_fractions=strip.span_fractions)
    except ValueError as exc:
        raise ConfigError(f"[model.aero] use_deck: CAERO5 {strip.eid} strips (NSPAN or the "
                          f"AEFACT of LSPAN): {exc}") from None


def spline_points(state: StructureState) -> np.ndarray:
    """Nodes of the spline at a position: the ``spline_nodes`` set, or the moving part's shell
    nodes (all its nodes without shells), whose (x, y) lie over the planform (the trapezoid,
    within :data:`PLANFORM_TOL_M`); ascending."""
    s = state.structure
    a = s.settings.aero
    if a.spline_nodes is not None:
        nodes = np.asarray(s.bulk.mesh.node_sets[a.spline_nodes], np.int64)
    else:
        shells = np.intersect1d(s.shell_nodes(), s.moving_nodes)
        nodes = shells if shells.size else s.moving_nodes
    planform = aero_planform(s, state.position_m)
    return nodes[planform.contains(state.mesh.nodes_m[nodes], PLANFORM_TOL_M)]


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
