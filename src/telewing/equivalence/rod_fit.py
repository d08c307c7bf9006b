"""Fitness and swarm identification of rod parameters on any contact model
(docs/method.md §5, docs/equivalence.md): the one-time set-up of the fast fitness
(:func:`prepare_rod_fitness`) and the swarm run with its timings (:func:`run_identification`).
The telescopic wing (:mod:`telewing.equivalence.wing`) and a user's structure
(:mod:`telewing.structure.chain`, docs/structure.md) both go through these two functions.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..fem.constraints import LinearConstraints, Prescribed
from ..fem.dofs import DofMap
from ..fem.mesh import Mesh
from .fast import OUTPUTS, UPDATES, FastRodModel, prepare_fast_model
from .fitness import DEFAULT_MEASURE, MEASURES, focus_dofs
from .identify import IdentificationResult, ParameterBounds, identify
from .pso import PSOSettings, SwarmState
from .rods import DEFAULT_AREA_M2, RodInterface, RodParameters

#: Relative interface residual of the swarm's PCG solutions on the large-interface route
#: (``krylov_tol`` of :func:`telewing.equivalence.fast.prepare_fast_model`): one inner PCG solve
#: instead of two, half the products with the interface matrices, and the fitness within
#: 2.7e-9 of the 1e-8 solution (measured on the coarse and medium wing; docs/equivalence.md,
#: "Accuracy the swarm needs"). The swarm's decisions compare fitness values that differ by far
#: more; the identified set is then solved directly for the correlation.
SWARM_KRYLOV_TOL = 1.0e-5
#: Forms of the wing-side move (:mod:`telewing.equivalence.wing`, module notes).
WING_SIDE_MOVES = ("offset_rods", "surface_nodes")


@dataclass(frozen=True)
class IdentificationSettings:
    """Settings of a rod-parameter identification (docs/method.md §5; the wing's and a user's
    structure's, docs/structure.md).

    Attributes
    ----------
    pso : PSOSettings
        Swarm (population, iterations, w, c1, c2, seed); default 50 x 50, seed 0.
    bounds : ParameterBounds
        Search box (E from 10 MPa to 1000 GPa on a log scale, h 0.05-1 mm, alpha 1-10).
    area_m2 : float
        Rod area A [m^2] (default 1 mm^2).
    pressure_pa : float
        Lower-skin pressure of the wing's static case [Pa] (the reference's load; not used
        for a user's structure, whose load is its own).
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
class RodFitness:
    """Batch fitness of a rod model against the reference focus response.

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


def prepare_rod_fitness(mesh: Mesh, dofmap: DofMap, interfaces: Sequence[RodInterface],
                        f: np.ndarray, focus_nodes: np.ndarray,
                        prescribed: Sequence[Prescribed], constraints: Sequence[LinearConstraints],
                        u_exact: np.ndarray,
                        settings: IdentificationSettings | None = None) -> RodFitness:
    """One-time set-up of the fast fitness on a contact model's mesh, supports and load.

    Parameters
    ----------
    mesh : Mesh
        The contact model's mesh (unshifted) [m].
    dofmap : DofMap
    interfaces : sequence of RodInterface
    f : ndarray, shape (n_dofs,)
        The static load [N, N m].
    focus_nodes : int ndarray, shape (n_focus,)
        Nodes whose translations the fitness compares.
    prescribed, constraints : the model's supports (those of the contact model)
    u_exact : ndarray, shape (n_dofs,)
        Reference static solution under ``f`` [m, rad].
    settings : IdentificationSettings, optional
        Box, rod area, measure, update and output of the fast path (``pressure_pa`` unused).

    Returns
    -------
    RodFitness
    """
    settings = IdentificationSettings() if settings is None else settings
    u_exact = np.asarray(u_exact, dtype=float)
    if u_exact.shape != (dofmap.n_dofs,):
        raise ValueError(f"u_exact must have shape ({dofmap.n_dofs},), got {u_exact.shape}")
    t0 = time.perf_counter()
    out = focus_dofs(dofmap, focus_nodes)
    b = settings.bounds
    fast = prepare_fast_model(
        mesh, dofmap, interfaces, f, out, prescribed, constraints, area_m2=settings.area_m2,
        max_gap_m=b.gap_m[1], move_elements=settings.wing_side_move == "surface_nodes",
        max_length_m=b.gap_m[1] * b.length_coefficient[1], update=settings.update,
        output=settings.output, krylov_tol=SWARM_KRYLOV_TOL,
    )
    return RodFitness(fast, u_exact[out], settings.measure, time.perf_counter() - t0)


def run_identification(
    fit: RodFitness,
    settings: IdentificationSettings,
    callback: Callable[[int, float, RodParameters], None] | None = None,
    *,
    start: SwarmState | None = None,
    on_state: Callable[[SwarmState], None] | None = None,
    close: bool = False,
) -> IdentificationResult:
    """The swarm of :func:`telewing.equivalence.identify.identify` on a prepared fitness.

    Parameters
    ----------
    fit : RodFitness
    settings : IdentificationSettings
        Its ``bounds`` and ``pso`` are used.
    callback : callable, optional
        ``callback(iteration, best_fitness, best_parameters)`` after every iteration.
    start : SwarmState, optional
        Checkpoint to continue from (the result equals the uninterrupted run's).
    on_state : callable, optional
        ``on_state(state)`` after every iteration, before ``callback``.
    close : bool
        Release the fast model's sparse factor afterwards (when the caller prepared ``fit``
        only for this run).

    Returns
    -------
    IdentificationResult
        ``timings_s``: ``setup_s``, ``swarm_s``, ``per_evaluation_s``, ``n_evaluations``,
        ``n_interface_dofs``.
    """
    t0 = time.perf_counter()
    try:
        result = identify(fit, settings.bounds, settings.pso, callback, start=start,
                          on_state=on_state)
    finally:
        if close:
            fit.fast.close()
    swarm_s = time.perf_counter() - t0
    n_eval = result.swarm.n_evaluations
    timings = {"setup_s": fit.setup_s, "swarm_s": swarm_s,
               "per_evaluation_s": swarm_s / max(n_eval, 1), "n_evaluations": float(n_eval),
               "n_interface_dofs": float(fit.fast.n_interface_dofs)}
    return replace(result, timings_s=timings)
