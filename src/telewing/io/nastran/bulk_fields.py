"""The bulk data of a Nastran deck as cards of typed fields, the unit systems the reader knows,
and the report of what telewing cannot represent (docs/bulk_data.md).

pyNastran (through :func:`~telewing.io.nastran.deck.import_pynastran`) splits the file into its
sections, follows INCLUDE statements and cuts each card into its fields (small, large and free
field, continuations); it converts each field to an int, a float (``1.-3``, ``1.0D+3``), a
string or None (blank). Everything after that — defaults, checks, units, meaning — is
telewing's: no pyNastran card object is built. Why not pyNastran's cards (``BDF.read_bdf``
with cross-referencing), measured on the coarse wing's deck (20,418 cards, 2026-12-17): it is
no faster (0.67 s against 0.70 s for this reader, lexing included), it stops at the first card
it cannot cross-reference (a GRID in an undefined system: ``KeyError``) where a user needs
every problem of the deck in one report, and it accepts, as valid objects, what telewing's
elements cannot represent (CTETRA, CQUAD4 with ZOFFS, PSHELL with a bending material of its
own, GRID with CD): every field telewing reads would still have to be checked here, card by
card, which is most of this code (docs/bulk_data.md, "Why telewing interprets the cards").
"""

from __future__ import annotations

import math
import sys
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from ...fem.point_masses import format_ids
from .deck import _bdf_class, import_pynastran

_LEXER_MODULES = ("pyNastran.bdf.bdf_interface.pybdf", "pyNastran.bdf.bdf_interface.utils",
                  "pyNastran.bdf.bdf_interface.assign_type")


@dataclass(frozen=True)
class UnitSystem:
    """A consistent unit system of a deck: the SI value of one deck unit of each quantity.

    Attributes
    ----------
    name : str
    length_m, mass_kg, time_s, force_n, stress_pa : float
        SI value of the deck's unit of length, mass, time, force and stress. Consistency
        (``force = mass length / time^2``, ``stress = force / length^2``) is checked to 1e-12.
    """

    name: str
    length_m: float
    mass_kg: float
    time_s: float
    force_n: float
    stress_pa: float

    def __post_init__(self) -> None:
        force = self.mass_kg * self.length_m / self.time_s**2
        stress = self.force_n / self.length_m**2
        if not (math.isclose(force, self.force_n, rel_tol=1e-12)
                and math.isclose(stress, self.stress_pa, rel_tol=1e-12)):
            raise ValueError(f"unit system {self.name!r} is not consistent: mass x length / "
                             f"time^2 = {force:.12g} N, force / length^2 = {stress:.12g} Pa")

    @property
    def density_kgm3(self) -> float:
        """SI value of the deck's unit of mass density [kg/m^3]."""
        return self.mass_kg / self.length_m**3

    @property
    def area_m2(self) -> float:
        """SI value of the deck's unit of area [m^2]."""
        return self.length_m**2

    @property
    def moment_nm(self) -> float:
        """SI value of the deck's unit of moment [N m]."""
        return self.force_n * self.length_m

    @property
    def inertia_kgm2(self) -> float:
        """SI value of the deck's unit of mass moment of inertia [kg m^2]."""
        return self.mass_kg * self.length_m**2


_LBF_N = 4.4482216152605  # pound-force [N] (exact by definition)
_INCH_M = 0.0254
#: The unit systems of :func:`telewing.io.nastran.bulk.read_bulk_data` (docs/bulk_data.md,
#: "Units"); US: inch, lbf, s, mass in lbf s^2 / in (the "snail"), stress in psi.
UNIT_SYSTEMS: Mapping[str, UnitSystem] = MappingProxyType({u.name: u for u in (
    UnitSystem("mm-t-s-N-MPa", 1e-3, 1e3, 1.0, 1.0, 1e6),
    UnitSystem("m-kg-s-N-Pa", 1.0, 1.0, 1.0, 1.0, 1.0),
    UnitSystem("mm-kg-ms-kN-GPa", 1e-3, 1.0, 1e-3, 1e3, 1e9),
    UnitSystem("in-lbf-s", _INCH_M, _LBF_N / _INCH_M, 1.0, _LBF_N, _LBF_N / _INCH_M**2),
)})
#: Other names of the unit systems.
UNIT_ALIASES: Mapping[str, str] = MappingProxyType({"SI": "m-kg-s-N-Pa"})


