"""A user's Nastran bulk data deck as telewing's finite-element objects, SI units
(docs/bulk_data.md).

:func:`read_bulk_data` reads the bulk data of a deck (the executive and case control are skipped;
INCLUDE files are read) in the unit system the caller declares, and returns a :class:`BulkModel`:
the mesh (nodes in metres, one element block per element card and property), the GRID and
element ids, SET1 node sets, BSURF / BSURFS face sets, CONM2 point masses, the constraints and
loads by set id, and the CAERO5 / PAERO5 planform as plain data. The constraints and loads become
telewing's objects for a DOF map: :meth:`BulkModel.supports` (``Prescribed`` and
``LinearConstraints``, as :meth:`DeckStructure.supports
<telewing.io.nastran.reader.DeckStructure.supports>`) and :meth:`BulkModel.load_vector`.

Every card or field telewing cannot represent is reported at once in an
:class:`UnsupportedCardsError` (card, reason, ids); ``ignore=`` drops card types with a warning.
The card-by-card rules are in :mod:`.bulk_grids`, :mod:`.bulk_cards`, :mod:`.bulk_faces`,
:mod:`.bulk_constraints` and :mod:`.bulk_loads`; the lexing and the unit systems in
:mod:`.bulk_fields`.
"""

from __future__ import annotations

import functools
import logging
import warnings
from collections import defaultdict
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
import scipy.sparse as sp

from ...fem.constraints import LinearConstraints, Prescribed
from ...fem.dofs import DofMap, build_dof_map
from ...fem.mesh import Mesh
from ...fem.point_masses import PointMasses, format_ids, point_mass_matrix
from ...geometry.sets import FaceSet
from . import bulk_cards as cards_
from . import bulk_constraints as bc
from . import bulk_loads as bl
from .bulk_aero import AeroStrips, Paero5, read_aero
from .bulk_faces import ElementIndex, build_face_sets, face_nodes, split_faces
from .bulk_fields import (
    UNIT_ALIASES,
    UNIT_SYSTEMS,
    Card,
    Issues,
    UnitSystem,
    UnsupportedCardsError,
    expand_ids,
    read_cards,
    unit_system,
)
from .bulk_grids import Frames, GridTable, node_indices, parse_grids, resolve_frames

log = logging.getLogger(__name__)

#: The cards the reader takes (docs/bulk_data.md, "What is read").
SUPPORTED_CARDS = (
    "GRID", "GRDSET", "CORD2R", "CQUAD4", "CTRIA3", "CHEXA", "CPENTA", "CROD", "CONROD",
    "PSHELL", "PSOLID", "PROD", "MAT1", "CONM2", "SPC", "SPC1", "SPCADD", "MPC", "MPCADD",
    "RBE2", "RBE3", "FORCE", "MOMENT", "PLOAD4", "LOAD", "SET1", "BSURF", "BSURFS", "CAERO5",
    "PAERO5", "AEFACT", "PARAM")
#: Analysis set-up cards of a deck that telewing takes from its own settings instead (modes,
#: flutter conditions, spline); pass ``ignore=SOLUTION_CARDS`` to drop them (with a warning).
SOLUTION_CARDS = ("EIGRL", "EIGR", "EIGC", "AERO", "MKAERO1", "MKAERO2", "FLFACT", "FLUTTER",
                  "SPLINE1", "SPLINE2", "TABDMP1")
