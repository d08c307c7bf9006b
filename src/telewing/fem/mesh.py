"""Finite-element mesh as arrays (struct of arrays, no per-node or per-element objects).

Element kinds, their node counts and node orders (gmsh order) are those of
:mod:`telewing.fem.kinds`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from .kinds import element_kind
from .materials import IsotropicMaterial


@dataclass(frozen=True)
class ElementBlock:
    """All elements of one kind, one material and one section family.

    Attributes
    ----------
    kind : str
        One of :data:`telewing.fem.kinds.ELEMENT_KINDS`.
    connectivity : ndarray of int, shape (n_elements, n_nodes_per_element)
        Node indices into :attr:`Mesh.nodes_m`.
    material : IsotropicMaterial
    thickness_m : ndarray, shape (n_elements,), optional
        Shell thickness [m]; required for shell kinds.
    area_m2 : ndarray, shape (n_elements,), optional
        Rod cross-section area [m^2]; required for ``rod2``.
    name : str
        Part name (for example ``"upper_skin"``).
    """

    kind: str
    connectivity: np.ndarray
    material: IsotropicMaterial
    thickness_m: np.ndarray | None = None
    area_m2: np.ndarray | None = None
    name: str = ""

    def __post_init__(self) -> None:
        try:
            kind = element_kind(self.kind)
        except ValueError as exc:
            raise ValueError(f"block {self.name!r}: {exc}") from None
        conn = np.asarray(self.connectivity, dtype=np.int64)
        if conn.ndim != 2 or conn.shape[1] != kind.n_nodes:
            raise ValueError(
                f"block {self.name!r}: connectivity of {self.kind} must have shape "
                f"(n_elements, {kind.n_nodes}), got {conn.shape}"
            )
        object.__setattr__(self, "connectivity", conn)
        if kind.section is not None:
            value = _section(getattr(self, kind.section), conn.shape[0], kind.section, self)
            object.__setattr__(self, kind.section, value)

    @property
    def n_elements(self) -> int:
        return int(self.connectivity.shape[0])


def _section(value, n: int, field_name: str, block: ElementBlock) -> np.ndarray:
    if value is None:
        raise ValueError(f"block {block.name!r}: {field_name} is required for {block.kind}")
    arr = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0.0):
        raise ValueError(f"block {block.name!r}: {field_name} must be > 0 for every element")
    return arr


@dataclass(frozen=True)
class Mesh:
    """Nodes, element blocks and named node sets.

    Attributes
    ----------
    nodes_m : ndarray, shape (n_nodes, 3)
        Node coordinates [m].
    blocks : tuple of ElementBlock
    node_sets : mapping of str to ndarray of int
        Named node index sets (for example ``"clamp"``).
    """

    nodes_m: np.ndarray
    blocks: tuple[ElementBlock, ...]
    node_sets: Mapping[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        nodes = np.asarray(self.nodes_m, dtype=float)
        if nodes.ndim != 2 or nodes.shape[1] != 3:
            raise ValueError(f"nodes_m must have shape (n_nodes, 3), got {nodes.shape}")
        object.__setattr__(self, "nodes_m", nodes)
        object.__setattr__(self, "blocks", tuple(self.blocks))
        for block in self.blocks:
            conn = block.connectivity
            if conn.size and (conn.min() < 0 or conn.max() >= nodes.shape[0]):
                raise ValueError(f"block {block.name!r}: connectivity refers to missing nodes")
        sets = {k: np.asarray(v, dtype=np.int64) for k, v in dict(self.node_sets).items()}
        object.__setattr__(self, "node_sets", MappingProxyType(sets))

    @property
    def n_nodes(self) -> int:
        return int(self.nodes_m.shape[0])