def unit_system(name: str) -> UnitSystem:
    """The unit system of a name (:data:`UNIT_SYSTEMS` or an alias of :data:`UNIT_ALIASES`).

    Parameters
    ----------
    name : str
        For example ``"mm-t-s-N-MPa"`` or ``"SI"``.

    Returns
    -------
    UnitSystem
        The SI value of one deck unit of length, mass, time, force and stress.

    Raises
    ------
    ValueError
        If the name is unknown; the message lists the allowed names.
    """
    key = UNIT_ALIASES.get(name, name) if isinstance(name, str) else name
    try:
        return UNIT_SYSTEMS[key]
    except (KeyError, TypeError):
        allowed = [*UNIT_SYSTEMS, *(f"{a} (= {t})" for a, t in UNIT_ALIASES.items())]
        raise ValueError(f"unknown unit system {name!r}; allowed: {', '.join(allowed)}") \
            from None


class UnsupportedCardsError(ValueError):
    """The deck has cards (or fields) telewing cannot represent.

    The message lists every card name with the reason and its ids (at most ten, then
    ``+N more``), the cards the reader takes, and the ``ignore=`` that would drop the card
    types it does not take; :attr:`cards` holds every id.

    Attributes
    ----------
    cards : dict of (str, str) to list of int or str
        (card name, reason) -> ids of the cards.
    """

    def __init__(self, cards: Mapping[tuple[str, str], list], supported: Iterable[str] = ()):
        self.cards = {k: list(v) for k, v in cards.items()}
        supported = tuple(supported)
        lines = [f"  {card} ({reason}): {format_ids(ids)}"
                 for (card, reason), ids in self.cards.items()]
        foreign = [c for c in dict.fromkeys(c for c, _ in self.cards) if c not in supported]
        text = ("the bulk data has cards telewing cannot represent (docs/bulk_data.md, 'What "
                "is read'):\n" + "\n".join(lines))
        if supported:
            text += f"\ntelewing reads: {', '.join(supported)}"
        if foreign:
            text += (f"\npass ignore=({', '.join(repr(c) for c in foreign)},) to drop the card "
                     f"types it does not read (with a warning)")
        super().__init__(text)


@dataclass
class Issues:
    """Unsupported cards and fields, collected while reading (raised at once).

    Attributes
    ----------
    supported : tuple of str
        The cards the reader takes (named in the error).
    found : dict of (str, str) to list
        (card, reason) -> ids.
    """

    supported: tuple[str, ...] = ()
    found: dict = field(default_factory=dict)

    def add(self, card: str, reason: str, ident) -> None:
        self.found.setdefault((card, reason), []).append(ident)

    def raise_if_any(self) -> None:
        if self.found:
            raise UnsupportedCardsError(self.found, self.supported)


#: Marks a required field of :meth:`Card.int` and :meth:`Card.real`.
REQUIRED = object()


