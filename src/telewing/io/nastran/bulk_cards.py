"""Elements, properties, materials and point masses of a bulk data deck (CQUAD4, CTRIA3, CHEXA,
CPENTA, CROD, CONROD, PSHELL, PSOLID, PROD, MAT1, CONM2) as telewing's element blocks and
:class:`~telewing.fem.point_masses.PointMasses`, SI units (docs/bulk_data.md, "Elements,
properties, materials").

Reading is in two steps: ``parse_*`` reads one card's fields (checks that need no other card,
unsupported fields reported to an :class:`~.bulk_fields.Issues`), :func:`build_blocks` and
:func:`build_point_masses` resolve the references.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ...fem.elements._shell_common import SHEAR_CORRECTION
from ...fem.materials import IsotropicMaterial
from ...fem.mesh import ElementBlock
from ...fem.point_masses import PointMasses
from ...geometry.wing_mesh import positive_solids
from .bulk_fields import REQUIRED, Card, Issues, UnitSystem
from .bulk_grids import Frames, node_indices
from .model import NASTRAN_ELEMENTS

#: telewing element kind of each element card read.
ELEMENT_CARDS = {**{card: kind for kind, card in NASTRAN_ELEMENTS.items()}, "CONROD": "rod2"}
#: Corner nodes of each element card, and the node count of its mid-side-node variant.
_CORNERS = {"CQUAD4": 4, "CTRIA3": 3, "CHEXA": 8, "CPENTA": 6, "CROD": 2, "CONROD": 2}
_MIDSIDE = {"CHEXA": 20, "CPENTA": 15}
#: Tolerance of telewing's shear factor TS/T = 5/6 (Nastran's default is written 0.833333).
TS_T_TOLERANCE = 1e-6
#: Relative tolerance of E = 2 (1 + NU) G when MAT1 gives all three.
MAT1_TOLERANCE = 1e-4


@dataclass(frozen=True)
class Property:
    """A PSHELL, PSOLID or PROD: the card, its material id and its section (deck units).

    Attributes
    ----------
    card : str
    mid : int
    section : float or None
        PSHELL thickness T (None when blank), PROD area A; None for PSOLID.
    """

    card: str
    mid: int
    section: float | None


def parse_mat1(card: Card, issues: Issues, units: UnitSystem, wtmass: float):
    """(MID, IsotropicMaterial in SI) of a MAT1, or (MID, None) with the problem in ``issues``.

    E, G and NU follow Nastran's rules: one of them blank is derived from the other two
    (``G = E / 2(1 + NU)``); E alone or G alone (Nastran then sets the others to 0) and three
    values that are not isotropic to :data:`MAT1_TOLERANCE` are rejected. RHO times WTMASS is the
    density. GE (structural damping) must be blank or 0; A, TREF, ST, SC, SS, MCSID are not used.
    """
    mid = card.int(1, "MID", minimum=1)
    e, g, nu = card.real(2, "E", None), card.real(3, "G", None), card.real(4, "NU", None)
    given = (e is not None, g is not None, nu is not None)
    if given == (True, False, True):
        pass
    elif given == (True, True, False):
        nu = e / (2.0 * g) - 1.0
    elif given == (False, True, True):
        e = 2.0 * (1.0 + nu) * g
    elif given == (True, True, True):
        if abs(e / (2.0 * (1.0 + nu) * g) - 1.0) > MAT1_TOLERANCE:
            issues.add("MAT1", f"E, G and NU not isotropic: E != 2 (1 + NU) G to "
                       f"{MAT1_TOLERANCE:g} (give two of them)", mid)
            return mid, None
    else:
        issues.add("MAT1", "fewer than two of E, G, NU given: Nastran sets the missing ones "
                   "to 0, an isotropic material needs two of them", mid)
        return mid, None
    if card.real(8, "GE", 0.0) != 0.0:
        issues.add("MAT1", "GE != 0: telewing has no material damping (allowed: blank or 0)",
                   mid)
        return mid, None
    rho = card.real(5, "RHO", 0.0) * wtmass
    try:
        mat = IsotropicMaterial(e * units.stress_pa, nu, rho * units.density_kgm3, f"MAT1 {mid}")
    except ValueError as exc:
        issues.add("MAT1", f"not a valid isotropic material ({exc})", mid)
        return mid, None
    return mid, mat


def parse_property(card: Card, issues: Issues) -> tuple[int, Property]:
    """(PID, Property) of a PSHELL, PSOLID or PROD; unsupported fields go to ``issues``.

    PSHELL: MID2 = MID3 = MID1, 12I/T^3 = 1, TS/T = 5/6 (telewing's shell: bending and
    transverse shear of the membrane material, shear factor 5/6), NSM and MID4 blank; Z1, Z2
    (stress recovery) are not used. PSOLID: FCTN blank or SMECH; CORDM, IN, STRESS, ISOP (the
    integration Nastran would use) are not used. PROD: J, NSM blank or 0 (telewing's rod is
    axial only).
    """
    pid = card.int(1, "PID", minimum=1)
    mid = card.int(2, "MID" if card.name != "PSHELL" else "MID1", 0, minimum=0)
    if mid == 0:
        issues.add(card.name, "MID blank: telewing's elements need a material", pid)
    if card.name == "PSOLID":
        if card.raw(7) not in (None, "SMECH"):
            issues.add("PSOLID", "FCTN is not SMECH: structural solids only", pid)
        return pid, Property("PSOLID", mid, None)
    if card.name == "PROD":
        area = card.real(3, "A")
        if area <= 0.0:
            raise ValueError(f"PROD {pid}: A must be > 0, got {area}")
        for i, what in ((4, "J"), (6, "NSM")):
            if card.real(i, what, 0.0) != 0.0:
                issues.add("PROD", f"{what} != 0: telewing's rod is axial only, massless "
                           f"beyond rho A (allowed: blank or 0)", pid)
        return pid, Property("PROD", mid, area)
    t = card.real(3, "T", None)
    checks = (
        (card.int(4, "MID2", None) == mid, "MID2 != MID1 (blank: no bending, -1: plane "
         "strain): telewing's shells bend with the membrane material, MID2 = MID1"),
        (card.int(6, "MID3", None) == mid, "MID3 != MID1 (blank: no transverse shear "
         "flexibility): telewing's shells are Reissner-Mindlin shells, MID3 = MID1"),
        (card.real(5, "12I/T^3", 1.0) == 1.0, "12I/T^3 != 1: telewing's bending inertia is "
         "t^3/12"),
        (abs(card.real(7, "TS/T", 0.833333) - SHEAR_CORRECTION) <= TS_T_TOLERANCE,
         f"TS/T != 5/6 (to {TS_T_TOLERANCE:g}): telewing's shear factor is 5/6"),
        (card.real(8, "NSM", 0.0) == 0.0, "NSM != 0: no non-structural mass"),
        (card.int(11, "MID4", None) is None, "MID4 given: no membrane-bending coupling"),
    )
    for ok, reason in checks:
        if not ok:
            issues.add("PSHELL", reason, pid)
    if t is not None and t <= 0.0:
        raise ValueError(f"PSHELL {pid}: T must be > 0, got {t}")
    return pid, Property("PSHELL", mid, t)


@dataclass
class ElementCards:
    """Parsed element cards of one type (struct of arrays, deck order).

    Attributes
    ----------
    card : str
    eids, keys : list of int
        Element ids; PID (MID for CONROD).
    grids : list of list of int
        Corner GRID ids.
    corner_t : list of list of float
        Shell corner thicknesses T1.. as written (NaN: blank); :func:`build_blocks` resolves
        them against PSHELL T.
    tflag : list of int
        Shells: 0 (absolute) or 1 (relative to PSHELL T).
    area : list of float
        CONROD area A (deck units).
    """

    card: str
    eids: list
    keys: list
    grids: list
    corner_t: list
    tflag: list
    area: list


def new_element_cards(card: str) -> ElementCards:
    return ElementCards(card, [], [], [], [], [], [])


def parse_element(card: Card, out: ElementCards, issues: Issues) -> None:
    """Append one element card to ``out``; mid-side nodes, offsets and unequal corner
    thicknesses go to ``issues``."""
    name, n = card.name, _CORNERS[card.name]
    eid = card.int(1, "EID", minimum=1)
    if name == "CONROD":
        grids = [card.int(2, "G1", minimum=1), card.int(3, "G2", minimum=1)]
        out.keys.append(card.int(4, "MID", minimum=1))
        area = card.real(5, "A")
        if area <= 0.0:
            raise ValueError(f"CONROD {eid}: A must be > 0, got {area}")
        out.area.append(area)
        for i, what in ((6, "J"), (8, "NSM")):
            if card.real(i, what, 0.0) != 0.0:
                issues.add("CONROD", f"{what} != 0: telewing's rod is axial only (allowed: "
                           f"blank or 0)", eid)
    else:
        # Nastran's default PID is the EID for shells and rods; a solid must give it
        default = eid if name in ("CQUAD4", "CTRIA3", "CROD") else REQUIRED
        out.keys.append(card.int(2, "PID", default, minimum=1))
        grids = [card.int(3 + k, f"G{k + 1}", minimum=1) for k in range(n)]
        if name in _MIDSIDE and any(v is not None for v in card.fields[2 + n:2 + _MIDSIDE[name]]):
            issues.add(name, f"mid-side nodes ({_MIDSIDE[name]}-node element): telewing's "
                       f"{ELEMENT_CARDS[name]} has {n} corner nodes only", eid)
        if name in ("CQUAD4", "CTRIA3"):
            offset_field = 8 if name == "CQUAD4" else 7
            if card.real(offset_field, "ZOFFS", 0.0) != 0.0:
                issues.add(name, "ZOFFS != 0: telewing's shells have no offset", eid)
            t = [card.real(11 + k, f"T{k + 1}", np.nan) for k in range(n)]
            flag = card.int(10, "TFLAG", 0)
            if flag not in (0, 1):
                raise ValueError(f"{name} {eid}: TFLAG must be 0 or 1, got {flag}")
            given = [v for v in t if not np.isnan(v)]
            if len(given) == n and not np.allclose(given, given[0], rtol=1e-12, atol=0.0):
                issues.add(name, "corner thicknesses T1.. differ: telewing's shell thickness "
                           "is constant over an element", eid)
            out.corner_t.append(t)
            out.tflag.append(flag)
    out.eids.append(eid)
    out.grids.append(grids)


@dataclass(frozen=True)
class Blocks:
    """The element blocks of a deck and where each element came from.

    Attributes
    ----------
    blocks : tuple of ElementBlock
        One per (element card, PID), CONROD per MID; in the order of their smallest element id.
    element_ids : tuple of int ndarray
        Element ids of each block's rows, increasing.
    flipped : tuple of bool ndarray
        Solids whose two ends were swapped (G1.. <-> G5.. of a CHEXA, G1.. <-> G4.. of a
        CPENTA) for a positive Jacobian; False for shells and rods.
    """

    blocks: tuple[ElementBlock, ...]
    element_ids: tuple[np.ndarray, ...]
    flipped: tuple[np.ndarray, ...]


def build_blocks(elements: Sequence[ElementCards], properties: Mapping[int, Property],
                 materials: Mapping[int, IsotropicMaterial], grid_ids: np.ndarray,
                 nodes_m: np.ndarray, units: UnitSystem, issues: Issues) -> Blocks:
    """Element blocks from parsed element cards (SI: thickness [m], area [m^2]).

    Raises
    ------
    ValueError
        A PID or MID that is missing or of the wrong card (a CQUAD4 on a PSOLID), a shell
        without thickness; the message names the element or property.
    """
    groups = []
    for ec in elements:
        if not ec.eids:
            continue
        eids, keys = np.asarray(ec.eids, np.int64), np.asarray(ec.keys, np.int64)
        grids = np.asarray(ec.grids, np.int64)
        order = np.lexsort((eids, keys))  # by key, then by element id
        starts = np.r_[0, np.nonzero(np.diff(keys[order]))[0] + 1, order.size]
        for a, b in zip(starts[:-1], starts[1:], strict=True):
            rows = order[a:b]
            groups.append((int(eids[rows[0]]), ec, int(keys[rows[0]]), rows, eids, grids))
    groups.sort(key=lambda g: g[0])
    blocks, ids, flipped = [], [], []
    for _, ec, key, rows, eids, grids in groups:
        card, kind = ec.card, ELEMENT_CARDS[ec.card]
        where = f"{card} {eids[rows[0]]}"
        conn = node_indices(grid_ids, grids[rows], where)
        section, name = {}, f"{card} PID {key}"
        if card == "CONROD":
            mid, name = key, f"CONROD MID {key}"
            section["area_m2"] = np.asarray(ec.area)[rows] * units.area_m2
        else:
            prop = _property(properties, key, card, where)
            mid = prop.mid
            if card == "CROD":
                section["area_m2"] = prop.section * units.area_m2
            elif card in ("CQUAD4", "CTRIA3"):
                section["thickness_m"] = _shell_thickness(ec, rows, prop, key, issues) \
                    * units.length_m
        if mid not in materials:
            raise ValueError(f"{where}: MAT1 {mid} is not defined")
        flip = np.zeros(rows.size, bool)
        if kind in ("hex8", "wedge6"):
            positive = positive_solids(nodes_m, conn, kind)
            flip = np.any(positive != conn, axis=1)
            conn = positive
        blocks.append(ElementBlock(kind, conn, materials[mid], name=name, **section))
        ids.append(eids[rows])
        flipped.append(flip)
    return Blocks(tuple(blocks), tuple(ids), tuple(flipped))


_PROPERTY_OF = {"CQUAD4": "PSHELL", "CTRIA3": "PSHELL", "CHEXA": "PSOLID", "CPENTA": "PSOLID",
                "CROD": "PROD"}


def _property(properties: Mapping[int, Property], pid: int, card: str, where: str) -> Property:
    want = _PROPERTY_OF[card]
    prop = properties.get(pid)
    if prop is None or prop.card != want:
        found = "not defined" if prop is None else f"a {prop.card}"
        raise ValueError(f"{where}: PID {pid} is {found}; a {card} needs a {want}")
    return prop


def _shell_thickness(ec: ElementCards, rows: np.ndarray, prop: Property, pid: int,
                     issues: Issues) -> np.ndarray:
    """Thickness of each shell (deck units): the corners T1.. (TFLAG 1: times PSHELL T),
    blank corners PSHELL T; corners that differ go to ``issues``."""
    corner = np.asarray(ec.corner_t, float)[rows]
    flag = np.asarray(ec.tflag)[rows]
    t_prop = np.nan if prop.section is None else prop.section
    t = np.where(np.isnan(corner), t_prop, np.where(flag[:, None] == 1, corner * t_prop, corner))
    if np.any(np.isnan(t)):
        eid = ec.eids[rows[np.nonzero(np.isnan(t).any(axis=1))[0][0]]]
        raise ValueError(f"{ec.card} {eid}: no thickness (PSHELL {pid} T blank and the "
                         f"element's T1.. blank)")
    uneven = ~np.isclose(t, t[:, :1], rtol=1e-12, atol=0.0).all(axis=1)
    for r in np.nonzero(uneven)[0]:
        issues.add(ec.card, "corner thicknesses T1.. differ: telewing's shell thickness is "
                   "constant over an element", ec.eids[rows[r]])
    if np.any(t[:, 0] <= 0.0):
        raise ValueError(f"{ec.card} {ec.eids[rows[np.argmin(t[:, 0])]]}: thickness must be > 0")
    return t[:, 0]


def parse_conm2(card: Card) -> tuple:
    """(EID, GRID, CID, mass, offset (3,), inertia tensor (3, 3)) of a CONM2, deck units.

    The tensor is Nastran's: ``[[I11, -I21, -I31], [-I21, I22, -I32], [-I31, -I32, I33]]``.
    """
    eid = card.int(1, "EID", minimum=1)
    g = card.int(2, "G", minimum=1)
    cid = card.int(3, "CID", 0, minimum=-1)
    m = card.real(4, "M")
    x = np.array([card.real(5 + k, f"X{k + 1}", 0.0) for k in range(3)])
    i11, i21, i22, i31, i32, i33 = (card.real(9 + k, f"I{n}", 0.0)
                                    for k, n in enumerate((11, 21, 22, 31, 32, 33)))
    inertia = np.array([[i11, -i21, -i31], [-i21, i22, -i32], [-i31, -i32, i33]])
    return eid, g, cid, m, x, inertia


def build_point_masses(records: Sequence[tuple], grid_ids: np.ndarray, basic: np.ndarray,
                       frames: Frames, units: UnitSystem, wtmass: float) -> PointMasses:
    """The CONM2 records as point masses in SI (global axes), mass and inertia times WTMASS.

    CID = 0: offset and inertia in the basic system; CID > 0: in that CORD2R (rotated to
    basic: ``d = R x``, ``J = R J' R^T``); CID = -1: X1-X3 are the basic coordinates of the
    centre of gravity and the inertia is in basic axes.
    """
    n = len(records)
    eids = np.array([r[0] for r in records], np.int64)
    nodes = node_indices(grid_ids, np.array([r[1] for r in records], np.int64),
                         "CONM2" if n == 0 else f"CONM2 {eids[0]}")
    offset = np.zeros((n, 3))
    inertia = np.zeros((n, 3, 3))
    for k, (eid, _, cid, _, x, j) in enumerate(records):
        if cid == -1:
            offset[k], inertia[k] = x - basic[nodes[k]], j
        else:
            r = frames.rotation(cid, f"CONM2 {eid}")
            offset[k], inertia[k] = r @ x, r @ j @ r.T
    mass = np.array([r[3] for r in records], float) * wtmass * units.mass_kg
    return PointMasses(nodes, mass, offset * units.length_m,
                       inertia * wtmass * units.inertia_kgm2, eids)

