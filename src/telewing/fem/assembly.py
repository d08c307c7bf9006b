"""Assembly of element matrices into global sparse matrices (no element physics here)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import scipy.sparse as sp

from .dofs import DofMap
from .elements import block_matrices
from .kinds import element_kind
from .mesh import ElementBlock, Mesh


class _Triplets:
    """Preallocated COO triplets filled block by block.

    Why not lists and ``np.concatenate``: at a million DOFs the triplets are ~10^8 entries, and
    holding the element matrices, their per-block triplets and the concatenated copies at once
    took about 10 GB beside the CSR result (measured at the paper preset); filling one buffer
    keeps only the buffer and the conversion.
    """

    def __init__(self, n_dofs: int, n_entries: int, dtype) -> None:
        self.idx_type = np.int32 if n_dofs < 2**31 - 1 else np.int64
        self.n_dofs = n_dofs
        self.rows = np.empty(n_entries, dtype=self.idx_type)
        self.cols = np.empty(n_entries, dtype=self.idx_type)
        self.vals = np.empty(n_entries, dtype=dtype)
        self.filled = 0

    def add(self, edofs: np.ndarray, mat: np.ndarray, imag: np.ndarray | None = None) -> None:
        """Append elements: DOFs (n_e, n), matrices (n_e, n, n) and, for a complex buffer, an
        optional imaginary part of the same shape (written in place, no complex temporary)."""
        n_e, n = edofs.shape
        part = slice(self.filled, self.filled + n_e * n * n)
        e = edofs.astype(self.idx_type, copy=False)
        self.rows[part].reshape(n_e, n, n)[...] = e[:, :, None]
        self.cols[part].reshape(n_e, n, n)[...] = e[:, None, :]
        if imag is None:
            self.vals[part] = mat.reshape(-1)
        else:
            self.vals[part].real = mat.reshape(-1)
            self.vals[part].imag = imag.reshape(-1)
        self.filled = part.stop

    def tocsr(self) -> sp.csr_matrix:
        n = self.n_dofs
        a = sp.coo_matrix((self.vals, (self.rows, self.cols)), shape=(n, n))
        self.rows = self.cols = self.vals = None  # the CSR conversion copies them
        a = a.tocsr()
        a.sum_duplicates()
        return a


def scatter(
    n_dofs: int, element_dofs: list[np.ndarray], element_matrices: list[np.ndarray]
) -> sp.csr_matrix:
    """Sum element matrices into one global CSR matrix.

    Parameters
    ----------
    n_dofs : int
    element_dofs : list of int arrays, each shape (n_elements, n)
        Global DOF numbers of each block's elements.
    element_matrices : list of arrays, each shape (n_elements, n, n)
        Real or complex element matrices, same order as ``element_dofs``.

    Returns
    -------
    scipy.sparse.csr_matrix, shape (n_dofs, n_dofs), duplicates summed, indices sorted.
    """
    if len(element_dofs) != len(element_matrices):
        raise ValueError(f"scatter: {len(element_dofs)} DOF arrays for "
                         f"{len(element_matrices)} matrix arrays")
    if not element_dofs:
        return sp.csr_matrix((n_dofs, n_dofs))
    dtype = np.result_type(*[m.dtype for m in element_matrices])
    trip = _Triplets(n_dofs, sum(m.size for m in element_matrices), dtype)
    for edofs, mat in zip(element_dofs, element_matrices, strict=True):
        trip.add(edofs, mat)
    return trip.tocsr()


def block_slice(block: ElementBlock, start: int, stop: int) -> ElementBlock:
    """The elements ``start:stop`` of a block, as a block."""
    return replace(
        block,
        connectivity=block.connectivity[start:stop],
        thickness_m=None if block.thickness_m is None else block.thickness_m[start:stop],
        area_m2=None if block.area_m2 is None else block.area_m2[start:stop],
    )


def assemble(
    mesh: Mesh, dofmap: DofMap, chunk_size: int = 50_000
) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Global stiffness and mass matrices of a mesh.

    Parameters
    ----------
    mesh : Mesh
        Node coordinates in metres; every block's kernel is evaluated for all its elements at once.
    dofmap : DofMap
    chunk_size : int
        Elements per kernel call (bounds the kernels' temporary memory).

    Returns
    -------
    K : csr_matrix, shape (n_dofs, n_dofs)
        Stiffness [N/m, N/rad, N m/rad].
    M : csr_matrix, shape (n_dofs, n_dofs)
        Consistent mass [kg, kg m, kg m^2].

    Notes
    -----
    K and M share one sparsity pattern, so they are scattered in one pass as the complex matrix
    K + iM (one COO-to-CSR conversion instead of two, the dominant cost at a million DOFs).
    """
    n_entries = sum(b.n_elements * element_kind(b.kind).n_dofs ** 2
                    for b in mesh.blocks)
    trip = _Triplets(dofmap.n_dofs, n_entries, np.complex128)
    for block in mesh.blocks:
        dpn = element_kind(block.kind).dofs_per_node
        for start in range(0, block.n_elements, chunk_size):
            part = block_slice(block, start, start + chunk_size)
            k_e, m_e = block_matrices(part, mesh.nodes_m)
            trip.add(dofmap.element_dofs(part.connectivity, dpn), k_e, imag=m_e)
            del k_e, m_e
    if trip.filled != n_entries:
        raise RuntimeError(f"assembly: {trip.filled} matrix entries for {n_entries} expected")
    a = trip.tocsr()
    k = sp.csr_matrix((a.data.real.copy(), a.indices, a.indptr), shape=a.shape)
    m = sp.csr_matrix((a.data.imag.copy(), a.indices.copy(), a.indptr.copy()), shape=a.shape)
    return k, m
