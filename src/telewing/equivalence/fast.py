"""Fast fitness evaluation: factor the rod-free model once, solve in the interface DOFs.

The parameters (E, h, alpha) change only the rods and, when a part's contact nodes alone are
moved, the elements next to the interface that the move distorts (see
:mod:`telewing.equivalence.rods`). Everything else — the rod-free stiffness of all other
elements, the constraints, the load — is fixed. With ``u = T u_r + u0`` the elimination of the
prescribed and multipoint-constrained DOFs (:func:`telewing.fem.constraints.build_reduction`),

    K_r(p) = K_0r + T_S^T K_S(p) T_S,

where ``S`` are the global DOFs that the parameters touch (the translations of every overlap
node of every interface, plus all DOFs of the distorted elements), ``K_S(p)`` is the stiffness
of the rods and of the distorted elements on those DOFs, and ``K_0r = T^T K_0 T`` is the reduced
stiffness of all other elements. The reduced DOFs split into ``J`` (those that ``T_S`` touches)
and ``R`` (the rest). ``K_0`` is singular in general — the wing side hangs only on the rods — but
``K_RR`` is not, since fixing the interface holds every part. Static condensation (a Schur
complement, Guyan 1965 / Przemieniecki 1968 substructuring) gives, computed ONCE with ``n_J``
right-hand sides on one sparse factorization of ``K_RR``,

    S_JJ = K_JJ - K_JR K_RR^-1 K_RJ,     g_J = f_J - K_JR K_RR^-1 f_R,

and for the output (focus) DOFs ``o``: ``u_o = a_o + Q_oJ u_J`` with
``a_o = T_oR K_RR^-1 f_R + u0_o`` and ``Q_oJ = T_oJ - T_oR K_RR^-1 K_RJ``. Each evaluation is then
exact and costs one assembly of the rods (KD-tree) and one dense Cholesky factorization of

    (S_JJ + T_SJ^T K_S(p) T_SJ) u_J = g_J - T_SJ^T K_S(p) u0_S,

independent of the model size (``n_J^3 / 3`` flops; it grows with the interface only). The full
displacement vector, when wanted, costs one more back-substitution with ``K_RR``. A parameter set
that leaves the interface system singular (for example alpha = 1 on non-matching meshes: hardly
any rods) is reported as NaN.

Woodbury on the rods (``update="woodbury"``): when the parameters change only rods (no
distorted elements) and there are fewer rods than interface DOFs — the telescopic wing's
coarse interfaces, where ``l <= alpha h <= 10 mm`` reaches only nearly facing nodes — the
interface system is a rank-``n_rods`` update of ``S_JJ``. ``S_JJ`` itself is singular (the wing
side hangs on the rods), so a fixed regularisation ``P = k_0 U_P^T U_P`` (grounded springs on
the translations of three non-collinear wing-side nodes, ``k_0`` the mean diagonal of
``S_JJ``) makes ``A = S_JJ + P`` positive definite; ``A^-1`` is formed once. Per evaluation,
with ``U = [U_rods; U_P]`` and ``D = diag(E A / l, -k_0)`` (the springs removed again),

    (A + U^T D U)^-1 = A^-1 - A^-1 U^T (D^-1 + U A^-1 U^T)^-1 U A^-1

(Woodbury 1950; Hager, SIAM Review 31, 1989), a dense solve of size ``n_rods + 9`` instead
of ``n_J``. The capacitance matrix is singular exactly when the rod model is (matrix
determinant lemma); a pivot of its springs block below
:data:`telewing.equivalence.woodbury.SPRING_PIVOT_TOLERANCE`, or a residual of the
interface equations still above 1e-8 relative after three steps of iterative refinement
(the subtraction of the regularisation loses digits when the rods are soft), reports NaN.
With many rods (fine meshes) the Schur path (``update="schur"``, the default) is cheaper.

Candidate nodes (``max_length_m``): a node that has no node of the other surface within the
largest rod length ``alpha h`` that will be evaluated (plus the largest move) can never carry
a rod; such nodes are left out of ``S``, which shrinks ``n_J``. Asking for a longer rod later
is an error.

Large interfaces (``output="solve"``, chosen automatically when ``Q_oJ`` would exceed
:data:`DENSE_OUTPUT_MAX_ENTRIES`; the paper mesh: ``n_J = 21,024``): ``S_JJ`` comes from
PARDISO's Schur-complement mode (about one factorization instead of ``n_J`` solves), ``Q_oJ``
is never formed — the focus displacements come from one batched back-substitution of
``K_RR`` — and the Woodbury solutions are checked against the residual of the full sparse
system (:mod:`telewing.equivalence.woodbury`). Deflated PCG (``krylov``,
:mod:`telewing.equivalence.deflated_cg`) is tried first on every set; the sets it does not
solve go to the Woodbury update.

Offset rods (``move_elements=False``): the moved nodes' shift by ``h`` enters the rods'
geometry (length, direction) only; the continuum keeps its coordinates and no element is
distorted. See :mod:`telewing.equivalence.wing` for why the telescopic wing uses this.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.spatial import cKDTree

from ..fem.assembly import assemble, scatter
from ..fem.condensation import Condensation, SingularRestError, condense
from ..fem.constraints import LinearConstraints, Prescribed, Reduction, build_reduction
from ..fem.dense import SINGULAR_PIVOT_RATIO, matmul, symmetric_matmul
from ..fem.dofs import DofMap
from ..fem.elements import block_matrices
from ..fem.elements.rod import axial_stiffness
from ..fem.elements.rod import stiffness_mass as rod_stiffness_mass
from ..fem.kinds import element_kind
from ..fem.materials import IsotropicMaterial
from ..fem.mesh import ElementBlock, Mesh
from ..fem.mkl import pardiso_available
from . import deflated_cg
from .fitness import MEASURES
from .rods import DEFAULT_AREA_M2, RodInterface, generate_rods, shift_directions
from .woodbury import (
    LARGE_CAPACITANCE,
    RegularisedInverse,
    blas_limit,
    capacitance,
    regularised_inverse,
    solve_batch,
    spread_triplet,
)

log = logging.getLogger(__name__)

#: Default BLAS threads of the dense interface factorizations (needs threadpoolctl; without it
#: the BLAS default applies): one, because two threads made small factorizations many times
#: slower on a shared 2-core machine (measurements: docs/equivalence.md, "Large interfaces").
DENSE_BLAS_THREADS = 1
#: Relative residual of the interface equations above which a Woodbury solution counts as
#: singular (NaN).
WOODBURY_RESIDUAL = 1.0e-8
#: Steps of iterative refinement of a Woodbury solution before it is declared singular.
WOODBURY_REFINEMENTS = 3
#: The same with the float32 ``A^-1`` of the large-interface route: its products round in
#: float32, so each step gains about two digits instead of about eight (measured on the
#: two-layer test model, E = 1000 GPa, h = 0.05 mm, alpha = 10: 2.6e-2, 7.2e-4, 7.0e-6,
#: 6.9e-8, 1.0e-9).
WOODBURY_REFINEMENTS_SINGLE = 10
#: Interface updates of :func:`prepare_fast_model`.
UPDATES = ("schur", "woodbury")
#: Output (focus) displacements: dense ``Q_oJ`` or one back-substitution per batch.
OUTPUTS = ("auto", "dense", "solve")
#: Condensation onto J: ``n_j`` back-substitutions or PARDISO's Schur-complement mode.
CONDENSATIONS = ("auto", "solves", "pardiso")
#: ``"auto"`` keeps the dense ``Q_oJ`` up to this many entries (1 GiB), beyond it solves.
DENSE_OUTPUT_MAX_ENTRIES = 2**27
#: Relative interface residual the deflated PCG must reach by default (with the dense S_JJ);
#: the columns that do not reach it go to the Woodbury update. Every PCG solution is then
#: checked against the full system to the same tolerance (``krylov_tol`` of
#: :func:`prepare_fast_model`; the identification's swarm uses a looser one,
#: :data:`telewing.equivalence.rod_fit.SWARM_KRYLOV_TOL`).
KRYLOV_TOL = 1.0e-8
#: Deflated PCG before the Woodbury update: ``"auto"`` = with ``output="solve"`` (large
#: interfaces; keeps S_JJ next to its regularised inverse).
KRYLOV = ("auto", "on", "off")
#: Softest interface modes added to deflated PCG's basis (approximated by
#: :func:`telewing.equivalence.deflated_cg.soft_subspace`), at most n_J / 40 (below that the
#: deflation costs more per iteration than the products it saves): the cap decides up to
#: n_J = 25,600 (coarse 50, medium 218, paper 630). On medium 70 modes - the paper's former
#: 200 in proportion to n_J - needed 519 column products for a batch of 50 where 218 need 416
#: (docs/equivalence.md, "Deflation with the softest interface modes").
DEFLATION_MODES = 640
#: Rod sets of at most this many rods skip PCG on the large-interface route: the Woodbury
#: update (capacitance of order n_rods + 9) refined against the dense S_JJ, then checked against
#: the full system like a PCG solution. PCG needs its most steps for few very stiff rods (the
#: rank-n_rods part of the preconditioned operator has eigenvalues up to E A / l times the
#: interface compliance), the Woodbury update the fewest (docs/equivalence.md, "Few rods: the
#: Woodbury update first").
DIRECT_RODS = 500
#: Memory of the deflated PCG's coarse matrices held at once (``E`` and its factor, 2 n_Z^2
#: numbers per set: 6.6 MB with 640 basis vectors) [bytes]: larger batches are solved in
#: chunks.
KRYLOV_BATCH_BYTES = 2**29
#: Memory of the capacitance factors held at once in a Woodbury batch [bytes].
CAPACITANCE_BATCH_BYTES = 2**30
_UNIT = IsotropicMaterial(1.0, 0.0, 0.0, "unit")


def _subset(block: ElementBlock, mask: np.ndarray) -> ElementBlock:
    return replace(
        block,
        connectivity=block.connectivity[mask],
        thickness_m=None if block.thickness_m is None else block.thickness_m[mask],
        area_m2=None if block.area_m2 is None else block.area_m2[mask],
    )


def _split_distorted(mesh: Mesh, shift: np.ndarray):
    """Blocks split into rigidly moved / unmoved elements and elements the shift distorts."""
    fixed, distorted = [], []
    for block in mesh.blocks:
        sh = shift[block.connectivity]  # (ne, nn, 3)
        bad = np.any(np.abs(sh - sh[:, :1]) > 0.0, axis=(1, 2))
        if np.any(~bad):
            fixed.append(_subset(block, ~bad))
        if np.any(bad):
            distorted.append(_subset(block, bad))
    return tuple(fixed), tuple(distorted)


def _as_parameter_array(params) -> np.ndarray:
    p = np.atleast_2d(np.asarray(params, dtype=float))
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(
            f"parameters must have shape (n, 3) = (E [Pa], h [m], alpha), got {p.shape}")
    bad = ~(np.isfinite(p).all(axis=1) & (p[:, 0] > 0) & (p[:, 1] > 0) & (p[:, 2] >= 1.0))
    if np.any(bad):
        raise ValueError(f"invalid rod parameters (E > 0, h > 0, alpha >= 1): {p[bad][0]}")
    return p


def distinct_rows(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The first row of every group of equal rows of ``p`` (n, d), in the order of ``p``, and
    for every row the position of its group's first row among them.

    Returns
    -------
    keep : int ndarray, shape (n_distinct,)
        Ascending row indices; ``p[keep]`` has no two equal rows.
    columns : int ndarray, shape (n,)
        ``p[keep][columns]`` equals ``p`` row for row (bit for bit).
    """
    _, first, group = np.unique(p, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    return first[order], rank[np.reshape(group, -1)]


@dataclass(frozen=True, eq=False)
class _InterfaceSystem:
    """The condensed interface system ``K_J(p) u_J = b(p)`` without its rods (module docstring).

    Attributes
    ----------
    cond : Condensation
        The rod-free reduced stiffness condensed onto J (:mod:`telewing.fem.condensation`).
    g_j : ndarray, shape (n_j,)
        Condensed load ``f_J - K_JR K_RR^-1 f_R`` [N].
    f_j, f_r : ndarray, shapes (n_j,), (n_r,)
        The reduced load on J and on R [N].
    s_of : int ndarray, shape (n_dofs,)
        Position of a global DOF in ``s_dofs`` (-1: not touched by the parameters).
    t_sj : csr_matrix, shape (n_s, n_j)
        Reduction rows of the S DOFs on J.
    u0_s : ndarray, shape (n_s,)
        Prescribed part of the S DOFs [m].
    """

    cond: Condensation
    g_j: np.ndarray
    f_j: np.ndarray
    f_r: np.ndarray
    s_of: np.ndarray
    t_sj: sp.csr_matrix
    u0_s: np.ndarray

    def back_substitute(self, u_j: np.ndarray) -> np.ndarray:
        """``u_R`` (n_r, q) of interface solutions ``u_j`` (n_j, q)."""
        return self.cond.back_substitute(self.f_r, u_j)

    def rhs(self, rods: Sequence[RodsOnJ], cols) -> np.ndarray:
        """Right-hand sides ``g_J - U_r^T k_r c0`` of columns ``cols``, shape (n_j, q)."""
        return np.column_stack([self.g_j - rods[c].u_rj.T @ (rods[c].k * rods[c].c0)
                                for c in cols])

    def residual(self, rods: Sequence[RodsOnJ], cols, rhs: np.ndarray, u: np.ndarray,
                 full_system: bool):
        """``b - K_J u`` of columns ``cols`` (rhs (n_j, q), u (n_j, q)) and, with
        ``full_system``, the back-substituted u_R: the residual of the full sparse system after
        u_R equals the condensed one and needs no dense S_JJ."""
        rods_q = [rods[c] for c in cols]
        if full_system:
            ur = self.back_substitute(u)
            r = (self.f_j[:, None] - self.cond.k_rj.T @ ur - self.cond.k_jj @ u
                 - rod_forces(rods_q, u, True))
            return r, ur
        return rhs - matmul(self.cond.schur, u) - rod_forces(rods_q, u, False), None


@dataclass(frozen=True)
class RodsOnJ:
    """The rods of one parameter set on the interface DOFs J.

    Attributes
    ----------
    u_rj : csr_matrix, shape (n_rods, n_j)
        Elongation rows (the direction cosines on the wing node, their negatives on the middle
        node).
    k : ndarray, shape (n_rods,)
        Axial stiffness ``E A / l`` [N/m].
    c0 : ndarray, shape (n_rods,)
        Elongations from the prescribed displacements [m].
    """

    u_rj: sp.csr_matrix
    k: np.ndarray
    c0: np.ndarray


def rod_forces(rods: Sequence[RodsOnJ], u: np.ndarray, with_prescribed: bool) -> np.ndarray:
    """``U_r^T k_r (U_r u [+ c0])`` per column of ``u`` (n_j, q); one RodsOnJ per column."""
    out = np.empty_like(u)
    for q, r in enumerate(rods):
        e = r.u_rj @ u[:, q]
        out[:, q] = r.u_rj.T @ (r.k * (e + r.c0 if with_prescribed else e))
    return out


# --------------------------------------------------------------------- interface solvers
# One parameter set's interface system is solved by one of three strategies, chosen once in
# :func:`_interface_solver`: a dense Cholesky of S_JJ plus the parameters' stiffness
# (``update="schur"``), the Woodbury rod update of a regularised inverse of S_JJ
# (``update="woodbury"``), or deflated PCG preconditioned by that inverse with the Woodbury
# update for the sets it does not solve (``update="woodbury"`` with ``krylov``).


@dataclass(frozen=True, eq=False)
class CholeskyUpdate:
    """Per set: ``S_JJ + T_SJ^T K_S(p) T_SJ`` formed and factored (dense Cholesky)."""

    name = "schur"
    krylov = False

    def solve(self, model: FastRodModel, p: np.ndarray):
        """``u_J`` (n_j, n), NaN columns where singular; no u_R."""
        system = model._system
        u_j = np.full((model.n_interface_dofs, p.shape[0]), np.nan)
        with blas_limit(model.blas_threads):
            for i, row in enumerate(p):
                k_s = model.parameter_stiffness(*row)
                upd = (system.t_sj.T @ k_s @ system.t_sj).tocoo()
                upd.sum_duplicates()
                a = system.cond.schur.copy()
                a[upd.row, upd.col] += upd.data
                b = system.g_j - system.t_sj.T @ (k_s @ system.u0_s)
                try:
                    c, low = sla.cho_factor(a, lower=True, overwrite_a=True, check_finite=False)
                except np.linalg.LinAlgError:
                    continue
                piv = np.diag(c) ** 2
                if not (piv.min() > SINGULAR_PIVOT_RATIO * piv.max()):
                    continue
                u_j[:, i] = sla.cho_solve((c, low), b, check_finite=False)
        return u_j, None


@dataclass(frozen=True, eq=False)
class WoodburyUpdate:
    """Per batch: the rods as a rank-``n_rods`` update of ``A = S_JJ + P`` (module docstring),
    in groups whose capacitance factors fit :data:`CAPACITANCE_BATCH_BYTES`; optionally
    deflated PCG first (``start``).

    Attributes
    ----------
    inverse : RegularisedInverse
        ``A^-1`` and the regularisation rows.
    start : tuple (Z, S_JJ Z) or None
        Deflated PCG's basis (orthonormal; its first ``n_null`` columns span ``A^-1 U_p^T``,
        which holds the null space of ``S_JJ``) and its image; None: no PCG.
    n_null : int
        Columns of Z that span ``A^-1 U_p^T`` (formed in float64): a rod set is singular
        exactly when ``Z_0^T K_J Z_0`` on them is (:func:`_frees_a_part`).
    full_residual : bool
        Check solutions against the full sparse system (``output="solve"``) instead of the
        dense ``S_JJ``.
    krylov_tol : float
        Relative interface residual of a PCG solution (checked against the full system); the
        Woodbury update's solutions are refined to :data:`WOODBURY_RESIDUAL` whatever it is.
    """

    inverse: RegularisedInverse
    start: tuple[np.ndarray, np.ndarray] | None
    full_residual: bool
    n_null: int = 0
    krylov_tol: float = KRYLOV_TOL
    direct_rods: int = 0
    name = "woodbury"

    @property
    def krylov(self) -> bool:
        return self.start is not None

    def solve(self, model: FastRodModel, p: np.ndarray):
        """``u_J`` (n_j, n) and, with ``full_residual``, ``u_R`` (n_r, n); NaN if singular."""
        system = model._system
        n = p.shape[0]
        u_j = np.full((model.n_interface_dofs, n), np.nan)
        u_r = np.full((system.cond.r.size, n), np.nan) if self.full_residual else None
        rods = [model._rods_on_j(row) for row in p]
        todo = np.arange(n)
        if self.start is not None:
            few = np.array([r.k.size <= self.direct_rods for r in rods], dtype=bool)
            todo = np.concatenate([
                self._direct_group(model, rods, np.flatnonzero(few), u_j, u_r),
                self._krylov_group(model, rods, np.flatnonzero(~few), u_j, u_r)])
        for group in self._capacitance_groups(rods, todo):
            self._woodbury_group(model, rods, group, u_j, u_r)
        return u_j, u_r

    def _capacitance_groups(self, rods, cols):
        """``cols`` in consecutive groups whose capacitances fit
        :data:`CAPACITANCE_BATCH_BYTES`."""
        n_p = self.inverse.u_p.shape[0]
        group, held = [], 0
        for i in cols:
            size = 8 * (rods[i].k.size + n_p) ** 2
            if group and held + size > CAPACITANCE_BATCH_BYTES:
                yield group
                group, held = [], 0
            group.append(int(i))
            held += size
        if group:
            yield group

    def _direct_group(self, model, rods, cols: np.ndarray, u_j: np.ndarray,
                      u_r: np.ndarray | None) -> np.ndarray:
        """Sets of at most ``direct_rods`` rods on the PCG route, by the Woodbury update
        refined against the dense ``S_JJ`` to ``krylov_tol`` and then checked against the
        full system like a PCG solution (docs/equivalence.md, "Few rods: the Woodbury update
        first"). Singular sets (judged exactly, as on the PCG route) stay NaN; returns the
        columns left for the ordinary Woodbury update (refined against the full system)."""
        if not cols.size:
            return cols
        system = model._system
        z, sz = self.start
        z0, sz0 = z[:, : self.n_null], sz[:, : self.n_null]
        e0 = z0.T @ sz0
        free = np.array([_frees_a_part(e0 + uz.T @ (rods[c].k[:, None] * uz))
                         for c, uz in ((c, rods[c].u_rj @ z0) for c in cols)], dtype=bool)
        cols = cols[~free]
        left = []
        for group in self._capacitance_groups(rods, cols):
            group = np.asarray(group)
            caps = [capacitance(self.inverse, rods[c].u_rj, rods[c].k, model.blas_threads)
                    for c in group]
            rhs = system.rhs(rods, group)

            def on_schur(u, which, group=group, rhs=rhs):
                return system.residual(rods, group[which], rhs[:, which], u, False)

            x, _ = solve_batch(self.inverse, caps, rhs, on_schur, tol=self.krylov_tol,
                               max_refinements=WOODBURY_REFINEMENTS_SINGLE
                               if self.inverse.ainv.dtype == np.float32 else WOODBURY_REFINEMENTS)
            left.append(self._accept(system, rods, group, rhs, x, u_j, u_r))
        return np.concatenate(left) if left else cols[:0]

    def _accept(self, system, rods, cols: np.ndarray, rhs: np.ndarray, x: np.ndarray,
                u_j: np.ndarray, u_r: np.ndarray | None) -> np.ndarray:
        """Write the columns of ``x`` (solutions of ``cols``, NaN where none) that pass the
        residual check (against the full system with ``full_residual``) into ``u_j`` /
        ``u_r``; returns the columns that did not."""
        done = np.flatnonzero(np.isfinite(x).all(axis=0))
        good = np.zeros(cols.size, dtype=bool)
        if done.size:
            c = cols[done]
            r, ur = system.residual(rods, c, rhs[:, done], x[:, done], self.full_residual)
            tol = max(self.krylov_tol, WOODBURY_RESIDUAL)
            ok = np.linalg.norm(r, axis=0) <= tol * np.linalg.norm(rhs[:, done], axis=0)
            u_j[:, c[ok]] = x[:, done[ok]]
            if u_r is not None and ur is not None:
                u_r[:, c[ok]] = ur[:, ok]
            good[done[ok]] = True
        return cols[~good]

    def _woodbury_group(self, model, rods, cols, u_j: np.ndarray, u_r: np.ndarray | None):
        """Solve columns ``cols`` by the Woodbury update into ``u_j`` / ``u_r`` in place."""
        system = model._system
        caps = [capacitance(self.inverse, rods[c].u_rj, rods[c].k, model.blas_threads)
                for c in cols]
        rhs = system.rhs(rods, cols)
        cols = np.asarray(cols)

        def residual(u, which):
            return system.residual(rods, cols[which], rhs[:, which], u, self.full_residual)

        uj, ur = solve_batch(self.inverse, caps, rhs, residual, tol=WOODBURY_RESIDUAL,
                             max_refinements=WOODBURY_REFINEMENTS_SINGLE
                             if self.inverse.ainv.dtype == np.float32 else WOODBURY_REFINEMENTS)
        u_j[:, cols] = uj
        if u_r is not None and ur is not None:
            u_r[:, cols] = ur

    def _krylov_group(self, model, rods, cols: np.ndarray, u_j: np.ndarray,
                      u_r: np.ndarray | None) -> np.ndarray:
        """Deflated PCG for the columns ``cols`` (:mod:`telewing.equivalence.deflated_cg`), in
        chunks whose coarse matrices ``E`` and their factors (2 n_z^2 numbers per set,
        :func:`_deflated_images`) stay under :data:`KRYLOV_BATCH_BYTES`; the converged columns
        that pass the residual check are written into ``u_j`` / ``u_r``. Returns the columns
        left for the Woodbury update (not the singular sets, which stay NaN)."""
        if not cols.size:
            return cols
        z, sz = self.start
        szz = z.T @ sz
        left, chunk, held = [], [], 0
        for c in cols:
            size = 16 * z.shape[1] ** 2
            if chunk and held + size > KRYLOV_BATCH_BYTES:
                left.append(self._krylov_chunk(model, rods, np.asarray(chunk), szz, u_j, u_r))
                chunk, held = [], 0
            chunk.append(c)
            held += size
        if chunk:
            left.append(self._krylov_chunk(model, rods, np.asarray(chunk), szz, u_j, u_r))
        return np.concatenate(left) if left else np.zeros(0, dtype=np.int64)

    def _krylov_chunk(self, model, rods, cols: np.ndarray, szz: np.ndarray, u_j: np.ndarray,
                      u_r: np.ndarray | None) -> np.ndarray:
        """:meth:`_krylov_group` for the columns ``cols`` of the batch (``szz = Z^T S_JJ Z``)."""
        system = model._system
        part = [rods[c] for c in cols]
        z, sz = self.start
        images = _deflated_images(part, z, sz, szz)
        singular = np.array([_frees_a_part(e[: self.n_null, : self.n_null])
                             for e in images.e], dtype=bool)
        if singular.any():
            keep = np.flatnonzero(~singular)
            cols, part = cols[keep], [part[k] for k in keep]
            images = images.subset(keep)
            if not cols.size:
                return cols
        rhs = system.rhs(rods, cols)

        def apply_k(x, which):
            return (symmetric_matmul(system.cond.schur, x)
                    + rod_forces([part[c] for c in which], x, False))

        x, conv = deflated_cg.solve(apply_k, self.inverse.times, z, images, rhs,
                                    tol=self.krylov_tol)
        x[:, ~conv] = np.nan
        return self._accept(system, rods, cols, rhs, x, u_j, u_r)


def _deflated_images(rods: Sequence[RodsOnJ], z: np.ndarray, sz: np.ndarray,
                     szz: np.ndarray) -> deflated_cg.DeflatedImages:
    """``K Z`` of the rod sets for deflated PCG without an ``n_j x n_z`` array per set:
    ``Z^T K Z = Z^T S Z + (U Z)^T k (U Z)`` (the set's ``U Z``, rods x n_z, only while forming
    it) and ``(K Z)^T v = (S Z)^T v + Z^T (U^T k U v)`` for all columns at once, with the shared
    ``S Z`` (n_j, n_z): a set holds only its n_z x n_z ``E``."""
    e = []
    for r in rods:
        uz = r.u_rj @ z
        e.append(szz + uz.T @ (r.k[:, None] * uz))

    def times(v, which):
        return sz.T @ v + z.T @ rod_forces([rods[c] for c in which], v, False)

    return deflated_cg.DeflatedImages(e, times)


def _frees_a_part(e_null: np.ndarray) -> bool:
    """True if the rods leave a part free: ``Z_0^T K_J Z_0`` (n_null, n_null) on a basis of a
    space that holds the null space of ``S_JJ`` is singular (``K_J`` is positive
    semi-definite, so ``K_J v = 0`` for some v in the null space of ``S_JJ`` exactly when it
    is), judged by :data:`SINGULAR_PIVOT_RATIO` on its eigenvalues. Independent of the
    precision of ``A^-1``, unlike the Woodbury capacitance's pivots."""
    if e_null.size == 0:
        return False
    lam = np.linalg.eigvalsh(0.5 * (e_null + e_null.T))
    return not lam[0] > SINGULAR_PIVOT_RATIO * lam[-1]


InterfaceSolver = CholeskyUpdate | WoodburyUpdate


@dataclass(frozen=True)
class _Focus:
    """Focus displacements ``u_o = a_o + Q_oJ u_J`` (dense ``Q_oJ``) or ``T_o u_r + u0_o``.

    Attributes
    ----------
    a_o : ndarray, shape (n_o,)
        ``T_oR K_RR^-1 f_R + u0_o`` [m].
    q_oj : ndarray, shape (n_o, n_j), or None
        ``T_oJ - T_oR K_RR^-1 K_RJ`` (``output="dense"``).
    t_o : csr_matrix, shape (n_o, n_free)
        Reduction rows of the output DOFs.
    """

    a_o: np.ndarray
    q_oj: np.ndarray | None
    t_o: sp.csr_matrix


@dataclass(frozen=True, eq=False)
class FastRodModel:
    """The rod model's static response for any (E, h, alpha) without refactoring.

    Build with :func:`prepare_fast_model`. Parameter batches are arrays of shape (n, 3) with
    columns E [Pa], h [m], alpha [-].

    Attributes
    ----------
    interfaces : tuple of RodInterface
    dofmap : DofMap
    base_nodes_m : ndarray, shape (n_nodes, 3)
        Unshifted node coordinates [m].
    shift : ndarray, shape (n_nodes, 3)
        Node translation per unit h.
    s_dofs : int ndarray, shape (n_s,)
        Global DOFs touched by the parameters.
    distorted_blocks : tuple of ElementBlock
        Elements whose nodes move by different amounts (recomputed for every h).
    output_dofs : int ndarray, shape (n_o,)
        Global DOFs whose displacements the fast path returns (the focus translations).
    area_m2 : float
        Rod area A [m^2].
    blas_threads : int or None
        BLAS threads for the per-evaluation dense factorizations (None: the library default).
    max_length_m : float or None
        Longest rod ``alpha h`` the model was prepared for [m].
    output : {"dense", "solve"}
        Focus displacements from the dense ``Q_oJ`` or by one back-substitution per batch.
    condensation : {"solves", "pardiso"}
        How ``S_JJ`` was formed (:mod:`telewing.fem.condensation`).
    """

    interfaces: tuple[RodInterface, ...]
    dofmap: DofMap
    base_nodes_m: np.ndarray
    shift: np.ndarray
    s_dofs: np.ndarray
    distorted_blocks: tuple[ElementBlock, ...]
    output_dofs: np.ndarray
    area_m2: float
    blas_threads: int | None
    max_length_m: float | None
    output: str
    condensation: str
    _system: _InterfaceSystem = field(repr=False)
    _focus: _Focus = field(repr=False)
    _reduction: Reduction = field(repr=False)
    _solver: InterfaceSolver = field(repr=False)

    @property
    def n_interface_dofs(self) -> int:
        """``n_j``."""
        return int(self._system.cond.j.size)

    @property
    def schur_jj(self) -> np.ndarray | None:
        """Condensed rod-free stiffness on the interface reduced DOFs, (n_j, n_j) [N/m]; None
        when the Woodbury inverse was formed in its place (``output="solve"``, no PCG)."""
        return self._system.cond.schur

    @property
    def backend(self) -> str:
        """Sparse solver of the one-time factorization."""
        return self._system.cond.backend

    @property
    def update(self) -> str:
        """Interface solver: ``"schur"`` (dense Cholesky) or ``"woodbury"``."""
        return self._solver.name

    @property
    def krylov(self) -> bool:
        """True when deflated PCG is tried before the Woodbury update."""
        return self._solver.krylov

    def _check_reach(self, gap_m: float, length_coefficient: float) -> None:
        if self.max_length_m is not None and (
                length_coefficient * gap_m > self.max_length_m * (1.0 + 1e-12)):
            raise ValueError(
                f"fast rod model: rods up to alpha h = {length_coefficient * gap_m:.4g} m "
                f"asked, but the model was prepared for max_length_m = {self.max_length_m:.4g} m")

    def rod_rows(self, gap_m: float, length_coefficient: float):
        """Rod elongation rows on the S DOFs and the rods' lengths.

        Returns
        -------
        u_s : csr_matrix, shape (n_rods, n_s)
            Row r: ``d_r`` on the wing node's translations, ``-d_r`` on the middle node's, so
            that the rods' stiffness is ``K_S = U_S^T diag(E A / l) U_S``
            (:func:`telewing.fem.elements.rod.axial_stiffness`).
        length_m : ndarray, shape (n_rods,) [m]
        """
        self._check_reach(gap_m, length_coefficient)
        nodes = self.base_nodes_m + gap_m * self.shift
        s_of = self._system.s_of
        rows, cols, vals, lengths = [], [], [], []
        n0 = 0
        for itf in self.interfaces:
            rods = generate_rods(nodes, itf, gap_m, length_coefficient)
            if rods.n_rods == 0:
                continue
            d = rods.direction
            idx = s_of[self.dofmap.element_dofs(rods.node_pairs, 3)]  # (n_r, 6)
            rows.append(np.repeat(np.arange(n0, n0 + rods.n_rods), 6))
            cols.append(idx.ravel())
            vals.append(np.hstack([d, -d]).ravel())
            lengths.append(rods.length_m)
            n0 += rods.n_rods
        if not rows:
            return sp.csr_matrix((0, self.s_dofs.size)), np.zeros(0)
        u_s = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                            shape=(n0, self.s_dofs.size))
        return u_s, np.concatenate(lengths)

    # ----------------------------------------------------------------- per-parameter parts
    def parameter_stiffness(self, youngs_modulus_pa: float, gap_m: float,
                            length_coefficient: float) -> sp.csr_matrix:
        """``K_S(p)``: rods plus distorted elements on the DOFs ``s_dofs``, shape (n_s, n_s)."""
        self._check_reach(gap_m, length_coefficient)
        nodes = self.base_nodes_m + gap_m * self.shift
        s_of = self._system.s_of
        edofs, mats = [], []
        for itf in self.interfaces:
            rods = generate_rods(nodes, itf, gap_m, length_coefficient)
            if rods.n_rods == 0:
                continue
            k, _ = rod_stiffness_mass(nodes[rods.node_pairs], np.full(rods.n_rods, self.area_m2),
                                      _UNIT)
            edofs.append(s_of[self.dofmap.element_dofs(rods.node_pairs, 3)])
            mats.append(youngs_modulus_pa * k)
        for block in self.distorted_blocks:
            k, _ = block_matrices(block, nodes)
            dpn = element_kind(block.kind).dofs_per_node
            edofs.append(s_of[self.dofmap.element_dofs(block.connectivity, dpn)])
            mats.append(k)
        return scatter(self.s_dofs.size, edofs, mats)

    def _rods_on_j(self, p: np.ndarray) -> RodsOnJ:
        """Rod rows on J, their stiffness E A / l [N/m] and elongations from prescribed values."""
        u_s, length = self.rod_rows(p[1], p[2])
        return RodsOnJ((u_s @ self._system.t_sj).tocsr(),
                       axial_stiffness(p[0], self.area_m2, length), u_s @ self._system.u0_s)

    def _solutions(self, params):
        """``u_J`` (n_j, n) with NaN columns where singular, and ``u_R`` (n_r, n) or None.

        Equal rows of ``params`` are solved once (:func:`distinct_rows`): a swarm whose
        particles sit on the same corner of the search box repeats one set many times
        (docs/equivalence.md, "Equal parameter sets are solved once")."""
        p = _as_parameter_array(params)
        keep, columns = distinct_rows(p)
        if keep.size == p.shape[0]:
            return self._solver.solve(self, p)
        u_j, u_r = self._solver.solve(self, p[keep])
        return u_j[:, columns], None if u_r is None else u_r[:, columns]

    def interface_displacements(self, params) -> np.ndarray:
        """Reduced interface unknowns ``u_J`` of a batch, shape (n, n_j); NaN rows if singular."""
        return self._solutions(params)[0].T

    # ----------------------------------------------------------------- responses
    def _reduced(self, u_j: np.ndarray, u_r: np.ndarray | None) -> np.ndarray:
        """Reduced DOF vectors (n_free, n) from u_J and u_R (back-substituted if None)."""
        if u_r is None:
            u_r = self._system.back_substitute(u_j)
        out = np.zeros((self._reduction.n_free, u_j.shape[1]))
        out[self._system.cond.j] = u_j
        out[self._system.cond.r] = u_r
        out[:, ~np.isfinite(u_j).all(axis=0)] = np.nan
        return out

    def output_displacements(self, params) -> np.ndarray:
        """Displacements of ``output_dofs`` for a batch, shape (n, n_o) [m]."""
        u_j, u_r = self._solutions(params)
        if self._focus.q_oj is not None:
            return self._focus.a_o[None, :] + u_j.T @ self._focus.q_oj.T
        u = self._focus.t_o @ self._reduced(u_j, u_r) + self._reduction.u0[self.output_dofs, None]
        return u.T

    def displacements(self, params) -> np.ndarray:
        """Full DOF vectors for a batch, shape (n, n_dofs) [m, rad] (one extra solve each)."""
        u_j, u_r = self._solutions(params)
        u = self._reduction.expand(self._reduced(u_j, u_r))
        u[:, ~np.isfinite(u_j).all(axis=0)] = np.nan
        return u.T

    def fitness(self, params, u_exact_o: np.ndarray, measure: str = "cosine") -> np.ndarray:
        """Fitness of a batch against the reference focus response, shape (n,).

        Parameters
        ----------
        params : array_like, shape (n, 3)
            E [Pa], h [m], alpha [-] per row.
        u_exact_o : ndarray, shape (n_o,)
            Reference displacements on ``output_dofs`` [m].
        measure : str
            A criterion of :data:`telewing.equivalence.fitness.MEASURES` (docs/method.md §5).
            The default here is the article's ``"cosine"``; the study's and the commands' default
            criterion (:data:`telewing.equivalence.fitness.DEFAULT_MEASURE`,
            ``"relative_error"``) is passed in by :class:`telewing.equivalence.wing.WingFitness`.
        """
        if measure not in MEASURES:
            raise ValueError(f"fitness measure must be one of {sorted(MEASURES)}, got {measure!r}")
        return np.atleast_1d(MEASURES[measure](u_exact_o, self.output_displacements(params)))

    def close(self) -> None:
        """Release the sparse factor."""
        self._system.cond.close()