@dataclass(frozen=True)
class Card:
    """One bulk data card: its name and typed fields.

    Attributes
    ----------
    name : str
        Card name (``"GRID"``; large-field ``*`` removed).
    fields : tuple
        Fields 1, 2, ... of the card (field 0, the name, left out): int, float, str (upper
        case) or None for a blank field.
    """

    name: str
    fields: tuple

    @property
    def ident(self):
        """Field 1, the card's id (EID, PID, MID, SID, GRID id; the name of a PARAM)."""
        return self.fields[0] if self.fields else None

    def _value(self, i: int):
        return self.fields[i - 1] if 0 < i <= len(self.fields) else None

    def _fail(self, i: int, what: str, expected: str, value) -> ValueError:
        return ValueError(f"{self.name} {self.ident}: field {i} ({what}) must be {expected}, "
                          f"got {value!r}")

    def int(self, i: int, what: str, default=REQUIRED, *, minimum: int | None = None):
        """Integer field ``i`` (``fields[i - 1]``, Nastran's field ``i + 1``: field 1 is the
        card's name); a blank field gives ``default`` (an error when the field is required)."""
        v = self._value(i)
        if v is None:
            if default is REQUIRED:
                raise self._fail(i, what, "an integer", v)
            return default
        if isinstance(v, bool) or not isinstance(v, int) \
                or (minimum is not None and v < minimum):
            raise self._fail(i, what, "an integer" + (f" >= {minimum}" if minimum is not None
                                                      else ""), v)
        return v

    def real(self, i: int, what: str, default=REQUIRED):
        """Real field ``i``; an integer is taken as a real (Nastran would require a '.'), a
        blank field gives ``default`` (an error when the field is required)."""
        v = self._value(i)
        if v is None:
            if default is REQUIRED:
                raise self._fail(i, what, "a real number", v)
            return default if default is None else float(default)
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise self._fail(i, what, "a real number", v)
        return float(v)

    def components(self, i: int, what: str, *, blank: bool = False) -> tuple[int, ...]:
        """Component digits of field ``i`` (``123456``) as sorted 0-based components; a blank
        (or 0) field gives ``()`` when ``blank`` is allowed."""
        v = self._value(i)
        if v is None or v == 0:
            if blank:
                return ()
            raise self._fail(i, what, "distinct digits 1-6", v)
        digits = str(v) if isinstance(v, int) and v > 0 else ""
        if not digits or not set(digits) <= set("123456") or len(set(digits)) != len(digits):
            raise self._fail(i, what, "distinct digits 1-6", v)
        return tuple(sorted(int(d) - 1 for d in digits))

    def raw(self, i: int):
        """Field ``i`` as read (int, float, str or None)."""
        return self._value(i)

    def tail(self, start: int) -> list:
        """Fields ``start``, ``start + 1``, ... to the end, trailing blanks removed."""
        out = list(self.fields[start - 1:])
        while out and out[-1] is None:
            out.pop()
        return out


def expand_ids(card: Card, values: Iterable, what: str) -> list[int]:
    """Integers of a list field with ``THRU`` (``1 THRU 5``) and ``BY`` (``1 THRU 9 BY 2``)
    ranges; blanks are skipped."""
    items = [v for v in values if v is not None]
    out: list[int] = []
    i = 0
    while i < len(items):
        v = items[i]
        if v == "THRU":
            if not out or i + 1 >= len(items) or not isinstance(items[i + 1], int):
                raise ValueError(f"{card.name} {card.ident}: {what}: THRU needs an integer on "
                                 f"both sides")
            stop, step = items[i + 1], 1
            i += 2
            if i + 1 < len(items) and items[i] == "BY":
                step = items[i + 1]
                i += 2
            if not isinstance(step, int) or step <= 0 or stop < out[-1]:
                raise ValueError(f"{card.name} {card.ident}: {what}: bad THRU range "
                                 f"{out[-1]} THRU {stop} BY {step}")
            out.extend(range(out[-1] + step, stop + 1, step))
            continue
        if not isinstance(v, int) or v <= 0:
            raise ValueError(f"{card.name} {card.ident}: {what}: {v!r} is not a positive "
                             f"integer (nor THRU / BY)")
        out.append(v)
        i += 1
    return out


def read_cards(path) -> list[Card]:
    """The bulk data cards of a deck (executive and case control skipped, INCLUDEs read).

    Parameters
    ----------
    path : str or Path
        Nastran input file: a whole deck (with ``BEGIN BULK``) or bulk data only.

    Returns
    -------
    list of Card
        In the order of the file (ENDDATA ends the bulk data).
    """
    bdf = _bdf_class()(debug=None)
    pybdf = import_pynastran(_LEXER_MODULES[0])
    import_pynastran(*_LEXER_MODULES[1:])
    to_fields = sys.modules[_LEXER_MODULES[1]].to_fields
    interpret = sys.modules[_LEXER_MODULES[2]].interpret_value
    lines = pybdf.BDFInputPy(True, False, "utf-8", consider_superelements=False,
                             log=bdf.log, debug=None)
    bulk, ilines = lines.get_lines(str(path), punch=None, make_ilines=True)[3:5]
    cards_list, cards_dict, _ = bdf.get_bdf_cards(bulk, ilines)
    cards_list = list(cards_list) + [[name, c[0], c[1], c[2]] for name, items in
                                     cards_dict.items() for c in items]
    out = []
    for name, _comment, card_lines, _where in cards_list:
        values = [interpret(v) for v in to_fields(card_lines, name)[1:]]
        while values and values[-1] is None:
            values.pop()
        out.append(Card(name.upper(), tuple(values)))
    return out
