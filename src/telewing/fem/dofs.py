"""Degree-of-freedom map: 6 DOFs per node, rotations only where an element carries them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kinds import element_kind
from .mesh import Mesh

#: Names of the six nodal DOFs, in storage order.
COMPONENTS = ("ux", "uy", "uz", "rx", "ry", "rz")


@dataclass(frozen=True)
class DofMap:
    """Global numbering of the nodal degrees of freedom.

    Attributes
    ----------
    index : ndarray of int64, shape (n_nodes, 6)
        Global DOF number of (node, component), -1 where the DOF does not exist. Components are
        (ux, uy, uz, rx, ry, rz). Translations exist on every node used by an element; rotations
        only on nodes of elements that have rotational DOFs (shells), so nodes that carry only
        solids or rods have no singular rotational DOFs. Numbering is node-major.
    n_dofs : int
    """

    index: np.ndarray
    n_dofs: int

    def dofs(self, nodes, components=(0, 1, 2)) -> np.ndarray:
        """Global DOF numbers of ``components`` of ``nodes``, node-major.

        Parameters
        ----------
        nodes : array_like of int, shape (n,)
        components : sequence of int in 0..5

        Returns
        -------
        ndarray of int64, shape (n * len(components),)

        Raises
        ------
        ValueError
            If a requested DOF does not exist (for example a rotation of a solid-only node).
        """
        nodes = np.atleast_1d(np.asarray(nodes, dtype=np.int64))
        comps = np.atleast_1d(np.asarray(components, dtype=np.int64))
        out = self.index[nodes[:, None], comps[None, :]].ravel()
        if np.any(out < 0):
            bad = np.argwhere(self.index[nodes[:, None], comps[None, :]] < 0)[0]
            raise ValueError(
                f"node {nodes[bad[0]]} has no DOF {COMPONENTS[comps[bad[1]]]} "
                "(not used by any element, or a rotation of a solid/rod-only node)"
            )
        return out

    def element_dofs(self, connectivity: np.ndarray, dofs_per_node: int) -> np.ndarray:
        """DOF numbers of every element, shape (n_elements, n_nodes_per_element * dofs_per_node)."""
        edofs = self.index[connectivity][:, :, :dofs_per_node]
        return edofs.reshape(connectivity.shape[0], -1)

    def node_of_dof(self) -> tuple[np.ndarray, np.ndarray]:
        """Inverse map: (node, component) of every global DOF, each shape (n_dofs,)."""
        node, comp = np.nonzero(self.index >= 0)
        order = self.index[node, comp]
        inv_node = np.empty(self.n_dofs, dtype=np.int64)
        inv_comp = np.empty(self.n_dofs, dtype=np.int64)
        inv_node[order] = node
        inv_comp[order] = comp
        return inv_node, inv_comp

    def nodal_field(self, u: np.ndarray) -> np.ndarray:
        """Scatter a DOF vector (n_dofs,) or (n_dofs, k) to nodes.

        Returns shape (n_nodes, 6) or (n_nodes, 6, k), zero where a DOF does not exist.
        """
        shape = (self.index.shape[0], 6, *u.shape[1:])
        out = np.zeros(shape, dtype=u.dtype)
        mask = self.index >= 0
        out[mask] = u[self.index[mask]]
        return out

    def translations(self, u: np.ndarray) -> np.ndarray:
        """Nodal translations of DOF vectors [m]: (n_dofs,) -> (n_nodes, 3), or (n_dofs, k) ->
        (k, n_nodes, 3) (one row block per vector: mode shapes as stored by the study), zero
        where a node has no translation."""
        field = self.nodal_field(np.asarray(u))[:, :3]
        return field if field.ndim == 2 else np.moveaxis(field, -1, 0)


def build_dof_map(mesh: Mesh) -> DofMap:
    """Build the DOF map of a mesh (see :class:`DofMap`)."""
    active = np.zeros((mesh.n_nodes, 6), dtype=bool)
    for block in mesh.blocks:
        dofs_per_node = element_kind(block.kind).dofs_per_node
        active[np.unique(block.connectivity), :dofs_per_node] = True
    index = np.full((mesh.n_nodes, 6), -1, dtype=np.int64)
    n = int(active.sum())
    index[active] = np.arange(n, dtype=np.int64)
    return DofMap(index=index, n_dofs=n)
