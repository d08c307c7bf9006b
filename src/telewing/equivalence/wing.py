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

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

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
from ..fem.assembly import assemble, scatter
from ..fem.constraints import Reduction, build_reduction
from ..fem.dofs import DofMap, build_dof_map
from ..fem.elements.rod import stiffness_mass as rod_stiffness_mass
from ..fem.materials import IsotropicMaterial
from ..fem.mesh import Mesh
from ..fem.modal import ModalSolution, solve_modes
from ..fem.static import solve_static
from ..geometry.model import WingModel
from ..modal.classes import ModeClasses
from .correlation import (
    NORMALISATIONS,
    ModalCorrelation,
    StaticErrorMap,
    correlate_modes,
    static_error_map,
)
from .fast import OUTPUTS, UPDATES, FastRodModel, prepare_fast_model
from .fitness import DEFAULT_MEASURE, MEASURES, all_criteria, focus_dofs
from .identify import IdentificationResult, ParameterBounds, identify
from .pso import PSOSettings, SwarmState
from .rods import (
    DEFAULT_AREA_M2,
    RodInterface,
    RodParameters,
    RodSet,
    RodStatistics,
    equivalent_model,
    generate_rods,
    rod_interface,
    shifted_nodes,
)

#: Forms of the wing-side move (module notes).
WING_SIDE_MOVES = ("offset_rods", "surface_nodes")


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


def _rod_stiffness(nodes_m: np.ndarray, rod_sets, dofmap: DofMap, youngs_modulus_pa: float,
                   area_m2: float) -> sp.csr_matrix:
    """Global stiffness of the rods on ``nodes_m`` (docs/method.md §4 kernel) [N/m]."""
    material = IsotropicMaterial(youngs_modulus_pa, 0.0, 0.0, "rods")
    edofs, mats = [], []
    for rs in rod_sets:
        if rs.n_rods:
            k, _ = rod_stiffness_mass(nodes_m[rs.node_pairs], np.full(rs.n_rods, area_m2),
                                      material)
            edofs.append(dofmap.element_dofs(rs.node_pairs, 3))
            mats.append(k)
    return scatter(dofmap.n_dofs, edofs, mats)


