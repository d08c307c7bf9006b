"""Rod elements across a planar contact interface (docs/method.md §4).

The contact between two non-matching surface meshes is replaced by two-node rods (axial
stiffness ``E A / l`` only, kernel :mod:`telewing.fem.elements.rod`). With the three parameters

- ``E`` [Pa]: the rods' elastic modulus,
- ``h`` [m]: the contact surface distance,
- ``alpha`` [-] (>= 1): the element length coefficient,

the wing-side nodes are moved by ``h`` along the interface normal, away from the middle part
(the "small movement that makes room for the rods"), and a rod is created for every pair
(i on the wing side, j on the middle part) of overlap nodes whose distance after the move is
``l <= alpha h``. ``alpha = 1`` keeps only exactly facing nodes; no node correspondence is needed.
Pairs are found with a KD-tree (``cKDTree.sparse_distance_matrix``), vectorised over all nodes.

What "moved by h" means for the FE model
----------------------------------------
The interface is closed (zero clearance) in the contact model; the rod model gets a gap of
``h`` that the rods bridge. Which nodes move is the setting ``moved_nodes`` of
:func:`rod_interface`:

- default, literally docs/method.md §4: only the wing-side contact-surface nodes move. The element
  layer of the wing side next to the interface is thinned by ``h`` (relative change ``h / t`` of
  its thickness ``t``); everything else is untouched. Works for any wing side, also a single body
  that carries both interfaces.
- a rigid translation of a whole wing-side part (pass all its nodes): the part's own stiffness
  matrix is unchanged (translation invariance) and only the rods see ``h``. Constraints that tie
  the part to others (built on the unshifted geometry) stay kinematically valid to first order;
  the lever arm ``h`` times a rotation (``h <= 1 mm``) is neglected. For the telescopic wing this
  means translating the actuator's upper part by ``+h`` and its lower part by ``-h`` along Z.
  Preferred where a part can move as a whole: the identification then changes only the rods.

Both are exact in the fast evaluation of :mod:`telewing.equivalence.fast`, which recomputes the
elements distorted by the move (nodes moved by different amounts) for every ``h``.

The overlap
-----------
Only nodes inside the overlap of the two surfaces take part: a wing-side node whose projection
along the normal falls on the middle part's faces, and a middle-part node whose projection falls
on the wing side's faces (tolerance 1e-9 of the surfaces' size). For the convex overlaps of the
telescopic wing (intersections of rectangles) a rod between two overlap nodes stays in the
overlap. Nodes outside it are reported.

References
----------
docs/method.md §4-5; the rod element: J. S. Przemieniecki, Theory of Matrix Structural Analysis,
McGraw-Hill, 1968; KD-tree range search: J. L. Bentley, Multidimensional binary search trees
used for associative searching, Commun. ACM 18(9), 1975.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from ..fem.assembly import scatter
from ..fem.dofs import DofMap
from ..fem.elements.rod import stiffness_mass as rod_stiffness_mass
from ..fem.faces import closest_faces
from ..fem.materials import IsotropicMaterial
from ..fem.mesh import ElementBlock, Mesh

#: Default rod cross-section area [m^2] (1 mm^2), a fixed setting of the method.
DEFAULT_AREA_M2 = 1.0e-6
#: Relative tolerance of the length test ``l <= alpha h (1 + tol)`` (facing nodes at alpha = 1).
LENGTH_TOLERANCE = 1.0e-9


@dataclass(frozen=True)
class RodParameters:
    """The three identified rod parameters (SI units).

    Attributes
    ----------
    youngs_modulus_pa : float
        Rod elastic modulus E [Pa], > 0.
    gap_m : float
        Contact surface distance h [m], > 0.
    length_coefficient : float
        Element length coefficient alpha [-], >= 1.
    """

    youngs_modulus_pa: float
    gap_m: float
    length_coefficient: float

    def __post_init__(self) -> None:
        if not (np.isfinite(self.youngs_modulus_pa) and self.youngs_modulus_pa > 0.0):
            raise ValueError(f"rod E must be > 0 Pa, got {self.youngs_modulus_pa}")
        if not (np.isfinite(self.gap_m) and self.gap_m > 0.0):
            raise ValueError(f"rod gap h must be > 0 m, got {self.gap_m}")
        if not (np.isfinite(self.length_coefficient) and self.length_coefficient >= 1.0):
            raise ValueError(f"rod alpha must be >= 1, got {self.length_coefficient}")

    def as_array(self) -> np.ndarray:
        """``[E (Pa), h (m), alpha]``, shape (3,)."""
        return np.array([self.youngs_modulus_pa, self.gap_m, self.length_coefficient])

    @classmethod
    def from_array(cls, p) -> RodParameters:
        """From ``[E (Pa), h (m), alpha]``."""
        e, h, a = np.asarray(p, dtype=float).reshape(3)
        return cls(float(e), float(h), float(a))


@dataclass(frozen=True)
class RodInterface:
    """One planar contact interface, prepared for rod generation.

    Attributes
    ----------
    normal : ndarray, shape (3,)
        Unit normal from the middle part toward the wing side.
    wing_nodes : int ndarray, shape (n_w,)
        Wing-side contact nodes inside the overlap.
    middle_nodes : int ndarray, shape (n_m,)
        Middle-part contact nodes inside the overlap.
    moved_nodes : int ndarray, shape (n_v,)
        Nodes translated by ``h * normal`` (contains ``wing_nodes``, none of ``middle_nodes``).
    wing_nodes_outside, middle_nodes_outside : int ndarray
        Contact nodes outside the overlap (no rod can start there).
    name : str
    """

    normal: np.ndarray
    wing_nodes: np.ndarray
    middle_nodes: np.ndarray
    moved_nodes: np.ndarray
    wing_nodes_outside: np.ndarray
    middle_nodes_outside: np.ndarray
    name: str = ""


def _face_list(faces) -> list[np.ndarray]:
    if faces is None:
        return []
    if isinstance(faces, np.ndarray):
        faces = [faces]
    return [np.asarray(f, dtype=np.int64) for f in faces if np.size(f)]


def _on_surface(points: np.ndarray, nodes_m: np.ndarray, faces: list[np.ndarray],
                normal: np.ndarray, tol_m: float) -> np.ndarray:
    """Whether the projections of ``points`` along ``normal`` fall on the faces' surface."""
    if not faces or points.shape[0] == 0:
        return np.ones(points.shape[0], dtype=bool)
    face_nodes = np.unique(np.concatenate([f.ravel() for f in faces]))
    offset = float(np.mean(nodes_m[face_nodes] @ normal))
    proj = points - ((points @ normal) - offset)[:, None] * normal
    dist = np.full(points.shape[0], np.inf)
    for f in faces:
        _, _, d = closest_faces(proj, nodes_m, f, n_candidates=16)
        dist = np.minimum(dist, d)
    return dist <= tol_m


