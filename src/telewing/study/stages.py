"""The stages of the study as plain functions taking and returning frozen results
(docs/method.md §1).

    mesh_stage            WingSettings                        -> WingMesh (gmsh, once)
    reference_stage       WingMesh, ReferenceSettings         -> ReferenceResult (e_min)
    identification_stage  WingMesh, ReferenceResult,
                          IdentificationStageSettings         -> IdentificationStageResult
    state_stage           WingMesh, e, RodParameters,
                          StateSettings                       -> StateResult (any e)
    with_flutter_basis    StateResult, WingMesh, BasisSettings -> StateResult with its basis
    state_aerodynamics, flutter_point (telewing.study.flutter_stage)

Each stage takes the settings object it reads (:mod:`telewing.study.settings`), never the
whole configuration; its cache key is derived from that object (:mod:`telewing.study.runner`).

The reference is the frictionless hard-contact model (:mod:`telewing.contact.reference`); the
identification and correlation use :mod:`telewing.equivalence.wing`. Results hold arrays only
(no assembled matrices), so they can be stored (:mod:`telewing.study.cache`) and sent to other
processes; a stage that needs an assembled model rebuilds it from the mesh (seconds).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..aero.panels import WingPlanform
from ..contact.reference import (
    build_reference_model,
    contact_layout,
    reference_modes,
    reference_static,
)
from ..equivalence.identify import IdentificationResult, identification_notes
from ..equivalence.pso import SwarmState
from ..equivalence.rods import RodParameters
from ..equivalence.wing import (
    Correlation,
    WingFitness,
    build_equivalent_model,
    correlate,
    equivalent_modes,
    identify_wing,
)
from ..fem.modal import ModalSolution
from ..flutter import ModalBasis
from ..flutter.wing import spline_nodes
from ..geometry.model import WingMesh, WingModel
from ..geometry.settings import WingSettings
from ..geometry.wing_mesh import build_wing_mesh
from ..modal.classes import ModeClasses, wing_mode_classes
from .flutter_stage import exposed_planform
from .settings import (
    BasisSettings,
    IdentificationStageSettings,
    ReferenceSettings,
    StateSettings,
)


def mesh_stage(settings: WingSettings) -> WingMesh:
    """Mesh the telescopic wing once (gmsh); every morph state is a translation of it."""
    return build_wing_mesh(settings)


@dataclass(frozen=True)
class ReferenceResult:
    """The contact reference at the reference extension (docs/method.md §3).

    Attributes
    ----------
    extension_m : float
    u_m : ndarray, shape (n_dofs,)
        Static solution under the lower-skin pressure [m, rad].
    static_converged : bool
        Whether the contact active set converged.
    n_closed : tuple of int
        Closed contact points per interface in the static solution.
    n_contact_points : tuple of int
        Contact points per interface (the overlap's slave nodes); () in results stored before
        it was recorded.
    modes : ModalSolution
        Linearised about ``base_state``.
    classes : ModeClasses
        Class and kinetic-energy fractions of every mode (:mod:`telewing.modal.classes`).
    base_state : {"loaded", "touching"}
        ``loaded``: the contact state of the static solution (closed points tied along the
        normal, open points free); ``touching``: every contact point of the overlap closed.
    seconds : dict of str to float
        ``static_s``, ``modes_s`` [s] (``modes_s`` includes the classification).
    """

    extension_m: float
    u_m: np.ndarray
    static_converged: bool
    n_closed: tuple[int, ...]
    modes: ModalSolution
    classes: ModeClasses
    base_state: str
    seconds: dict
    n_contact_points: tuple[int, ...] = ()

    @property
    def closed_fraction(self) -> tuple[float, ...]:
        """Closed fraction of the contact points per interface (() if not recorded)."""
        return tuple(c / n for c, n in zip(self.n_closed, self.n_contact_points, strict=True))


def reference_stage(wing: WingMesh, settings: ReferenceSettings) -> ReferenceResult:
    """Static and modal solution of the contact reference at ``settings.extension_m``.

    Parameters
    ----------
    wing : WingMesh
    settings : ReferenceSettings
        Extension [m], supports, pressure [Pa], modal base state, number of modes.
    """
    e = settings.extension_m
    ref = build_reference_model(wing.at_extension(e), settings.supports)
    t0 = time.perf_counter()
    static = reference_static(ref, settings.pressure_pa)
    t1 = time.perf_counter()
    base = static if settings.base_state == "loaded" else None
    modes = reference_modes(ref, settings.n_modes, base_state=base)
    classes = wing_mode_classes(ref.model.mesh, ref.dofmap, ref.m, modes.phi)
    t2 = time.perf_counter()
    n_closed = tuple(int(np.count_nonzero(s.closed)) for s in static.interfaces)
    return ReferenceResult(extension_m=e, u_m=static.u, static_converged=bool(static.converged),
                           n_closed=n_closed, modes=modes, classes=classes,
                           base_state=settings.base_state,
                           seconds={"static_s": t1 - t0, "modes_s": t2 - t1},
                           n_contact_points=tuple(int(s.closed.size)
                                                  for s in static.interfaces))


@dataclass(frozen=True)
class StateResult:
    """Modal solution of the rod-equivalent model at one extension (a morph state).

    Attributes
    ----------
    extension_m : float
    parameters : RodParameters
    frequencies_hz : ndarray, shape (n_modes,)
    mode_shapes_m : ndarray, shape (n_modes, n_nodes, 3)
        Nodal translations of the mass-normalised modes.
    classes : ModeClasses
        Class and kinetic-energy fractions of every mode (:mod:`telewing.modal.classes`; the
        rods are massless, so the mass matrix is the reference's).
    basis : ModalBasis or None
        The modes at the flutter spline points, with the structural damping; None until
        :func:`with_flutter_basis` builds it for the flutter settings (it is not part of the
        state's cache key).
    planform : WingPlanform
        The exposed planform of the aerodynamic panels.
    n_rods : int
    seconds : float
        Wall time of assembly, modal solution and classification [s].
    rod_statistics : dict of str to RodStatistics
        Per interface: rods, overlap nodes without a rod, rod lengths and inclinations
        (:class:`telewing.equivalence.rods.RodStatistics`).
    """

    extension_m: float
    parameters: RodParameters
    frequencies_hz: np.ndarray
    mode_shapes_m: np.ndarray
    classes: ModeClasses
    basis: ModalBasis | None
    planform: WingPlanform
    n_rods: int
    seconds: float
    rod_statistics: dict = field(default_factory=dict)

    def rod_notes(self) -> tuple[str, ...]:
        """A warning per interface on which most overlap nodes of the wing side get no rod
        (the rule l <= alpha h finds no partner: interface elements much larger than
        alpha h; docs/equivalence.md)."""
        return rod_coverage_notes(self.rod_statistics, self.extension_m)


def rod_coverage_notes(statistics: dict, extension_m: float) -> tuple[str, ...]:
    """Warnings for the interfaces of ``statistics`` (name -> RodStatistics) where more than
    :data:`MOST_NODES_WITHOUT_ROD` of the wing side's overlap nodes have no rod."""
    notes = []
    for name, st in statistics.items():
        n_overlap = (round(st.n_rods / st.rods_per_wing_node_mean) if st.n_rods
                     else st.n_wing_nodes_without_rod)  # wing-side overlap nodes
        if n_overlap and st.n_wing_nodes_without_rod > MOST_NODES_WITHOUT_ROD * n_overlap:
            notes.append(f"extension {1e3 * extension_m:g} mm, interface {name}: "
                         f"{st.n_wing_nodes_without_rod} of {n_overlap} wing-side overlap nodes "
                         f"have no rod (l <= alpha h finds no partner; {st.n_rods} rods)")
    return tuple(notes)


#: Fraction of the wing side's overlap nodes without a rod above which a state is flagged.
MOST_NODES_WITHOUT_ROD = 0.5


def equivalent_classes(model: WingModel, eq, modes: ModalSolution) -> ModeClasses:
    """Mode classes of the rod-equivalent model ``eq`` of ``model`` (its mass matrix is the
    reference's: the rods are massless)."""
    return wing_mode_classes(model.mesh, eq.dofmap, eq.m, modes.phi)


def _state_from_modes(model: WingModel, eq, modes: ModalSolution, settings: StateSettings,
                      seconds: float, classes: ModeClasses | None = None) -> StateResult:
    e = float(model.extension_m)
    t0 = time.perf_counter()
    if classes is None:
        classes = equivalent_classes(model, eq, modes)
    seconds += time.perf_counter() - t0
    shapes = eq.dofmap.translations(modes.phi)
    return StateResult(extension_m=e, parameters=eq.parameters,
                       frequencies_hz=modes.frequencies_hz.copy(),
                       mode_shapes_m=shapes, classes=classes,
                       basis=None, planform=exposed_planform(settings.planform, e),
                       n_rods=eq.n_rods,
                       seconds=seconds, rod_statistics=eq.rod_statistics())


def state_basis(model: WingModel, mode_shapes_m: np.ndarray, frequencies_hz: np.ndarray,
                flutter: BasisSettings) -> ModalBasis:
    """The flutter basis of a morph state from its stored modes.

    The same basis as :func:`telewing.flutter.wing.wing_modal_basis` of the DOF modes: uz of
    every mode at the spline nodes (the exposed upper skin, thinned to
    ``flutter.spline_max_points``: :func:`telewing.flutter.wing.spline_nodes`), negative
    frequencies set to 0, structural damping ``flutter.structural_damping_g`` on every mode.
    The state's cache key does not hold these two flutter settings (docs/study.md).

    Parameters
    ----------
    model : WingModel
        The wing at the state's extension (global coordinates) [m].
    mode_shapes_m : ndarray, shape (n_modes, n_nodes, 3)
        Nodal translations of the mass-normalised modes (``StateResult.mode_shapes_m``).
    frequencies_hz : ndarray, shape (n_modes,)
        Natural frequencies [Hz].
    flutter : BasisSettings
        Spline points cap and structural damping (a :class:`~telewing.config.FlutterConfig`
        has the same fields).

    Returns
    -------
    ModalBasis
        Points (n_points, 3) [m], w (n_points, n_modes) [m per unit modal coordinate].
    """
    nodes = spline_nodes(model, flutter.spline_max_points)
    w = np.ascontiguousarray(np.asarray(mode_shapes_m)[:, nodes, 2].T)
    freqs = np.maximum(np.asarray(frequencies_hz, float), 0.0)
    return ModalBasis(model.mesh.nodes_m[nodes], w, freqs,
                      np.full(freqs.size, float(flutter.structural_damping_g)))


def with_flutter_basis(state: StateResult, wing: WingMesh,
                       flutter: BasisSettings) -> StateResult:
    """``state`` with its basis rebuilt from its modes for the flutter settings ``flutter``
    (:func:`state_basis`, no solve: a state read from the cache may hold the basis of other
    ``structural_damping_g`` or ``spline_max_points`` values)."""
    model = wing.at_extension(state.extension_m)
    return replace(state, basis=state_basis(model, state.mode_shapes_m, state.frequencies_hz,
                                            flutter))


def state_stage(wing: WingMesh, extension_m: float, parameters: RodParameters,
                settings: StateSettings) -> StateResult:
    """Equivalent model and modes at extension ``extension_m`` [m] with the identified rods
    (no flutter basis yet: :func:`with_flutter_basis`)."""
    t0 = time.perf_counter()
    model = wing.at_extension(extension_m)
    eq = build_equivalent_model(model, parameters, settings.supports, area_m2=settings.area_m2,
                                wing_side_move=settings.wing_side_move)
    modes = equivalent_modes(eq, settings.n_modes)
    return _state_from_modes(model, eq, modes, settings, time.perf_counter() - t0)


@dataclass(frozen=True)
class IdentificationStageResult:
    """Identified rod parameters and the correlation at the reference extension
    (docs/method.md §5-6).

    Attributes
    ----------
    parameters : RodParameters
    fitness : float
        F at the identified parameters.
    history_best : ndarray, shape (n_iterations,)
        Convergence curve of the swarm (best F per iteration).
    n_evaluations : int
    correlation : Correlation
        Static error map, frequencies, MAC and pairing of the first
        ``modes.n_correlation_modes`` out-of-plane wing modes of each model.
    reference_state : StateResult
        The equivalent model's modal state at the reference extension (reused by the sweep).
    seconds : dict of str to float
        ``identification_s``, ``correlation_s`` [s] and the swarm's own timings.
    notes : tuple of str
        What a report should say (fewer out-of-plane modes correlated than asked).
    identification : IdentificationResult or None
        The swarm's own result (best and mean fitness per iteration, bounds, swarm settings,
        timings); None with ``method = "given"`` and in results stored before it was kept.
    """

    parameters: RodParameters
    fitness: float
    history_best: np.ndarray
    n_evaluations: int
    correlation: Correlation
    reference_state: StateResult
    seconds: dict
    notes: tuple[str, ...] = ()
    identification: IdentificationResult | None = None


def identification_stage(wing: WingMesh, reference: ReferenceResult,
                         settings: IdentificationStageSettings, callback=None, *,
                         start: SwarmState | None = None,
                         on_state=None,
                         fitness: WingFitness | None = None) -> IdentificationStageResult:
    """Identify (E, h, alpha) on the reference extension and correlate the equivalent model.

    Parameters
    ----------
    wing : WingMesh
    reference : ReferenceResult
    settings : IdentificationStageSettings
    callback : callable, optional
        ``callback(iteration, best_fitness, best_parameters)`` after every swarm iteration.
    start : SwarmState, optional
        Checkpoint of an interrupted swarm of the same settings to continue from (the result
        equals the uninterrupted run's; ignored with ``method = "given"``).
    on_state : callable, optional
        ``on_state(state)`` with the swarm's :class:`~telewing.equivalence.pso.SwarmState`
        after every iteration, before ``callback`` (the study stores it: docs/study.md).
    fitness : WingFitness, optional
        A fitness prepared by the caller on this reference and ``settings.swarm``
        (:func:`telewing.equivalence.wing.prepare_wing_fitness`), to reuse afterwards (for
        example for sensitivity scans); it is not released here. Prepared and released here
        if not given.
    """
    model = wing.at_extension(reference.extension_m)
    st = settings.state
    ref = contact_layout(model, st.supports)  # K and M are not needed here (2 GB at paper size)
    t0 = time.perf_counter()
    if settings.method == "given":  # no swarm: the correlation below evaluates F at these
        params = settings.given
        history, n_eval, swarm_s, ident = None, 0, {}, None
    else:
        ident = identify_wing(ref, reference.u_m, settings.swarm, callback,
                              fitness=fitness, start=start, on_state=on_state)
        params, n_eval = ident.parameters, int(ident.swarm.n_evaluations)
        history = np.asarray(ident.swarm.history_best, float)
        swarm_s = {f"swarm_{k}": float(v) for k, v in dict(ident.timings_s).items()}
    t1 = time.perf_counter()
    eq = build_equivalent_model(model, params, st.supports, area_m2=st.area_m2,
                                wing_side_move=st.wing_side_move)
    modes = equivalent_modes(eq, st.n_modes)
    eq_classes = equivalent_classes(model, eq, modes)
    t2 = time.perf_counter()
    n_corr, notes = _correlation_count(settings.n_correlation_modes, reference.classes,
                                       eq_classes, st.n_modes)
    corr = correlate(ref, reference.u_m, reference.modes, eq, n_corr,
                     pressure_pa=settings.pressure_pa, eq_modes=modes,
                     ref_classes=reference.classes, eq_classes=eq_classes,
                     measure=settings.fitness)
    t3 = time.perf_counter()
    state = _state_from_modes(model, eq, modes, st, t2 - t1, eq_classes)
    seconds = {"identification_s": t1 - t0, "correlation_s": t3 - t1, **swarm_s}
    best = float(corr.fitness if history is None else ident.fitness)
    history = np.array([best]) if history is None else history
    if settings.method != "given":  # given parameters are the user's, not the swarm's
        notes = identification_notes(ident) + tuple(notes)
    return IdentificationStageResult(params, best, history, n_eval, corr, state, seconds,
                                     notes, ident)


def _correlation_count(n_asked: int, ref_classes: ModeClasses, eq_classes: ModeClasses,
                       n_computed: int) -> tuple[int, tuple[str, ...]]:
    """How many out-of-plane wing modes the correlation compares, and a note when fewer than
    asked (rather than losing the swarm's result to an error after it ran).

    Raises
    ------
    RuntimeError
        If either model has no out-of-plane wing mode among its computed modes.
    """
    n_ref, n_eq = ref_classes.out_of_plane.size, eq_classes.out_of_plane.size
    n = min(n_asked, n_ref, n_eq)
    if n == n_asked:
        return n, ()
    text = (f"the reference has {n_ref} and the equivalent model {n_eq} out-of-plane wing "
            f"modes among their {n_computed} modes")
    if n == 0:
        raise RuntimeError(f"correlation: nothing to compare: {text}; raise [modes] n_modes")
    return n, (f"correlation: {n} out-of-plane wing modes compared instead of {n_asked}: "
               f"{text} (raise [modes] n_modes)",)
