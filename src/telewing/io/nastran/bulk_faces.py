"""Element faces of a bulk data deck: face numbers, faces named by corner GRIDs (BSURFS, PLOAD4)
and by shell elements (BSURF), as telewing face arrays with outward right-hand normals
(docs/bulk_data.md, "Face numbering").

Face numbers follow CalculiX / Abaqus (S1..S6 of a hexahedron, S1..S5 of a wedge) on the deck's
node order G1, G2, ...; shells have face 1 (the element's own normal, G1 -> G2 -> G3 by the
right-hand rule) and face 2 (reversed). The node order of every solid face below makes its
right-hand normal point out of an element with a positive Jacobian (the reader swaps the two ends
of a solid whose Jacobian is negative, and maps the face numbers with it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...fem.kinds import element_kind
from ...fem.mesh import Mesh
from ...geometry.sets import FaceSet
from ..calculix import HEX_FACES
from .bulk_grids import node_indices, sorted_positions

#: Local corners (0-based, outward order) of the faces of each solid kind, face 1 first; a
#: triangle is padded with -1. Hexahedron: CalculiX's C3D8 faces (io.calculix.HEX_FACES, listed
#: there inward) reversed. Wedge (C3D6): S1 = G1 G2 G3, S2 = G4 G5 G6, S3 = G1 G2 G5 G4,
#: S4 = G2 G3 G6 G5, S5 = G3 G1 G4 G6.
SOLID_FACES = {
    "hex8": np.array([f[::-1] for f in HEX_FACES]),
    "wedge6": np.array([[0, 2, 1, -1], [3, 4, 5, -1], [0, 1, 4, 3], [1, 2, 5, 4],
                        [2, 0, 3, 5]]),
}
#: Face numbers that the swap of a solid's two ends exchanges (its two end faces).
_END_FACES = (1, 2)


@dataclass(frozen=True)
class ElementIndex:
    """Element id -> (block, row) of a mesh whose blocks carry element ids.

    Attributes
    ----------
    eids : int ndarray, shape (n,)
        Element ids, increasing.
    block, row : int ndarray, shape (n,)
        Block index and row in the block of each id.
    """

    eids: np.ndarray
    block: np.ndarray
    row: np.ndarray

    @classmethod
    def of(cls, element_ids) -> ElementIndex:
        """From the element ids of each block (a sequence of int arrays)."""
        ids = [np.asarray(e, np.int64) for e in element_ids]
        eids = np.concatenate(ids) if ids else np.zeros(0, np.int64)
        block = np.concatenate([np.full(e.size, b) for b, e in enumerate(ids)]) if ids \
            else np.zeros(0, np.int64)
        row = np.concatenate([np.arange(e.size) for e in ids]) if ids else np.zeros(0, np.int64)
        order = np.argsort(eids, kind="stable")
        return cls(eids[order], block[order], row[order])

    def locate(self, eids, where: str) -> tuple[np.ndarray, np.ndarray]:
        """(block, row) of each id, shape (n,) each.

        Raises
        ------
        ValueError
            If an id is not an element of the mesh; the message names ``where``.
        """
        eids = np.asarray(eids, np.int64).reshape(-1)
        pos, bad = sorted_positions(self.eids, eids)
        if np.any(bad):
            raise ValueError(f"{where}: element {int(eids[bad][0])} is not a CQUAD4, CTRIA3, "
                             f"CHEXA, CPENTA, CROD or CONROD of the deck")
        return self.block[pos], self.row[pos]


def face_nodes(mesh: Mesh, flipped, block: int, rows: np.ndarray,
               faces: np.ndarray, where: str) -> np.ndarray:
    """Node indices of faces ``faces`` (deck numbers, 1-based) of elements ``rows`` of a block.

    Returns
    -------
    int ndarray, shape (n, 4) or (n, 3)
        Outward order (shells: the element's normal for face 1, reversed for face 2).
    """
    b = mesh.blocks[block]
    kind = element_kind(b.kind)
    conn = b.connectivity[rows]
    faces = np.asarray(faces, np.int64)
    if kind.is_shell:
        if np.any((faces < 1) | (faces > 2)):
            raise ValueError(f"{where}: face numbers of a shell are 1 (its normal) and 2 "
                             f"(reversed), got {int(faces[(faces < 1) | (faces > 2)][0])}")
        reverse = np.r_[0, np.arange(conn.shape[1] - 1, 0, -1)]
        return np.where(faces[:, None] == 1, conn, conn[:, reverse])
    if kind.family != "solid":
        raise ValueError(f"{where}: {b.kind} elements ({b.name}) have no faces")
    table = SOLID_FACES[b.kind]
    n_faces = table.shape[0]
    if np.any((faces < 1) | (faces > n_faces)):
        raise ValueError(f"{where}: face numbers of a {b.kind} are 1..{n_faces}, got "
                         f"{int(faces[(faces < 1) | (faces > n_faces)][0])}")
    swap = np.asarray(flipped[block])[rows] & np.isin(faces, _END_FACES)
    faces = np.where(swap, sum(_END_FACES) - faces, faces)
    local = table[faces - 1]  # (n, 4), -1 padded
    out = np.take_along_axis(conn, np.maximum(local, 0), axis=1)
    return np.where(local >= 0, out, -1)


def split_faces(nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(quads (n_q, 4), triangles (n_t, 3)) of face rows padded with -1, order kept."""
    nodes = np.asarray(nodes, np.int64)
    if nodes.shape[1] == 3:
        return np.zeros((0, 4), np.int64), nodes
    tri = nodes[:, 3] < 0
    return nodes[~tri], nodes[tri, :3]


def faces_by_corners(mesh: Mesh, flipped, block: int, rows: np.ndarray,
                     corners: np.ndarray, grid_ids: np.ndarray, where: str,
                     candidates=None) -> np.ndarray:
    """The solid faces that contain given corner nodes, in outward order starting at the first
    corner.

    Parameters
    ----------
    corners : int ndarray, shape (n, k)
        Node indices of k >= 1 corners of each face (BSURFS: three; PLOAD4: two diagonal
        corners of a quadrilateral face, or one corner of a wedge's triangle).
    grid_ids : int ndarray, shape (n_nodes,)
        GRID id of each node (for the message).
    candidates : sequence of int, optional
        Face numbers to search (default all; PLOAD4 on a wedge's triangle: 1 and 2).

    Returns
    -------
    int ndarray, shape (n, 4)
        Face nodes, -1 padded for triangles.

    Raises
    ------
    ValueError
        If the corners are not on exactly one face of their element.
    """
    b = mesh.blocks[block]
    if element_kind(b.kind).family != "solid":
        raise ValueError(f"{where}: element of {b.name} ({b.kind}) is not a solid")
    numbers = range(1, SOLID_FACES[b.kind].shape[0] + 1) if candidates is None else candidates
    all_faces = np.stack([face_nodes(mesh, flipped, block, rows, np.full(rows.size, f), where)
                          for f in numbers], axis=1)  # (n, n_candidates, 4)
    hit = np.ones(all_faces.shape[:2], bool)
    for k in range(corners.shape[1]):
        hit &= (all_faces == corners[:, k, None, None]).any(axis=2)
    count = hit.sum(axis=1)
    if np.any(count != 1):
        bad = int(np.nonzero(count != 1)[0][0])
        raise ValueError(f"{where}: GRIDs {grid_ids[corners[bad]].tolist()} are corners of "
                         f"{count[bad]} faces of their element ({b.kind}), not of exactly one")
    return start_at(all_faces[np.arange(rows.size), np.argmax(hit, axis=1)], corners[:, 0])


def start_at(faces: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """Faces (n, 4, -1 padded for triangles) turned cyclically to start at a node of each
    (``nodes`` (n,); a face without its node starts where it did), the normal unchanged."""
    size = np.where(faces[:, 3] < 0, 3, 4)
    start = np.argmax(faces == nodes[:, None], axis=1)
    idx = (start[:, None] + np.arange(4)[None, :]) % size[:, None]
    rolled = np.take_along_axis(faces, idx, axis=1)
    return np.where(np.arange(4)[None, :] < size[:, None], rolled, -1)


def build_face_sets(sets, mesh: Mesh, index: ElementIndex, flipped,
                    grid_ids: np.ndarray) -> dict:
    """Face sets ``"BSURF <id>"`` (shells, their own normal) and ``"BSURFS <id>"`` (solid faces
    named by three corners, outward, starting at G1), faces in the order of the card.

    Parameters
    ----------
    sets : mapping
        ``"BSURF"``: [(id, [EID])], ``"BSURFS"``: [(id, int array (n, 4) of EID, G1, G2, G3)].
    mesh : Mesh
    index : ElementIndex
    flipped : sequence of bool ndarray
        Per block, solids with swapped ends.
    grid_ids : int ndarray, shape (n_nodes,)

    Returns
    -------
    dict of str to FaceSet
    """
    out = {}
    for sid, eids in sets["BSURF"]:
        where = f"BSURF {sid}"
        blocks, rows = index.locate(eids, where)
        nodes = np.full((len(eids), 4), -1, np.int64)
        for b in np.unique(blocks):
            sel = np.nonzero(blocks == b)[0]
            if not element_kind(mesh.blocks[b].kind).is_shell:
                raise ValueError(f"{where}: element {eids[sel[0]]} is not a shell (BSURF "
                                 f"takes CQUAD4 / CTRIA3; solid faces: BSURFS)")
            f = face_nodes(mesh, flipped, b, rows[sel], np.ones(sel.size, np.int64), where)
            nodes[sel, :f.shape[1]] = f
        out[where] = FaceSet.from_faces(mesh.nodes_m, *split_faces(nodes))
    for sid, entries in sets["BSURFS"]:
        where = f"BSURFS {sid}"
        blocks, rows = index.locate(entries[:, 0], where)
        corners = node_indices(grid_ids, entries[:, 1:], where)
        nodes = np.full((entries.shape[0], 4), -1, np.int64)
        for b in np.unique(blocks):
            sel = np.nonzero(blocks == b)[0]
            nodes[sel] = faces_by_corners(mesh, flipped, b, rows[sel], corners[sel], grid_ids,
                                          where)
        out[where] = FaceSet.from_faces(mesh.nodes_m, *split_faces(nodes))
    return out