def _check_choices(update: str, output: str, condensation: str, krylov: str) -> None:
    for name, value, allowed in (("update", update, UPDATES), ("output", output, OUTPUTS),
                                 ("krylov", krylov, KRYLOV),
                                 ("condensation", condensation, CONDENSATIONS)):
        if value not in allowed:
            raise ValueError(f"fast rod model: {name} must be one of {allowed}, got {value!r}")


def _choose_paths(output: str, condensation: str, n_output: int, n_j: int, n_r: int):
    """Resolve ``"auto"`` of ``output`` and ``condensation`` (see :func:`prepare_fast_model`)."""
    if output == "auto":
        output = "dense" if n_output * n_j <= DENSE_OUTPUT_MAX_ENTRIES else "solve"
    if condensation == "auto":
        condensation = "pardiso" if output == "solve" and n_r and pardiso_available() else "solves"
    if condensation == "pardiso" and output == "dense":
        raise ValueError('fast rod model: output="dense" needs condensation="solves" '
                         "(Q_oJ is formed from the same back-substitutions)")
    return output, condensation


def _interface_solver(update: str, krylov: str, output: str, system: _InterfaceSystem,
                      u_p_rows, blas_threads: int | None,
                      deflation_modes: int = DEFLATION_MODES,
                      krylov_tol: float = KRYLOV_TOL) -> InterfaceSolver:
    """The interface solver of ``update`` (the one place where it is chosen).

    ``"woodbury"`` forms the regularised inverse ``A^-1`` of ``S_JJ`` (in ``S_JJ``'s memory
    when ``output="solve"`` and no PCG: ``system.cond.schur`` is then set to None) and, with
    ``krylov`` on (``"auto"``: with ``output="solve"``), deflated PCG's basis: ``A^-1 U_p^T``
    (the null space of ``S_JJ``) and the ``deflation_modes`` softest modes of A. With PCG and
    ``output="solve"`` (the large-interface route) ``A^-1`` is kept in float32: it is the
    preconditioner and the Woodbury fallback, whose results the residual checks correct
    (docs/equivalence.md, "Products with the interface matrices").
    """
    if update == "schur":
        return CholeskyUpdate()
    use_krylov = krylov == "on" or (krylov == "auto" and output == "solve")
    schur = system.cond.schur
    u_p = u_p_rows()
    in_place = output == "solve" and not use_krylov
    with blas_limit(blas_threads if schur.shape[0] < LARGE_CAPACITANCE else None):
        inverse = regularised_inverse(schur, u_p, overwrite=in_place,
                                      single=use_krylov and output == "solve")
    if in_place:
        system.cond.schur = None  # its memory now holds the inverse
    start = None
    if use_krylov:  # orthonormal basis of A^-1 U_p^T (A^-1 symmetric) and the soft modes
        n_j = schur.shape[0]
        soft = deflated_cg.soft_subspace(inverse.times, n_j,
                                         min(int(deflation_modes), n_j // 40))
        z = np.linalg.qr(np.hstack([inverse.null_part, soft]))[0]
        start = (z, symmetric_matmul(schur, z))
    return WoodburyUpdate(inverse, start, full_residual=output == "solve",
                          n_null=inverse.null_part.shape[1], krylov_tol=krylov_tol,
                          direct_rods=DIRECT_RODS if use_krylov else 0)


def _parameter_dofs(mesh: Mesh, dofmap: DofMap, interfaces, distorted, max_length_m,
                    max_gap_m: float, shift: np.ndarray) -> np.ndarray:
    """The global DOFs S that the parameters touch: the candidate overlap nodes'
    translations and every DOF of the distorted elements."""
    reach = None
    if max_length_m is not None:
        reach = float(max_length_m) + max_gap_m * float(np.linalg.norm(shift, axis=1).max())
    node_s = [dofmap.dofs(_candidate_nodes(mesh.nodes_m, i, reach), (0, 1, 2))
              for i in interfaces]
    for block in distorted:
        dpn = element_kind(block.kind).dofs_per_node
        node_s.append(dofmap.element_dofs(block.connectivity, dpn).ravel())
    return np.unique(np.concatenate(node_s)) if node_s else np.zeros(0, np.int64)


def _rod_free_blocks(mesh: Mesh, shift: np.ndarray, move_elements: bool, update: str,
                     max_gap_m: float):
    """Blocks whose stiffness does not depend on h, and the distorted ones (checked valid up
    to ``max_gap_m``)."""
    if move_elements:
        fixed_blocks, distorted = _split_distorted(mesh, shift)
    else:
        fixed_blocks, distorted = tuple(mesh.blocks), ()
    if update == "woodbury" and distorted:
        raise ValueError("fast rod model: the Woodbury update needs rods-only parameters; "
                         "use move_elements=False or translate whole parts")
    for block in distorted:
        try:
            block_matrices(block, mesh.nodes_m + max_gap_m * shift)
        except ValueError as exc:
            raise ValueError(
                f"fast rod model: moving the contact nodes by h = {max_gap_m:.3g} m makes "
                f"elements of block {block.name!r} invalid ({exc}); use a thicker element layer "
                "at the interface or translate the whole part (moved_nodes)"
            ) from exc
    return fixed_blocks, distorted


def prepare_fast_model(
    mesh: Mesh,
    dofmap: DofMap,
    interfaces: Sequence[RodInterface],
    f: np.ndarray,
    output_dofs: np.ndarray,
    prescribed: Sequence[Prescribed] = (),
    constraints: Sequence[LinearConstraints] = (),
    *,
    area_m2: float = DEFAULT_AREA_M2,
    max_gap_m: float = 1.0e-3,
    backend: str = "auto",
    chunk_size: int = 256,
    blas_threads: int | None = DENSE_BLAS_THREADS,
    move_elements: bool = True,
    max_length_m: float | None = None,
    update: str = "schur",
    output: str = "auto",
    condensation: str = "auto",
    krylov: str = "auto",
    deflation_modes: int = DEFLATION_MODES,
    krylov_tol: float = KRYLOV_TOL,
) -> FastRodModel:
    """One-time set-up of the fast evaluation (factorization and interface Schur complement).

    Parameters
    ----------
    mesh : Mesh
        The contact model's mesh (unshifted) [m]; the rods are not part of it.
    dofmap : DofMap
        Its DOF map (also the rod model's: the rods connect existing nodes).
    interfaces : sequence of RodInterface
    f : ndarray, shape (n_dofs,)
        Load [N].
    output_dofs : int ndarray, shape (n_o,)
        Global DOFs returned by the fast path, e.g.
        :func:`telewing.equivalence.fitness.focus_dofs`.
    prescribed, constraints : the model's single- and multipoint constraints (independent of
        the parameters; the same as in the contact model).
    area_m2 : float
        Rod area A [m^2].
    max_gap_m : float
        Largest h that will be evaluated [m]: the elements distorted by the move are checked to
        stay valid (positive Jacobians) up to it, so that a too thin element layer next to the
        interface is an error here and not in the middle of a swarm run.
    backend : str
        Sparse solver, see :func:`telewing.fem.linsolve.factorize`.
    chunk_size : int
        Right-hand sides per back-substitution block while condensing.
    blas_threads : int or None
        BLAS threads of the per-evaluation dense factorizations (default 1, see
        :data:`DENSE_BLAS_THREADS`; None leaves the library default).
    move_elements : bool
        True (default): the moved nodes move in the continuum too (elements between moved and
        unmoved nodes are distorted and recomputed per h). False: offset rods, the move
        enters the rods' geometry only and no element changes.
    max_length_m : float, optional
        Largest rod length ``alpha h`` that will be evaluated [m]; nodes farther than it (plus
        ``max_gap_m`` times the largest move) from every node of the other surface are left out
        of the interface DOFs. Default: all overlap nodes.
    update : {"schur", "woodbury"}
        Per-evaluation solve: dense Cholesky of the interface Schur complement, or the
        Woodbury rod update (needs ``move_elements=False`` or no distorted element).
    output : {"auto", "dense", "solve"}
        Focus displacements from a dense ``Q_oJ`` (n_o x n_j, formed at set-up) or by one
        back-substitution of ``K_RR`` per batch (no ``Q_oJ``; with the Woodbury update the
        residual check then uses the full sparse system, and without ``krylov`` ``S_JJ`` is
        overwritten by the Woodbury inverse). ``"auto"``: dense up to
        :data:`DENSE_OUTPUT_MAX_ENTRIES` entries.
    condensation : {"auto", "solves", "pardiso"}
        ``S_JJ`` by ``n_j`` back-substitutions (needed for a dense ``Q_oJ``) or by PARDISO's
        Schur-complement mode (:func:`telewing.fem.condensation.pardiso_schur_complement`,
        about one factorization). ``"auto"``: PARDISO when ``output="solve"`` and PARDISO is
        available.
    krylov : {"auto", "on", "off"}
        With the Woodbury update: try deflated PCG on each set first (cheap for many rods
        that are not very stiff) and keep ``S_JJ`` next to its inverse (one more n_j x n_j
        array). ``"auto"``: on with ``output="solve"``.
    deflation_modes : int
        With deflated PCG: the softest modes of ``A = S_JJ + P`` added to its basis (at most
        ``n_j // 40``; 0: only the null space of ``S_JJ``).
    krylov_tol : float
        With deflated PCG: the relative interface residual its solutions must reach (in
        [1e-8, 1e-3]; default :data:`KRYLOV_TOL`). Looser is cheaper: 1e-5 needs one inner
        PCG solve instead of two and moves the fitness by at most 2.7e-9 (measured,
        docs/equivalence.md, "Accuracy the swarm needs").

    Returns
    -------
    FastRodModel
    """
    _check_choices(update, output, condensation, krylov)
    if not 1e-8 <= krylov_tol <= 1e-3:
        raise ValueError(f"fast rod model: krylov_tol must be in [1e-8, 1e-3], got {krylov_tol}")
    interfaces = tuple(interfaces)
    shift = shift_directions(mesh.n_nodes, interfaces)
    fixed_blocks, distorted = _rod_free_blocks(mesh, shift, move_elements, update, max_gap_m)
    k0, _ = assemble(Mesh(mesh.nodes_m, fixed_blocks), dofmap)
    s_dofs = _parameter_dofs(mesh, dofmap, interfaces, distorted, max_length_m, max_gap_m, shift)
    s_of = np.full(dofmap.n_dofs, -1, dtype=np.int64)
    s_of[s_dofs] = np.arange(s_dofs.size)

    red = build_reduction(dofmap.n_dofs, prescribed, constraints)
    t = red.t.tocsr()
    t_s = t[s_dofs]
    t_s.eliminate_zeros()
    j_free = np.unique(t_s.indices)
    n_r = red.n_free - j_free.size
    output_dofs = np.asarray(output_dofs, dtype=np.int64)
    output, condensation = _choose_paths(output, condensation, output_dofs.size, j_free.size,
                                         n_r)

    f_r = red.reduce_load(k0, np.asarray(f, dtype=float))
    t_o = t[output_dofs]
    is_j = np.zeros(red.n_free, dtype=bool)
    is_j[j_free] = True
    t_or = t_o[:, ~is_j].tocsr()
    q = t_o[:, j_free].toarray() if output == "dense" else None
    try:
        cond = condense(red.reduce_matrix(k0), j_free, method=condensation, backend=backend,
                        chunk_size=chunk_size, other_rows=None if q is None else t_or,
                        other_dense=q)
    except SingularRestError as exc:
        raise ValueError(
            "fast rod model: the rod-free model with its interface DOFs held is singular "
            f"({exc}): a part is held neither by constraints nor by an interface") from exc
    y_r = cond.rest_solution(f_r[cond.r])
    system = _InterfaceSystem(cond, g_j=f_r[j_free] - cond.k_rj.T @ y_r, f_j=f_r[j_free].copy(),
                              f_r=f_r[cond.r], s_of=s_of, t_sj=t_s[:, j_free].tocsr(),
                              u0_s=red.u0[s_dofs])
    focus = _Focus(a_o=red.u0[output_dofs] + t_or @ y_r, q_oj=q, t_o=t_o)
    solver = _interface_solver(
        update, krylov, output, system,
        lambda: _regularisation_rows(system.t_sj, s_of, dofmap, mesh.nodes_m, interfaces),
        blas_threads, deflation_modes, krylov_tol)
    log.debug("fast rod model: %d interface DOFs, %d focus DOFs; update %s%s, output %s, "
              "condensation %s, backend %s", j_free.size, output_dofs.size, solver.name,
              " with deflated PCG" if solver.krylov else "", output, condensation, cond.backend)
    return FastRodModel(
        interfaces=interfaces, dofmap=dofmap, base_nodes_m=mesh.nodes_m, shift=shift,
        s_dofs=s_dofs, distorted_blocks=distorted, output_dofs=output_dofs,
        area_m2=float(area_m2), blas_threads=blas_threads,
        max_length_m=None if max_length_m is None else float(max_length_m),
        output=output, condensation=condensation,
        _system=system, _focus=focus, _reduction=red, _solver=solver,
    )


def _candidate_nodes(nodes_m: np.ndarray, itf: RodInterface, reach_m: float | None) -> np.ndarray:
    """Overlap nodes of both sides that have a node of the other side within ``reach_m``."""
    both = np.concatenate([itf.wing_nodes, itf.middle_nodes])
    if reach_m is None or itf.wing_nodes.size == 0 or itf.middle_nodes.size == 0:
        return both
    tw, tm = cKDTree(nodes_m[itf.wing_nodes]), cKDTree(nodes_m[itf.middle_nodes])
    pairs = tw.sparse_distance_matrix(tm, reach_m, output_type="ndarray")
    return np.concatenate([itf.wing_nodes[np.unique(pairs["i"])],
                           itf.middle_nodes[np.unique(pairs["j"])]])


def _regularisation_rows(t_sj, s_of, dofmap, nodes_m, interfaces) -> sp.csr_matrix:
    """Rows on J of the Woodbury regularisation springs: the translations of three
    well-spread wing-side interface nodes (:mod:`telewing.equivalence.woodbury`)."""
    moved = np.unique(np.concatenate([i.moved_nodes for i in interfaces]))
    cand = moved[s_of[dofmap.index[moved, 0]] >= 0] if moved.size else moved
    if cand.size == 0:
        raise ValueError("fast rod model (Woodbury): no wing-side node on the interface")
    picks = cand[spread_triplet(nodes_m[cand])]
    u_p = t_sj[s_of[dofmap.dofs(picks, (0, 1, 2))]]
    return u_p[np.diff(u_p.indptr) > 0].tocsr()
