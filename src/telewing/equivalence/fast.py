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
determinant lemma); a pivot ratio below :data:`SINGULAR_PIVOT_RATIO`, or a residual of the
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

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.spatial import cKDTree

from ..contact.schur import pardiso_available, schur_complement
from ..fem.assembly import assemble, scatter
from ..fem.constraints import LinearConstraints, Prescribed, Reduction, build_reduction
from ..fem.dense import matmul, symmetrize_inplace
from ..fem.dofs import DofMap
from ..fem.elements import block_matrices
from ..fem.elements.rod import stiffness_mass as rod_stiffness_mass
from ..fem.linsolve import Factorization, factorize
from ..fem.materials import IsotropicMaterial
from ..fem.mesh import ELEMENT_KINDS, ElementBlock, Mesh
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

#: Default BLAS threads of the dense interface factorizations (needs threadpoolctl; without it
#: the BLAS default applies). Measured on the shared 2-core machine: OpenBLAS's two threads made a
#: 161 x 161 Cholesky 80 times slower than one thread (24 ms instead of 0.3 ms) and a 2419 x 2419
#: one three times slower under load (0.68 s instead of 0.23 s); on an idle machine two threads
#: win by at most 1.4x from ~2000 DOFs on.
DENSE_BLAS_THREADS = 1
#: Pivot ratio ``min / max`` of the interface Cholesky factor below which the rod model is
#: treated as singular (a mechanism) and its response reported as NaN.
SINGULAR_PIVOT_RATIO = 1.0e-12
#: Relative residual of the interface equations above which a Woodbury solution counts as
#: singular (NaN).
WOODBURY_RESIDUAL = 1.0e-8
#: Steps of iterative refinement of a Woodbury solution before it is declared singular.
WOODBURY_REFINEMENTS = 3
#: Interface updates of :func:`prepare_fast_model`.
UPDATES = ("schur", "woodbury")
#: Output (focus) displacements: dense ``Q_oJ`` or one back-substitution per batch.
OUTPUTS = ("auto", "dense", "solve")
#: Condensation onto J: ``n_j`` back-substitutions or PARDISO's Schur-complement mode.
CONDENSATIONS = ("auto", "solves", "pardiso")
#: ``"auto"`` keeps the dense ``Q_oJ`` up to this many entries (1 GiB), beyond it solves.
DENSE_OUTPUT_MAX_ENTRIES = 2**27
#: Relative interface residual the deflated PCG must reach (with the dense S_JJ); the columns
#: that do not reach it go to the Woodbury update. Every solution is then checked against
#: :data:`WOODBURY_RESIDUAL` like a Woodbury one.
KRYLOV_TOL = 1.0e-8
#: Deflated PCG before the Woodbury update: ``"auto"`` = with ``output="solve"`` (large
#: interfaces; keeps S_JJ next to its regularised inverse).
KRYLOV = ("auto", "on", "off")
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
    schur_jj : ndarray, shape (n_j, n_j), or None
        Condensed rod-free stiffness on the interface reduced DOFs [N/m]; None when the
        Woodbury inverse was formed in its place (``output="solve"``).
    n_interface_dofs : int
        ``n_j``.
    area_m2 : float
        Rod area A [m^2].
    backend : str
        Sparse solver of the one-time factorization.
    blas_threads : int or None
        BLAS threads for the per-evaluation dense factorizations (None: the library default).
    output : {"dense", "solve"}
        Focus displacements from the dense ``Q_oJ`` or by one back-substitution per batch.
    condensation : {"solves", "pardiso"}
        How ``S_JJ`` was formed.
    """

    interfaces: tuple[RodInterface, ...]
    dofmap: DofMap
    base_nodes_m: np.ndarray
    shift: np.ndarray
    s_dofs: np.ndarray
    distorted_blocks: tuple[ElementBlock, ...]
    output_dofs: np.ndarray
    schur_jj: np.ndarray | None
    area_m2: float
    backend: str
    blas_threads: int | None
    _s_of: np.ndarray = field(repr=False)
    _t_sj: sp.csr_matrix = field(repr=False)
    _u0_s: np.ndarray = field(repr=False)
    _g_j: np.ndarray = field(repr=False)
    _a_o: np.ndarray = field(repr=False)
    _q_oj: np.ndarray | None = field(repr=False)
    _reduction: Reduction = field(repr=False)
    _j_free: np.ndarray = field(repr=False)
    _r_free: np.ndarray = field(repr=False)
    _k_rj: sp.csr_matrix = field(repr=False)
    _f_r: np.ndarray = field(repr=False)
    _factor_rr: Factorization | None = field(repr=False)
    _k_jj: sp.csr_matrix = field(repr=False)
    _f_j: np.ndarray = field(repr=False)
    _t_o: sp.csr_matrix = field(repr=False)
    max_length_m: float | None = None
    update: str = "schur"
    output: str = "dense"
    condensation: str = "solves"
    krylov: bool = False
    _woodbury: RegularisedInverse | None = field(default=None, repr=False)
    _krylov: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False)

    @property
    def n_interface_dofs(self) -> int:
        return int(self._j_free.size)

    def _check_reach(self, gap_m: float, length_coefficient: float) -> None:
        if self.max_length_m is not None and (
                length_coefficient * gap_m > self.max_length_m * (1.0 + 1e-12)):
            raise ValueError(
                f"fast rod model: rods up to alpha h = {length_coefficient * gap_m:.4g} m "
                f"asked, but the model was prepared for max_length_m = {self.max_length_m:.4g} m")

    def rod_rows(self, gap_m: float, length_coefficient: float):
        """Rod elongation rows on the S DOFs and the rods' ``A / l``.

        Returns
        -------
        u_s : csr_matrix, shape (n_rods, n_s)
            Row r: ``d_r`` on the wing node's translations, ``-d_r`` on the middle node's, so
            that the rods' stiffness is ``K_S = E U_S^T diag(A / l) U_S``.
        a_over_l : ndarray, shape (n_rods,) [m]
        """
        self._check_reach(gap_m, length_coefficient)
        nodes = self.base_nodes_m + gap_m * self.shift
        rows, cols, vals, a_l = [], [], [], []
        n0 = 0
        for itf in self.interfaces:
            rods = generate_rods(nodes, itf, gap_m, length_coefficient)
            if rods.n_rods == 0:
                continue
            d = rods.direction
            idx = self._s_of[self.dofmap.element_dofs(rods.node_pairs, 3)]  # (n_r, 6)
            rows.append(np.repeat(np.arange(n0, n0 + rods.n_rods), 6))
            cols.append(idx.ravel())
            vals.append(np.hstack([d, -d]).ravel())
            a_l.append(self.area_m2 / rods.length_m)
            n0 += rods.n_rods
        if not rows:
            return sp.csr_matrix((0, self.s_dofs.size)), np.zeros(0)
        u_s = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                            shape=(n0, self.s_dofs.size))
        return u_s, np.concatenate(a_l)

    # ----------------------------------------------------------------- per-parameter parts
    def parameter_stiffness(self, youngs_modulus_pa: float, gap_m: float,
                            length_coefficient: float) -> sp.csr_matrix:
        """``K_S(p)``: rods plus distorted elements on the DOFs ``s_dofs``, shape (n_s, n_s)."""
        self._check_reach(gap_m, length_coefficient)
        nodes = self.base_nodes_m + gap_m * self.shift
        edofs, mats = [], []
        for itf in self.interfaces:
            rods = generate_rods(nodes, itf, gap_m, length_coefficient)
            if rods.n_rods == 0:
                continue
            k, _ = rod_stiffness_mass(nodes[rods.node_pairs], np.full(rods.n_rods, self.area_m2),
                                      _UNIT)
            edofs.append(self._s_of[self.dofmap.element_dofs(rods.node_pairs, 3)])
            mats.append(youngs_modulus_pa * k)
        for block in self.distorted_blocks:
            k, _ = block_matrices(block, nodes)
            dpn = ELEMENT_KINDS[block.kind][1]
            edofs.append(self._s_of[self.dofmap.element_dofs(block.connectivity, dpn)])
            mats.append(k)
        return scatter(self.s_dofs.size, edofs, mats)

    def _rods_on_j(self, p: np.ndarray):
        """Rod rows on J, their stiffness E A / l [N/m] and elongations from prescribed values."""
        u_s, a_l = self.rod_rows(p[1], p[2])
        return (u_s @ self._t_sj).tocsr(), p[0] * a_l, u_s @ self._u0_s

    @staticmethod
    def _rod_forces(rods, u: np.ndarray, with_prescribed: bool) -> np.ndarray:
        """``U_r^T k_r (U_r u [+ c0])`` per column; ``rods`` one (u_rj, k, c0) per column."""
        out = np.empty_like(u)
        for q, (u_rj, k, c0) in enumerate(rods):
            e = u_rj @ u[:, q]
            out[:, q] = u_rj.T @ (k * (e + c0 if with_prescribed else e))
        return out

    def _back_substitute(self, u_j: np.ndarray) -> np.ndarray:
        """``u_R = K_RR^-1 (f_R - K_RJ u_J)`` for columns u_j (n_j, q) -> (n_r, q)."""
        if not self._r_free.size:
            return np.zeros((0, u_j.shape[1]))
        rhs = np.subtract(self._f_r[:, None], self._k_rj @ np.nan_to_num(u_j), order="F")
        return self._factor_rr.solve(rhs).reshape(self._r_free.size, -1)

    def _woodbury_batch(self, p: np.ndarray):
        """Interface solutions of a batch (and u_R when ``output="solve"``): deflated PCG first
        when enabled, the Woodbury update for the rest, in groups whose capacitance factors fit
        :data:`CAPACITANCE_BATCH_BYTES`."""
        n = p.shape[0]
        u_j = np.full((self.n_interface_dofs, n), np.nan)
        u_r = np.full((self._r_free.size, n), np.nan) if self.output == "solve" else None
        rods = [self._rods_on_j(row) for row in p]
        todo = np.arange(n)
        if self.krylov:
            todo = self._krylov_group(rods, u_j, u_r)
        n_p = self._woodbury.u_p.shape[0]
        group, held = [], 0
        for i in todo:
            size = 8 * (rods[i][1].size + n_p) ** 2
            if group and held + size > CAPACITANCE_BATCH_BYTES:
                self._woodbury_group(rods, group, u_j, u_r)
                group, held = [], 0
            group.append(int(i))
            held += size
        if group:
            self._woodbury_group(rods, group, u_j, u_r)
        return u_j, u_r

    def _rhs(self, rods, cols) -> np.ndarray:
        return np.column_stack([self._g_j - rods[c][0].T @ (rods[c][1] * rods[c][2])
                                for c in cols])

    def _residual(self, rods, cols, rhs: np.ndarray, u: np.ndarray):
        """``b - K_J u`` of columns ``cols`` (rhs (n_j, q), u (n_j, q)) and, for
        ``output="solve"``, the back-substituted u_R: the residual of the full sparse system
        after u_R equals the condensed one and needs no dense S_JJ."""
        rods_q = [rods[c] for c in cols]
        if self.output == "solve":
            ur = self._back_substitute(u)
            r = (self._f_j[:, None] - self._k_rj.T @ ur - self._k_jj @ u
                 - self._rod_forces(rods_q, u, True))
            return r, ur
        return rhs - matmul(self.schur_jj, u) - self._rod_forces(rods_q, u, False), None

    def _woodbury_group(self, rods, cols, u_j: np.ndarray, u_r: np.ndarray | None) -> None:
        """Solve columns ``cols`` by the Woodbury update into ``u_j`` / ``u_r`` in place."""
        inv = self._woodbury
        caps = [capacitance(inv, rods[c][0], rods[c][1], self.blas_threads) for c in cols]
        rhs = self._rhs(rods, cols)
        cols = np.asarray(cols)

        def residual(u, which):
            return self._residual(rods, cols[which], rhs[:, which], u)

        uj, ur = solve_batch(inv, caps, rhs, residual, tol=WOODBURY_RESIDUAL,
                             max_refinements=WOODBURY_REFINEMENTS)
        u_j[:, cols] = uj
        if u_r is not None and ur is not None:
            u_r[:, cols] = ur

    def _krylov_group(self, rods, u_j: np.ndarray, u_r: np.ndarray | None) -> np.ndarray:
        """Deflated PCG for every column (:mod:`telewing.equivalence.deflated_cg`); the
        converged ones that pass the residual check are written into ``u_j`` / ``u_r``.
        Returns the columns left for the Woodbury update."""
        cols = np.arange(len(rods))
        rhs = self._rhs(rods, cols)
        z, sz = self._krylov

        def apply_k(x, which):
            return matmul(self.schur_jj, x) + self._rod_forces([rods[c] for c in which], x,
                                                                  False)

        kz = [sz + u_rj.T @ (k[:, None] * (u_rj @ z)) for u_rj, k, _ in rods]
        x, conv = deflated_cg.solve(apply_k, lambda r: matmul(self._woodbury.ainv, r), z, kz,
                                    rhs, tol=KRYLOV_TOL)
        if conv.any():
            c = cols[conv]
            r, ur = self._residual(rods, c, rhs[:, c], x[:, c])
            good = np.linalg.norm(r, axis=0) <= WOODBURY_RESIDUAL * np.linalg.norm(rhs[:, c],
                                                                                    axis=0)
            u_j[:, c[good]] = x[:, c[good]]
            if u_r is not None and ur is not None:
                u_r[:, c[good]] = ur[:, good]
            conv[c[~good]] = False
        return cols[~conv]

    def _schur_solution(self, p: np.ndarray) -> np.ndarray | None:
        k_s = self.parameter_stiffness(*p)
        upd = (self._t_sj.T @ k_s @ self._t_sj).tocoo()
        upd.sum_duplicates()
        a = self.schur_jj.copy()
        a[upd.row, upd.col] += upd.data
        b = self._g_j - self._t_sj.T @ (k_s @ self._u0_s)
        try:
            c, low = sla.cho_factor(a, lower=True, overwrite_a=True, check_finite=False)
        except np.linalg.LinAlgError:
            return None
        piv = np.diag(c) ** 2
        if not (piv.min() > SINGULAR_PIVOT_RATIO * piv.max()):
            return None
        return sla.cho_solve((c, low), b, check_finite=False)

    def _solutions(self, params):
        """``u_J`` (n_j, n) with NaN columns where singular, and ``u_R`` (n_r, n) or None."""
        p = _as_parameter_array(params)
        if self._woodbury is not None:
            return self._woodbury_batch(p)
        u_j = np.full((self.n_interface_dofs, p.shape[0]), np.nan)
        with blas_limit(self.blas_threads):
            for i, row in enumerate(p):
                sol = self._schur_solution(row)
                if sol is not None:
                    u_j[:, i] = sol
        return u_j, None

    def interface_displacements(self, params) -> np.ndarray:
        """Reduced interface unknowns ``u_J`` of a batch, shape (n, n_j); NaN rows if singular."""
        return self._solutions(params)[0].T

    # ----------------------------------------------------------------- responses
    def _reduced(self, u_j: np.ndarray, u_r: np.ndarray | None) -> np.ndarray:
        """Reduced DOF vectors (n_free, n) from u_J and u_R (back-substituted if None)."""
        if u_r is None:
            u_r = self._back_substitute(u_j)
        out = np.zeros((self._reduction.n_free, u_j.shape[1]))
        out[self._j_free] = u_j
        out[self._r_free] = u_r
        out[:, ~np.isfinite(u_j).all(axis=0)] = np.nan
        return out

    def output_displacements(self, params) -> np.ndarray:
        """Displacements of ``output_dofs`` for a batch, shape (n, n_o) [m]."""
        u_j, u_r = self._solutions(params)
        if self._q_oj is not None:
            return self._a_o[None, :] + u_j.T @ self._q_oj.T
        u = self._t_o @ self._reduced(u_j, u_r) + self._reduction.u0[self.output_dofs, None]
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
        if self._factor_rr is not None:
            self._factor_rr.close()


def _factor_checked(k_rr: sp.csr_matrix, backend: str) -> Factorization:
    fac = factorize(k_rr, positive_definite=True, backend=backend)
    w = np.random.default_rng(0).standard_normal(k_rr.shape[0])
    err = np.linalg.norm(fac.solve(k_rr @ w) - w) / np.linalg.norm(w)
    if not err < 1e-6:
        fac.close()
        raise ValueError(
            "fast rod model: the rod-free model with its interface DOFs held is singular "
            f"(solve error {err:.1e}): a part is held neither by constraints nor by an interface"
        )
    return fac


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
        Schur-complement mode (:func:`telewing.contact.schur.schur_complement`, about one
        factorization). ``"auto"``: PARDISO when ``output="solve"`` and PARDISO is available.
    krylov : {"auto", "on", "off"}
        With the Woodbury update: try deflated PCG on each set first (cheap for many rods
        that are not very stiff) and keep ``S_JJ`` next to its inverse (one more n_j x n_j
        array). ``"auto"``: on with ``output="solve"``.

    Returns
    -------
    FastRodModel
    """
    if update not in UPDATES:
        raise ValueError(f"fast rod model: update must be one of {UPDATES}, got {update!r}")
    if output not in OUTPUTS:
        raise ValueError(f"fast rod model: output must be one of {OUTPUTS}, got {output!r}")
    if krylov not in KRYLOV:
        raise ValueError(f"fast rod model: krylov must be one of {KRYLOV}, got {krylov!r}")
    if condensation not in CONDENSATIONS:
        raise ValueError(f"fast rod model: condensation must be one of {CONDENSATIONS}, "
                         f"got {condensation!r}")
    interfaces = tuple(interfaces)
    shift = shift_directions(mesh.n_nodes, interfaces)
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
    k0, _ = assemble(Mesh(mesh.nodes_m, fixed_blocks), dofmap)

    reach = None
    if max_length_m is not None:
        reach = float(max_length_m) + max_gap_m * float(np.linalg.norm(shift, axis=1).max())
    node_s = [dofmap.dofs(_candidate_nodes(mesh.nodes_m, i, reach), (0, 1, 2))
              for i in interfaces]
    for block in distorted:
        dpn = ELEMENT_KINDS[block.kind][1]
        node_s.append(dofmap.element_dofs(block.connectivity, dpn).ravel())
    s_dofs = np.unique(np.concatenate(node_s)) if node_s else np.zeros(0, np.int64)
    s_of = np.full(dofmap.n_dofs, -1, dtype=np.int64)
    s_of[s_dofs] = np.arange(s_dofs.size)

    red = build_reduction(dofmap.n_dofs, prescribed, constraints)
    t = red.t.tocsr()
    t_s = t[s_dofs]
    t_s.eliminate_zeros()
    j_free = np.unique(t_s.indices)
    is_j = np.zeros(red.n_free, dtype=bool)
    is_j[j_free] = True
    r_free = np.nonzero(~is_j)[0]

    output_dofs = np.asarray(output_dofs, dtype=np.int64)
    if output == "auto":
        output = "dense" if output_dofs.size * j_free.size <= DENSE_OUTPUT_MAX_ENTRIES else "solve"
    if condensation == "auto":
        condensation = ("pardiso" if output == "solve" and r_free.size and pardiso_available()
                        else "solves")
    if condensation == "pardiso" and output == "dense":
        raise ValueError('fast rod model: output="dense" needs condensation="solves" '
                         "(Q_oJ is formed from the same back-substitutions)")

    k_r = red.reduce_matrix(k0)
    f_r = red.reduce_load(k0, np.asarray(f, dtype=float))
    k_r_rows_r = k_r[r_free]
    k_rr = k_r_rows_r[:, r_free].tocsr()
    k_rj = k_r_rows_r[:, j_free].tocsr()
    k_jj = k_r[j_free][:, j_free].tocsr()
    if condensation == "pardiso" and r_free.size:  # before K_RR's own factor: lower peak
        schur = schur_complement(k_r, j_free)
    else:
        schur = k_jj.toarray()
    del k_r, k_r_rows_r

    t_o = t[output_dofs]
    t_or = t_o[:, r_free].tocsr()
    q = t_o[:, j_free].toarray() if output == "dense" else None
    g_j = f_r[j_free].copy()
    a_o = red.u0[output_dofs].copy()
    fac = None
    if r_free.size:
        fac = _factor_checked(k_rr, backend)
        y_r = fac.solve(f_r[r_free])
        g_j -= k_rj.T @ y_r
        a_o += t_or @ y_r
        if condensation == "solves":
            for start in range(0, j_free.size, chunk_size):
                cols = slice(start, min(start + chunk_size, j_free.size))
                x = fac.solve(k_rj[:, cols].toarray()).reshape(r_free.size, -1)
                schur[:, cols] -= k_rj.T @ x
                if q is not None:
                    q[:, cols] -= t_or @ x
    if condensation == "solves":  # PARDISO's Schur complement comes back symmetrised
        symmetrize_inplace(schur)
    t_sj = t_s[:, j_free].tocsr()
    woodbury = krylov_data = None
    use_krylov = update == "woodbury" and (krylov == "on" or (krylov == "auto"
                                                              and output == "solve"))
    if update == "woodbury":
        u_p = _regularisation_rows(t_sj, s_of, dofmap, mesh.nodes_m, interfaces)
        in_place = output == "solve" and not use_krylov
        with blas_limit(blas_threads if schur.shape[0] < LARGE_CAPACITANCE else None):
            woodbury = regularised_inverse(schur, u_p, overwrite=in_place)
        if in_place:
            schur = None  # its memory now holds the inverse
        if use_krylov:  # orthonormal basis of A^-1 U_p^T (A^-1 symmetric)
            z = np.linalg.qr(np.asarray(u_p @ woodbury.ainv).T)[0]
            krylov_data = (z, matmul(schur, z))
    return FastRodModel(
        interfaces=interfaces, dofmap=dofmap, base_nodes_m=mesh.nodes_m, shift=shift,
        s_dofs=s_dofs, distorted_blocks=distorted, output_dofs=output_dofs, schur_jj=schur,
        area_m2=float(area_m2), backend=fac.backend if fac is not None else "dense",
        blas_threads=blas_threads,
        _s_of=s_of, _t_sj=t_sj, _u0_s=red.u0[s_dofs], _g_j=g_j, _a_o=a_o,
        _q_oj=q, _reduction=red, _j_free=j_free, _r_free=r_free, _k_rj=k_rj,
        _f_r=f_r[r_free], _factor_rr=fac, _k_jj=k_jj, _f_j=f_r[j_free].copy(), _t_o=t_o,
        max_length_m=None if max_length_m is None else float(max_length_m), update=update,
        output=output, condensation=condensation, _woodbury=woodbury,
        krylov=use_krylov, _krylov=krylov_data,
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