def build_equivalent_model(
    model: WingModel,
    params: RodParameters,
    supports: SupportSettings = DEFAULT_SUPPORTS,
    *,
    area_m2: float = DEFAULT_AREA_M2,
    wing_side_move: str = "offset_rods",
    matrices: bool = True,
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

    Returns
    -------
    EquivalentModel
    """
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
        k = (k + _rod_stiffness(rod_nodes, rod_sets, dofmap, params.youngs_modulus_pa,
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
@dataclass(frozen=True)
class IdentificationSettings:
    """Settings of the wing's rod-parameter identification (docs/method.md §5).

    Attributes
    ----------
    pso : PSOSettings
        Swarm (population, iterations, w, c1, c2, seed); default 50 x 50, seed 0.
    bounds : ParameterBounds
        Search box (E from 10 MPa to 1000 GPa on a log scale, h 0.05-1 mm, alpha 1-10).
    area_m2 : float
        Rod area A [m^2] (default 1 mm^2).
    pressure_pa : float
        Lower-skin pressure of the static case [Pa] (the reference's load).
    wing_side_move : {"offset_rods", "surface_nodes"}
    measure : {"relative_error", "cosine", "cosine_magnitude"}
        Fitness criterion (:data:`telewing.equivalence.fitness.MEASURES`; default
        :data:`~telewing.equivalence.fitness.DEFAULT_MEASURE`, chosen by measurement in
        docs/equivalence.md; ``"cosine"`` is the article's).
    update : {"woodbury", "schur"}
        Per-evaluation solve of the fast path (:mod:`telewing.equivalence.fast`);
        ``"woodbury"`` needs ``wing_side_move="offset_rods"``.
    output : {"auto", "dense", "solve"}
        Focus displacements of the fast path from a dense ``Q_oJ`` or by back-substitution
        (``"auto"``: dense while ``Q_oJ`` fits 1 GiB; the paper mesh needs ``"solve"``).
    """

    pso: PSOSettings = field(default_factory=PSOSettings)
    bounds: ParameterBounds = field(default_factory=ParameterBounds)
    area_m2: float = DEFAULT_AREA_M2
    pressure_pa: float = 1.0
    wing_side_move: str = "offset_rods"
    measure: str = DEFAULT_MEASURE
    update: str = "woodbury"
    output: str = "auto"

    def __post_init__(self) -> None:
        if not (np.isfinite(self.area_m2) and self.area_m2 > 0.0):
            raise ValueError(f"area_m2 must be > 0, got {self.area_m2}")
        if not (np.isfinite(self.pressure_pa) and self.pressure_pa != 0.0):
            raise ValueError(f"pressure_pa must be finite and non-zero, got {self.pressure_pa}")
        if self.wing_side_move not in WING_SIDE_MOVES:
            raise ValueError(f"wing_side_move must be one of {WING_SIDE_MOVES}, "
                             f"got {self.wing_side_move!r}")
        if self.measure not in MEASURES:
            raise ValueError(f"measure must be one of {sorted(MEASURES)}, got {self.measure!r}")
        if self.update not in UPDATES:
            raise ValueError(f"update must be one of {UPDATES}, got {self.update!r}")
        if self.output not in OUTPUTS:
            raise ValueError(f"output must be one of {OUTPUTS}, got {self.output!r}")
        if self.update == "woodbury" and self.wing_side_move != "offset_rods":
            raise ValueError('update="woodbury" needs wing_side_move="offset_rods"')


@dataclass(frozen=True, eq=False)
class WingFitness:
    """Batch fitness of the wing's rod model against the reference focus response.

    Call with parameters of shape (n, 3) (E [Pa], h [m], alpha [-]) -> F of shape (n,).

    Attributes
    ----------
    fast : FastRodModel
    u_exact_o : ndarray, shape (3 n_focus,)
        Reference focus translations [m].
    measure : str
    setup_s : float
        Wall time of the one-time set-up [s].
    """

    fast: FastRodModel
    u_exact_o: np.ndarray
    measure: str
    setup_s: float

    def __call__(self, params) -> np.ndarray:
        return self.fast.fitness(params, self.u_exact_o, self.measure)


def prepare_wing_fitness(ref: ContactLayout, u_exact: np.ndarray,
                         settings: IdentificationSettings | None = None) -> WingFitness:
    """One-time set-up of the fast fitness on the reference's mesh, supports and load.

    Parameters
    ----------
    ref : ContactLayout
    u_exact : ndarray, shape (n_dofs,)
        Reference static solution (``reference_static(ref).u``) [m, rad].
    settings : IdentificationSettings, optional

    Returns
    -------
    WingFitness
    """
    settings = IdentificationSettings() if settings is None else settings
    u_exact = np.asarray(u_exact, dtype=float)
    if u_exact.shape != (ref.dofmap.n_dofs,):
        raise ValueError(f"u_exact must have shape ({ref.dofmap.n_dofs},), got {u_exact.shape}")
    t0 = time.perf_counter()
    interfaces = wing_rod_interfaces(ref.model, settings.wing_side_move)
    out = focus_dofs(ref.dofmap, ref.model.mesh.node_sets["focus"])
    b = settings.bounds
    fast = prepare_fast_model(
        ref.model.mesh, ref.dofmap, interfaces, ref.lower_skin_pressure(settings.pressure_pa),
        out, ref.supports.prescribed, ref.supports.constraints, area_m2=settings.area_m2,
        max_gap_m=b.gap_m[1], move_elements=settings.wing_side_move == "surface_nodes",
        max_length_m=b.gap_m[1] * b.length_coefficient[1], update=settings.update,
        output=settings.output,
    )
    return WingFitness(fast, u_exact[out], settings.measure, time.perf_counter() - t0)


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
    t0 = time.perf_counter()
    try:
        result = identify(fit, settings.bounds, settings.pso, callback, start=start,
                          on_state=on_state)
    finally:
        if fitness is None:  # prepared here: release its sparse factor (GBs at paper size) now
            fit.fast.close()
    swarm_s = time.perf_counter() - t0
    n_eval = result.swarm.n_evaluations
    timings = {"setup_s": fit.setup_s, "swarm_s": swarm_s,
               "per_evaluation_s": swarm_s / max(n_eval, 1), "n_evaluations": float(n_eval),
               "n_interface_dofs": float(fit.fast.n_interface_dofs)}
    return replace(result, timings_s=timings)


# --------------------------------------------------------------------------- correlation
@dataclass(frozen=True, eq=False)
class Correlation:
    """Static and modal correlation of the equivalent model with the reference (docs/method.md §6).

    Attributes
    ----------
    focus_nodes : int ndarray, shape (n_focus,)
    u_reference, u_equivalent : ndarray, shape (n_dofs,)
        Static solutions [m, rad].
    fitness : float
        The identification's criterion (``criterion``) of the two static responses on the
        focus nodes.
    static : StaticErrorMap
        Error per focus node (normalisation in ``static.normalisation``) and its maximum.
    modal : ModalCorrelation
        MAC (n_modes x n_modes), pairing, paired frequencies and relative errors.
    reference_hz, equivalent_hz : ndarray, shape (n_modes,)
        Frequencies of the compared modes of each model [Hz], ascending (the rows and the
        columns of ``modal.mac``).
    reference_mode_index, equivalent_mode_index : int ndarray, shape (n_modes,)
        Which modes were compared: 0-based indices into each model's full mode list, ascending
        (``modal.pairing`` indexes these subsets). ``arange(n_modes)`` without mode classes;
        the first ``n_modes`` out-of-plane wing modes with them.
    reference_classes, equivalent_classes : tuple of str
        Class of each compared mode (:data:`telewing.modal.classes.MODE_CLASSES`), empty when
        that model's classes were not given.
    selection : {"first", "out-of-plane"}
        How the compared modes were chosen.
    criterion : str
        Name of the criterion in ``fitness`` (:data:`telewing.equivalence.fitness.MEASURES`).
    criteria : dict of str to float
        The value of every criterion of ``MEASURES`` for the same two responses.
    """

    focus_nodes: np.ndarray
    u_reference: np.ndarray
    u_equivalent: np.ndarray
    fitness: float
    static: StaticErrorMap
    modal: ModalCorrelation
    reference_hz: np.ndarray
    equivalent_hz: np.ndarray
    reference_mode_index: np.ndarray
    equivalent_mode_index: np.ndarray
    reference_classes: tuple[str, ...] = ()
    equivalent_classes: tuple[str, ...] = ()
    selection: str = "first"
    criterion: str = DEFAULT_MEASURE
    criteria: dict = field(default_factory=dict)

    def pairs(self) -> list[dict]:
        """One record per pair of modes, ascending in the reference mode: ``reference_mode``,
        ``equivalent_mode`` (numbers from 1 in each model's full mode list), their classes
        (None when not known), frequencies [Hz], relative frequency error and MAC."""
        pr, mc = self.modal.pairing, self.modal
        out = []
        for k, (i, j) in enumerate(zip(pr.reference_modes, pr.equivalent_modes, strict=True)):
            out.append({
                "reference_mode": int(self.reference_mode_index[i]) + 1,
                "equivalent_mode": int(self.equivalent_mode_index[j]) + 1,
                "reference_class": self.reference_classes[i] if self.reference_classes
                else None,
                "equivalent_class": self.equivalent_classes[j] if self.equivalent_classes
                else None,
                "reference_hz": float(mc.reference_hz[k]),
                "equivalent_hz": float(mc.equivalent_hz[k]),
                "relative_error": float(mc.relative_error[k]),
                "mac": float(pr.paired_mac[k]),
            })
        return out

    def summary(self) -> dict[str, float]:
        """Headline figures (percent where named so): ``fitness`` is the identification's
        criterion, ``fitness_<name>`` every criterion."""
        return {
            "fitness": self.fitness,
            **{f"fitness_{k}": v for k, v in self.criteria.items()},
            "max_static_error_percent": 100.0 * self.static.max_abs_error,
            "max_abs_frequency_error_percent": 100.0 * self.modal.max_abs_relative_error,
            "min_paired_mac": self.modal.pairing.min_paired_mac,
            "max_off_pair_mac": self.modal.pairing.max_off_pair_mac,
        }


def correlate(
    ref: ContactLayout,
    u_exact: np.ndarray,
    ref_modes: ModalSolution,
    eq: EquivalentModel,
    n_modes: int,
    *,
    pressure_pa: float = 1.0,
    normalisation: str = "focus_max",
    eq_modes: ModalSolution | None = None,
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
    eq_modes : ModalSolution, optional
        Precomputed modes of ``eq``; solved if not given (required with ``eq_classes``).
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
    if normalisation not in NORMALISATIONS:
        raise ValueError(f"normalisation must be one of {NORMALISATIONS}, got {normalisation!r}")
    if eq.dofmap.n_dofs != ref.dofmap.n_dofs:
        raise ValueError("correlate: the equivalent and reference models differ in DOFs")
    if ref_modes.n_modes < n_modes:
        raise ValueError(f"correlate: {n_modes} modes asked, the reference has "
                         f"{ref_modes.n_modes}")
    focus = ref.model.mesh.node_sets["focus"]
    out = focus_dofs(ref.dofmap, focus)
    u_eq = equivalent_static(eq, pressure_pa)
    u_ref = np.asarray(u_exact, dtype=float)
    static = static_error_map(u_ref[out], u_eq[out], normalisation)
    if measure not in MEASURES:
        raise ValueError(f"correlate: measure must be one of {sorted(MEASURES)}, got {measure!r}")
    criteria = all_criteria(u_ref[out], u_eq[out])
    if eq_modes is None and eq_classes is not None:
        raise ValueError("correlate: eq_classes given without the eq_modes they classify")
    modes = equivalent_modes(eq, n_modes) if eq_modes is None else eq_modes
    if modes.n_modes < n_modes:
        raise ValueError(f"correlate: only {modes.n_modes} equivalent modes converged")
    for name, c, m in (("ref_classes", ref_classes, ref_modes), ("eq_classes", eq_classes, modes)):
        if c is not None and len(c.classes) != m.n_modes:
            raise ValueError(f"correlate: {name} has {len(c.classes)} modes, the modes "
                             f"{m.n_modes}")
    if ref_classes is not None and eq_classes is not None:
        selection = "out-of-plane"
        i_ref, i_eq = ref_classes.out_of_plane[:n_modes], eq_classes.out_of_plane[:n_modes]
        for model, idx, total in (("reference", i_ref, ref_modes.n_modes),
                                  ("equivalent", i_eq, modes.n_modes)):
            if idx.size < n_modes:
                raise ValueError(f"correlate: {n_modes} out-of-plane wing modes asked, the "
                                 f"{model} model has {idx.size} among its {total} modes "
                                 "(compute more modes)")
    else:
        selection = "first"
        i_ref = i_eq = np.arange(n_modes)
    common = ref.dofmap.dofs(np.arange(ref.dofmap.index.shape[0]), (0, 1, 2))
    modal = correlate_modes(ref_modes.frequencies_hz[i_ref], ref_modes.phi[np.ix_(common, i_ref)],
                            modes.frequencies_hz[i_eq], modes.phi[np.ix_(common, i_eq)])
    return Correlation(focus_nodes=focus, u_reference=u_ref, u_equivalent=u_eq,
                       fitness=criteria[measure], criterion=measure, criteria=criteria,
                       static=static, modal=modal,
                       reference_hz=ref_modes.frequencies_hz[i_ref].copy(),
                       equivalent_hz=modes.frequencies_hz[i_eq].copy(),
                       reference_mode_index=np.array(i_ref, dtype=np.int64),
                       equivalent_mode_index=np.array(i_eq, dtype=np.int64),
                       reference_classes=() if ref_classes is None else
                       tuple(ref_classes.classes[i] for i in i_ref),
                       equivalent_classes=() if eq_classes is None else
                       tuple(eq_classes.classes[i] for i in i_eq),
                       selection=selection)
