"""Named node sets and face sets of a telewing model as SET1, BSURF and BSURFS cards, so that a
deck of the built-in wing carries its contact surfaces and can be read back with
:func:`~telewing.io.nastran.bulk.read_bulk_data` (docs/bulk_data.md, "Writing sets").

The cards use :func:`~telewing.io.nastran.structure_cards.add_structure`'s numbering: GRID ids
:attr:`StructuralModel.node_grid_ids <telewing.io.nastran.model.StructuralModel.node_grid_ids>`,
element ``e`` of the mesh's blocks in block order is element id ``e + 1``. The set's name is
the card's comment. The writer's default output does not change: these cards are written only
when this function is called.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ...fem.kinds import element_kind
from ...geometry.sets import FaceSet
from .bulk_faces import SOLID_FACES, start_at
from .model import StructuralModel


def _element_faces(model: StructuralModel):
    """Every face of every element: nodes (n, 4) in outward order (-1 padded), element ids
    (n,), and whether it is a shell's own face (n,)."""
    nodes, eids, shell = [], [], []
    first = 1
    for block in model.mesh.blocks:
        kind = element_kind(block.kind)
        conn = block.connectivity
        ids = first + np.arange(block.n_elements)
        first += block.n_elements
        if kind.is_shell:
            faces = np.full((block.n_elements, 4), -1, np.int64)
            faces[:, :conn.shape[1]] = conn
            nodes.append(faces)
            eids.append(ids)
            shell.append(np.ones(block.n_elements, bool))
        elif kind.family == "solid":
            table = SOLID_FACES[block.kind]
            faces = np.where(table[None] >= 0, conn[:, np.maximum(table, 0)], -1)
            nodes.append(faces.reshape(-1, 4))
            eids.append(np.repeat(ids, table.shape[0]))
            shell.append(np.zeros(faces.shape[0] * table.shape[0], bool))
    if not nodes:
        return np.zeros((0, 4), np.int64), np.zeros(0, np.int64), np.zeros(0, bool)
    return np.concatenate(nodes), np.concatenate(eids), np.concatenate(shell)


def _rows_key(a: np.ndarray) -> np.ndarray:
    """One sortable key per row of an int array (n, 4): its sorted entries as a void view."""
    s = np.ascontiguousarray(np.sort(a, axis=1))
    return s.view(np.dtype((np.void, s.dtype.itemsize * s.shape[1]))).ravel()