#: Why some common cards are not read (the others: not among :data:`SUPPORTED_CARDS`).
_REJECTED = {
    **dict.fromkeys(("CTETRA",), "telewing has no tetrahedral element"),
    **dict.fromkeys(("CPYRAM",), "telewing has no pyramid element"),
    **dict.fromkeys(("CQUAD8", "CTRIA6", "CQUAD", "CQUADR", "CTRIAR"),
                    "telewing's shells are CQUAD4 and CTRIA3 (corner nodes only)"),
    **dict.fromkeys(("CBAR", "CBEAM", "CBEND", "CTUBE"), "telewing has no beam element"),
    **dict.fromkeys(("CELAS1", "CELAS2", "CELAS3", "CELAS4", "CBUSH", "CBUSH1D", "CGAP",
                     "CDAMP1", "CDAMP2", "CVISC"), "telewing has no spring, damper or gap"),
    **dict.fromkeys(("CONM1", "CMASS1", "CMASS2", "CMASS3", "CMASS4"),
                    "point masses are read from CONM2 only"),
    **dict.fromkeys(("CORD2C", "CORD2S", "CORD1R", "CORD1C", "CORD1S"),
                    "coordinate systems are read from CORD2R only"),
    **dict.fromkeys(("MAT2", "MAT8", "MAT9", "PCOMP", "PCOMPG", "MATT1"),
                    "telewing's materials are isotropic (MAT1)"),
    **dict.fromkeys(("SPCD",), "no enforced motion as a load (SPC values are read)"),
    **dict.fromkeys(("GRAV", "RFORCE", "PLOAD", "PLOAD1", "PLOAD2", "FORCE1", "FORCE2",
                     "MOMENT1", "MOMENT2", "TEMP", "TEMPD"),
                    "loads are read from FORCE, MOMENT, PLOAD4 and LOAD only"),
    **dict.fromkeys(("RBAR", "RBE1", "RROD", "RSPLINE", "RTRPLT"),
                    "rigid elements are read from RBE2 and RBE3 only"),
    **dict.fromkeys(("SPOINT", "EPOINT"), "telewing has no scalar points"),
}


@dataclass(frozen=True, eq=False)
class BulkModel:
    """A bulk data deck in telewing's terms, SI units (docs/bulk_data.md).

    Attributes
    ----------
    mesh : Mesh
        Every GRID a node, in increasing GRID id order, basic coordinates [m]; one block per
        (element card, PID) (``name`` ``"CQUAD4 PID 3"``; CONROD per MID), rows in increasing
        element id; node sets ``"SET1 <id>"``.
    grid_ids : int ndarray, shape (n_nodes,)
        GRID id of each node.
    element_ids : tuple of int ndarray
        Element ids of each block's rows, shape (n_elements,) each.
    flipped : tuple of bool ndarray
        Per block, the solids whose two ends were swapped for a positive Jacobian (face
        numbers follow the deck's node order regardless: :func:`element_face_set`).
    face_sets : mapping of str to FaceSet
        ``"BSURF <id>"`` (shells, their own normal) and ``"BSURFS <id>"`` (solid faces,
        outward), faces in the order of the card.
    point_masses : PointMasses
        The CONM2 elements (labels: their EIDs), mass and inertia times WTMASS.
    constraints : BulkConstraints
    loads : BulkLoads
    aero : tuple of AeroStrips
        The CAERO5 cards, by EID.
    units : UnitSystem
        The deck's unit system (declared by the caller).
    wtmass : float
        PARAM WTMASS (1 when absent), applied to densities and point masses.
    """

    mesh: Mesh
    grid_ids: np.ndarray
    element_ids: tuple[np.ndarray, ...]
    flipped: tuple[np.ndarray, ...]
    face_sets: Mapping[str, FaceSet]
    point_masses: PointMasses
    constraints: bc.BulkConstraints
    loads: bl.BulkLoads
    aero: tuple[AeroStrips, ...]
    units: UnitSystem
    wtmass: float

    @functools.cached_property
    def element_index(self) -> ElementIndex:
        """Element id -> (block, row) of the mesh's elements."""
        return ElementIndex.of(self.element_ids)

    def node_index(self, grid_ids) -> np.ndarray:
        """Node indices of GRID ids, shape of ``grid_ids`` (ValueError for an unknown id)."""
        return node_indices(self.grid_ids, grid_ids, "node_index")

    def dof_map(self) -> DofMap:
        """telewing's DOF map of the mesh, plus all six DOFs of every GRID that no element uses
        but a CONM2, RBE2 or RBE3 names (a free grid point of Nastran).

        Returns
        -------
        DofMap
            Node-major numbering, as :func:`telewing.fem.dofs.build_dof_map`.
        """
        base = build_dof_map(self.mesh)
        active = base.index >= 0
        named = [self.point_masses.nodes]
        for _, gn, _, gm in self.constraints.rbe2:
            named += [np.r_[gn], gm]
        for e in self.constraints.rbe3:
            named += [np.r_[e.ref], e.nodes]
        nodes = np.unique(np.concatenate(named)) if named else np.zeros(0, np.int64)
        free = nodes[~active[nodes, 0]]
        if free.size == 0:
            return base
        active[free] = True
        index = np.full(active.shape, -1, np.int64)
        index[active] = np.arange(int(active.sum()))
        return DofMap(index, int(active.sum()))

    def supports(self, dofmap: DofMap, spc_id: int | None = None,
                 mpc_id: int | None = None) -> tuple[Prescribed, LinearConstraints]:
        """The constraints on ``dofmap``: GRID PS, SPC set ``spc_id`` (an SPCADD or an SPC /
        SPC1 set), MPC set ``mpc_id`` (MPCADD or MPC), every RBE2 and RBE3.

        Parameters
        ----------
        dofmap : DofMap
            :meth:`dof_map` (or :func:`~telewing.fem.dofs.build_dof_map` of the mesh).
        spc_id, mpc_id : int, optional
            The case control's SPC and MPC requests (None: no such set).

        Returns
        -------
        Prescribed
            DOFs [-] and values [m or rad].
        LinearConstraints
            One row per dependent DOF (docs/bulk_data.md, "Constraints").
        """
        return bc.bulk_supports(self.constraints, dofmap, self.mesh.nodes_m, self.grid_ids,
                                spc_id, mpc_id)

    def load_vector(self, dofmap: DofMap, load_id: int) -> np.ndarray:
        """The global force vector of load set ``load_id`` (a LOAD, or a FORCE / MOMENT /
        PLOAD4 set id) on ``dofmap``, shape (n_dofs,) [N, N m] (docs/bulk_data.md, "Loads")."""
        return bl.load_vector(self.mesh, dofmap, self.element_index, self.flipped,
                              self.grid_ids, self.loads, load_id)

    def point_mass_matrix(self, dofmap: DofMap) -> sp.csr_matrix:
        """The CONM2 masses on ``dofmap``, shape (n_dofs, n_dofs) [kg, kg m, kg m^2]; add it
        to the mass matrix of :func:`telewing.fem.assembly.assemble`
        (:func:`telewing.fem.point_masses.point_mass_matrix`)."""
        return point_mass_matrix(self.point_masses, dofmap)


