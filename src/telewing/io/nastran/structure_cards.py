"""Structural cards of a deck (deck units): GRID (with the offset rod ends), CQUAD4 / CTRIA3 /
CHEXA / CPENTA / CROD, PSHELL / PSOLID / PROD, MAT1, SPC1 and MPC of a
:class:`~telewing.io.nastran.model.StructuralModel`."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...fem.kinds import element_kind
from ...fem.materials import IsotropicMaterial
from ...fem.mesh import ElementBlock
from .model import MPC_SID, NASTRAN_ELEMENTS, SPC_SID, StructuralModel
from .units import MM2_PER_M2, MM_PER_M, MPA_PER_PA, TMM3_PER_KGM3


@dataclass
class _Ids:
    """Running identification numbers of materials and properties."""

    materials: dict = field(default_factory=dict)
    properties: dict = field(default_factory=dict)

    def material(self, bdf, mat: IsotropicMaterial) -> int:
        if mat not in self.materials:
            mid = len(self.materials) + 1
            bdf.add_mat1(mid, mat.youngs_modulus_pa * MPA_PER_PA, None, mat.poisson_ratio,
                         rho=mat.density_kgm3 * TMM3_PER_KGM3,
                         comment=f"material {mat.name!r}: E [MPa], nu, rho [t/mm^3]")
            self.materials[mat] = mid
        return self.materials[mat]

    def prop(self, key, create) -> int:
        if key not in self.properties:
            pid = len(self.properties) + 1
            create(pid)
            self.properties[key] = pid
        return self.properties[key]


def _block_cards(bdf, ids: _Ids, block: ElementBlock, first_eid: int,
                 grid_ids: np.ndarray) -> int:
    """Element and property cards of one block (nodes as ``grid_ids``); returns the next
    element id."""
    mid = ids.material(bdf, block.material)
    conn = grid_ids[block.connectivity]
    card = NASTRAN_ELEMENTS[block.kind]
    if element_kind(block.kind).is_shell:
        t_mm = block.thickness_m * MM_PER_M
        for t in np.unique(t_mm):
            ids.prop(("PSHELL", mid, float(t)), lambda pid, t=t: bdf.add_pshell(
                pid, mid1=mid, t=float(t), mid2=mid, twelveIt3=1.0, mid3=mid, tst=5.0 / 6.0,
                comment=f"shell section {float(t):g} mm ({block.name})"))
        pids = [ids.properties[("PSHELL", mid, float(t))] for t in t_mm]
    elif block.kind == "rod2":
        a_mm2 = block.area_m2 * MM2_PER_M2
        for a in np.unique(a_mm2):
            ids.prop(("PROD", mid, float(a)), lambda pid, a=a: bdf.add_prod(
                pid, mid, float(a), j=0.0, comment=f"rod section {float(a):g} mm^2"))
        pids = [ids.properties[("PROD", mid, float(a))] for a in a_mm2]
    else:
        pid = ids.prop(("PSOLID", mid), lambda pid: bdf.add_psolid(
            pid, mid, comment=f"solid section ({block.name})"))
        pids = [pid] * block.n_elements
    add = {"CQUAD4": bdf.add_cquad4, "CTRIA3": bdf.add_ctria3, "CHEXA": bdf.add_chexa,
           "CPENTA": bdf.add_cpenta, "CROD": bdf.add_crod}[card]
    for e in range(block.n_elements):
        comment = f"{block.name} ({block.kind})" if e == 0 else ""
        add(first_eid + e, pids[e], [int(n) for n in conn[e]], comment=comment)
    return first_eid + block.n_elements


def _offset_grids(model: StructuralModel) -> tuple[np.ndarray, list[np.ndarray]]:
    """Offset rod ends: their (node, coordinates [m]) and each rod set's GRID ids (n_rods, 2)."""
    nodes_m = model.mesh.nodes_m
    first = model.first_offset_id
    extra: dict[tuple, int] = {}
    owner, coords, grid_ids = [], [], []
    for rs in model.rods:
        ids = model.node_grid_ids[rs.node_pairs]
        off = np.any(rs.ends_m != nodes_m[rs.node_pairs], axis=2)
        for r, end in zip(*np.nonzero(off), strict=True):
            node = int(rs.node_pairs[r, end])
            key = (node, *map(float, rs.ends_m[r, end]))
            if key not in extra:
                extra[key] = first + len(extra)
                owner.append(node)
                coords.append(rs.ends_m[r, end])
            ids[r, end] = extra[key]
        grid_ids.append(ids)
    table = np.zeros(len(owner), dtype=[("node", np.int64), ("xyz", float, 3)])
    if owner:
        table["node"], table["xyz"] = owner, coords
    return table, grid_ids


