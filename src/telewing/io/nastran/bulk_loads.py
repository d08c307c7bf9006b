"""Static loads of a bulk data deck — FORCE, MOMENT, PLOAD4 and their LOAD combinations — as a
global force vector on a DOF map (docs/bulk_data.md, "Loads").

Pressure (PLOAD4) follows Nastran's signs: on a shell a positive pressure acts along the
element's normal (G1 -> G2 -> G3, right-hand rule), on a solid face it acts into the element.
telewing's :func:`~telewing.fem.loads.pressure_load` takes the traction ``-p n`` of a face's
right-hand normal ``n``, so a shell face gets ``-p`` and an outward solid face ``+p``.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ...fem.dofs import COMPONENTS, DofMap
from ...fem.kinds import element_kind
from ...fem.loads import nodal_loads, pressure_load
from ...fem.mesh import Mesh
from .bulk_faces import ElementIndex, face_nodes, faces_by_corners, split_faces
from .bulk_fields import Card, Issues, UnitSystem
from .bulk_grids import Frames, node_indices


@dataclass(frozen=True)
class Pload4:
    """One PLOAD4 (or a THRU range of shells), SI.

    Attributes
    ----------
    eids : int ndarray, shape (n,)
        Loaded elements (a THRU range: the shells with ids in the range).
    pressure_pa : float
    g1, g34 : int or None
        Solid face: corner G1 and the diagonally opposite corner G34 (node indices; G34 None for
        the triangle of a wedge); None for shells.
    """

    eids: np.ndarray
    pressure_pa: float
    g1: int | None
    g34: int | None


@dataclass(frozen=True)
class BulkLoads:
    """The load cards of a deck by set id (node indices, SI, basic axes).

    Attributes
    ----------
    forces, moments : mapping of int to (int ndarray, ndarray)
        FORCE / MOMENT set id -> (nodes (n,), vectors (n, 3) [N] or [N m]).
    pressures : mapping of int to list of Pload4
    combinations : mapping of int to (float, tuple of (float, int))
        LOAD set id -> (overall scale S, ((S_i, L_i), ...)).
    """

    forces: Mapping[int, tuple] = field(default_factory=dict)
    moments: Mapping[int, tuple] = field(default_factory=dict)
    pressures: Mapping[int, list] = field(default_factory=dict)
    combinations: Mapping[int, tuple] = field(default_factory=dict)

    @property
    def set_ids(self) -> list[int]:
        """Every load set id of the deck (FORCE, MOMENT, PLOAD4 and LOAD)."""
        return sorted({*self.forces, *self.moments, *self.pressures, *self.combinations})


def parse_force(card: Card) -> tuple[int, int, int, np.ndarray]:
    """(SID, GRID, CID, F N (3,)) of a FORCE or MOMENT, deck units (N is not normalised)."""
    sid = card.int(1, "SID", minimum=1)
    f = card.real(4, "F", 0.0)
    n = np.array([card.real(5 + k, f"N{k + 1}", 0.0) for k in range(3)])
    return sid, card.int(2, "G", minimum=1), card.int(3, "CID", 0, minimum=0), f * n


def parse_pload4(card: Card, issues: Issues) -> tuple[int, list[int] | tuple, float, int, int]:
    """(SID, (EID,) or (EID1, EID2) of a THRU range, P1, G1, G34) of a PLOAD4, deck units.

    Corner pressures P2-P4 that differ from P1, a direction (CID, N1-N3) and SORL / LDIR other
    than SURF / NORM go to ``issues``.
    """
    sid = card.int(1, "SID", minimum=1)
    eid = card.int(2, "EID", minimum=1)
    p1 = card.real(3, "P1")
    if any(card.real(i, f"P{i - 2}", p1) != p1 for i in (4, 5, 6)):
        issues.add("PLOAD4", "corner pressures P2-P4 differ from P1: uniform pressure only",
                   sid)
    if card.int(9, "CID", 0) != 0 or any(card.real(i, "N", 0.0) != 0.0 for i in (10, 11, 12)):
        issues.add("PLOAD4", "CID / N1-N3 given: pressure normal to the face only", sid)
    if card.raw(13) not in (None, "SURF") or card.raw(14) not in (None, "NORM"):
        issues.add("PLOAD4", "SORL / LDIR other than SURF / NORM: pressure normal to the face "
                   "only", sid)
    if card.raw(7) == "THRU":
        return sid, (eid, card.int(8, "EID2", minimum=eid)), p1, 0, 0
    return sid, (eid,), p1, card.int(7, "G1", 0, minimum=0), card.int(8, "G34", 0, minimum=0)


def parse_load(card: Card) -> tuple[int, float, tuple]:
    """(SID, S, ((S_i, L_i), ...)) of a LOAD combination."""
    sid = card.int(1, "SID", minimum=1)
    scale = card.real(2, "S")
    items = card.tail(3)
    if not items or len(items) % 2:
        raise ValueError(f"LOAD {sid}: needs pairs (S_i, L_i), got {len(items)} fields")
    pairs = tuple((card.real(3 + 2 * k, f"S{k + 1}"), card.int(4 + 2 * k, f"L{k + 1}",
                                                             minimum=1))
                  for k in range(len(items) // 2))
    return sid, scale, pairs


def pload4_eids(index: ElementIndex, mesh: Mesh, first: int, last: int, where: str):
    """Element ids of a THRU range: every element with an id in [first, last], all shells."""
    sel = index.eids[(index.eids >= first) & (index.eids <= last)]
    if sel.size == 0:
        raise ValueError(f"{where}: no element with an id in {first} THRU {last}")
    blocks, _ = index.locate(sel, where)
    kinds = {mesh.blocks[b].kind for b in np.unique(blocks)}
    if not all(element_kind(k).is_shell for k in kinds):
        raise ValueError(f"{where}: THRU ranges load shells only; the range has "
                         f"{', '.join(sorted(kinds))}")
    return sel


def _set_force(mesh: Mesh, dofmap: DofMap, index: ElementIndex, flipped, grid_ids,
               loads: BulkLoads, sid: int) -> np.ndarray:
    """Force vector [N] of one FORCE / MOMENT / PLOAD4 set id (zero if the set is empty)."""
    f = np.zeros(dofmap.n_dofs)
    for table, comps, card in ((loads.forces, (0, 1, 2), "FORCE"),
                               (loads.moments, (3, 4, 5), "MOMENT")):
        if sid in table:
            nodes, vectors = table[sid]
            missing = np.any(dofmap.index[nodes][:, comps] < 0, axis=1)
            if np.any(missing):
                g = int(grid_ids[nodes[missing][0]])
                raise ValueError(f"{card} {sid}: GRID {g} has no DOFs "
                                 f"{'/'.join(COMPONENTS[c] for c in comps)} in telewing's model "
                                 f"(docs/bulk_data.md, 'Loads')")
            f += nodal_loads(dofmap, nodes, vectors, comps)
    for item in loads.pressures.get(sid, []):
        where = f"PLOAD4 {sid} (element {int(item.eids[0])})"
        blocks, rows = index.locate(item.eids, where)
        for b in np.unique(blocks):
            sel = rows[blocks == b]
            if element_kind(mesh.blocks[b].kind).is_shell:
                faces, p = face_nodes(mesh, flipped, b, sel, np.ones(sel.size, np.int64),
                                      where), -item.pressure_pa
            else:
                if item.g1 is None:
                    raise ValueError(f"{where}: a solid face needs G1 (and G34)")
                corners = [item.g1] if item.g34 is None else [item.g1, item.g34]
                candidates = (1, 2) if item.g34 is None else None
                faces = faces_by_corners(mesh, flipped, b, sel,
                                         np.array([corners] * sel.size), grid_ids, where,
                                         candidates)
                p = item.pressure_pa
            for arr in split_faces(faces):
                if arr.size:
                    f += pressure_load(mesh.nodes_m, dofmap, arr, p)
    return f


def load_vector(mesh: Mesh, dofmap: DofMap, index: ElementIndex, flipped, grid_ids,
                loads: BulkLoads, load_id: int) -> np.ndarray:
    """The global force vector [N, N m] of a load set id (a LOAD combination or a set itself).

    Raises
    ------
    ValueError
        The id is not a load set of the deck (the message lists them), a LOAD refers to a
        LOAD or to a missing set, a load acts on a DOF telewing does not have.
    """
    direct = {*loads.forces, *loads.moments, *loads.pressures}
    if load_id in loads.combinations:
        scale, pairs = loads.combinations[load_id]
        f = np.zeros(dofmap.n_dofs)
        for s_i, l_i in pairs:
            if l_i not in direct:
                what = "a LOAD (LOAD cannot refer to LOAD)" if l_i in loads.combinations \
                    else "not a FORCE, MOMENT or PLOAD4 set"
                raise ValueError(f"LOAD {load_id}: L = {l_i} is {what}")
            f += s_i * _set_force(mesh, dofmap, index, flipped, grid_ids, loads, l_i)
        return scale * f
    if load_id in direct:
        return _set_force(mesh, dofmap, index, flipped, grid_ids, loads, load_id)
    raise ValueError(f"load set {load_id} is not in the deck; load sets: {loads.set_ids}")


def build_loads(load_cards: Mapping[str, object], frames: Frames, mesh: Mesh,
                index: ElementIndex, grid_ids: np.ndarray, units: UnitSystem) -> BulkLoads:
    """The parsed load cards with node indices, SI values and basic axes.

    Parameters
    ----------
    load_cards : mapping
        ``"FORCE"``, ``"MOMENT"``, ``"PLOAD4"``, ``"LOAD"``: the parse_* results.
    frames : Frames
        The deck's coordinate systems (CID of FORCE and MOMENT).
    mesh : Mesh
    index : ElementIndex
    grid_ids : int ndarray, shape (n_nodes,)
    units : UnitSystem

    Returns
    -------
    BulkLoads
    """
    tables = {}
    for card, factor in (("FORCE", units.force_n), ("MOMENT", units.moment_nm)):
        table: dict[int, list] = defaultdict(list)
        for sid, g, cid, v in load_cards[card]:
            r = frames.rotation(cid, f"{card} {sid}")
            table[sid].append((g, r @ v * factor))
        tables[card] = {sid: (node_indices(grid_ids, [g for g, _ in e], f"{card} {sid}"),
                              np.array([v for _, v in e])) for sid, e in table.items()}
    pressures: dict[int, list] = defaultdict(list)
    for sid, eids, p1, g1, g34 in load_cards["PLOAD4"]:
        where = f"PLOAD4 {sid}"
        if len(eids) == 2:
            eids = pload4_eids(index, mesh, eids[0], eids[1], where)
        g = [None if v == 0 else int(node_indices(grid_ids, v, where)) for v in (g1, g34)]
        pressures[sid].append(Pload4(np.asarray(eids, np.int64), p1 * units.stress_pa, *g))
    return BulkLoads(tables["FORCE"], tables["MOMENT"], dict(pressures), load_cards["LOAD"])