def element_face_set(model: BulkModel, pairs) -> FaceSet:
    """Faces given by (element id, face number), with outward normals.

    Face numbers (docs/bulk_data.md, "Face numbering"): CHEXA S1..S6 and CPENTA S1..S5 of
    CalculiX / Abaqus on the deck's node order (S1 the face G1 G2 G3 (G4), S2 the opposite end,
    then the sides from G1 G2); CQUAD4 / CTRIA3 face 1 the element's own normal, face 2
    reversed.

    Parameters
    ----------
    model : BulkModel
    pairs : int array_like, shape (n, 2)
        (EID, face number) of each face.

    Returns
    -------
    FaceSet
        Quadrilaterals and triangles, each in the order of ``pairs``.
    """
    pairs = np.asarray(pairs, np.int64).reshape(-1, 2)
    blocks, rows = model.element_index.locate(pairs[:, 0], "element_face_set")
    nodes = np.full((pairs.shape[0], 4), -1, np.int64)
    for b in np.unique(blocks):
        sel = np.nonzero(blocks == b)[0]
        out = face_nodes(model.mesh, model.flipped, b, rows[sel], pairs[sel, 1],
                         f"element_face_set (element {int(pairs[sel[0], 0])})")
        nodes[sel, :out.shape[1]] = out
    quads, tris = split_faces(nodes)
    return FaceSet.from_faces(model.mesh.nodes_m, quads, tris)


# ---------------------------------------------------------------------------------- reading
def _check_ignore(ignore) -> tuple[str, ...]:
    if isinstance(ignore, str) or not isinstance(ignore, Iterable):
        raise TypeError(f"ignore must be a sequence of card names, got {ignore!r}")
    names = tuple(ignore)
    if not all(isinstance(n, str) and n.strip() for n in names):
        raise TypeError(f"ignore must be a sequence of card names, got {ignore!r}")
    return tuple(n.strip().upper() for n in names)


def _wtmass(params: list[Card]) -> float:
    """PARAM WTMASS (1.0 without it); the other PARAMs are not used."""
    values = {p.real(2, "V1") for p in params if p.ident == "WTMASS"}
    if len(values) > 1:
        raise ValueError(f"PARAM WTMASS given with different values: {sorted(values)}")
    w = values.pop() if values else 1.0
    if not w > 0.0:
        raise ValueError(f"PARAM WTMASS must be > 0, got {w}")
    return w


