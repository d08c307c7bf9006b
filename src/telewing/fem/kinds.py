"""The element kinds: one registry of everything telewing knows about each kind.

An element kind is a name (``"quad4_shell"``, ``"hex8"``, ...) and an :class:`ElementKind`
record in :data:`ELEMENT_KINDS`: node count, family (shell, solid, rod) and with it the DOFs per
node and the section property, the kernel module in :mod:`telewing.fem.elements`, the edges and
corner stencils of the quality measures, and the codes of the kind in the file formats (VTK /
meshio cell type, gmsh element type, Nastran card). The mesh, the kernels, the mesher, the
quality report and the VTU and Nastran writers read their metadata from here (docs/fem.md,
"Element kinds"). The format codes are plain data: this module imports no file-format library.

Node ordering of every element kind follows gmsh (identical to VTK for all kinds except the
wedge, whose VTK order reverses the triangle sense, :attr:`ElementKind.vtk_node_order`):

- ``quad4_shell``: 4 nodes counter-clockwise; the shell normal follows the right-hand rule.
- ``tri3_shell``: 3 nodes counter-clockwise; the shell normal follows the right-hand rule.
- ``hex8``: nodes 0-3 on the face zeta = -1 at (xi, eta) = (-1,-1), (1,-1), (1,1), (-1,1), nodes
  4-7 above them on zeta = +1.
- ``wedge6``: nodes 0-2 on zeta = -1 at (xi, eta) = (0,0), (1,0), (0,1), nodes 3-5 above them on
  zeta = +1.
- ``rod2``: 2 nodes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

#: Element families and the DOFs per node their kernels return (6 = ux, uy, uz, rx, ry, rz;
#: 3 = ux, uy, uz).
DOFS_PER_NODE: Mapping[str, int] = MappingProxyType({"shell": 6, "solid": 3, "rod": 3})
#: Section property of each family: the :class:`~telewing.fem.mesh.ElementBlock` field that the
#: kernel needs besides the material (solids need none).
SECTION: Mapping[str, str | None] = MappingProxyType(
    {"shell": "thickness_m", "solid": None, "rod": "area_m2"})
#: Normalisation of the corner scaled Jacobian at 60-degree corners (triangles, wedges), so that
#: the equilateral shape scores 1 (Verdict; telewing.geometry.quality).
EQUILATERAL_CORNER_SCALE = 2.0 / math.sqrt(3.0)


@dataclass(frozen=True)
class ElementKind:
    """What telewing knows about one element kind.

    Attributes
    ----------
    name : str
        The kind's name, the key of :data:`ELEMENT_KINDS` and
        :attr:`telewing.fem.mesh.ElementBlock.kind`.
    family : {"shell", "solid", "rod"}
        Sets :attr:`dofs_per_node` and :attr:`section`.
    n_nodes : int
        Nodes per element.
    kernel : str
        Module of :mod:`telewing.fem.elements` with the kernel ``stiffness_mass(xyz[, section],
        material)`` of the kind.
    label : str
        Short name for reports (``"quad"``, ``"hex"``, ...).
    edges : tuple of (int, int)
        Edges as node-index pairs (the aspect ratio of :mod:`telewing.geometry.quality`).
    corners : tuple of tuple of int
        Corner stencils: the corner node, then its edge neighbours in right-handed order (two
        for shells, three for solids; none for rods), for the corner scaled Jacobian.
    corner_scale : float
        Normalisation of the corner scaled Jacobian so that the ideal shape scores 1:
        :data:`EQUILATERAL_CORNER_SCALE` for 60-degree corners, 1 otherwise.
    meshio_type, vtk_cell_type : str, int
        Cell type in meshio and in VTK (the ``types`` array of a VTU file).
    vtk_node_order : tuple of int or None
        Permutation from the gmsh node order to VTK's (``vtk = gmsh[:, order]``); None when they
        are the same.
    gmsh_type : int
        gmsh element type number (the first-order element of the kind's shape).
    nastran_card : str
        Nastran element card (node order unpermuted: gmsh order = Nastran order).
    nastran95 : bool
        Whether NASTRAN-95 has the card (it has no CHEXA / CPENTA / PSOLID).
    """

    name: str
    family: str
    n_nodes: int
    kernel: str
    label: str
    edges: tuple[tuple[int, int], ...]
    corners: tuple[tuple[int, ...], ...]
    corner_scale: float
    meshio_type: str
    vtk_cell_type: int
    vtk_node_order: tuple[int, ...] | None
    gmsh_type: int
    nastran_card: str
    nastran95: bool

    def __post_init__(self) -> None:
        if self.family not in DOFS_PER_NODE:
            raise ValueError(f"element kind {self.name!r}: family {self.family!r}; allowed: "
                             f"{', '.join(DOFS_PER_NODE)}")
        used = {i for pair in self.edges for i in pair} | {i for c in self.corners for i in c}
        if not used <= set(range(self.n_nodes)):
            raise ValueError(f"element kind {self.name!r}: edges or corners name nodes outside "
                             f"0..{self.n_nodes - 1}")
        if self.vtk_node_order is not None \
                and sorted(self.vtk_node_order) != list(range(self.n_nodes)):
            raise ValueError(f"element kind {self.name!r}: vtk_node_order is not a permutation "
                             f"of its {self.n_nodes} nodes")

    @property
    def dofs_per_node(self) -> int:
        """DOFs per node the kernel returns: 6 for shells, 3 for solids and rods."""
        return DOFS_PER_NODE[self.family]

    @property
    def n_dofs(self) -> int:
        """DOFs per element, ``n_nodes * dofs_per_node`` (the kernel's matrix size)."""
        return self.n_nodes * self.dofs_per_node

    @property
    def section(self) -> str | None:
        """The block's section field the kernel takes (``"thickness_m"``, ``"area_m2"``), or
        None (solids)."""
        return SECTION[self.family]

    @property
    def is_shell(self) -> bool:
        return self.family == "shell"


_QUAD_EDGES = ((0, 1), (1, 2), (2, 3), (3, 0))
_TRI_EDGES = ((0, 1), (1, 2), (2, 0))

#: The element kinds, in display order (the ``element_kind`` code of a VTU file is the index in
#: this order).
ELEMENT_KINDS: Mapping[str, ElementKind] = MappingProxyType({k.name: k for k in (
    ElementKind(
        "quad4_shell", "shell", 4, kernel="shell_quad", label="quad", edges=_QUAD_EDGES,
        corners=((0, 1, 3), (1, 2, 0), (2, 3, 1), (3, 0, 2)), corner_scale=1.0,
        meshio_type="quad", vtk_cell_type=9, vtk_node_order=None, gmsh_type=3,
        nastran_card="CQUAD4", nastran95=True),
    ElementKind(
        "tri3_shell", "shell", 3, kernel="shell_tri", label="tri", edges=_TRI_EDGES,
        corners=((0, 1, 2), (1, 2, 0), (2, 0, 1)), corner_scale=EQUILATERAL_CORNER_SCALE,
        meshio_type="triangle", vtk_cell_type=5, vtk_node_order=None, gmsh_type=2,
        nastran_card="CTRIA3", nastran95=True),
    ElementKind(
        "hex8", "solid", 8, kernel="solid_hex8", label="hex",
        edges=(*_QUAD_EDGES, (4, 5), (5, 6), (6, 7), (7, 4), (0, 4), (1, 5), (2, 6), (3, 7)),
        corners=((0, 1, 3, 4), (1, 2, 0, 5), (2, 3, 1, 6), (3, 0, 2, 7),
                 (4, 7, 5, 0), (5, 4, 6, 1), (6, 5, 7, 2), (7, 6, 4, 3)), corner_scale=1.0,
        meshio_type="hexahedron", vtk_cell_type=12, vtk_node_order=None, gmsh_type=5,
        nastran_card="CHEXA", nastran95=False),
    ElementKind(
        "wedge6", "solid", 6, kernel="solid_wedge6", label="wedge",
        edges=(*_TRI_EDGES, (3, 4), (4, 5), (5, 3), (0, 3), (1, 4), (2, 5)),
        corners=((0, 1, 2, 3), (1, 2, 0, 4), (2, 0, 1, 5),
                 (3, 5, 4, 0), (4, 3, 5, 1), (5, 4, 3, 2)),
        corner_scale=EQUILATERAL_CORNER_SCALE, meshio_type="wedge", vtk_cell_type=13,
        vtk_node_order=(0, 2, 1, 3, 5, 4), gmsh_type=6, nastran_card="CPENTA",
        nastran95=False),
    ElementKind(
        "rod2", "rod", 2, kernel="rod", label="rod", edges=((0, 1),), corners=(),
        corner_scale=1.0, meshio_type="line", vtk_cell_type=3, vtk_node_order=None,
        gmsh_type=1, nastran_card="CROD", nastran95=True),
)})


def element_kind(name: str) -> ElementKind:
    """The registered kind of a name.

    Parameters
    ----------
    name : str
        An element kind name (a key of :data:`ELEMENT_KINDS`).

    Returns
    -------
    ElementKind

    Raises
    ------
    ValueError
        If the kind is unknown; the message names it and the known kinds.
    """
    try:
        return ELEMENT_KINDS[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown element kind {name!r}; allowed: "
                         f"{sorted(ELEMENT_KINDS)}") from None
