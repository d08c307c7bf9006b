"""Element quality per part: counts by kind, minimum scaled Jacobian, maximum aspect ratio.

Definitions (vectorised over all elements of a block):

- Scaled Jacobian (Knupp, "Achieving finite element mesh quality via optimization of the
  Jacobian matrix norm and associated quantities", Int. J. Numer. Meth. Engng 48, 2000; the
  Verdict library's corner form, Stimpson et al., Sandia 2007): at every corner, the determinant
  of the unit edge vectors leaving the corner (solids), or the sine of the corner angle signed by
  the element normal (shells); the element value is the minimum over its corners. 1 for a
  rectangle or a rectangular box; <= 0 for an inverted corner. Triangles and wedges are
  normalised by 2/sqrt(3) so that the equilateral shape scores 1 (capped at 1).
- Aspect ratio: longest over shortest edge of the element (1 for a square or a cube).

The corner stencils, edges and normalisations of each kind are those of
:mod:`telewing.fem.kinds` (``corners``, ``edges``, ``corner_scale``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..fem.kinds import element_kind
from ..fem.mesh import Mesh


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def scaled_jacobian(xyz: np.ndarray, kind: str) -> np.ndarray:
    """Minimum corner scaled Jacobian of each element.

    Parameters
    ----------
    xyz : ndarray, shape (n_elements, n_nodes, 3)
        Node coordinates [m] in gmsh order.
    kind : str
        Element kind of :data:`telewing.fem.kinds.ELEMENT_KINDS`.

    Returns
    -------
    ndarray, shape (n_elements,)
        In [-1, 1]; rods return 1.
    """
    k = element_kind(kind)
    if k.family == "shell":
        corners = np.array(k.corners)
        # Newell's element normal (the sum of the edge cross products): zero only when the
        # element has no area at all, which scores 0
        newell = np.cross(xyz[:, corners[:, 0]], xyz[:, corners[:, 1]]).sum(axis=1)
        size = np.linalg.norm(newell, axis=1, keepdims=True)
        normal = np.divide(newell, size, out=np.zeros_like(newell), where=size > 0)
        e1 = _unit(xyz[:, corners[:, 1]] - xyz[:, corners[:, 0]])
        e2 = _unit(xyz[:, corners[:, 2]] - xyz[:, corners[:, 0]])
        sj = np.einsum("eck,ek->ec", np.cross(e1, e2), normal).min(axis=1)
        return np.minimum(sj * k.corner_scale, 1.0) if k.corner_scale != 1.0 else sj
    if k.family == "solid":
        stencil = np.array(k.corners)
        base = xyz[:, stencil[:, 0]]
        e = [_unit(xyz[:, stencil[:, j]] - base) for j in (1, 2, 3)]
        det = np.einsum("eck,eck->ec", np.cross(e[0], e[1]), e[2])
        if k.corner_scale != 1.0:
            det = np.minimum(det * k.corner_scale, 1.0)
        return det.min(axis=1)
    return np.ones(xyz.shape[0])


def aspect_ratio(xyz: np.ndarray, kind: str) -> np.ndarray:
    """Longest over shortest edge length of each element, shape (n_elements,)."""
    edges = np.array(element_kind(kind).edges)
    length = np.linalg.norm(xyz[:, edges[:, 1]] - xyz[:, edges[:, 0]], axis=-1)
    return length.max(axis=1) / length.min(axis=1)


@dataclass(frozen=True)
class PartQuality:
    """Quality figures of one part (all blocks with the same name).

    Attributes
    ----------
    part : str
    element_counts : mapping of str to int
        Elements per kind.
    n_nodes : int
        Nodes used by the part.
    min_scaled_jacobian : float
    max_aspect_ratio : float
    """

    part: str
    element_counts: Mapping[str, int]
    n_nodes: int
    min_scaled_jacobian: float
    max_aspect_ratio: float

    @property
    def n_elements(self) -> int:
        """Elements of all kinds."""
        return int(sum(self.element_counts.values()))


def mesh_quality(mesh: Mesh) -> tuple[PartQuality, ...]:
    """Quality figures per part (block name), in block order.

    Parameters
    ----------
    mesh : Mesh

    Returns
    -------
    tuple of PartQuality
    """
    grouped: dict[str, list] = {}
    for block in mesh.blocks:
        grouped.setdefault(block.name, []).append(block)
    out = []
    for part, blocks in grouped.items():
        counts, sj, ar, nodes = {}, [], [], []
        for b in blocks:
            xyz = mesh.nodes_m[b.connectivity]
            counts[b.kind] = counts.get(b.kind, 0) + b.n_elements
            sj.append(scaled_jacobian(xyz, b.kind).min())
            ar.append(aspect_ratio(xyz, b.kind).max())
            nodes.append(b.connectivity.ravel())
        out.append(PartQuality(part, counts, int(np.unique(np.concatenate(nodes)).size),
                               float(min(sj)), float(max(ar))))
    return tuple(out)