def rod_interface(
    nodes_m: np.ndarray,
    wing_nodes,
    middle_nodes,
    normal,
    *,
    wing_faces=None,
    middle_faces=None,
    moved_nodes=None,
    name: str = "",
) -> RodInterface:
    """Prepare one interface: restrict its contact nodes to the overlap, choose the moved nodes.

    Parameters
    ----------
    nodes_m : ndarray, shape (n_nodes, 3)
        Node coordinates of the contact (unshifted) model [m].
    wing_nodes, middle_nodes : int array_like
        Contact-surface nodes of the wing side and of the middle part.
    normal : array_like, shape (3,)
        Interface normal pointing from the middle part toward the wing side (normalised here).
    wing_faces, middle_faces : int ndarray (n_f, 3 | 4) or a sequence of them, optional
        The two contact surfaces' faces. If given, the other side's nodes are restricted to the
        overlap (projection on these faces); if not, the nodes are taken as already inside it.
    moved_nodes : int array_like, optional
        Nodes translated by ``h`` along the normal. Default: ``wing_nodes`` (docs/method.md §4
        literally); pass a whole wing-side part for a rigid translation (see the module notes).
    name : str

    Returns
    -------
    RodInterface

    Raises
    ------
    ValueError
        On a zero normal, nodes on both sides, moved middle-part nodes, or unmoved wing nodes.
    """
    nodes_m = np.asarray(nodes_m, dtype=float)
    n = np.asarray(normal, dtype=float).reshape(3)
    if not np.linalg.norm(n) > 0.0:
        raise ValueError(f"interface {name!r}: the normal must be non-zero")
    n = n / np.linalg.norm(n)
    wing = np.unique(np.asarray(wing_nodes, dtype=np.int64))
    middle = np.unique(np.asarray(middle_nodes, dtype=np.int64))
    if np.intersect1d(wing, middle).size:
        raise ValueError(f"interface {name!r}: a node is on both the wing side and the middle part")
    moved = wing if moved_nodes is None else np.unique(np.asarray(moved_nodes, dtype=np.int64))
    if np.setdiff1d(wing, moved).size:
        raise ValueError(f"interface {name!r}: every wing-side contact node must be moved")
    if np.intersect1d(moved, middle).size:
        raise ValueError(f"interface {name!r}: middle-part contact nodes must not be moved")
    both = nodes_m[np.concatenate([wing, middle])]
    tol = 1e-9 * max(float(np.ptp(both, axis=0).max()) if both.size else 0.0, 1e-300)
    in_w = _on_surface(nodes_m[wing], nodes_m, _face_list(middle_faces), n, tol)
    in_m = _on_surface(nodes_m[middle], nodes_m, _face_list(wing_faces), n, tol)
    return RodInterface(
        normal=n, wing_nodes=wing[in_w], middle_nodes=middle[in_m], moved_nodes=moved,
        wing_nodes_outside=wing[~in_w], middle_nodes_outside=middle[~in_m], name=name,
    )