def _same_cycle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Whether faces ``b`` (n, 4, -1 padded) run through the nodes of ``a`` in the same
    cyclic order (the same normal), shape (n,)."""
    return np.all(start_at(b, a[:, 0]) == a, axis=1)


def match_faces(model: StructuralModel, faces: FaceSet,
                solid: bool) -> tuple[np.ndarray, np.ndarray] | None:
    """The element face of each face of a set, or None when one has none.

    Parameters
    ----------
    model : StructuralModel
    faces : FaceSet
    solid : bool
        Look among the faces of solids (True) or shells' own faces (False).

    Returns
    -------
    (int ndarray, int ndarray) or None
        Element id (n,) and the face's nodes (n, 4, -1 padded) in the set's order (quads, then
        triangles), matched with the same normal.
    """
    nodes, eids, shell = _element_faces(model)
    keep = shell != solid
    nodes, eids = nodes[keep], eids[keep]
    wanted = np.full((faces.n_faces, 4), -1, np.int64)
    wanted[:len(faces.quads)] = faces.quads
    wanted[len(faces.quads):, :3] = faces.triangles
    key_e, key_w = _rows_key(nodes), _rows_key(wanted)
    order = np.argsort(key_e, kind="stable")
    lo = np.searchsorted(key_e[order], key_w, side="left")
    hi = np.searchsorted(key_e[order], key_w, side="right")
    if np.any(hi == lo):
        return None
    face = np.repeat(np.arange(wanted.shape[0]), hi - lo)
    cand = order[np.concatenate([np.arange(a, b) for a, b in zip(lo, hi, strict=True)])]
    ok = _same_cycle(wanted[face], nodes[cand])
    chosen = np.full(wanted.shape[0], -1, np.int64)
    chosen[face[ok][::-1]] = cand[ok][::-1]  # the first matching candidate of each face
    if np.any(chosen < 0):
        return None
    return eids[chosen], wanted


@dataclass(frozen=True)
class WrittenSets:
    """Where each named set went: its key in :attr:`BulkModel.mesh.node_sets
    <telewing.io.nastran.bulk.BulkModel>` / :attr:`BulkModel.face_sets
    <telewing.io.nastran.bulk.BulkModel.face_sets>` when the deck is read back.

    Attributes
    ----------
    node_sets : dict of str to str
        Node set name -> ``"SET1 <id>"``.
    face_sets : dict of str to str
        Face set name -> ``"BSURFS <id>"`` or ``"BSURF <id>"``.
    """

    node_sets: dict
    face_sets: dict


def add_set_cards(bdf, model: StructuralModel, node_sets: Mapping[str, np.ndarray] | None = None,
                  face_sets: Mapping[str, FaceSet] | None = None,
                  first_id: int = 1001) -> WrittenSets:
    """Add a SET1 per node set and a BSURFS (faces of solids) or BSURF (shells) per face set.

    Parameters
    ----------
    bdf : pyNastran.bdf.bdf.BDF
        The deck, with the structure of ``model`` (:func:`add_structure`, or
        :func:`~telewing.io.nastran.deck.build_bdf`).
    model : StructuralModel
    node_sets : mapping of str to int ndarray
        Named node index sets, shape (n,) each.
    face_sets : mapping of str to FaceSet
        Named face sets with outward normals. A set must be made of solid faces (written as
        BSURFS: element id and the face's first three GRIDs, so the reader gets the same nodes
        in the same order) or of shells with their own normal (BSURF: element ids).
    first_id : int
        Id of the first card; the others follow, node sets first, then face sets (one running
        number for SET1, BSURF and BSURFS).

    Returns
    -------
    WrittenSets

    Raises
    ------
    ValueError
        An id already used by a SET1, BSURF or BSURFS of ``bdf``, or a face set that is neither
        all solid faces nor all shells with their own normal.
    """
    node_sets, face_sets = dict(node_sets or {}), dict(face_sets or {})
    n_sets = len(node_sets) + len(face_sets)
    used = set(bdf.sets) | set(bdf.bsurf) | set(bdf.bsurfs)
    clash = sorted(used & set(range(first_id, first_id + n_sets)))
    if clash:
        raise ValueError(f"set ids {clash} are already used in the deck; pass another first_id")
    grid = model.node_grid_ids
    written = WrittenSets({}, {})
    sid = first_id
    for name, nodes in node_sets.items():
        bdf.add_set1(sid, [int(g) for g in grid[np.asarray(nodes, np.int64)]],
                     comment=f"node set {name!r}")
        written.node_sets[name] = f"SET1 {sid}"
        sid += 1
    for name, faces in face_sets.items():
        solid = match_faces(model, faces, solid=True)
        if solid is not None:
            eids, nodes = solid
            g = grid[nodes[:, :3]]
            bdf.add_bsurfs(sid, [int(e) for e in eids], [int(v) for v in g[:, 0]],
                           [int(v) for v in g[:, 1]], [int(v) for v in g[:, 2]],
                           comment=f"face set {name!r} (faces of solids, outward)")
            written.face_sets[name] = f"BSURFS {sid}"
        else:
            shell = match_faces(model, faces, solid=False)
            if shell is None:
                raise ValueError(f"face set {name!r}: its faces are neither all faces of solids "
                                 f"nor all shell elements with their own normal (BSURFS / "
                                 f"BSURF)")
            bdf.add_bsurf(sid, [int(e) for e in shell[0]],
                          comment=f"face set {name!r} (shell elements, their normal)")
            written.face_sets[name] = f"BSURF {sid}"
        sid += 1
    return written
