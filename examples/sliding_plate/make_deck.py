"""Write ``plate_in_channel.bdf``: a flat plate whose solid root slides in a fixed channel
(docs/structure.md, "Example"). Units mm-t-s-N-MPa. Run ``python make_deck.py`` in this folder.

- Plate: CQUAD4 (PID 1), 2.5 mm aluminium, x in [0, 200] (chord, 10 elements), y in
  [-200, 300] (span, 25 elements), on z = 0. Its root y in [-200, 0] is embedded in the mid-plane
  of the slider (shared GRIDs), the rest sticks out of the channel.
- Slider: CHEXA (PID 2), aluminium, x in [0, 200], y in [-200, 0], z in [-3, 3]
  (10 x 10 x 2 elements).
- Channel: two steel jaws, CHEXA (PID 3), x in [0, 200], y in [-200, 0], z in [3, 13] and
  [-13, -3] (8 x 8 x 1 elements: non-matching with the slider), clamped at y = -200
  (SPC1 set 1, components 123).
- Contact: the slider's top faces (BSURFS 11) against the upper jaw's lower faces (BSURFS 12),
  its bottom faces (BSURFS 13) against the lower jaw's upper faces (BSURFS 14).
- Supports of the slider: a guide, u_x = 0 on its mid-plane nodes at x = 100 mm (SPC1 set 1,
  component 1: no chordwise drift, no yaw), and the actuator, the mean u_y of its inner end
  face y = -200 mm is zero (MPC set 2).
- Load: PLOAD4 set 10, 1 kPa on the exposed plate (y > 0), along the shells' normal (+z).
- Node sets: SET1 20 the exposed plate's nodes (y >= 0, the focus), SET1 21 the slider's inner
  end face.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DECK = HERE / "plate_in_channel.bdf"

CHORD, SPAN_OUT, ROOT, HALF_T, JAW = 200.0, 300.0, 200.0, 3.0, 10.0
NX, NY_OUT, NY_ROOT = 10, 15, 10          # plate / slider elements
NJ = 8                                     # jaw elements in x and y
PLATE_T, PRESSURE_MPA = 2.5, 1.0e-3


def card(name: str, *fields) -> str:
    """One free-field card: the name and 8 fields, then 8 per continuation line."""
    text = ["" if v is None else repr(float(v)) if isinstance(v, float) else str(v)
            for v in fields]
    lines = [",".join([name, *text[:8]])]
    lines += [",".join(["", *text[k:k + 8]]) for k in range(8, len(text), 8)]
    return "\n".join(lines)


def grid_block(first_id: int, xs, ys, zs) -> np.ndarray:
    """GRID ids of a structured block of nodes, shape (nz, ny, nx)."""
    return first_id + np.arange(len(xs) * len(ys) * len(zs)).reshape(len(zs), len(ys), len(xs))


def hexes(ids: np.ndarray) -> np.ndarray:
    """CHEXA connectivity (G1-G4 at the lower z, counter-clockwise seen from +z; G5-G8 above)
    of a structured node block (nz, ny, nx), shape (n, 8)."""
    a = ids[:-1, :-1, :-1]
    b, c, d = ids[:-1, :-1, 1:], ids[:-1, 1:, 1:], ids[:-1, 1:, :-1]
    up = [ids[1:, :-1, :-1], ids[1:, :-1, 1:], ids[1:, 1:, 1:], ids[1:, 1:, :-1]]
    return np.stack([a, b, c, d, *up], axis=-1).reshape(-1, 8)


def main() -> Path:
    cards = []
    x = np.linspace(0.0, CHORD, NX + 1)
    y = np.linspace(-ROOT, SPAN_OUT, NY_ROOT + NY_OUT + 1)
    coords = {}
    # plate (z = 0): ids 1..
    plate = grid_block(1, x, y, [0.0])[0]
    for (j, i), g in np.ndenumerate(plate):
        coords[int(g)] = (x[i], y[j], 0.0)
    # slider: z = -3, 0, +3; its mid-plane nodes are the plate's
    y_root = y[: NY_ROOT + 1]
    slider = np.empty((3, NY_ROOT + 1, NX + 1), np.int64)
    slider[1] = plate[: NY_ROOT + 1]
    extra = grid_block(1001, x, y_root, [-HALF_T, HALF_T])
    slider[0], slider[2] = extra[0], extra[1]
    for k, z in ((0, -HALF_T), (2, HALF_T)):
        for (j, i), g in np.ndenumerate(slider[k]):
            coords[int(g)] = (x[i], y_root[j], z)
    # jaws
    xj, yj = np.linspace(0.0, CHORD, NJ + 1), np.linspace(-ROOT, 0.0, NJ + 1)
    jaws = {}
    for name, first, zs in (("upper", 2001, [HALF_T, HALF_T + JAW]),
                            ("lower", 3001, [-HALF_T - JAW, -HALF_T])):
        ids = grid_block(first, xj, yj, zs)
        jaws[name] = ids
        for (k, j, i), g in np.ndenumerate(ids):
            coords[int(g)] = (xj[i], yj[j], zs[k])
    for g in sorted(coords):
        cards.append(card("GRID", g, None, *(float(c) for c in coords[g])))
    # elements
    quads = np.stack([plate[:-1, :-1], plate[:-1, 1:], plate[1:, 1:], plate[1:, :-1]],
                     axis=-1).reshape(-1, 4)
    eid = 1
    plate_eids = np.arange(eid, eid + len(quads))
    for e, q in zip(plate_eids, quads, strict=True):
        cards.append(card("CQUAD4", int(e), 1, *map(int, q)))
    eid = 1001
    blocks = {"slider": (hexes(slider), 2)}
    blocks.update({name: (hexes(ids), 3) for name, ids in jaws.items()})
    eids = {}
    for name, (conn, pid) in blocks.items():
        eids[name] = np.arange(eid, eid + len(conn))
        for e, h in zip(eids[name], conn, strict=True):
            cards.append(card("CHEXA", int(e), pid, *map(int, h)))
        eid += 1000
    cards += [card("PSHELL", 1, 1, PLATE_T, 1, None, 1),
              card("PSOLID", 2, 1), card("PSOLID", 3, 2),
              card("MAT1", 1, 70000.0, None, 0.33, 2.7e-9),
              card("MAT1", 2, 210000.0, None, 0.3, 7.85e-9)]
    # contact faces: top (G5 G6 G7) and bottom (G1 G2 G3) of the hexes
    n_layer = NX * NY_ROOT
    s_conn, s_eid = blocks["slider"][0], eids["slider"]
    top, bottom = slice(n_layer, 2 * n_layer), slice(0, n_layer)
    faces = {11: (s_eid[top], s_conn[top][:, 4:7]),
             13: (s_eid[bottom], s_conn[bottom][:, 0:3]),
             12: (eids["upper"], blocks["upper"][0][:, 0:3]),
             14: (eids["lower"], blocks["lower"][0][:, 4:7])}
    for sid, (es, gs) in faces.items():
        fields = [v for e, g in zip(es, gs, strict=True) for v in (int(e), *map(int, g))]
        cards.append(card("BSURFS", sid, None, None, None, *fields))
    # supports
    clamp = np.concatenate([jaws["upper"][:, 0, :].ravel(), jaws["lower"][:, 0, :].ravel()])
    cards.append(card("SPC1", 1, 123, *map(int, clamp)))
    guide = slider[1, :, NX // 2]
    cards.append(card("SPC1", 1, 1, *map(int, guide)))
    end = slider[:, 0, :].ravel()
    dependent = int(slider[1, 0, NX // 2])
    terms = [dependent] + [int(g) for g in end if g != dependent]
    mpc = [2]
    for k, g in enumerate(terms):
        if k >= 2 and k % 2 == 0:
            mpc += [None, None]  # field 8 of a line and field 1 of the next
        mpc += [g, 2, 1.0]
    cards.append(card("MPC", *mpc))
    # load on the exposed plate
    exposed = plate_eids[NX * NY_ROOT:]
    cards.append(card("PLOAD4", 10, int(exposed[0]), PRESSURE_MPA, None, None, None, "THRU",
                      int(exposed[-1])))
    # node sets
    cards.append(card("SET1", 20, *map(int, plate[NY_ROOT:].ravel())))
    cards.append(card("SET1", 21, *map(int, end)))
    head = ["$ plate_in_channel.bdf: written by make_deck.py (units mm-t-s-N-MPa)",
            "SOL 101", "CEND", "SPC = 1", "MPC = 2", "LOAD = 10", "BEGIN BULK"]
    DECK.write_text("\n".join([*head, *cards, "ENDDATA", ""]))
    return DECK


if __name__ == "__main__":
    print(f"wrote {main()}")