@dataclass(frozen=True)
class RodStatistics:
    """Summary of a rod set (lengths in m, angles in degrees).

    ``inclination`` is the angle between a rod's axis and the interface normal (0 = normal rod).
    """

    n_rods: int
    length_min_m: float
    length_mean_m: float
    length_max_m: float
    inclination_min_deg: float
    inclination_mean_deg: float
    inclination_max_deg: float
    rods_per_wing_node_mean: float
    n_wing_nodes_without_rod: int
    n_middle_nodes_without_rod: int
    n_wing_nodes_outside_overlap: int
    n_middle_nodes_outside_overlap: int

    def as_dict(self) -> dict[str, float | int]:
        return dict(self.__dict__)


@dataclass(frozen=True)
class RodSet:
    """The rods of one interface for one (h, alpha).

    Attributes
    ----------
    node_pairs : int ndarray, shape (n_rods, 2)
        (wing-side node, middle-part node) of every rod; the rod element runs from the first to
        the second.
    length_m : ndarray, shape (n_rods,)
        Rod lengths after the move [m].
    direction : ndarray, shape (n_rods, 3)
        Unit axis vectors from the middle-part node to the wing-side node.
    normal : ndarray, shape (3,)
        Interface normal (middle part toward wing side).
    gap_m, length_coefficient : float
        The h [m] and alpha [-] the set was built with.
    wing_nodes_without_rod, middle_nodes_without_rod : int ndarray
        Overlap nodes that no rod reaches.
    wing_nodes_outside, middle_nodes_outside : int ndarray
        Contact nodes outside the overlap.
    """

    node_pairs: np.ndarray
    length_m: np.ndarray
    direction: np.ndarray
    normal: np.ndarray
    gap_m: float
    length_coefficient: float
    wing_nodes_without_rod: np.ndarray
    middle_nodes_without_rod: np.ndarray
    wing_nodes_outside: np.ndarray
    middle_nodes_outside: np.ndarray

    @property
    def n_rods(self) -> int:
        return int(self.node_pairs.shape[0])

    @property
    def inclination_deg(self) -> np.ndarray:
        """Angle between each rod axis and the normal [deg], shape (n_rods,)."""
        return np.degrees(np.arccos(np.clip(np.abs(self.direction @ self.normal), 0.0, 1.0)))

    def statistics(self) -> RodStatistics:
        """Counts, length and inclination statistics, nodes without a rod."""
        n = self.n_rods
        stat = (lambda a, f: float(f(a)) if n else float("nan"))  # noqa: E731
        incl = self.inclination_deg
        n_wing = np.unique(self.node_pairs[:, 0]).size + self.wing_nodes_without_rod.size
        return RodStatistics(
            n_rods=n,
            length_min_m=stat(self.length_m, np.min),
            length_mean_m=stat(self.length_m, np.mean),
            length_max_m=stat(self.length_m, np.max),
            inclination_min_deg=stat(incl, np.min),
            inclination_mean_deg=stat(incl, np.mean),
            inclination_max_deg=stat(incl, np.max),
            rods_per_wing_node_mean=n / n_wing if n_wing else float("nan"),
            n_wing_nodes_without_rod=int(self.wing_nodes_without_rod.size),
            n_middle_nodes_without_rod=int(self.middle_nodes_without_rod.size),
            n_wing_nodes_outside_overlap=int(self.wing_nodes_outside.size),
            n_middle_nodes_outside_overlap=int(self.middle_nodes_outside.size),
        )


