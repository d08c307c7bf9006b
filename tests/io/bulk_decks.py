"""Small Nastran bulk data decks for the reader's tests (free-field cards, every float written
with all its digits), the SI values of the unit systems from their definitions, and telewing's
own decks written and read back."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import scipy.sparse.linalg as spla

from telewing.io.nastran import add_set_cards, build_bdf, deck_text, read_bulk_data

#: SI value of one deck unit, from the definitions (NIST SP 811, appendix B): inch = 0.0254 m,
#: pound-force = 4.4482216152605 N; the US mass unit lbf s^2/in and the psi follow.
INCH_M = 0.0254
LBF_N = 4.4482216152605
#: (length, mass, time, force, stress) of each system [m, kg, s, N, Pa].
UNITS_SI = {
    "m-kg-s-N-Pa": (1.0, 1.0, 1.0, 1.0, 1.0),
    "mm-t-s-N-MPa": (1e-3, 1e3, 1.0, 1.0, 1e6),
    "mm-kg-ms-kN-GPa": (1e-3, 1.0, 1e-3, 1e3, 1e9),
    "in-lbf-s": (INCH_M, 175.12683524647636, 1.0, LBF_N, 6894.757293168361),
}


def field(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float | np.floating):
        return repr(float(v))
    return str(v)


def card(name: str, *fields) -> str:
    """One card in free field: the name and 8 fields on the first line, 8 per continuation."""
    values = [field(v) for v in fields]
    lines = [",".join([name, *values[:8]])]
    for k in range(8, len(values), 8):
        lines.append(",".join(["", *values[k:k + 8]]))
    return "\n".join(lines)


def write_deck(path: Path, cards, executive: bool = True) -> Path:
    """A deck file: SOL 103 and a case control (ignored by the reader), then the bulk data."""
    head = ["SOL 103", "CEND", "TITLE = test", "SPC = 1", "BEGIN BULK"] if executive else []
    path.write_text("\n".join([*head, *cards, "ENDDATA", ""]))
    return path


def plate_cards(units: str, geometry_units: str = "m-kg-s-N-Pa", nx: int = 4,
                ny: int = 2) -> list[str]:
    """A clamped aluminium plate (CQUAD4, PSHELL, MAT1, SPC1 set 1 on x = 0), a CROD stiffener
    along its far edge and a CONM2 with offset and inertia at the free corner, in ``units``.

    The plate is 0.25 m x 0.125 m x 2^-9 m in SI geometry (exact binary fractions, exact in mm
    too) or 8 in x 4 in x 0.078125 in in inch geometry: its coordinates and thickness are
    written as ``value * (L_geometry / L_units)``, the reader multiplies by ``L_units``, so a deck
    in the geometry's own system and one in ``units`` give the same SI coordinates to the bit
    (the tests check it) and the comparison of the decks sees the reader's unit factors, not
    the round-off of the input. Material, section, mass and inertia are converted from SI with
    :data:`UNITS_SI`.
    """
    length, mass, _, _, stress = UNITS_SI["m-kg-s-N-Pa" if units == "SI" else units]
    scale = UNITS_SI[geometry_units][0] / length
    size = (0.25, 0.125, 2.0**-9) if geometry_units != "in-lbf-s" else (8.0, 4.0, 0.078125)
    density = mass / length**3
    xs, ys = np.linspace(0.0, size[0], nx + 1) * scale, np.linspace(0.0, size[1], ny + 1) * scale
    out = []
    gid = lambda i, j: 1 + i + j * (nx + 1)  # noqa: E731
    for j, y in enumerate(ys):
        for i, x in enumerate(xs):
            out.append(card("GRID", gid(i, j), None, x, y, 0.0))
    eid = 1
    for j in range(ny):
        for i in range(nx):
            out.append(card("CQUAD4", eid, 1, gid(i, j), gid(i + 1, j), gid(i + 1, j + 1),
                            gid(i, j + 1)))
            eid += 1
    for i in range(nx):
        out.append(card("CROD", 100 + i, 2, gid(i, ny), gid(i + 1, ny)))
    inertia = 1.0 / (mass * length**2)
    out += [card("PSHELL", 1, 1, size[2] * scale, 1, None, 1),
            card("PROD", 2, 1, 4e-5 / length**2),
            card("MAT1", 1, 71e9 / stress, None, 0.33, 2800.0 / density),
            card("SPC1", 1, 123456, *[gid(0, j) for j in range(ny + 1)]),
            card("CONM2", 200, gid(nx, ny), 0, 0.05 / mass, 0.01 / length, 0.0,
                 0.005 / length, None, 2e-5 * inertia, 1e-6 * inertia, 3e-5 * inertia, 0.0,
                 0.0, 4e-5 * inertia)]
    return out


# ------------------------------------------------------------------- telewing's decks, read back
def write_and_read(path: Path, model, n_modes: int, node_sets, face_sets):
    """A telewing :class:`~telewing.io.nastran.StructuralModel` through telewing's deck writer
    (with the SET1 / BSURF / BSURFS cards of the named sets) and back through the bulk data
    reader in the deck's units (mm-t-s-N-MPa); the EIGRL of the deck is dropped, with the
    warning of ``ignore=``. Returns (BulkModel, WrittenSets)."""
    bdf, _ = build_bdf(model, n_modes)
    written = add_set_cards(bdf, model, node_sets, face_sets)
    path.write_text(deck_text(bdf, ["units: mm, t, s, N, MPa"]))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        bulk = read_bulk_data(path, "mm-t-s-N-MPa", ignore=("EIGRL",))
    assert [str(w.message) for w in caught] == ["read_bulk_data: dropped 1 EIGRL (10)"]
    return bulk, written


def dof_permutation(dofmap, grid_ids, bulk, bulk_dofmap) -> np.ndarray:
    """For every DOF of ``dofmap`` (nodes numbered as GRIDs ``grid_ids``) the DOF of the read-back
    model with the same GRID id and component, shape (n_dofs,)."""
    node, comp = dofmap.node_of_dof()
    out = bulk_dofmap.index[bulk.node_index(grid_ids[node]), comp]
    assert np.all(out >= 0)
    return out


def relative_difference(a, b) -> float:
    """Relative Frobenius difference |a - b| / |b| of two sparse matrices."""
    return float(spla.norm(a - b) / spla.norm(b))
