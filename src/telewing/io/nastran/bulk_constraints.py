"""Constraints of a bulk data deck — GRID PS, SPC, SPC1, SPCADD, MPC, MPCADD, RBE2, RBE3 — as
telewing's :class:`~telewing.fem.constraints.Prescribed` and
:class:`~telewing.fem.constraints.LinearConstraints` on a DOF map (docs/bulk_data.md,
"Constraints").

Rules of the DOFs telewing does not have (rotations of nodes of solids and rods only, DOFs of
nodes no element uses): a single-point constraint of such a DOF with a zero value, and a
dependent DOF of an RBE2 or RBE3 that does not exist, are dropped (no element, mass or load
acts on the DOF, so the equation only defines it); every other use of a missing DOF (an MPC
term, an independent DOF of a rigid element, an enforced value) is an error naming the card.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ...fem.constraints import LinearConstraints, Prescribed
from ...fem.dofs import COMPONENTS, DofMap
from .bulk_fields import Card, Issues, UnitSystem, expand_ids
from .bulk_grids import node_indices
from .bulk_rigid import Rbe3, Rows, dof_name, need_dofs, rbe2_rows, rbe3_rows


@dataclass(frozen=True)
class BulkConstraints:
    """The constraint cards of a deck, by set id (node indices, SI values).

    Attributes
    ----------
    permanent : (int ndarray, int ndarray)
        GRID PS: (nodes, components), always applied.
    spc : mapping of int to (int ndarray, int ndarray, ndarray)
        SPC / SPC1 set id -> (nodes, components, values [m or rad]), one entry per DOF.
    spcadd, mpcadd : mapping of int to tuple of int
        SPCADD / MPCADD set id -> the set ids it unites.
    mpc : mapping of int to list of (int ndarray, int ndarray, ndarray)
        MPC set id -> equations (nodes, components, coefficients); the first term is the
        dependent DOF. Coefficients are per SI unit (a translation's coefficient divided by the
        deck's length unit, docs/bulk_data.md).
    rbe2 : list of (int, int, tuple of int, int ndarray)
        (EID, independent node GN, components CM, dependent nodes GM).
    rbe3 : list of Rbe3
    """

    permanent: tuple[np.ndarray, np.ndarray]
    spc: Mapping[int, tuple] = field(default_factory=dict)
    spcadd: Mapping[int, tuple[int, ...]] = field(default_factory=dict)
    mpc: Mapping[int, list] = field(default_factory=dict)
    mpcadd: Mapping[int, tuple[int, ...]] = field(default_factory=dict)
    rbe2: list = field(default_factory=list)
    rbe3: list = field(default_factory=list)


# ------------------------------------------------------------------------------------ parsing
def parse_spc(card: Card) -> tuple[int, list]:
    """(SID, [(GRID, components, value)]) of an SPC (one or two entries), deck units."""
    sid = card.int(1, "SID", minimum=1)
    out = []
    for g, c, d in ((2, 3, 4), (5, 6, 7)):
        if card.raw(g) is None:
            continue
        out.append((card.int(g, f"G{g // 3 + 1}", minimum=1),
                    card.components(c, f"C{g // 3 + 1}"), card.real(d, f"D{g // 3 + 1}", 0.0)))
    return sid, out


def parse_spc1(card: Card) -> tuple[int, list]:
    """(SID, [(GRID, components, 0.0)]) of an SPC1 (THRU ranges expanded)."""
    sid = card.int(1, "SID", minimum=1)
    comps = card.components(2, "C")
    return sid, [(g, comps, 0.0) for g in expand_ids(card, card.tail(3), "G")]


def parse_add(card: Card) -> tuple[int, tuple[int, ...]]:
    """(SID, set ids) of an SPCADD / MPCADD / LOAD-free set union."""
    return card.int(1, "SID", minimum=1), tuple(expand_ids(card, card.tail(2), "S"))


def parse_mpc(card: Card) -> tuple[int, list[tuple[int, int, float]]]:
    """(SID, [(GRID, component, coefficient)]) of one MPC equation, dependent term first."""
    sid = card.int(1, "SID", minimum=1)
    terms = []
    n = len(card.fields)
    for base in range(2, n + 1, 8):
        for g in (base, base + 3):
            if g > n or card.raw(g) is None:
                continue
            comps = card.components(g + 1, f"C (term {len(terms) + 1})")
            if len(comps) != 1:
                raise ValueError(f"MPC {sid}: each term has one component, got {card.raw(g + 1)}")
            coef = card.real(g + 2, f"A (term {len(terms) + 1})", 0.0)
            terms.append((card.int(g, "G", minimum=1), comps[0], coef))
    if not terms or terms[0][2] == 0.0:
        raise ValueError(f"MPC {sid}: the first (dependent) term needs a non-zero coefficient")
    return sid, terms


def parse_rbe2(card: Card) -> tuple[int, int, tuple[int, ...], list[int]]:
    """(EID, GN, CM, [GM]) of an RBE2; a trailing real (ALPHA, thermal) is not used."""
    eid = card.int(1, "EID", minimum=1)
    items = card.tail(4)
    while items and isinstance(items[-1], float):
        items.pop()
    return (eid, card.int(2, "GN", minimum=1), card.components(3, "CM"),
            expand_ids(card, items, "GM"))


def parse_rbe3(card: Card, issues: Issues) -> tuple | None:
    """(EID, REFGRID, REFC, [(weight, components, [GRIDs])]) of an RBE3; UM goes to
    ``issues``, ALPHA / TREF are not used. Weights must be written as reals."""
    eid = card.int(1, "EID", minimum=1)
    ref = card.int(3, "REFGRID", minimum=1)
    refc = card.components(4, "REFC")
    items = card.tail(5)
    groups = []
    i = 0
    while i < len(items):
        v = items[i]
        if v is None:
            i += 1
        elif isinstance(v, float):
            comps = Card("RBE3", (eid, items[i + 1] if i + 1 < len(items) else None))
            groups.append((v, comps.components(2, "C"), []))
            i += 2
        elif isinstance(v, int) and groups:
            groups[-1][2].append(v)
            i += 1
        elif v == "UM":
            issues.add("RBE3", "UM given: telewing takes the reference point's REFC as the "
                       "dependent DOFs", eid)
            return None
        elif v in ("ALPHA", "TREF"):
            break
        else:
            raise ValueError(f"RBE3 {eid}: unexpected field {v!r} (weights must be reals, "
                             f"followed by components and GRIDs)")
    if not groups or not all(g[2] for g in groups):
        raise ValueError(f"RBE3 {eid}: every weight needs components and at least one GRID")
    return eid, ref, refc, groups


# ---------------------------------------------------------------------------- DOF equations
def _set_ids(sid, direct: Mapping, unions: Mapping[int, tuple], what: str) -> tuple[int, ...]:
    """The set ids a case-control request ``sid`` selects (a union card or a set itself)."""
    if sid is None:
        return ()
    if sid in unions:
        for s in unions[sid]:
            if s not in direct:
                raise ValueError(f"{what}ADD {sid}: set {s} is not an {what} set (defined: "
                                 f"{sorted(direct)})")
        return unions[sid]
    if sid in direct:
        return (sid,)
    raise ValueError(f"{what} set {sid} is not in the deck; defined: {sorted(direct)} "
                     f"({what}ADD: {sorted(unions)})")


def prescribed_dofs(c: BulkConstraints, dofmap: DofMap, grid_ids: np.ndarray,
                    spc_id: int | None) -> tuple[Prescribed, list[str]]:
    """GRID PS and the SPC set ``spc_id`` as prescribed DOFs, and a label per DOF."""
    nodes, comps = [c.permanent[0]], [c.permanent[1]]
    values, labels = [np.zeros(c.permanent[0].size)], ["GRID PS"] * c.permanent[0].size
    for s in _set_ids(spc_id, c.spc, c.spcadd, "SPC"):
        n, k, v = c.spc[s]
        nodes.append(n)
        comps.append(k)
        values.append(v)
        labels += [f"SPC set {s}"] * n.size
    nodes, comps, values = (np.concatenate(a) for a in (nodes, comps, values))
    dofs = dofmap.index[nodes, comps]
    missing = dofs < 0
    if np.any(missing & (values != 0.0)):
        k = int(np.nonzero(missing & (values != 0.0))[0][0])
        raise ValueError(f"{labels[k]}: enforced value {values[k]:g} on GRID "
                         f"{int(grid_ids[nodes[k]])} {COMPONENTS[comps[k]]}, a DOF telewing's "
                         f"model does not have")
    keep = ~missing
    dofs, values = dofs[keep], values[keep]
    labels = [lab for lab, k in zip(labels, keep, strict=True) if k]
    order = np.lexsort((values, dofs))
    d, v = dofs[order], values[order]
    clash = (d[1:] == d[:-1]) & (v[1:] != v[:-1])
    if np.any(clash):
        k = int(np.nonzero(clash)[0][0])
        raise ValueError(f"{dof_name(dofmap, grid_ids, int(d[k]))} is prescribed twice with "
                         f"different values ({labels[order[k]]}: {v[k]:g}, "
                         f"{labels[order[k + 1]]}: {v[k + 1]:g})")
    return Prescribed(dofs, values), labels


def mpc_rows(c: BulkConstraints, dofmap: DofMap, grid_ids: np.ndarray, mpc_id: int | None,
             out: Rows) -> None:
    """Rows of the MPC equations of set ``mpc_id`` (every term's DOF must exist)."""
    for s in _set_ids(mpc_id, c.mpc, c.mpcadd, "MPC"):
        for k, (nodes, comps, coefs) in enumerate(c.mpc[s]):
            where = f"MPC {s} (equation {k + 1} of the set)"
            dofs = need_dofs(dofmap, nodes, comps, grid_ids, where)
            out.add(dofs[:1], dofs[None, 1:], (coefs[1:] / coefs[0])[None, :], where)


def bulk_supports(c: BulkConstraints, dofmap: DofMap, nodes_m: np.ndarray,
                  grid_ids: np.ndarray, spc_id: int | None = None,
                  mpc_id: int | None = None) -> tuple[Prescribed, LinearConstraints]:
    """Prescribed DOFs (GRID PS, SPC set) and constraint rows (MPC set, every RBE2 and RBE3).

    Raises
    ------
    ValueError
        A set id not in the deck (the message lists the defined ones), a needed DOF that does
        not exist, a DOF that is the dependent of two rows or both prescribed and dependent
        (the message names both cards).
    """
    prescribed, p_labels = prescribed_dofs(c, dofmap, grid_ids, spc_id)
    rows = Rows()
    mpc_rows(c, dofmap, grid_ids, mpc_id, rows)
    rbe2_rows(c.rbe2, dofmap, nodes_m, grid_ids, rows)
    rbe3_rows(c.rbe3, dofmap, nodes_m, grid_ids, rows)
    slaves = np.asarray(rows.slaves, np.int64)
    order = np.argsort(slaves, kind="stable")
    twice = np.nonzero(slaves[order][1:] == slaves[order][:-1])[0]
    if twice.size:
        i, j = order[twice[0]], order[twice[0] + 1]
        raise ValueError(f"{dof_name(dofmap, grid_ids, int(slaves[i]))} is the dependent DOF "
                         f"of two constraints: {rows.labels[i]} and {rows.labels[j]}")
    both = np.nonzero(np.isin(slaves, prescribed.dofs))[0]
    if both.size:
        k = int(both[0])
        p = int(np.nonzero(prescribed.dofs == slaves[k])[0][0])
        raise ValueError(f"{dof_name(dofmap, grid_ids, int(slaves[k]))} is dependent in "
                         f"{rows.labels[k]} and prescribed by {p_labels[p]}")
    return prescribed, rows.constraints(dofmap.n_dofs)


def as_arrays(entries: Sequence[tuple]) -> tuple[np.ndarray, ...]:
    """(nodes, components, values) arrays of (node, components, value) entries, one per DOF."""
    nodes = [n for n, comps, _ in entries for _ in comps]
    comps = [c for _, cs, _ in entries for c in cs]
    values = [v for _, cs, v in entries for _ in cs]
    return (np.asarray(nodes, np.int64), np.asarray(comps, np.int64),
            np.asarray(values, float))


def build_constraints(cc: Mapping[str, object], ps: np.ndarray, grid_ids: np.ndarray,
                      units: UnitSystem) -> BulkConstraints:
    """The parsed constraint cards with node indices and SI values.

    Parameters
    ----------
    cc : mapping
        ``"spc"``, ``"spcadd"``, ``"mpc"``, ``"mpcadd"``, ``"rbe2"``, ``"rbe3"``: the parse_*
        results.
    ps : int ndarray, shape (n_nodes,)
        GRID PS bit masks.
    grid_ids : int ndarray, shape (n_nodes,)
    units : UnitSystem
        SPC values of translations times the length unit; MPC coefficients of translations
        divided by it.

    Returns
    -------
    BulkConstraints
    """
    bits = np.arange(6)
    has = (ps[:, None] >> bits[None, :]) & 1 == 1
    perm = np.nonzero(has)
    spc_entries: dict[int, list] = defaultdict(list)
    for sid, entries in cc["spc"]:
        spc_entries[sid] += entries
    spc = {}
    for sid, entries in spc_entries.items():
        nodes = node_indices(grid_ids, [g for g, _, _ in entries], f"SPC {sid}")
        n, k, v = as_arrays([(n, c, v) for n, (_, c, v) in zip(nodes, entries, strict=True)])
        spc[sid] = (n, k, v * np.where(k < 3, units.length_m, 1.0))
    mpc: dict[int, list] = defaultdict(list)
    for sid, terms in cc["mpc"]:
        nodes = node_indices(grid_ids, [g for g, _, _ in terms], f"MPC {sid}")
        comps = np.array([c for _, c, _ in terms], np.int64)
        coefs = np.array([a for _, _, a in terms]) / np.where(comps < 3, units.length_m, 1.0)
        mpc[sid].append((nodes, comps, coefs))
    rbe2 = [(eid, int(node_indices(grid_ids, gn, f"RBE2 {eid}")), cm,
             node_indices(grid_ids, gm, f"RBE2 {eid}")) for eid, gn, cm, gm in cc["rbe2"]]
    rbe3 = []
    for eid, ref, refc, groups in cc["rbe3"]:
        where = f"RBE3 {eid}"
        w = [wt for wt, comps, gs in groups for _ in gs for _ in comps]
        if not all(v > 0.0 for v in w):
            raise ValueError(f"{where}: weights must be > 0")
        nodes = [g for _, comps, gs in groups for g in gs for _ in comps]
        comp = [c for _, comps, gs in groups for _ in gs for c in comps]
        rbe3.append(Rbe3(eid, int(node_indices(grid_ids, ref, where)), refc, np.array(w),
                         node_indices(grid_ids, nodes, where), np.array(comp, np.int64)))
    return BulkConstraints((perm[0].astype(np.int64), perm[1].astype(np.int64)), spc,
                           cc["spcadd"], dict(mpc), cc["mpcadd"], rbe2, rbe3)
