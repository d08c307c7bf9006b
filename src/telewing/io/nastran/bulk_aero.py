"""CAERO5 / PAERO5 (piston-theory strips) of a bulk data deck as plain data, SI: the planform
of the aerodynamics (docs/bulk_data.md, "Aerodynamic strips")."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .bulk_fields import Card, UnitSystem
from .bulk_grids import Frames


@dataclass(frozen=True)
class Paero5:
    """A PAERO5 with its AEFACT lists (values as written: Mach numbers and angles in degrees,
    chordwise fractions).

    Attributes
    ----------
    pid : int
    nalpha, nxis, ntaus : int
    alpha, xis, taus : ndarray
        AEFACT LALPHA, LXIS, LTAUS values (empty when the id is blank or 0).
    caoc : ndarray
        CAOC1, CAOC2, ... (control surface chord fractions).
    """

    pid: int
    nalpha: int
    alpha: np.ndarray
    nxis: int
    xis: np.ndarray
    ntaus: int
    taus: np.ndarray
    caoc: np.ndarray


@dataclass(frozen=True)
class AeroStrips:
    """A CAERO5 (piston-theory strips) as plain data, SI, basic coordinates.

    Attributes
    ----------
    eid, pid : int
    corners_m : ndarray, shape (4, 3)
        Points 1, 2, 3, 4 [m]: 1 and 4 the leading edge at the two ends, 2 = 1 + X12 and
        3 = 4 + X43 along the x axis of CP.
    span_fractions : ndarray, shape (n_strips + 1,)
        Strip divisions from 0 (edge 1-2) to 1 (edge 4-3): ``NSPAN`` equal strips or the
        AEFACT LSPAN.
    theory : int
        NTHRY (0 piston theory, 1 Van Dyke, 2 Van Dyke with sweep).
    thickness : ndarray
        Values of AEFACT NTHICK (the thickness integrals) when such an AEFACT exists, else
        empty.
    paero : Paero5 or None
    """

    eid: int
    pid: int
    corners_m: np.ndarray
    span_fractions: np.ndarray
    theory: int
    thickness: np.ndarray
    paero: Paero5 | None

    @property
    def n_strips(self) -> int:
        return int(self.span_fractions.size - 1)


def read_aero(aero_cards: Mapping[str, Sequence[Card]], frames: Frames,
              units: UnitSystem) -> tuple[AeroStrips, ...]:
    """The CAERO5 cards (by EID) with their PAERO5 and AEFACT data.

    Parameters
    ----------
    aero_cards : mapping
        ``"CAERO5"``, ``"PAERO5"`` and ``"AEFACT"`` -> the cards.
    frames : Frames
        The deck's coordinate systems (CP of a CAERO5).
    units : UnitSystem

    Returns
    -------
    tuple of AeroStrips
    """
    aefacts = {}
    for c in aero_cards["AEFACT"]:
        sid = c.int(1, "SID", minimum=1)
        if sid in aefacts:
            raise ValueError(f"AEFACT {sid} is defined more than once")
        aefacts[sid] = np.array([c.real(i, f"D{i - 1}") for i in range(2, len(c.fields) + 1)])

    def aefact(card: Card, i: int, what: str) -> np.ndarray:
        sid = card.int(i, what, 0, minimum=0)
        if sid == 0:
            return np.zeros(0)
        if sid not in aefacts:
            raise ValueError(f"{card.name} {card.ident}: {what} = {sid} is not an AEFACT")
        return aefacts[sid]

    paeros = {}
    for c in aero_cards["PAERO5"]:
        pid = c.int(1, "PID", minimum=1)
        if pid in paeros:
            raise ValueError(f"PAERO5 {pid} is defined more than once")
        paeros[pid] = Paero5(pid, c.int(2, "NALPHA", 0), aefact(c, 3, "LALPHA"),
                             c.int(4, "NXIS", 0), aefact(c, 5, "LXIS"), c.int(6, "NTAUS", 0),
                             aefact(c, 7, "LTAUS"),
                             np.array([c.real(i, f"CAOC{i - 9}") for i in
                                       range(10, len(c.fields) + 1)]))
    out = []
    for c in sorted(aero_cards["CAERO5"], key=lambda c: c.ident):
        eid, pid = c.int(1, "EID", minimum=1), c.int(2, "PID", minimum=1)
        where = f"CAERO5 {eid}"
        cp = c.int(3, "CP", 0, minimum=0)
        nspan, lspan = c.int(4, "NSPAN", 0, minimum=0), c.int(5, "LSPAN", 0, minimum=0)
        if nspan > 0:
            fractions = np.linspace(0.0, 1.0, nspan + 1)
        elif lspan > 0:
            fractions = aefact(c, 5, "LSPAN")
        else:
            raise ValueError(f"{where}: NSPAN or LSPAN must be given")
        nthick = c.int(7, "NTHICK", 0, minimum=0)
        p1 = np.array([c.real(9 + k, "X1 Y1 Z1", 0.0) for k in range(3)])
        p4 = np.array([c.real(13 + k, "X4 Y4 Z4", 0.0) for k in range(3)])
        x12, x43 = c.real(12, "X12"), c.real(16, "X43", 0.0)
        local = np.array([p1, p1 + [x12, 0, 0], p4 + [x43, 0, 0], p4])
        corners = frames.points_to_basic(cp, local, where) * units.length_m
        out.append(AeroStrips(eid, pid, corners, fractions, c.int(6, "NTHRY", 0),
                              aefacts.get(nthick, np.zeros(0)), paeros.get(pid)))
    return tuple(out)
