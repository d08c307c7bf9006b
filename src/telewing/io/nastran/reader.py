"""A deck read back into telewing's terms (SI units): the structural cards that
:func:`~telewing.io.nastran.structure_cards.add_structure` writes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...fem.constraints import LinearConstraints, Prescribed
from ...fem.dofs import DofMap
from ...fem.kinds import element_kind
from ...fem.materials import IsotropicMaterial
from ...fem.mesh import ElementBlock, Mesh
from .deck import _bdf_class
from .model import MPC_SID, NASTRAN_ELEMENTS, SPC_SID
from .units import MM2_PER_M2, MM_PER_M, MPA_PER_PA, TMM3_PER_KGM3


@dataclass(frozen=True)
class DeckStructure:
    """The structure of a deck read back into telewing's terms (SI units).

    Attributes
    ----------
    mesh : Mesh
        Every GRID as a node (in increasing GRID id order) [m], one block per (element card,
        property) with its MAT1 material, PSHELL thickness or PROD area.
    grid_ids : int ndarray, shape (n_nodes,)
        GRID id of each node.
    spc : list of (int ndarray, tuple of int)
        SPC1 entries of the selected SPC set: (nodes, components 0..5).
    mpc : list of list of (int, int, float)
        MPC equations of the selected MPC set: terms (node, component 0..5, coefficient), the
        dependent term first.
    """

    mesh: Mesh
    grid_ids: np.ndarray
    spc: list
    mpc: list

    def supports(self, dofmap: DofMap) -> tuple[Prescribed, LinearConstraints]:
        """telewing constraints on ``dofmap``: the SPCs of existing DOFs, the MPC rows.

        SPCs on DOFs telewing does not have (rotations of solid and rod nodes) are dropped.
        """
        import scipy.sparse as sp

        dofs = []
        for nodes, comps in self.spc:
            idx = dofmap.index[np.asarray(nodes)[:, None], np.asarray(comps)[None, :]].ravel()
            dofs.append(idx[idx >= 0])
        dofs = np.unique(np.concatenate(dofs)) if dofs else np.zeros(0, np.int64)
        rows, cols, vals, slaves = [], [], [], []
        for r, terms in enumerate(self.mpc):
            for node, comp, coef in terms:
                rows.append(r)
                cols.append(int(dofmap.dofs([node], [comp])[0]))
                vals.append(coef)
            slaves.append(int(dofmap.dofs([terms[0][0]], [terms[0][1]])[0]))
        mat = sp.csr_matrix((vals, (rows, cols)), shape=(len(self.mpc), dofmap.n_dofs))
        return (Prescribed(dofs, np.zeros(dofs.size)),
                LinearConstraints(mat, np.asarray(slaves, dtype=np.int64)))


def read_deck_structure(path, spc_sid: int = SPC_SID, mpc_sid: int = MPC_SID) -> DeckStructure:
    """Read the structural cards of a deck (the subset :func:`add_structure` writes).

    Parameters
    ----------
    path : str or Path
        A Nastran bulk data file.
    spc_sid, mpc_sid : int
        SPC and MPC set ids to read.

    Returns
    -------
    DeckStructure
    """
    bdf = _bdf_class()(debug=None)
    bdf.read_bdf(str(path), xref=False)
    grid_ids = np.array(sorted(bdf.nodes), dtype=np.int64)
    index = {int(g): i for i, g in enumerate(grid_ids)}
    nodes_m = np.array([bdf.nodes[int(g)].xyz for g in grid_ids], dtype=float) / MM_PER_M
    materials = {mid: IsotropicMaterial(m.e / MPA_PER_PA, m.nu, m.rho / TMM3_PER_KGM3,
                                        f"MAT1 {mid}") for mid, m in bdf.materials.items()}
    kinds = {v: k for k, v in NASTRAN_ELEMENTS.items()}
    groups: dict[tuple, list] = {}
    for eid in sorted(bdf.elements):
        el = bdf.elements[eid]
        groups.setdefault((el.type, el.pid), []).append([index[int(n)] for n in el.nodes])
    blocks = []
    for (card, pid), conn in groups.items():
        prop = bdf.properties[pid]
        kind = kinds[card]
        mat = materials[prop.mid1 if prop.type == "PSHELL" else prop.mid]
        section = {}
        if element_kind(kind).is_shell:
            section["thickness_m"] = prop.t / MM_PER_M
        elif kind == "rod2":
            section["area_m2"] = prop.A / MM2_PER_M2
        blocks.append(ElementBlock(kind, np.asarray(conn), mat, name=f"{card} PID {pid}",
                                   **section))
    spc = [(np.array([index[int(n)] for n in c.nodes]), tuple(int(d) - 1 for d in c.components))
           for c in bdf.spcs.get(spc_sid, [])]
    mpc = [[(index[int(n)], int(c) - 1, float(v))
            for n, c, v in zip(card.nodes, card.components, card.coefficients, strict=True)]
           for card in bdf.mpcs.get(mpc_sid, [])]
    return DeckStructure(Mesh(nodes_m, tuple(blocks)), grid_ids, spc, mpc)