def shift_directions(n_nodes: int, interfaces: Sequence[RodInterface]) -> np.ndarray:
    """Per-node translation per unit h: the sum of the normals of the interfaces moving it.

    Returns
    -------
    ndarray, shape (n_nodes, 3) [m/m]
    """
    s = np.zeros((n_nodes, 3))
    for itf in interfaces:
        s[itf.moved_nodes] += itf.normal
    return s


def shifted_nodes(nodes_m: np.ndarray, interfaces: Sequence[RodInterface],
                  gap_m: float) -> np.ndarray:
    """Node coordinates with every interface's moved nodes translated by ``h`` (a new array).

    Parameters
    ----------
    nodes_m : ndarray, shape (n_nodes, 3) [m]
    interfaces : sequence of RodInterface
    gap_m : float
        h [m].

    Returns
    -------
    ndarray, shape (n_nodes, 3) [m]
    """
    nodes_m = np.asarray(nodes_m, dtype=float)
    return nodes_m + gap_m * shift_directions(nodes_m.shape[0], interfaces)


def generate_rods(shifted_nodes_m: np.ndarray, interface: RodInterface, gap_m: float,
                  length_coefficient: float) -> RodSet:
    """All rods ``l <= alpha h`` of one interface, on the shifted geometry.

    Parameters
    ----------
    shifted_nodes_m : ndarray, shape (n_nodes, 3)
        Node coordinates after the move (:func:`shifted_nodes`) [m].
    interface : RodInterface
    gap_m : float
        h [m], > 0.
    length_coefficient : float
        alpha [-], >= 1.

    Returns
    -------
    RodSet
        Rods sorted by (middle node, wing node).
    """
    RodParameters(1.0, gap_m, length_coefficient)  # validates h and alpha
    xw = shifted_nodes_m[interface.wing_nodes]
    xm = shifted_nodes_m[interface.middle_nodes]
    r = length_coefficient * gap_m * (1.0 + LENGTH_TOLERANCE)
    if xw.shape[0] and xm.shape[0]:
        sdm = cKDTree(xw).sparse_distance_matrix(cKDTree(xm), r, output_type="ndarray")
        i, j = sdm["i"].astype(np.int64), sdm["j"].astype(np.int64)
    else:
        i = j = np.zeros(0, dtype=np.int64)
    d = xw[i] - xm[j]
    length = np.linalg.norm(d, axis=1)
    keep = (length <= r) & (length > 0.0)
    i, j, d, length = i[keep], j[keep], d[keep], length[keep]
    order = np.lexsort((i, j))
    i, j, d, length = i[order], j[order], d[order], length[order]
    pairs = np.stack([interface.wing_nodes[i], interface.middle_nodes[j]], axis=1)
    return RodSet(
        node_pairs=pairs.reshape(-1, 2),
        length_m=length,
        direction=d / length[:, None] if length.size else np.zeros((0, 3)),
        normal=interface.normal,
        gap_m=float(gap_m),
        length_coefficient=float(length_coefficient),
        wing_nodes_without_rod=np.setdiff1d(interface.wing_nodes, pairs[:, 0]),
        middle_nodes_without_rod=np.setdiff1d(interface.middle_nodes, pairs[:, 1]),
        wing_nodes_outside=interface.wing_nodes_outside,
        middle_nodes_outside=interface.middle_nodes_outside,
    )


