"""The rod-equivalent model of the telescopic wing at any extension (docs/method.md §4-6).

The same mesh, supports and load as the contact reference (:mod:`telewing.contact.reference`);
the two contact interfaces (upper part / middle part, middle part / lower part) are replaced by
rods built from (E, h, alpha) without any node correspondence.

Which way the wing side moves
-----------------------------
docs/method.md §4 moves the wing-side contact nodes by h along the interface normal, away from the
middle part. On the telescopic wing the upper and lower actuator parts are one body with the
skins (conforming mesh), and the two interfaces have opposite normals (+Z above the middle
part, -Z below it), so the move cannot be a rigid translation of the wing: the upper contact
face must go up and the lower one down. Two forms, the setting ``wing_side_move``:

- ``"offset_rods"`` (default): the shifted coordinates ``x + h n`` of the wing-side contact
  nodes define the rods' geometry (length ``l``, direction, hence ``E A / l`` and the
  inclination); the continuum keeps its coordinates. Each rod is an offset rod: its wing end
  is attached to the wing node through a rigid offset ``h n`` whose lever arm (``h <= 1 mm``
  against a 60 mm wide, 3 m long structure) is neglected — the same first-order approximation
  as translating a whole part rigidly (:mod:`telewing.equivalence.rods`). Why this is right
  here: the wing's own stiffness and mass stay exactly those of the reference, so every
  difference between the two models comes from the rods; no element is distorted (a 1 mm
  move would thin the actuator's first 15 mm element layer by 7 %, a stiffening that depends
  on the mesh and that the identification could exploit), and the fast path only sees the
  rods (Woodbury update, :mod:`telewing.equivalence.fast`).
- ``"surface_nodes"``: docs/method.md §4 literally; the wing-side contact-face nodes are moved
  in the mesh, the actuator's element layer next to each interface is thinned by h. The fast path
  recomputes those elements for every h (Schur path, larger interface system).

The chordwise limiter and the spanwise lock are the reference's
(:func:`telewing.contact.wing.wing_supports` on the same mortar pairing, built on the unshifted
geometry): at every contact point of the overlap the wing-side X displacement equals the middle
part's, and (default ``relative_guide``) u_X = 0 on the wing's mid-plane nodes inside the
fuselage; the mean Y of the actuator parts' inner end faces is zero, the middle part is clamped.

Identification and correlation
------------------------------
:func:`identify_wing` runs the swarm of :func:`telewing.equivalence.identify.identify` on the
fast path against the reference static solution (1 Pa on the lower skin, focus = the external
segment's nodes); :func:`correlate` compares the equivalent model with the reference: the
static error map per focus node (:func:`telewing.equivalence.correlation.static_error_map`,
normalisation ``"focus_max"``: ``|u_eq,i - u_ref,i| / max_k |u_ref,k|``) and the modes (MAC on
the translations of all nodes, Hungarian pairing, frequency errors) — the first n modes of each
model, or, given both models' mode classes (:mod:`telewing.modal.classes`), the first n
out-of-plane wing modes (bending, torsion) of each, skipping in-plane, actuator-local and panel
modes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..contact.mortar import MortarCoupling
from ..contact.reference import ContactLayout
from ..contact.wing import (
    DEFAULT_SUPPORTS,
    INTERFACES,
    SupportSettings,
    WingSupports,
    lower_skin_load,
    wing_couplings,
    wing_supports,
)
from ..fem.assembly import assemble
from ..fem.constraints import Reduction, build_reduction
from ..fem.dofs import DofMap, build_dof_map
from ..fem.mesh import Mesh
from ..fem.modal import ModalSolution, solve_modes
from ..fem.static import solve_static
from ..geometry.model import WingModel
from ..modal.classes import ModeClasses
from .correlation import Correlation, ModeTranslations, correlate_responses
from .fitness import DEFAULT_MEASURE
from .identify import IdentificationResult
from .pso import SwarmState
from .rod_fit import (
    WING_SIDE_MOVES,
    IdentificationSettings,
    RodFitness,
    prepare_rod_fitness,
    run_identification,
)
from .rods import (
    DEFAULT_AREA_M2,
    RodInterface,
    RodParameters,
    RodSet,
    RodStatistics,
    equivalent_model,
    generate_rods,
    rod_interface,
    rod_stiffness,
    shifted_nodes,
)


def wing_rod_interfaces(model: WingModel,
                        wing_side_move: str = "offset_rods") -> tuple[RodInterface, ...]:
    """The wing's two rod interfaces (``"upper"``, ``"lower"``) at the model's extension.

    The normal of each interface is the middle part's outward face normal (toward the wing
    side: +Z for the upper, -Z for the lower interface); nodes outside the overlap are kept
    out (reported by the rod statistics). Both move forms move the wing-side contact nodes.

    Parameters
    ----------
    model : WingModel
    wing_side_move : {"offset_rods", "surface_nodes"}

    Returns
    -------
    tuple of RodInterface, shape (2,)
    """
    if wing_side_move not in WING_SIDE_MOVES:
        raise ValueError(f"wing_side_move must be one of {WING_SIDE_MOVES}, got {wing_side_move!r}")
    nodes = model.mesh.nodes_m
    out = []
    for key, (wing_set, middle_set) in INTERFACES.items():
        wf, mf = model.face_sets[wing_set], model.face_sets[middle_set]
        normals = np.vstack([mf.quad_normals, mf.triangle_normals])
        normal = normals.mean(axis=0)
        out.append(rod_interface(nodes, wf.nodes, mf.nodes, normal, wing_faces=wf.arrays(),
                                 middle_faces=mf.arrays(), name=key))
    return tuple(out)


@dataclass(frozen=True, eq=False)
class EquivalentModel:
    """The assembled rod-equivalent model of the wing at one extension.

    Attributes
    ----------
    model : WingModel
        The wing (unshifted coordinates) [m].
    parameters : RodParameters
    wing_side_move : str
        One of :data:`WING_SIDE_MOVES`.
    mesh : Mesh
        The continuum as assembled: ``model.mesh`` for ``"offset_rods"``, the mesh with the
        wing-side contact nodes moved for ``"surface_nodes"`` (rods not included) [m].
    rod_nodes_m : ndarray, shape (n_nodes, 3)
        Coordinates the rods are built on (wing-side contact nodes moved by h) [m].
    interfaces : tuple of RodInterface
    rod_sets : tuple of RodSet
        One per interface (``"upper"``, ``"lower"``).
    dofmap : DofMap
        The reference's DOF map (the rods connect existing nodes).
    k, m : csr_matrix, shape (n_dofs, n_dofs), or None
        Stiffness with the rods [N/m] and mass [kg] (rods massless); None when built with
        ``matrices=False`` (for writers that need the model's definition only).
    couplings : dict of str to MortarCoupling
        The mortar pairing the chordwise limiter is built on.
    supports : WingSupports
    area_m2 : float
        Rod area A [m^2].
    """

    model: WingModel
    parameters: RodParameters
    wing_side_move: str
    mesh: Mesh
    rod_nodes_m: np.ndarray
    interfaces: tuple[RodInterface, ...]
    rod_sets: tuple[RodSet, ...]
    dofmap: DofMap
    k: sp.csr_matrix | None
    m: sp.csr_matrix | None
    couplings: dict[str, MortarCoupling]
    supports: WingSupports
    area_m2: float

    @property
    def n_rods(self) -> int:
        return int(sum(r.n_rods for r in self.rod_sets))

    def rod_statistics(self) -> dict[str, RodStatistics]:
        """Rod count, length and inclination statistics, nodes without a rod, per interface."""
        return {i.name: r.statistics() for i, r in zip(self.interfaces, self.rod_sets,
                                                        strict=True)}

    def reduction(self) -> Reduction:
        """Elimination of the supports' constraints, ``u = T u_r + u0``."""
        return build_reduction(self.dofmap.n_dofs, self.supports.prescribed,
                               self.supports.constraints)

    def lower_skin_pressure(self, pressure_pa: float = 1.0) -> np.ndarray:
        """Uniform pressure on the lower skin, pushing up [N], shape (n_dofs,)
        (:func:`telewing.contact.wing.lower_skin_load`)."""
        return lower_skin_load(self.model, self.dofmap, pressure_pa)


def build_equivalent_model(
    model: WingModel,
    params: RodParameters,
    supports: SupportSettings = DEFAULT_SUPPORTS,
    *,
    area_m2: float = DEFAULT_AREA_M2,
    wing_side_move: str = "offset_rods",
    matrices: bool = True,
    interfaces: tuple[RodInterface, ...] | None = None,
) -> EquivalentModel:
    """Assemble the rod-equivalent model of the wing at the model's extension (docs/method.md §4).

    Parameters
    ----------
    model : WingModel
        The wing at any extension (``WingMesh.at_extension``).
    params : RodParameters
        E [Pa], h [m], alpha [-].
    supports : SupportSettings
        Forms of the clamp, chordwise limiter and spanwise lock (as in the reference).
    area_m2 : float
        Rod area A [m^2] (default 1 mm^2).
    wing_side_move : {"offset_rods", "surface_nodes"}
        See the module notes.
    matrices : bool
        Assemble K and M (default); False leaves them None (a Nastran deck needs only the
        definition; at the paper size the assembly is the memory peak, about 9 GB).
    interfaces : tuple of RodInterface, optional
        The rod interfaces; default :func:`wing_rod_interfaces` (the whole overlap).

    Returns
    -------
    EquivalentModel
    """
    if interfaces is None:
        interfaces = wing_rod_interfaces(model, wing_side_move)
    h, alpha = params.gap_m, params.length_coefficient
    dofmap = build_dof_map(model.mesh)
    if wing_side_move == "offset_rods":
        mesh = model.mesh
        rod_nodes = shifted_nodes(model.mesh.nodes_m, interfaces, h)
        rod_sets = tuple(generate_rods(rod_nodes, i, h, alpha) for i in interfaces)
    else:
        rm = equivalent_model(model.mesh, interfaces, params, area_m2=area_m2)
        mesh = Mesh(rm.mesh.nodes_m, model.mesh.blocks, model.mesh.node_sets)
        rod_nodes, rod_sets = rm.mesh.nodes_m, rm.rod_sets
    k = m = None
    if matrices:
        k, m = assemble(mesh, dofmap)
        k = (k + rod_stiffness(rod_nodes, rod_sets, dofmap, params.youngs_modulus_pa,
                                area_m2)).tocsr()
    couplings = wing_couplings(model, supports.slave_side)
    return EquivalentModel(
        model=model, parameters=params, wing_side_move=wing_side_move, mesh=mesh,
        rod_nodes_m=rod_nodes, interfaces=interfaces, rod_sets=rod_sets, dofmap=dofmap,
        k=k, m=m, couplings=couplings,
        supports=wing_supports(model, dofmap, couplings, supports), area_m2=float(area_m2),
    )


def equivalent_static(eq: EquivalentModel, pressure_pa: float = 1.0) -> np.ndarray:
    """Static response to a uniform pressure on the lower skin (pushing up).

    Parameters
    ----------
    eq : EquivalentModel
    pressure_pa : float
        Pressure [Pa] (docs/method.md §2: 1 Pa).

    Returns
    -------
    ndarray, shape (n_dofs,)
        Displacements [m] and rotations [rad].
    """
    return solve_static(eq.k, eq.lower_skin_pressure(pressure_pa), eq.reduction()).u


def equivalent_modes(eq: EquivalentModel, n_modes: int, **modal_options) -> ModalSolution:
    """Lowest natural modes of the rod-equivalent model (mass-normalised, no damping).

    Parameters
    ----------
    eq : EquivalentModel
    n_modes : int
    modal_options : passed to :func:`telewing.fem.modal.solve_modes`
    """
    return solve_modes(eq.k, eq.m, eq.reduction(), n_modes, **modal_options)


# --------------------------------------------------------------------------- identification
#: The wing's fitness is the generic one (:mod:`telewing.equivalence.rod_fit`).
WingFitness = RodFitness


def prepare_wing_fitness(ref: ContactLayout, u_exact: np.ndarray,
                         settings: IdentificationSettings | None = None, *,
                         interfaces: tuple[RodInterface, ...] | None = None) -> RodFitness:
    """One-time set-up of the fast fitness on the reference's mesh, supports and load.

    Parameters
    ----------
    ref : ContactLayout
    u_exact : ndarray, shape (n_dofs,)
        Reference static solution (``reference_static(ref).u``) [m, rad].
    settings : IdentificationSettings, optional
    interfaces : tuple of RodInterface, optional
        The rod interfaces; default :func:`wing_rod_interfaces` (the whole overlap). A probe of
        another candidate set passes its own (benchmarks/probe_closed_rods.py).

    Returns
    -------
    WingFitness
    """
    settings = IdentificationSettings() if settings is None else settings
    if interfaces is None:
        interfaces = wing_rod_interfaces(ref.model, settings.wing_side_move)
    return prepare_rod_fitness(ref.model.mesh, ref.dofmap, interfaces,
                               ref.lower_skin_pressure(settings.pressure_pa),
                               ref.model.mesh.node_sets["focus"], ref.supports.prescribed,
                               ref.supports.constraints, u_exact, settings)


def identify_wing(
    ref: ContactLayout,
    u_exact: np.ndarray,
    settings: IdentificationSettings | None = None,
    callback: Callable[[int, float, RodParameters], None] | None = None,
    *,
    fitness: WingFitness | None = None,
    start: SwarmState | None = None,
    on_state: Callable[[SwarmState], None] | None = None,
) -> IdentificationResult:
    """Identify (E, h, alpha) of the wing's rods against the contact reference (docs/method.md §5).

    Parameters
    ----------
    ref : ContactLayout
        The contact reference (normally at e = 1000 mm): a full reference model or only its
        layout (:func:`telewing.contact.reference.contact_layout`); the matrices are not used.
    u_exact : ndarray, shape (n_dofs,)
        Its static solution under ``settings.pressure_pa`` on the lower skin [m, rad].
    settings : IdentificationSettings, optional
    callback : callable, optional
        ``callback(iteration, best_fitness, best_parameters)`` after every iteration.
    fitness : WingFitness, optional
        A prepared fitness (:func:`prepare_wing_fitness`) to reuse; built if not given.
    start : SwarmState, optional
        Checkpoint of an interrupted swarm with the same ``settings`` to continue from
        (:func:`telewing.equivalence.identify.identify`); the result equals the uninterrupted
        run's. ``timings_s`` are this call's (``swarm_s`` covers the resumed iterations only).
    on_state : callable, optional
        ``on_state(state)`` with the swarm's state after every iteration, before ``callback``
        (the caller stores it; nothing is written here).

    Returns
    -------
    IdentificationResult
        ``timings_s``: ``setup_s``, ``swarm_s``, ``per_evaluation_s``, ``n_evaluations``,
        ``n_interface_dofs``.
    """
    settings = IdentificationSettings() if settings is None else settings
    fit = prepare_wing_fitness(ref, u_exact, settings) if fitness is None else fitness
    # prepared here: release its sparse factor (GBs at paper size) after the run
    return run_identification(fit, settings, callback, start=start, on_state=on_state,
                              close=fitness is None)


# --------------------------------------------------------------------------- correlation
def correlate(
    ref: ContactLayout,
    u_exact: np.ndarray,
    ref_modes: ModalSolution,
    eq: EquivalentModel,
    n_modes: int,
    *,
    pressure_pa: float = 1.0,
    normalisation: str = "focus_max",
    eq_modes: ModalSolution | ModeTranslations | None = None,
    ref_classes: ModeClasses | None = None,
    eq_classes: ModeClasses | None = None,
    measure: str = DEFAULT_MEASURE,
) -> Correlation:
    """Correlate the equivalent model with the reference, statically and modally.

    Parameters
    ----------
    ref : ContactLayout
    u_exact : ndarray, shape (n_dofs,)
        Reference static solution under ``pressure_pa`` [m, rad].
    ref_modes : ModalSolution
        Reference modes (at least ``n_modes``; the study's are linearised about the loaded
        state, :func:`telewing.contact.reference.reference_modes`).
    eq : EquivalentModel
        On the same wing model (same node numbering).
    n_modes : int
        Modes compared: the first ``n_modes`` of each model, or, when both ``ref_classes`` and
        ``eq_classes`` are given, the first ``n_modes`` out-of-plane wing modes (bending,
        torsion) of each model.
    pressure_pa : float
        Lower-skin pressure of the static case [Pa].
    normalisation : str
        Static error normalisation, one of
        :data:`telewing.equivalence.correlation.NORMALISATIONS` (default ``"focus_max"``).
    eq_modes : ModalSolution or ModeTranslations, optional
        Precomputed modes of ``eq`` (a morph state's stored ones:
        :class:`telewing.equivalence.correlation.ModeTranslations`); solved if not given
        (required with ``eq_classes``).
    ref_classes, eq_classes : ModeClasses, optional
        Classes of every mode of ``ref_modes`` and of ``eq_modes``
        (:func:`telewing.modal.classes.wing_mode_classes`); with both, the out-of-plane wing
        modes are compared (see ``n_modes``). Either alone is only recorded.
    measure : str
        The criterion reported as ``fitness`` (every criterion is in ``criteria``).

    Returns
    -------
    Correlation

    Raises
    ------
    ValueError
        If a model has fewer than ``n_modes`` modes (out-of-plane wing modes with classes), or
        the classes do not match the modes.
    """
    if eq.dofmap.n_dofs != ref.dofmap.n_dofs:
        raise ValueError("correlate: the equivalent and reference models differ in DOFs")
    focus = ref.model.mesh.node_sets["focus"]
    u_eq = equivalent_static(eq, pressure_pa)
    if eq_modes is None and eq_classes is not None:
        raise ValueError("correlate: eq_classes given without the eq_modes they classify")
    modes = equivalent_modes(eq, n_modes) if eq_modes is None else eq_modes
    return correlate_responses(ref.dofmap, focus, u_exact, u_eq, ref_modes, modes, n_modes,
                               normalisation=normalisation, ref_classes=ref_classes,
                               eq_classes=eq_classes, measure=measure)