def _named_homogeneous(items, names, values_of, message: str):
    """``(item, name)`` pairs (missing names empty); ValueError(message) if an item's
    prescribed values are not all zero (the deck has no enforced motion)."""
    names = list(names) + [""] * len(items)
    for item, name in zip(items, names, strict=False):
        if np.any(values_of(item) != 0.0):
            raise ValueError(message)
        yield item, name


def _spc_cards(bdf, model: StructuralModel, n_offset: int) -> int:
    """SPC1 of the prescribed DOFs and of the rotations telewing does not have; returns the count
    of SPC1 cards."""
    node_of, comp_of = model.dofmap.node_of_dof()
    count = 0
    for p, name in _named_homogeneous(
            model.prescribed, model.prescribed_names, lambda p: p.values,
            "the deck has no enforced motion: prescribed values must be zero"):
        dofs = np.unique(p.dofs)
        mask = np.zeros(model.mesh.n_nodes, dtype=np.int64)  # bit c: component c prescribed
        np.bitwise_or.at(mask, node_of[dofs], np.left_shift(1, comp_of[dofs]))
        for i, bits in enumerate(np.unique(mask[mask > 0])):
            comps = "".join(str(c + 1) for c in range(6) if bits >> c & 1)
            grids = model.node_grid_ids[np.nonzero(mask == bits)[0]]
            bdf.add_spc1(SPC_SID, comps, [int(g) for g in grids], comment=name if i == 0 else "")
            count += 1
    index = model.dofmap.index
    used = index[:, 0] >= 0
    no_rotation = model.node_grid_ids[used & (index[:, 3] < 0)]
    unused = model.node_grid_ids[~used]
    offset = model.first_offset_id + np.arange(n_offset)
    if no_rotation.size or offset.size:
        bdf.add_spc1(SPC_SID, "456", [int(g) for g in np.concatenate([no_rotation, offset])],
                     comment="rotations telewing does not have (solid and rod nodes, offset "
                             "rod ends)")
        count += 1
    if unused.size:
        bdf.add_spc1(SPC_SID, "123456", [int(g) for g in unused],
                     comment="nodes without elements")
        count += 1
    return count


def _mpc_cards(bdf, model: StructuralModel, offsets) -> int:
    """One MPC per constraint row (slave first) and three per offset rod end; returns the count."""
    node_of, comp_of = model.dofmap.node_of_dof()
    count = 0
    for lc, name in _named_homogeneous(
            model.constraints, model.constraint_names, lambda lc: lc.rhs,
            "multipoint constraints of the deck must be homogeneous (rhs = 0)"):
        mat = lc.matrix.tocsr()
        mat.sum_duplicates()
        for r in range(lc.n_rows):
            cols = mat.indices[mat.indptr[r]:mat.indptr[r + 1]]
            vals = mat.data[mat.indptr[r]:mat.indptr[r + 1]]
            keep = vals != 0.0
            cols, vals = cols[keep], vals[keep]
            s = int(lc.slave_dofs[r])
            order = np.r_[np.nonzero(cols == s)[0], np.nonzero(cols != s)[0]]
            if cols[order[0]] != s:
                raise ValueError(f"constraint row {r}: slave DOF {s} has no coefficient")
            bdf.add_mpc(MPC_SID, [int(model.node_grid_ids[node_of[c]]) for c in cols[order]],
                        [int(comp_of[c]) + 1 for c in cols[order]],
                        [float(v) for v in vals[order]], comment=name if r == 0 else "")
            count += 1
    first = model.first_offset_id
    for k, node in enumerate(offsets["node"]):
        for c in (1, 2, 3):
            bdf.add_mpc(MPC_SID, [first + k, int(model.node_grid_ids[node])], [c, c], [1.0, -1.0],
                        comment=("offset rod ends: translations of the end GRID equal those of "
                                 "the node it is attached to") if k == 0 and c == 1 else "")
            count += 1
    return count