def rod_block(rods: RodSet, youngs_modulus_pa: float, *, area_m2: float = DEFAULT_AREA_M2,
              density_kgm3: float = 0.0, name: str = "rods") -> ElementBlock:
    """The ``rod2`` element block of a rod set.

    Parameters
    ----------
    rods : RodSet
    youngs_modulus_pa : float
        E [Pa].
    area_m2 : float
        Cross-section area A [m^2] (default 1 mm^2).
    density_kgm3 : float
        Rod density [kg/m^3]. Default 0: the contact that the rods replace carries no mass of its
        own (the kernel's mass ``rho A l`` is along the axis only and ~1e-5 kg per steel rod).
    name : str
    """
    material = IsotropicMaterial(youngs_modulus_pa, 0.0, density_kgm3, name)
    return ElementBlock("rod2", rods.node_pairs, material, area_m2=area_m2, name=name)


@dataclass(frozen=True)
class RodModel:
    """The rod-equivalent model of one parameter set.

    Attributes
    ----------
    mesh : Mesh
        The contact model's mesh with the moved nodes shifted and one ``rod2`` block per
        interface that has rods (named ``"rods_<interface name or index>"``); node numbering and
        node sets unchanged, so the DOF map equals the contact model's.
    rod_sets : tuple of RodSet, one per interface
    parameters : RodParameters
    """

    mesh: Mesh
    rod_sets: tuple[RodSet, ...]
    parameters: RodParameters


def equivalent_model(
    mesh: Mesh,
    interfaces: Sequence[RodInterface],
    parameters: RodParameters,
    *,
    area_m2: float = DEFAULT_AREA_M2,
    density_kgm3: float = 0.0,
) -> RodModel:
    """Build the rod-equivalent model of a contact model (docs/method.md §4).

    Parameters
    ----------
    mesh : Mesh
        The contact model's mesh (unshifted, interfaces closed) [m].
    interfaces : sequence of RodInterface
    parameters : RodParameters
        E [Pa], h [m], alpha [-].
    area_m2 : float
        Rod area A [m^2].
    density_kgm3 : float
        Rod density [kg/m^3] (see :func:`rod_block`).

    Returns
    -------
    RodModel
    """
    h, alpha = parameters.gap_m, parameters.length_coefficient
    nodes = shifted_nodes(mesh.nodes_m, interfaces, h)
    rod_sets = tuple(generate_rods(nodes, itf, h, alpha) for itf in interfaces)
    blocks = list(mesh.blocks)
    for k, (itf, rs) in enumerate(zip(interfaces, rod_sets, strict=True)):
        if rs.n_rods:
            blocks.append(rod_block(rs, parameters.youngs_modulus_pa, area_m2=area_m2,
                                    density_kgm3=density_kgm3,
                                    name=f"rods_{itf.name or k}"))
    return RodModel(Mesh(nodes, tuple(blocks), dict(mesh.node_sets)), rod_sets, parameters)


def rod_stiffness(nodes_m: np.ndarray, rod_sets: Sequence[RodSet], dofmap: DofMap,
                  youngs_modulus_pa: float, area_m2: float = DEFAULT_AREA_M2) -> sp.csr_matrix:
    """Global stiffness of the rods of ``rod_sets`` on the coordinates ``nodes_m``
    (docs/method.md §4 kernel), shape (n_dofs, n_dofs) [N/m].

    Parameters
    ----------
    nodes_m : ndarray, shape (n_nodes, 3)
        Coordinates the rods are built on (the moved nodes shifted by h) [m].
    rod_sets : sequence of RodSet
    dofmap : DofMap
        The contact model's DOF map (the rods connect its nodes).
    youngs_modulus_pa : float
        E [Pa].
    area_m2 : float
        Rod area A [m^2].
    """
    material = IsotropicMaterial(youngs_modulus_pa, 0.0, 0.0, "rods")
    edofs, mats = [], []
    for rs in rod_sets:
        if rs.n_rods:
            k, _ = rod_stiffness_mass(nodes_m[rs.node_pairs], np.full(rs.n_rods, area_m2),
                                      material)
            edofs.append(dofmap.element_dofs(rs.node_pairs, 3))
            mats.append(k)
    return scatter(dofmap.n_dofs, edofs, mats)
