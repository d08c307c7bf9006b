"""Concentrated (point) masses at nodes: the 6 x 6 rigid-body mass of each, scattered into the
global mass matrix.

A point mass ``m`` whose centre of gravity sits at the offset ``d`` from its node, with the
inertia tensor ``J`` about the centre of gravity (global axes), moves rigidly with the node:
``v_cg = v + omega x d = [I, -D] q`` with ``D = [d]x`` (the cross-product matrix) and
``q = (u, theta)`` the node's six DOFs. Its kinetic energy ``1/2 m |v_cg|^2 + 1/2 omega^T J
omega`` gives the node's mass matrix (docs/bulk_data.md, "Point masses")::

    M = [[ m I,   -m D         ],
         [ m D,    J - m D D   ]]        (-m D D = m (|d|^2 I - d d^T), the parallel axes)

Nodes without rotational DOFs (nodes of solids and rods only, :mod:`telewing.fem.dofs`) keep the
translational block ``m I``, which does not depend on the offset; the rotational rows and
columns (the offset coupling and the rotary inertia) are dropped, with a warning naming the
masses that lose non-zero terms. That is what Nastran does with such a node: its rotations have
no stiffness and are removed by AUTOSPC.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .dofs import DofMap


def cross_matrices(vectors: np.ndarray) -> np.ndarray:
    """Cross-product matrices ``[d]x`` (``[d]x a = d x a``) of a stack of vectors.

    Parameters
    ----------
    vectors : ndarray, shape (n, 3)

    Returns
    -------
    ndarray, shape (n, 3, 3)
    """
    d = np.asarray(vectors, dtype=float)
    out = np.zeros((d.shape[0], 3, 3))
    out[:, 0, 1], out[:, 0, 2] = -d[:, 2], d[:, 1]
    out[:, 1, 0], out[:, 1, 2] = d[:, 2], -d[:, 0]
    out[:, 2, 0], out[:, 2, 1] = -d[:, 1], d[:, 0]
    return out


@dataclass(frozen=True)
class PointMasses:
    """Point masses at nodes, global axes, SI units.

    Attributes
    ----------
    nodes : int ndarray, shape (n,)
        Node index of each mass (a node may carry several).
    mass_kg : ndarray, shape (n,)
        Mass [kg], >= 0.
    offset_m : ndarray, shape (n, 3)
        Offset from the node to the mass's centre of gravity [m], global axes.
    inertia_kgm2 : ndarray, shape (n, 3, 3)
        Inertia tensor about the centre of gravity [kg m^2], global axes, symmetric (diagonal:
        moments of inertia; off-diagonal: minus the products of inertia).
    labels : int ndarray, shape (n,)
        Identification of each mass in messages (the CONM2 element id of a deck).
    """

    nodes: np.ndarray
    mass_kg: np.ndarray
    offset_m: np.ndarray
    inertia_kgm2: np.ndarray
    labels: np.ndarray

    def __post_init__(self) -> None:
        nodes = np.asarray(self.nodes, dtype=np.int64).reshape(-1)
        n = nodes.size
        mass = np.asarray(self.mass_kg, dtype=float).reshape(n)
        offset = np.asarray(self.offset_m, dtype=float).reshape(n, 3)
        inertia = np.asarray(self.inertia_kgm2, dtype=float).reshape(n, 3, 3)
        labels = np.asarray(self.labels, dtype=np.int64).reshape(n)
        if np.any(~np.isfinite(mass) | (mass < 0.0)):
            bad = labels[~np.isfinite(mass) | (mass < 0.0)]
            raise ValueError(f"point masses {format_ids(bad)}: mass_kg must be finite and "
                             f">= 0")
        if not (np.all(np.isfinite(offset)) and np.all(np.isfinite(inertia))):
            raise ValueError("point masses: offset_m and inertia_kgm2 must be finite")
        asym = np.abs(inertia - inertia.transpose(0, 2, 1)).max(axis=(1, 2), initial=0.0)
        scale = np.abs(inertia).max(axis=(1, 2), initial=0.0)
        if np.any(asym > 1e-12 * scale):
            raise ValueError(f"point masses {format_ids(labels[asym > 1e-12 * scale])}: "
                             f"inertia_kgm2 must be symmetric")
        for name, value in (("nodes", nodes), ("mass_kg", mass), ("offset_m", offset),
                            ("inertia_kgm2", inertia), ("labels", labels)):
            object.__setattr__(self, name, value)

    @property
    def n_masses(self) -> int:
        return int(self.nodes.size)


def format_ids(ids, limit: int = 10) -> str:
    """Identification numbers for a message: at most ``limit`` of them, then ``+N more``.

    Parameters
    ----------
    ids : int array_like, shape (n,)
    limit : int

    Returns
    -------
    str
        For example ``"3, 4, 7, +12 more"``.
    """
    ids = np.asarray(ids).reshape(-1)
    shown = ", ".join(str(v) for v in ids[:limit].tolist())
    return shown + (f", +{ids.size - limit} more" if ids.size > limit else "")


def point_mass_matrices(masses: PointMasses) -> np.ndarray:
    """The 6 x 6 mass matrix of every point mass at its node (module docstring).

    Parameters
    ----------
    masses : PointMasses

    Returns
    -------
    ndarray, shape (n, 6, 6)
        DOFs (ux, uy, uz, rx, ry, rz) of the node [kg, kg m, kg m^2].
    """
    m = masses.mass_kg[:, None, None]
    d = cross_matrices(masses.offset_m)
    out = np.zeros((masses.n_masses, 6, 6))
    out[:, :3, :3] = m * np.eye(3)
    out[:, :3, 3:] = -m * d
    out[:, 3:, :3] = m * d
    out[:, 3:, 3:] = masses.inertia_kgm2 - m * (d @ d)
    return out


def point_mass_matrix(masses: PointMasses, dofmap: DofMap) -> sp.csr_matrix:
    """The point masses as a global mass matrix (add it to the assembled M).

    Rotational rows and columns of nodes without rotational DOFs are dropped (module docstring),
    with a :class:`UserWarning` naming the masses that lose non-zero terms.

    Parameters
    ----------
    masses : PointMasses
    dofmap : DofMap

    Returns
    -------
    csr_matrix, shape (n_dofs, n_dofs)
        [kg, kg m, kg m^2], symmetric.

    Raises
    ------
    ValueError
        If a mass sits on a node without translational DOFs (used by no element); the message
        names the masses.
    """
    n = dofmap.n_dofs
    if masses.n_masses == 0:
        return sp.csr_matrix((n, n))
    dofs = dofmap.index[masses.nodes]  # (n_m, 6)
    no_translation = np.any(dofs[:, :3] < 0, axis=1)
    if np.any(no_translation):
        raise ValueError(f"point masses {format_ids(masses.labels[no_translation])} sit on "
                         f"nodes without translational DOFs (no element uses the node)")
    mats = point_mass_matrices(masses)
    no_rotation = np.any(dofs[:, 3:] < 0, axis=1)
    lost = no_rotation & (np.abs(mats[:, 3:, :]).max(axis=(1, 2)) > 0.0)
    if np.any(lost):
        warnings.warn(f"point masses {format_ids(masses.labels[lost])}: their nodes have no "
                      f"rotational DOFs; the offset coupling and the rotary inertia are dropped, "
                      f"the translational mass m I is kept (docs/bulk_data.md, 'Point masses')",
                      stacklevel=2)
    rows = np.broadcast_to(dofs[:, :, None], mats.shape)
    cols = np.broadcast_to(dofs[:, None, :], mats.shape)
    keep = (rows >= 0) & (cols >= 0) & (mats != 0.0)
    return sp.csr_matrix((mats[keep], (rows[keep], cols[keep])), shape=(n, n))
