"""VTU (VTK XML unstructured grid) output of meshes and fields, for ParaView.

:func:`write_vtu` writes one cell block per :class:`~telewing.fem.mesh.ElementBlock` with
meshio (N. Schloemer et al., https://github.com/nschloe/meshio), atomically: to a temporary file
in the target directory, then ``os.replace``, so a reader never sees a half-written file.

Always written:

- cell data ``part_id`` (index of the block's name in :func:`part_names` order),
  ``element_kind`` (index in :data:`telewing.fem.kinds.ELEMENT_KINDS` order: 0 quad4_shell,
  1 tri3_shell, 2 hex8, 3 wedge6, 4 rod2) and ``thickness_m`` (shell thickness [m], 0 for
  other kinds);
- point data ``set_<name>`` (1 on the nodes of every node set of the mesh, else 0).

Later stages pass their fields (displacements, mode shapes, errors) as ``point_data`` /
``cell_data``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from ..fem.kinds import ELEMENT_KINDS, element_kind
from ..fem.mesh import Mesh


def part_names(mesh: Mesh) -> tuple[str, ...]:
    """Distinct block names in block order; ``part_id`` indexes this tuple."""
    return tuple(dict.fromkeys(b.name for b in mesh.blocks))


def _vtk_connectivity(kind: str, conn: np.ndarray) -> np.ndarray:
    """Connectivity in VTK node order (the wedge's differs from gmsh's: VTK's first triangle
    faces away from the second)."""
    order = element_kind(kind).vtk_node_order
    return conn if order is None else conn[:, list(order)]


def _split_cell_field(name: str, value, sizes: list[int]) -> list[np.ndarray]:
    """A cell field as one array per block: accepts per-block arrays or one concatenated array."""
    if isinstance(value, Sequence) and not isinstance(value, np.ndarray) \
            and len(value) == len(sizes):
        arrays = [np.asarray(v) for v in value]
    else:
        arr = np.asarray(value)
        if arr.shape[0] != sum(sizes):
            raise ValueError(f"cell_data {name!r}: {arr.shape[0]} values for {sum(sizes)} "
                             f"elements")
        arrays = np.split(arr, np.cumsum(sizes)[:-1])
    for a, n in zip(arrays, sizes, strict=True):
        if a.shape[0] != n:
            raise ValueError(f"cell_data {name!r}: a block has {n} elements, got {a.shape[0]}")
    return arrays


def write_vtu(path, mesh: Mesh, point_data: Mapping | None = None,
              cell_data: Mapping | None = None) -> Path:
    """Write ``mesh`` and optional fields as a VTU file, atomically.

    Parameters
    ----------
    path : str or Path
        Target file (``.vtu``); its directory must exist.
    mesh : Mesh
        Coordinates are written as given [m].
    point_data : mapping of str to ndarray, optional
        Nodal fields, each of shape (n_nodes,) or (n_nodes, k) (for example a displacement
        field (n_nodes, 3) [m]).
    cell_data : mapping of str to ndarray or sequence of ndarray, optional
        Element fields: one array of shape (n_elements_total, ...) in block order, or one array
        per block.

    Returns
    -------
    Path
        The written file.

    Raises
    ------
    ValueError
        If a field has the wrong length.
    """
    import meshio

    path = Path(path)
    sizes = [b.n_elements for b in mesh.blocks]
    names = part_names(mesh)
    kinds = list(ELEMENT_KINDS)
    cells = [(element_kind(b.kind).meshio_type, _vtk_connectivity(b.kind, b.connectivity))
             for b in mesh.blocks]
    cdata = {
        "part_id": [np.full(b.n_elements, names.index(b.name), np.int32) for b in mesh.blocks],
        "element_kind": [np.full(b.n_elements, kinds.index(b.kind), np.int32)
                         for b in mesh.blocks],
        "thickness_m": [b.thickness_m if element_kind(b.kind).is_shell
                        else np.zeros(b.n_elements)
                        for b in mesh.blocks],
    }
    for name, value in (cell_data or {}).items():
        cdata[name] = _split_cell_field(name, value, sizes)
    pdata = {}
    for name, nodes in mesh.node_sets.items():
        flag = np.zeros(mesh.n_nodes, np.uint8)
        flag[nodes] = 1
        pdata[f"set_{name}"] = flag
    for name, value in (point_data or {}).items():
        arr = np.asarray(value)
        if arr.shape[0] != mesh.n_nodes:
            raise ValueError(f"point_data {name!r}: {arr.shape[0]} values for {mesh.n_nodes} "
                             f"nodes")
        pdata[name] = arr
    out = meshio.Mesh(mesh.nodes_m, cells, point_data=pdata, cell_data=cdata)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        meshio.write(tmp, out, file_format="vtu")
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path