def read_bulk_data(path, units: str, *, ignore=()) -> BulkModel:
    """Read the bulk data of a Nastran deck into telewing's objects, SI units.

    Parameters
    ----------
    path : str or Path
        A whole deck (executive and case control are skipped) or bulk data alone; INCLUDE
        files are read.
    units : str
        The deck's consistent unit system, one of :data:`UNIT_SYSTEMS` (``"mm-t-s-N-MPa"``,
        ``"m-kg-s-N-Pa"`` alias ``"SI"``, ``"mm-kg-ms-kN-GPa"``, ``"in-lbf-s"``).
    ignore : sequence of str
        Card names to drop (each dropped type named in one :class:`UserWarning`), for example
        :data:`SOLUTION_CARDS`.

    Returns
    -------
    BulkModel

    Raises
    ------
    UnsupportedCardsError
        Cards or fields telewing cannot represent (all of them, by card, reason and ids).
    ValueError
        An unknown unit system (the message lists the allowed ones), a malformed card or a
        missing reference (the message names the card and its id).
    """
    system = unit_system(units)
    ignore = _check_ignore(ignore)
    by_name: dict[str, list[Card]] = defaultdict(list)
    for card in read_cards(path):
        by_name[card.name].append(card)
    dropped = {n: by_name.pop(n) for n in ignore if n in by_name}
    if dropped:
        warnings.warn("read_bulk_data: dropped " + "; ".join(
            f"{len(c)} {n} ({format_ids([x.ident for x in c])})" for n, c in dropped.items()),
            stacklevel=2)
    issues = Issues(SUPPORTED_CARDS)
    for name, cards in by_name.items():
        if name not in SUPPORTED_CARDS:
            for card in cards:
                issues.add(name, _REJECTED.get(name, "not a card telewing reads"), card.ident)
    parsed = _parse(by_name, system, issues)
    issues.raise_if_any()
    model = _build(parsed, system, issues)
    issues.raise_if_any()
    log.debug("%s (%s): %d GRID, %d elements in %d blocks, %d CONM2, %d face sets, %d node "
              "sets", path, system.name, model.mesh.n_nodes,
              sum(b.n_elements for b in model.mesh.blocks), len(model.mesh.blocks),
              model.point_masses.n_masses, len(model.face_sets), len(model.mesh.node_sets))
    return model


@dataclass
class _Parsed:
    """Stage one: every supported card's fields (no cross references resolved)."""

    wtmass: float
    grids: GridTable
    frames: Frames
    materials: dict
    properties: dict
    elements: list
    conm2: list
    constraint_cards: dict
    load_cards: dict
    sets: dict
    aero_cards: dict


def _unique(items, card: str) -> dict:
    out = {}
    for key, value in items:
        if key in out:
            raise ValueError(f"{card} {key} is defined more than once")
        out[key] = value
    return out