def add_structure(bdf, model: StructuralModel, elements: bool = True) -> dict[str, int]:
    """Add the structural cards of ``model`` to a pyNastran ``BDF`` (deck units).

    Parameters
    ----------
    bdf : pyNastran.bdf.bdf.BDF
    model : StructuralModel
    elements : bool
        Write the element, property and material cards (default). False writes the GRIDs,
        SPC1 and MPC cards only: the stiffness and mass then come as assembled matrices
        (:mod:`.matrices`), so the model must have no rods of its own (they are in the
        stiffness matrix).

    Returns
    -------
    dict
        Card counts: ``grids``, ``offset_grids``, ``elements``, ``rods``, ``spc1``, ``mpc``.
    """
    if not elements and model.rods:
        raise ValueError("a model without element cards has no rods: their stiffness belongs "
                         "to the assembled matrix (leave StructuralModel.rods empty)")
    for rs in model.rods:
        if np.any(model.dofmap.index[rs.node_pairs.ravel(), :3] < 0):
            raise ValueError(f"rod set {rs.name!r} connects a node without translations")
    nodes_mm = model.mesh.nodes_m * MM_PER_M
    default_ids = model.grid_ids is None
    first_comment = ("telewing node i is GRID i + 1 [mm]" if default_ids
                     else "telewing's nodes, renumbered (StructuralModel.grid_ids) [mm]")
    for i, xyz in enumerate(nodes_mm):
        bdf.add_grid(int(model.node_grid_ids[i]), [float(v) for v in xyz],
                     comment=first_comment if i == 0 else "")
    offsets, rod_grids = _offset_grids(model)
    for k, xyz in enumerate(offsets["xyz"] * MM_PER_M):
        bdf.add_grid(model.first_offset_id + k, [float(v) for v in xyz],
                     comment="offset rod ends (x + h n), tied to their nodes by MPC"
                     if k == 0 else "")
    ids = _Ids()
    eid = 1
    if elements:
        for block in model.mesh.blocks:
            eid = _block_cards(bdf, ids, block, eid, model.node_grid_ids)
    n_continuum = eid - 1
    for rs, grids in zip(model.rods, rod_grids, strict=True):
        mid = ids.material(bdf, rs.material)
        for e in range(rs.n_rods):
            a = float(rs.area_m2[e] * MM2_PER_M2)
            pid = ids.prop(("PROD", mid, a), lambda pid, a=a, mid=mid: bdf.add_prod(
                pid, mid, a, j=0.0, comment=f"rod section {a:g} mm^2 (axial only)"))
            bdf.add_crod(eid, pid, [int(g) for g in grids[e]],
                         comment=rs.name if e == 0 else "")
            eid += 1
    n_spc = _spc_cards(bdf, model, offsets.size)
    n_mpc = _mpc_cards(bdf, model, offsets)
    return {"grids": model.mesh.n_nodes + offsets.size, "offset_grids": int(offsets.size),
            "elements": eid - 1, "rods": eid - 1 - n_continuum, "spc1": n_spc, "mpc": n_mpc}
