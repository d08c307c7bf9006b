"""The method's chain on a user's structure (docs/structure.md; docs/method.md §3-7).

    contact_reference     StructureState -> ReferenceSolution   (static + modes, hard contact)
    rod_interfaces        StructureState -> RodInterface per contact pair
    identify_structure    StructureState, ReferenceSolution -> IdentificationResult (swarm)
    equivalent_solution   StructureState, RodParameters -> EquivalentSolution (static + modes)
    correlate_structure   ReferenceSolution, EquivalentSolution -> Correlation
    check_position        StructureState, EquivalentSolution -> PositionCheck (the rods against
                          a contact reference solved at that position)
    position_flutter      StructureState, EquivalentSolution -> StructureFlutter (or None)
    reference_flutter     StructureState, ModalSolution -> StructureFlutter (or None): the
                          same flutter analysis on the contact reference's own modes
    chain_result          the stages' results -> ChainResult (correlation, identification notes)
    run_chain             UserStructure -> ChainResult (all of it: the rod model, the check
                          against the contact there and the flutter point at every position)

:func:`run_chain` calls the stages in that order in one go; a caller that stores the stages'
results (``telewing run``, :mod:`telewing.study.structure_runner`) calls the same functions one
by one, and continues an interrupted swarm through :func:`identify_structure`'s ``start`` and
``on_state`` (docs/structure.md, "telewing run").

Every step is the wing's own function on generic arguments: the contact solve and the modes of
:mod:`telewing.contact.reference` (``loaded_static``, ``linearised_modes``), the fast fitness and
swarm of :mod:`telewing.equivalence.rod_fit`, the rods of :mod:`telewing.equivalence.rods`
(offset rods: the moving side's contact nodes shifted by h along the normal for the rods only,
the continuum unchanged), the correlation of :mod:`telewing.equivalence.correlation` and the
mode classes of :mod:`telewing.modal.classes`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..contact.reference import linearised_modes, loaded_static
from ..contact.solve import ContactNotConverged, ContactSolution
from ..equivalence.correlation import Correlation, correlate_responses
from ..equivalence.identify import IdentificationResult, identification_notes
from ..equivalence.pso import SwarmState
from ..equivalence.rod_fit import IdentificationSettings, prepare_rod_fitness, run_identification
from ..equivalence.rods import (
    RodInterface,
    RodParameters,
    RodSet,
    generate_rods,
    rod_interface,
    rod_stiffness,
    shifted_nodes,
)
from ..fem.constraints import build_reduction
from ..fem.faces import face_normals
from ..fem.modal import ModalSolution, solve_modes
from ..fem.static import solve_static
from ..modal.classes import ModeClasses, classify_modes
from .flutter import StructureFlutter, structure_flutter
from .model import StructureState, UserStructure


@dataclass(frozen=True, eq=False)
class ReferenceSolution:
    """The contact reference at one position (docs/method.md §3).

    Attributes
    ----------
    position_m : float
    static : ContactSolution
        Under the structure's load; ``static.u`` shape (n_dofs,) [m, rad].
    modes : ModalSolution
        Linearised about ``base_state``; ``phi`` shape (n_dofs, n_modes).
    classes : ModeClasses
    base_state : {"loaded", "touching"}
    max_displacement_m : float
        Largest nodal translation of the static solution [m].
    seconds : dict of str to float
        ``static_s``, ``modes_s`` [s].
    """

    position_m: float
    static: ContactSolution
    modes: ModalSolution
    classes: ModeClasses
    base_state: str
    max_displacement_m: float
    seconds: dict


def max_translation(u, dofmap) -> float:
    """Largest nodal translation magnitude of a DOF vector (n_dofs,) [m]."""
    idx = dofmap.index[:, :3]
    has = idx[:, 0] >= 0
    return float(np.linalg.norm(np.asarray(u)[idx[has]], axis=1).max())


def mode_classes(state: StructureState, phi: np.ndarray) -> ModeClasses:
    """Mode classes (:func:`telewing.modal.classes.classify_modes`) of a structure's modes: the
    torsion fit on the moving part's shell nodes (all its nodes without shells), the fixed
    part as the "local" part, the settings' normal and span axes.

    Parameters
    ----------
    state : StructureState
    phi : ndarray, shape (n_dofs, n_modes)
        Mass-normalised modes.
    """
    s = state.structure
    moving = s.moving_nodes
    shells = np.intersect1d(s.shell_nodes(), moving)
    return classify_modes(phi, state.m, state.dofmap, state.mesh.nodes_m,
                          shells if shells.size else moving, s.fixed_nodes,
                          s.settings.normal_axis, s.settings.span_axis)


def contact_reference(state: StructureState, n_modes: int | None = None,
                      base_state: str | None = None, **options) -> ReferenceSolution:
    """Static contact solution under the structure's load and the modes about it.

    Parameters
    ----------
    state : StructureState
    n_modes : int, optional
        Default the settings' ``n_modes``.
    base_state : {"loaded", "touching"}, optional
        Default the settings' ``base_state``.
    options : passed to :func:`telewing.contact.solve.solve_contact`

    Returns
    -------
    ReferenceSolution
    """
    s = state.structure.settings
    n_modes = s.n_modes if n_modes is None else n_modes
    base_state = s.base_state if base_state is None else base_state
    couplings = list(state.couplings.values())
    options.setdefault("nodes_m", state.mesh.nodes_m)
    t0 = time.perf_counter()
    static = loaded_static(state.k, state.f, state.dofmap, couplings, state.prescribed,
                           state.constraints, **options)
    t1 = time.perf_counter()
    modes = linearised_modes(state.k, state.m, state.dofmap, couplings, n_modes,
                             state.prescribed, state.constraints,
                             static if base_state == "loaded" else None)
    t2 = time.perf_counter()
    return ReferenceSolution(state.position_m, static, modes, mode_classes(state, modes.phi),
                             base_state, max_translation(static.u, state.dofmap),
                             {"static_s": t1 - t0, "modes_s": t2 - t1})


def rod_interfaces(state: StructureState) -> tuple[RodInterface, ...]:
    """One rod interface per contact pair (docs/equivalence.md): the moving side is the rods'
    wing side, the normal the fixed side's mean outward face normal (toward the moving side).

    Returns
    -------
    tuple of RodInterface, one per pair, in the settings' order
    """
    nodes = state.mesh.nodes_m
    out = []
    for p in state.structure.settings.contact:
        slave, master = state.structure.pair_faces[p.name]
        moving, fixed = (slave, master) if p.moving_side == "slave" else (master, slave)
        normal = face_normals(nodes[fixed]).mean(axis=0)
        out.append(rod_interface(nodes, np.unique(moving), np.unique(fixed), normal,
                                 wing_faces=moving, middle_faces=fixed, name=p.name))
    return tuple(out)


def identify_structure(
    state: StructureState,
    reference: ReferenceSolution,
    settings: IdentificationSettings | None = None,
    callback: Callable[[int, float, RodParameters], None] | None = None,
    *,
    start: SwarmState | None = None,
    on_state: Callable[[SwarmState], None] | None = None,
) -> IdentificationResult:
    """Identify (E, h, alpha) of the rods against the contact reference's static solution on
    the focus nodes (docs/method.md §5), on the fast path (offset rods, Woodbury update).

    Parameters
    ----------
    state : StructureState
        At the reference's position.
    reference : ReferenceSolution
    settings : IdentificationSettings, optional
        Default the structure's (``[model.identification]``).
    callback : callable, optional
        ``callback(iteration, best_fitness, best_parameters)`` after every iteration.
    start : SwarmState, optional
        A checkpoint of the same swarm to continue from (the result equals the uninterrupted
        run's: :func:`telewing.equivalence.rod_fit.run_identification`).
    on_state : callable, optional
        ``on_state(state)`` with the swarm's :class:`~telewing.equivalence.pso.SwarmState`
        after every iteration, before ``callback`` (a checkpoint to store).
    """
    settings = state.structure.settings.identification if settings is None else settings
    fit = prepare_rod_fitness(state.mesh, state.dofmap, rod_interfaces(state), state.f,
                              state.focus_nodes, state.prescribed, state.constraints,
                              reference.static.u, settings)
    return run_identification(fit, settings, callback, start=start, on_state=on_state,
                              close=True)


@dataclass(frozen=True, eq=False)
class EquivalentSolution:
    """The rod-equivalent model at one position (docs/method.md §4).

    Attributes
    ----------
    position_m : float
    parameters : RodParameters
    u : ndarray, shape (n_dofs,)
        Static solution under the structure's load [m, rad].
    modes : ModalSolution
    classes : ModeClasses
    rod_sets : tuple of RodSet
        One per contact pair.
    """

    position_m: float
    parameters: RodParameters
    u: np.ndarray
    modes: ModalSolution
    classes: ModeClasses
    rod_sets: tuple[RodSet, ...]

    @property
    def n_rods(self) -> int:
        return int(sum(r.n_rods for r in self.rod_sets))


def equivalent_solution(state: StructureState, parameters: RodParameters,
                        n_modes: int | None = None,
                        area_m2: float | None = None) -> EquivalentSolution:
    """Assemble the rod model of ``state`` (offset rods) and solve its static case and modes.

    Parameters
    ----------
    state : StructureState
    parameters : RodParameters
        E [Pa], h [m], alpha [-].
    n_modes : int, optional
        Default the settings' ``n_modes``.
    area_m2 : float, optional
        Rod area [m^2]; default the identification's.
    """
    s = state.structure.settings
    n_modes = s.n_modes if n_modes is None else n_modes
    area = s.identification.area_m2 if area_m2 is None else area_m2
    interfaces = rod_interfaces(state)
    h, alpha = parameters.gap_m, parameters.length_coefficient
    rod_nodes = shifted_nodes(state.mesh.nodes_m, interfaces, h)
    rod_sets = tuple(generate_rods(rod_nodes, i, h, alpha) for i in interfaces)
    k = (state.k + rod_stiffness(rod_nodes, rod_sets, state.dofmap,
                                 parameters.youngs_modulus_pa, area)).tocsr()
    red = build_reduction(state.dofmap.n_dofs, state.prescribed, state.constraints)
    u = solve_static(k, state.f, red).u
    modes = solve_modes(k, state.m, red, n_modes)
    return EquivalentSolution(state.position_m, parameters, u, modes,
                              mode_classes(state, modes.phi), rod_sets)


def correlate_structure(state: StructureState, reference: ReferenceSolution,
                        equivalent: EquivalentSolution,
                        n_modes: int | None = None) -> Correlation:
    """Static error on the focus nodes, frequencies and MAC of the first ``n_modes``
    out-of-plane modes (bending, torsion) of each model (docs/method.md §6).

    Parameters
    ----------
    n_modes : int, optional
        Default the settings' ``n_correlation_modes``.
    """
    s = state.structure.settings
    return correlate_responses(
        state.dofmap, state.focus_nodes, reference.static.u, equivalent.u, reference.modes,
        equivalent.modes, s.n_correlation_modes if n_modes is None else n_modes,
        ref_classes=reference.classes, eq_classes=equivalent.classes,
        measure=s.identification.measure)


@dataclass(frozen=True, eq=False)
class PositionCheck:
    """The identified rods at one position against the contact reference solved there
    (docs/structure.md, "The rods at every position"): a user's structure's counterpart of the
    wing's :class:`telewing.equivalence.states.StateCorrelation`, with the reference's modes
    as the structure's own ``ModalSolution``.

    Attributes
    ----------
    position_m : float
    n_rods : int
        Rods of the rod model at this position.
    closed_fraction : tuple of float
        Share of each contact pair's points closed in this position's static reference.
    correlation : Correlation
        Static error on the focus nodes, frequencies and MAC of the first
        ``n_correlation_modes`` out-of-plane modes (:func:`correlate_structure`).
    misses : tuple of str
        The accuracy bounds missed (:data:`telewing.equivalence.states.ACCURACY_BOUNDS`),
        empty when all hold.
    base_state : {"loaded", "touching"}
        The contact state the reference's modes are linearised about.
    reference_modes : ModalSolution
        The contact reference's modes at this position (mass-normalised).
    reference_classes : ModeClasses
    seconds : float
        Contact solve, modes and correlation [s].
    """

    position_m: float
    n_rods: int
    closed_fraction: tuple[float, ...]
    correlation: Correlation
    misses: tuple[str, ...]
    base_state: str
    reference_modes: ModalSolution
    reference_classes: ModeClasses
    seconds: float


def check_position(state: StructureState, equivalent: EquivalentSolution) -> PositionCheck:
    """Solve the contact reference at ``state``'s position and correlate the rod model of that
    position with it (the article's claim that rods identified at one position represent the
    contact at the others, checked: docs/structure.md, "The rods at every position").

    Parameters
    ----------
    state : StructureState
        The structure at the position.
    equivalent : EquivalentSolution
        The rod model at the same position (:func:`equivalent_solution`, identified rods).

    Returns
    -------
    PositionCheck

    Raises
    ------
    ContactNotConverged
        The contact active set at this position did not settle (the message names the position
        and the setting that skips the check).
    ValueError
        Fewer out-of-plane modes than ``n_correlation_modes`` in either model.
    """
    from ..equivalence.states import ACCURACY_BOUNDS

    t0 = time.perf_counter()
    where = f"position {1e3 * state.position_m:g} mm"
    try:
        reference = contact_reference(state)
    except ContactNotConverged as exc:
        raise ContactNotConverged(
            f"the contact reference at {where} (the check of the rods there; [model] "
            f"correlate_positions = false skips it) did not converge: {exc}",
            exc.solution) from exc
    try:
        corr = correlate_structure(state, reference, equivalent)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from exc
    closed = tuple(float(np.asarray(i.closed).mean()) for i in reference.static.interfaces)
    return PositionCheck(state.position_m, equivalent.n_rods, closed, corr,
                         ACCURACY_BOUNDS.misses(corr), reference.base_state, reference.modes,
                         reference.classes, time.perf_counter() - t0)


@dataclass(frozen=True, eq=False)
class ChainResult:
    """The chain on a user's structure.

    Attributes
    ----------
    reference : ReferenceSolution
        At the first position of the settings.
    identification : IdentificationResult
    correlation : Correlation
    states : tuple of EquivalentSolution
        One per position (the identified rods).
    flutter : tuple of StructureFlutter
        One per position (empty without ``[model.aero]``).
    notes : tuple of str
        The identification's warnings (parameters on a bound of the box, a swarm that had not
        settled).
    checks : tuple of PositionCheck
        One per position after the first (the first is ``correlation``); empty with
        ``[model] correlate_positions = false``.
    reference_flutter : tuple of StructureFlutter
        One per position: the flutter point of the contact reference's own modes there (the
        first position's ``reference``, the others' checks); empty without ``[model.aero]`` or
        with ``correlate_positions = false``.
    """

    reference: ReferenceSolution
    identification: IdentificationResult
    correlation: Correlation
    states: tuple[EquivalentSolution, ...]
    flutter: tuple[StructureFlutter, ...]
    notes: tuple[str, ...] = ()
    checks: tuple[PositionCheck, ...] = ()
    reference_flutter: tuple[StructureFlutter, ...] = ()

    def summary(self) -> dict:
        """Headline figures in engineering units (mm, MPa, Hz, m/s, percent): the ones of
        ``examples/sliding_plate/expected.json``; ``checks`` has one entry per position after
        the first (:class:`PositionCheck`: rods, closed share per contact pair, the
        correlation's summary figures, the accuracy bounds missed), ``reference_flutter`` one
        per position (the flutter point of the contact reference's own modes)."""
        p = self.identification.parameters
        c = self.correlation
        return {
            "reference": {
                "position_mm": 1e3 * self.reference.position_m,
                "max_displacement_mm": 1e3 * self.reference.max_displacement_m,
                "frequencies_hz": [float(f) for f in self.reference.modes.frequencies_hz[:4]],
                "classes": list(self.reference.classes.classes[:4]),
                "n_closed": [int(np.count_nonzero(s.closed))
                             for s in self.reference.static.interfaces],
            },
            "identification": {
                "youngs_modulus_mpa": 1e-6 * p.youngs_modulus_pa, "gap_mm": 1e3 * p.gap_m,
                "length_coefficient": p.length_coefficient,
                "fitness": float(self.identification.fitness),
            },
            "correlation": {k: float(v) for k, v in c.summary().items()},
            "positions": [_position_summary(st, fl) for st, fl in
                          zip(self.states, self.flutter or (None,) * len(self.states),
                              strict=True)],
            "checks": [{"position_mm": 1e3 * c.position_m, "n_rods": c.n_rods,
                        "closed_fraction": list(c.closed_fraction),
                        **{k: float(v) for k, v in c.correlation.summary().items()},
                        "bounds_missed": list(c.misses)} for c in self.checks],
            "reference_flutter": [_flutter_summary(f) for f in self.reference_flutter],
            "notes": list(self.notes),
        }


def _flutter_summary(flutter: StructureFlutter) -> dict:
    pts = flutter.points
    return {"position_mm": 1e3 * flutter.position_m,
            "flutter_speed_mps": float(pts.flutter_speed_mps) if pts.has_flutter else None,
            "flutter_frequency_hz": float(pts.flutter_frequency_hz) if pts.has_flutter else None}


def _position_summary(state: EquivalentSolution, flutter: StructureFlutter | None) -> dict:
    out = {"position_mm": 1e3 * state.position_m, "n_rods": state.n_rods,
           "frequencies_hz": [float(f) for f in state.modes.frequencies_hz[:4]],
           "classes": list(state.classes.classes[:4])}
    if flutter is not None:
        pts = flutter.points
        out["flutter_speed_mps"] = float(pts.flutter_speed_mps) if pts.has_flutter else None
        out["flutter_frequency_hz"] = (float(pts.flutter_frequency_hz) if pts.has_flutter
                                       else None)
    return out


def position_flutter(state: StructureState,
                     equivalent: EquivalentSolution) -> StructureFlutter | None:
    """The flutter point of a position's rod model (:func:`structure_flutter` on
    ``equivalent.modes``), or None when the structure has no ``[model.aero]``."""
    return _flutter_of(state, equivalent.modes)


def _flutter_of(state: StructureState, modes: ModalSolution) -> StructureFlutter | None:
    """:func:`structure_flutter` of ``modes``, or None without ``[model.aero]``."""
    if state.structure.settings.aero is None:
        return None
    return structure_flutter(state, modes)


def reference_flutter(state: StructureState, modes: ModalSolution) -> StructureFlutter | None:
    """The flutter point of the contact reference's own modes at a position: the analysis of
    :func:`position_flutter` on ``modes`` instead of the rod model's, so that the two points
    differ by what the equivalence costs (docs/structure.md, "The rods at every position");
    None when the structure has no ``[model.aero]``.

    Parameters
    ----------
    state : StructureState
    modes : ModalSolution
        The contact reference's modes at ``state``'s position (``ReferenceSolution.modes`` or
        ``PositionCheck.reference_modes``), mass-normalised.
    """
    return _flutter_of(state, modes)


def chain_result(state0: StructureState, reference: ReferenceSolution,
                 identification: IdentificationResult, states, flutter,
                 checks=(), contact_flutter=()) -> ChainResult:
    """The :class:`ChainResult` of the stages' results: the correlation at the first position
    (:func:`correlate_structure`) and the identification's notes (parameters on a bound, a swarm
    that had not settled: :func:`telewing.equivalence.identify.identification_notes`).

    Parameters
    ----------
    state0 : StructureState
        The first position (the reference's).
    reference : ReferenceSolution
    identification : IdentificationResult
    states : sequence of EquivalentSolution
        One per position, the first at ``state0``'s.
    flutter : sequence of StructureFlutter
        One per position, or empty without ``[model.aero]``.
    checks : sequence of PositionCheck, optional
        One per position after the first (:func:`check_position`), or empty.
    contact_flutter : sequence of StructureFlutter, optional
        One per position (:func:`reference_flutter`), or empty.
    """
    correlation = correlate_structure(state0, reference, states[0])
    return ChainResult(reference, identification, correlation, tuple(states), tuple(flutter),
                       identification_notes(identification), tuple(checks),
                       tuple(contact_flutter))


def run_chain(structure: UserStructure,
              callback: Callable[[int, float, RodParameters], None] | None = None, *,
              start: SwarmState | None = None,
              on_state: Callable[[SwarmState], None] | None = None) -> ChainResult:
    """Contact reference, identification and correlation at the first position, then at every
    position the rod model, its check against the contact reference solved there (at the
    other positions, unless ``[model] correlate_positions = false``) and (with
    ``[model.aero]``) the flutter point of the rod model and, with the checks, of the contact
    reference's own modes (docs/structure.md).

    Parameters
    ----------
    structure : UserStructure
    callback : callable, optional
        The swarm's progress, ``callback(iteration, best_fitness, best_parameters)``.
    start, on_state : optional
        A swarm checkpoint to continue from and the checkpoint hook
        (:func:`identify_structure`).
    """
    s = structure.settings
    state0 = structure.at_position(s.positions_m[0])
    reference = contact_reference(state0)
    ident = identify_structure(state0, reference, callback=callback, start=start,
                               on_state=on_state)
    states, flutter, checks, contact = [], [], [], []
    for p in s.positions_m:
        first = p == s.positions_m[0]
        state = state0 if first else structure.at_position(p)
        eq = equivalent_solution(state, ident.parameters)
        states.append(eq)
        if not first and s.correlate_positions:
            checks.append(check_position(state, eq))
        point = position_flutter(state, eq)
        if point is not None:
            flutter.append(point)
        if s.correlate_positions and point is not None:
            contact.append(reference_flutter(
                state, reference.modes if first else checks[-1].reference_modes))
    return chain_result(state0, reference, ident, states, flutter, checks, contact)
