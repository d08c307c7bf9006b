"""A user's structure from its bulk data and settings, at any morph position (docs/structure.md).

:class:`UserStructure` holds what does not change with the morph: the deck (SI), the DOF map,
K and M (a translated part's elements translate rigidly, so neither changes; the CONM2 masses
are in M), the moving nodes and their direction of travel, the contact pairs' faces, the load's
faces and the focus nodes. :meth:`UserStructure.at_position` places the moving parts at a
position (like ``WingMesh.at_extension``) and builds what depends on it: the mortar couplings of
the contact pairs (only the overlap takes part), the supports from the deck's SPC / MPC / RBE2 /
RBE3 cards on the moved geometry plus the pairs' tangential ties, and the load vector.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp

from ..contact.mortar import MortarCoupling, mortar_coupling
from ..contact.rows import directional_constraints
from ..fem.assembly import assemble
from ..fem.constraints import LinearConstraints, Prescribed
from ..fem.dofs import DofMap
from ..fem.kinds import ELEMENT_KINDS
from ..fem.loads import pressure_load
from ..fem.mesh import Mesh
from ..geometry.sets import FaceSet
from ..io.nastran import BulkModel, element_face_set, read_bulk_data
from .settings import FaceSetRef, StructureSettings

_PID = re.compile(r"^\S+ PID (\d+)$")
#: A node on a guide's slab boundary is outside it (the built-in wing's guide: Y < 0) [m].
GUIDE_TOL_M = 1e-9


@dataclass(frozen=True, eq=False)
class StructureState:
    """The structure at one morph position: everything the contact reference, the rod model
    and the flutter of that position need.

    Attributes
    ----------
    position_m : float
        Translation of the moving parts along their directions [m].
    mesh : Mesh
        Nodes at the position [m]; the deck's blocks and node sets.
    dofmap : DofMap
    k, m : csr_matrix, shape (n_dofs, n_dofs)
        Stiffness [N/m] and mass [kg] without contact (CONM2 masses included).
    couplings : dict of str to MortarCoupling
        One per contact pair, by name, in the settings' order.
    prescribed : tuple of Prescribed
    constraints : tuple of LinearConstraints
        The deck's supports on the moved geometry (first: its MPC, RBE2, RBE3 rows) and the
        pairs' ties (one LinearConstraints per pair and direction).
    f : ndarray, shape (n_dofs,)
        The identification load [N, N m].
    focus_nodes : int ndarray, shape (n_focus,)
    structure : UserStructure
    """

    position_m: float
    mesh: Mesh
    dofmap: DofMap
    k: sp.csr_matrix
    m: sp.csr_matrix
    couplings: dict[str, MortarCoupling]
    prescribed: tuple[Prescribed, ...]
    constraints: tuple[LinearConstraints, ...]
    f: np.ndarray
    focus_nodes: np.ndarray
    structure: UserStructure


@dataclass(frozen=True, eq=False)
class UserStructure:
    """A user's structure, independent of the morph position.

    Attributes
    ----------
    bulk : BulkModel
        The deck in SI units, at its own geometry (position 0).
    settings : StructureSettings
    dofmap : DofMap
    k, m : csr_matrix, shape (n_dofs, n_dofs)
        Stiffness [N/m] and mass [kg] (CONM2 included), the same at every position.
    travel : ndarray, shape (n_nodes, 3)
        Unit direction of travel of each moving node, 0 on the fixed ones [-].
    pair_faces : dict of str to (ndarray, ndarray)
        Per contact pair the slave and master faces, shape (n_faces, 3 | 4) each.
    load_faces : tuple of ndarray
        Faces of a pressure load (empty for a deck load set).
    focus_nodes : int ndarray, shape (n_focus,)
    guide_nodes : tuple of int ndarray
        The candidate nodes of each ``[[model.guide]]`` (settings' order).
    """

    bulk: BulkModel
    settings: StructureSettings
    dofmap: DofMap
    k: sp.csr_matrix
    m: sp.csr_matrix
    travel: np.ndarray
    pair_faces: dict[str, tuple[np.ndarray, np.ndarray]]
    load_faces: tuple[np.ndarray, ...]
    focus_nodes: np.ndarray
    guide_nodes: tuple[np.ndarray, ...] = ()

    @property
    def moving_nodes(self) -> np.ndarray:
        """Nodes of the moving parts, ascending, shape (n_moving,)."""
        return np.flatnonzero(np.abs(self.travel).sum(axis=1) > 0.0)

    @property
    def fixed_nodes(self) -> np.ndarray:
        """Nodes that stay where the deck puts them, ascending."""
        return np.flatnonzero(np.abs(self.travel).sum(axis=1) == 0.0)

    def shell_nodes(self) -> np.ndarray:
        """Nodes of shell elements, ascending (empty without shells)."""
        conn = [b.connectivity.ravel() for b in self.bulk.mesh.blocks
                if ELEMENT_KINDS[b.kind].family == "shell"]
        return np.unique(np.concatenate(conn)) if conn else np.zeros(0, np.int64)

    def nodes_at(self, position_m: float) -> np.ndarray:
        """Node coordinates at a morph position [m], shape (n_nodes, 3)."""
        return self.bulk.mesh.nodes_m + float(position_m) * self.travel

    def at_position(self, position_m: float) -> StructureState:
        """The structure with its moving parts translated by ``position_m`` [m] along their
        directions (0: the deck's geometry).

        Returns
        -------
        StructureState
        """
        s = self.settings
        nodes = self.nodes_at(position_m)
        mesh = Mesh(nodes, self.bulk.mesh.blocks, self.bulk.mesh.node_sets)
        moved = replace(self.bulk, mesh=mesh)
        prescribed, rows = moved.supports(self.dofmap, s.spc_id, s.mpc_id)
        couplings = {name: mortar_coupling(nodes, slave, master)
                     for name, (slave, master) in self.pair_faces.items()}
        ties = [directional_constraints(couplings[p.name], self.dofmap,
                                        np.ones(couplings[p.name].slave_nodes.size, bool),
                                        np.asarray(d))
                for p in s.contact for d in p.tie_directions]
        if s.load.load_id is not None:
            f = moved.load_vector(self.dofmap, s.load.load_id)
        else:
            f = sum(pressure_load(nodes, self.dofmap, faces, s.load.pressure_pa)
                    for faces in self.load_faces)
        return StructureState(float(position_m), mesh, self.dofmap, self.k, self.m, couplings,
                              (prescribed, *self.guided(position_m)), (rows, *ties),
                              np.asarray(f, float), self.focus_nodes, self)

    def guided(self, position_m: float) -> tuple[Prescribed, ...]:
        """The ``[[model.guide]]`` supports at a position: per guide, u = 0 on its components
        of the candidate nodes strictly inside its slab (docs/structure.md, "Guides").

        Returns
        -------
        tuple of Prescribed
            One per guide (empty DOF arrays where no candidate is inside).
        """
        nodes = self.nodes_at(position_m)
        out = []
        for i, (guide, cand) in enumerate(zip(self.settings.guides, self.guide_nodes,
                                              strict=True)):
            x = nodes[cand, guide.axis]
            inside = cand[(x > guide.min_m + GUIDE_TOL_M) & (x < guide.max_m - GUIDE_TOL_M)]
            try:
                dofs = self.dofmap.dofs(inside, list(guide.components))
            except ValueError as exc:
                raise ValueError(f"[model] guide[{i}] ({guide.node_set}): {exc}") from None
            out.append(Prescribed(np.asarray(dofs, np.int64), np.zeros(dofs.size)))
        return tuple(out)


def face_set(bulk: BulkModel, ref: FaceSetRef, what: str) -> FaceSet:
    """The faces a settings reference names (a BSURF / BSURFS key or (element, face) pairs).

    Raises
    ------
    ValueError
        For a key the deck does not have (listing those it has).
    """
    if ref.key is None:
        return element_face_set(bulk, ref.faces)
    if ref.key not in bulk.face_sets:
        raise ValueError(f"{what}: the deck has no face set {ref.key!r}; it has "
                         f"{', '.join(sorted(bulk.face_sets)) or 'none'}")
    return bulk.face_sets[ref.key]


def _one_kind(faces: FaceSet, what: str) -> np.ndarray:
    arrays = faces.arrays()
    if len(arrays) != 1:
        raise ValueError(f"{what} must be of one face kind (quadrilaterals or triangles), "
                         f"got {len(arrays)}")
    return arrays[0]


def _node_set(bulk: BulkModel, name: str, what: str) -> np.ndarray:
    if name not in bulk.mesh.node_sets:
        raise ValueError(f"{what}: the deck has no node set {name!r}; it has "
                         f"{', '.join(sorted(bulk.mesh.node_sets)) or 'none'}")
    return np.asarray(bulk.mesh.node_sets[name], np.int64)


def _travel(bulk: BulkModel, settings: StructureSettings) -> np.ndarray:
    """Direction of travel per node (n_nodes, 3); checks that no element joins a moving and a
    fixed node and that no node belongs to two parts."""
    travel = np.zeros_like(bulk.mesh.nodes_m)
    owner = np.full(bulk.mesh.n_nodes, -1)
    pids: dict[int, list] = {}
    for b in bulk.mesh.blocks:
        if (match := _PID.match(b.name)) is not None:
            pids.setdefault(int(match.group(1)), []).append(b.connectivity.ravel())
    for i, part in enumerate(settings.moving):
        what = f"[model] moving[{i}]"
        if part.node_set is not None:
            nodes = _node_set(bulk, part.node_set, what)
        else:
            missing = sorted(set(part.pids) - set(pids))
            if missing:
                raise ValueError(f"{what}: no elements with PID {missing}; the deck has PIDs "
                                 f"{sorted(pids)}")
            nodes = np.unique(np.concatenate([c for p in part.pids for c in pids[p]]))
        if np.any(owner[nodes] >= 0):
            raise ValueError(f"{what}: nodes also in moving[{int(owner[nodes].max())}]")
        owner[nodes] = i
        travel[nodes] = part.direction
    moving = owner >= 0
    for b in bulk.mesh.blocks:
        part = moving[b.connectivity]
        mixed = np.flatnonzero(part.any(axis=1) != part.all(axis=1))
        if mixed.size:
            raise ValueError(f"[model] moving: {mixed.size} element(s) of {b.name!r} join moving "
                             f"and fixed nodes; a moving part must be a body of its own, in "
                             f"contact with the rest")
    return travel


def build_structure(bulk: BulkModel, settings: StructureSettings) -> UserStructure:
    """Assemble a user's structure and resolve its sets (docs/structure.md).

    Parameters
    ----------
    bulk : BulkModel
        The deck (:func:`telewing.io.nastran.read_bulk_data`), SI units.
    settings : StructureSettings

    Returns
    -------
    UserStructure

    Raises
    ------
    ValueError
        For a set the deck does not have, a moving part joined to the fixed part by an
        element, a contact side of mixed face kinds or a moving side that does not move.
    """
    travel = _travel(bulk, settings)
    moving = np.abs(travel).sum(axis=1) > 0.0
    pair_faces = {}
    for p in settings.contact:
        what = f"[model] contact {p.name!r}"
        slave = _one_kind(face_set(bulk, p.slave, what), f"{what} slave")
        master = _one_kind(face_set(bulk, p.master, what), f"{what} master")
        side = slave if p.moving_side == "slave" else master
        other = master if p.moving_side == "slave" else slave
        if not moving[side].all() or moving[other].any():
            raise ValueError(f"{what}: the {p.moving_side} side must belong to the moving part "
                             f"and the other side to the fixed part")
        pair_faces[p.name] = (slave, master)
    load_faces: tuple[np.ndarray, ...] = ()
    if settings.load.surface is not None:
        load_faces = tuple(face_set(bulk, settings.load.surface, "[model] load").arrays())
    focus = (np.arange(bulk.mesh.n_nodes) if settings.focus is None
             else _node_set(bulk, settings.focus, "[model] focus"))
    dofmap = bulk.dof_map()
    k, m = assemble(bulk.mesh, dofmap)
    m = (m + bulk.point_mass_matrix(dofmap)).tocsr()
    guides = tuple(_node_set(bulk, g.node_set, f"[model] guide[{i}]")
                   for i, g in enumerate(settings.guides))
    return UserStructure(bulk, settings, dofmap, k.tocsr(), m, travel, pair_faces, load_faces,
                         focus, guides)


def read_structure(settings: StructureSettings) -> UserStructure:
    """Read the settings' deck (:func:`telewing.io.nastran.read_bulk_data`) and build the
    structure (:func:`build_structure`)."""
    bulk = read_bulk_data(settings.bdf_path, settings.units, ignore=settings.ignore)
    return build_structure(bulk, settings)
