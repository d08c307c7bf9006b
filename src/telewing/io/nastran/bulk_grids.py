"""GRID points and rectangular coordinate systems (GRDSET, GRID, CORD2R) of a bulk data deck
(docs/bulk_data.md, "Grid points and coordinate systems").

Coordinates stay in deck units here; :mod:`.bulk` converts them to metres.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .bulk_fields import Card, Issues


@dataclass(frozen=True)
class Frames:
    """Rectangular coordinate systems resolved to the basic system (deck length units).

    Attributes
    ----------
    origins : mapping of int to ndarray, shape (3,)
        Origin of each system in basic coordinates (system 0 included).
    rotations : mapping of int to ndarray, shape (3, 3)
        Axes of each system: column k is the unit vector of local axis k in basic coordinates,
        so ``x_basic = origin + R x_local``.
    """

    origins: Mapping[int, np.ndarray]
    rotations: Mapping[int, np.ndarray]

    def rotation(self, cid: int, where: str) -> np.ndarray:
        """Axes ``R`` of system ``cid`` (shape (3, 3)); ``where`` names the card for the error."""
        try:
            return self.rotations[cid]
        except KeyError:
            raise ValueError(f"{where}: coordinate system {cid} is not defined (a CORD2R "
                             f"id or 0)") from None

    def points_to_basic(self, cid: int, xyz: np.ndarray, where: str) -> np.ndarray:
        """Points given in system ``cid`` in basic coordinates, shape (n, 3)."""
        r = self.rotation(cid, where)
        return self.origins[cid] + np.asarray(xyz, dtype=float) @ r.T


def parse_cord2r(card: Card) -> tuple[int, int, np.ndarray]:
    """(CID, RID, points A, B, C as a (3, 3) array) of a CORD2R."""
    cid = card.int(1, "CID", minimum=1)
    rid = card.int(2, "RID", 0, minimum=0)
    pts = np.array([card.real(3 + k, f"{'ABC'[k // 3]}{k % 3 + 1}", 0.0) for k in range(9)])
    return cid, rid, pts.reshape(3, 3)


def resolve_frames(cards: Sequence[Card]) -> Frames:
    """Resolve every CORD2R (chains of RIDs included) to the basic system.

    The axes follow Nastran's definition: origin A, z along A -> B, x in the plane of A, B, C
    (towards C), y = z x x.

    Raises
    ------
    ValueError
        A duplicate CID, an RID that is not 0 or a CORD2R, a cycle of RIDs, or points A, B, C
        that do not define a system (coincident or collinear); the message names the CORD2R.
    """
    raw: dict[int, tuple[int, np.ndarray]] = {}
    for card in cards:
        cid, rid, pts = parse_cord2r(card)
        if cid in raw:
            raise ValueError(f"CORD2R {cid} is defined twice")
        raw[cid] = (rid, pts)
    origins = {0: np.zeros(3)}
    rotations = {0: np.eye(3)}

    def resolve(cid: int, chain: tuple[int, ...]) -> None:
        if cid in rotations:
            return
        rid, pts = raw[cid]
        if rid in chain or rid == cid:
            raise ValueError(f"CORD2R {cid}: its reference systems form a cycle "
                             f"({' -> '.join(map(str, (*chain, cid, rid)))})")
        if rid not in raw and rid != 0:
            raise ValueError(f"CORD2R {cid}: RID {rid} is not a CORD2R (allowed: 0 or a "
                             f"CORD2R id)")
        if rid:
            resolve(rid, (*chain, cid))
        a, b, c = origins[rid] + pts @ rotations[rid].T
        z = b - a
        xc = c - a
        nz = np.linalg.norm(z)
        if nz == 0.0:
            raise ValueError(f"CORD2R {cid}: points A and B coincide")
        z = z / nz
        x = xc - (xc @ z) * z
        nx = np.linalg.norm(x)
        if nx <= 1e-12 * max(np.linalg.norm(xc), nz):
            raise ValueError(f"CORD2R {cid}: point C lies on the line through A and B")
        x = x / nx
        origins[cid] = a
        rotations[cid] = np.column_stack([x, np.cross(z, x), z])

    for cid in raw:
        resolve(cid, ())
    return Frames(origins, rotations)


@dataclass(frozen=True)
class GridTable:
    """The GRID cards, sorted by id (deck units).

    Attributes
    ----------
    ids : int ndarray, shape (n,)
        GRID ids, increasing.
    cp : int ndarray, shape (n,)
        Coordinate system of the coordinates.
    xyz : ndarray, shape (n, 3)
        Coordinates in system ``cp``.
    ps : int ndarray, shape (n,)
        Permanent single-point constraints as bit masks (bit c: component c, 0-based).
    """

    ids: np.ndarray
    cp: np.ndarray
    xyz: np.ndarray
    ps: np.ndarray

    def basic(self, frames: Frames) -> np.ndarray:
        """Coordinates in the basic system, shape (n, 3) (deck units)."""
        out = np.empty_like(self.xyz)
        for cid in np.unique(self.cp):
            rows = self.cp == cid
            out[rows] = frames.points_to_basic(int(cid), self.xyz[rows],
                                               f"GRID {int(self.ids[rows][0])}")
        return out


def component_mask(components: Sequence[int]) -> int:
    """Bit mask of 0-based components."""
    return sum(1 << c for c in components)


def parse_grids(grids: Sequence[Card], grdsets: Sequence[Card], issues: Issues) -> GridTable:
    """The GRID cards with the defaults of a GRDSET (CP, CD, PS, SEID).

    A displacement system (CD != 0) and a superelement id (SEID != 0) are reported to
    ``issues``: telewing's DOFs are in the basic system, and it has no superelements.
    """
    if len(grdsets) > 1:
        raise ValueError(f"{len(grdsets)} GRDSET cards; Nastran allows one")
    defaults = Card("GRDSET", ())
    if grdsets:
        defaults = grdsets[0]
    d_cp = defaults.int(2, "CP", 0, minimum=0)
    d_cd = defaults.int(6, "CD", 0, minimum=-1)
    d_ps = defaults.components(7, "PS", blank=True)
    d_seid = defaults.int(8, "SEID", 0, minimum=0)
    n = len(grids)
    ids = np.empty(n, np.int64)
    cp = np.empty(n, np.int64)
    ps = np.empty(n, np.int64)
    xyz = np.empty((n, 3))
    for k, card in enumerate(grids):
        ids[k] = card.int(1, "ID", minimum=1)
        cp[k] = card.int(2, "CP", d_cp, minimum=0)
        xyz[k] = [card.real(3 + j, f"X{j + 1}", 0.0) for j in range(3)]
        if card.int(6, "CD", d_cd, minimum=-1) != 0:
            issues.add("GRID", "CD != 0: displacement coordinate systems (and fluid points, "
                       "CD = -1) are not supported, telewing's DOFs are in the basic system "
                       "(allowed: CD = 0 or blank)", ids[k])
        if card.int(8, "SEID", d_seid, minimum=0) != 0:
            issues.add("GRID", "SEID != 0: telewing has no superelements (allowed: 0 or "
                       "blank)", ids[k])
        ps[k] = component_mask(card.components(7, "PS", blank=True) or d_ps)
    order = np.argsort(ids, kind="stable")
    ids = ids[order]
    dup = ids[1:][ids[1:] == ids[:-1]]
    if dup.size:
        raise ValueError(f"GRID {int(dup[0])} is defined more than once")
    return GridTable(ids, cp[order], xyz[order], ps[order])


def sorted_positions(sorted_ids: np.ndarray, ids) -> tuple[np.ndarray, np.ndarray]:
    """Positions of ``ids`` in the increasing array ``sorted_ids``, and where an id is missing.

    Returns
    -------
    pos : int ndarray, shape of ``ids``
        Position of each id (meaningless where missing).
    missing : bool ndarray, shape of ``ids``
    """
    ids = np.asarray(ids, dtype=np.int64)
    if sorted_ids.size == 0:
        return np.zeros(ids.shape, np.int64), np.ones(ids.shape, bool)
    pos = np.minimum(np.searchsorted(sorted_ids, ids), sorted_ids.size - 1)
    return pos, sorted_ids[pos] != ids


def node_indices(grid_ids: np.ndarray, ids, where: str) -> np.ndarray:
    """Node indices of GRID ids (``grid_ids`` increasing).

    Raises
    ------
    ValueError
        If an id is not a GRID; the message names ``where`` (the card) and the id.
    """
    pos, bad = sorted_positions(grid_ids, ids)
    if np.any(bad):
        raise ValueError(f"{where}: GRID {int(np.asarray(ids)[bad].ravel()[0])} is not defined")
    return pos
