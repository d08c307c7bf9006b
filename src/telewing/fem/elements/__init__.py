"""Element kernels.

Every kernel computes the stiffness and consistent mass matrices of *all* elements of one kind
at once, in global coordinates, as arrays of shape ``(n_elements, n_dof, n_dof)``. DOFs are
ordered node by node, and within a node as (ux, uy, uz[, rx, ry, rz]). Kernels know no DOF
numbering and no assembly. The kernel module of each kind is
:attr:`telewing.fem.kinds.ElementKind.kernel`.
"""

from __future__ import annotations

import importlib

import numpy as np

from ..kinds import element_kind
from ..mesh import ElementBlock


def block_matrices(block: ElementBlock, nodes_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Element stiffness [N/m] and mass [kg] matrices of one block.

    Parameters
    ----------
    block : ElementBlock
    nodes_m : ndarray, shape (n_nodes, 3)
        Node coordinates [m].

    Returns
    -------
    k_e, m_e : ndarray, shape (n_elements, n_dof, n_dof)
        ``n_dof`` is :attr:`telewing.fem.kinds.ElementKind.n_dofs` of the block's kind.
    """
    kind = element_kind(block.kind)
    kernel = importlib.import_module(f"{__name__}.{kind.kernel}")
    xyz = nodes_m[block.connectivity]
    if kind.section is None:
        return kernel.stiffness_mass(xyz, block.material)
    return kernel.stiffness_mass(xyz, getattr(block, kind.section), block.material)