def _parse(by_name: Mapping[str, list[Card]], units: UnitSystem, issues: Issues) -> _Parsed:
    def get(name: str) -> list[Card]:
        return by_name.get(name, [])

    wtmass = _wtmass(get("PARAM"))
    grids = parse_grids(get("GRID"), get("GRDSET"), issues)
    frames = resolve_frames(get("CORD2R"))
    materials = _unique((cards_.parse_mat1(c, issues, units, wtmass) for c in get("MAT1")),
                        "MAT1")
    properties = _unique((cards_.parse_property(c, issues)
                          for n in ("PSHELL", "PSOLID", "PROD") for c in get(n)), "property")
    elements = []
    for name in cards_.ELEMENT_CARDS:
        ec = cards_.new_element_cards(name)
        for c in get(name):
            cards_.parse_element(c, ec, issues)
        elements.append(ec)
    constraint_cards = {
        "spc": [bc.parse_spc(c) for c in get("SPC")] + [bc.parse_spc1(c) for c in get("SPC1")],
        "spcadd": _unique((bc.parse_add(c) for c in get("SPCADD")), "SPCADD"),
        "mpc": [bc.parse_mpc(c) for c in get("MPC")],
        "mpcadd": _unique((bc.parse_add(c) for c in get("MPCADD")), "MPCADD"),
        "rbe2": [bc.parse_rbe2(c) for c in get("RBE2")],
        "rbe3": [r for r in (bc.parse_rbe3(c, issues) for c in get("RBE3")) if r is not None],
    }
    load_cards = {
        "FORCE": [bl.parse_force(c) for c in get("FORCE")],
        "MOMENT": [bl.parse_force(c) for c in get("MOMENT")],
        "PLOAD4": [bl.parse_pload4(c, issues) for c in get("PLOAD4")],
        "LOAD": _unique(((s, (f, p)) for s, f, p in (bl.parse_load(c) for c in get("LOAD"))),
                        "LOAD"),
    }
    sets = {"SET1": [], "BSURF": [], "BSURFS": []}
    for c in get("SET1"):
        if "SKIN" in c.fields[1:]:
            issues.add("SET1", "SKIN: telewing reads SET1 as a list of GRIDs", c.ident)
            continue
        sets["SET1"].append((c.int(1, "SID", minimum=1), expand_ids(c, c.tail(2), "IDs")))
    for c in get("BSURF"):
        sets["BSURF"].append((c.int(1, "ID", minimum=1), expand_ids(c, c.tail(2), "EIDs")))
    for c in get("BSURFS"):
        entries = [c.int(5 + k, "EID/G", minimum=1) for k in range(len(c.tail(5)))]
        if not entries or len(entries) % 4:
            raise ValueError(f"BSURFS {c.ident}: needs groups (EID, G1, G2, G3)")
        sets["BSURFS"].append((c.int(1, "ID", minimum=1), np.reshape(entries, (-1, 4))))
    _unique(((sid, None) for sid, _ in sets["SET1"]), "SET1")
    _unique(((sid, None) for name in ("BSURF", "BSURFS") for sid, _ in sets[name]),
            "BSURF / BSURFS")
    aero_cards = {n: get(n) for n in ("CAERO5", "PAERO5", "AEFACT")}
    return _Parsed(wtmass, grids, frames, materials, properties, elements,
                   [cards_.parse_conm2(c) for c in get("CONM2")], constraint_cards,
                   load_cards, sets, aero_cards)


def _build(p: _Parsed, units: UnitSystem, issues: Issues) -> BulkModel:
    grid_ids = p.grids.ids
    basic = p.grids.basic(p.frames)
    nodes_m = basic * units.length_m
    blocks = cards_.build_blocks(p.elements, p.properties, p.materials, grid_ids, nodes_m,
                                 units, issues)
    ids = [*blocks.element_ids, np.array([m[0] for m in p.conm2], np.int64),
           np.array([r[0] for r in p.constraint_cards["rbe2"]], np.int64),
           np.array([r[0] for r in p.constraint_cards["rbe3"]], np.int64)]
    all_ids = np.sort(np.concatenate(ids))
    if np.any(all_ids[1:] == all_ids[:-1]):
        raise ValueError(f"element id {int(all_ids[1:][all_ids[1:] == all_ids[:-1]][0])} is "
                         f"used twice (elements, CONM2, RBE2 and RBE3 share their ids)")
    node_sets = {}
    for sid, members in p.sets["SET1"]:
        known = np.isin(members, grid_ids)
        if not np.all(known):
            issues.add("SET1", "ids that are not GRIDs: telewing reads SET1 as node sets", sid)
            continue
        node_sets[f"SET1 {sid}"] = node_indices(grid_ids, members, f"SET1 {sid}")
    mesh = Mesh(nodes_m, blocks.blocks, node_sets)
    index = ElementIndex.of(blocks.element_ids)
    face_sets = build_face_sets(p.sets, mesh, index, blocks.flipped, grid_ids)
    masses = cards_.build_point_masses(p.conm2, grid_ids, basic, p.frames, units, p.wtmass)
    return BulkModel(
        mesh=mesh, grid_ids=grid_ids, element_ids=blocks.element_ids, flipped=blocks.flipped,
        face_sets=MappingProxyType(face_sets), point_masses=masses,
        constraints=bc.build_constraints(p.constraint_cards, p.grids.ps, grid_ids, units),
        loads=bl.build_loads(p.load_cards, p.frames, mesh, index, grid_ids, units),
        aero=read_aero(p.aero_cards, p.frames, units), units=units, wtmass=p.wtmass)


__all__ = ["SOLUTION_CARDS", "SUPPORTED_CARDS", "UNIT_ALIASES", "UNIT_SYSTEMS", "AeroStrips",
           "BulkModel", "Paero5", "UnsupportedCardsError", "element_face_set", "read_bulk_data"]
