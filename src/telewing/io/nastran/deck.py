"""The deck as a whole: the pyNastran ``BDF`` of a model (executive and case control, structure
with its point masses, modes, flutter) and its text in large fields, in either dialect (the
deck of a morph state and its atomic write: :mod:`.equivalent`; of a user's structure:
:mod:`.structure_deck`)."""

from __future__ import annotations

import importlib
import io
import sys
import threading
from collections.abc import Sequence

import numpy as np

from ...fem.kinds import ELEMENT_KINDS
from .flutter_cards import (
    EIGC_SID,
    NASTRAN95_MAX_LINES,
    NASTRAN95_MAX_LOOPS,
    add_flutter,
    add_flutter_nastran95,
    loop_alter,
)
from .matrices import g_set_rows, matrix_alter_statements
from .model import (
    EIGRL_SID,
    FLUTTER_SID,
    MPC_SID,
    SPC_SID,
    TABDMP_SID,
    FlutterDeck,
    StructuralModel,
)
from .structure_cards import add_structure
from .units import MM_PER_M, T_PER_KG, TMM2_PER_KGM2

#: How to get the optional Nastran writer (docs/nastran.md), as install.sh does it. pyNastran
#: 1.4.1, its latest release, declares ``numpy < 2`` and ``scipy < 2``, which would downgrade
#: numpy; the parts used here work with numpy 2, so it goes in without its dependency pins and
#: its three small pure-Python dependencies are named explicitly.
PYNASTRAN_INSTALL = ('pip install --no-deps pyNastran==1.4.1 "cpylog>=1.4" "docopt-ng>=0.9" '
                     '"colorama>=0.4"')

#: Deck dialects: MSC / NX Nastran SOL 145, or NASTRAN-95 APP AERO SOL 10 (docs/nastran.md).
DIALECTS = ("msc", "nastran95")
#: Element kinds the NASTRAN-95 dialect writes (NASTRAN-95 has no CHEXA / CPENTA / PSOLID):
#: those with :attr:`telewing.fem.kinds.ElementKind.nastran95`.
NASTRAN95_KINDS = tuple(name for name, k in ELEMENT_KINDS.items() if k.nastran95)

_PYNASTRAN_MODULES = ("pyNastran.bdf.bdf", "pyNastran.bdf.case_control_deck",
                      "pyNastran.bdf.field_writer_16")
_IMPORT_LOCK = threading.Lock()


def _in1d(ar1, ar2, assume_unique=False, invert=False):
    """``numpy.in1d`` as NumPy < 2.4 defines it: ``isin`` of the flattened first argument."""
    return np.isin(np.ravel(ar1), ar2, assume_unique=assume_unique, invert=invert)


def import_pynastran(*modules: str):
    """Import pyNastran modules; returns the last one.

    pyNastran 1.4.1's ``pyNastran.bdf.bdf`` runs ``in1d = np.in1d`` when it is imported, and
    NumPy 2.4 removed that alias of ``numpy.isin``. No code path avoids it (the import itself
    needs the name), so the alias is set on numpy only for the duration of the import and
    removed again: the module keeps its own global ``in1d``, which is how it calls the
    function later (``get_displacement_index*``, not used by telewing), so nothing else in
    the process sees a patched numpy. The other pyNastran modules that bind the alias (OP2
    results, GUI, converters) are imported the same way, by name (:mod:`telewing.io.mode_files`
    reads OP2 files through this function).

    Raises
    ------
    ImportError
        pyNastran cannot be imported; the message names the cause and the install command
        (:data:`PYNASTRAN_INSTALL`).
    """
    with _IMPORT_LOCK:  # the alias must not be removed while another thread imports
        alias = not hasattr(np, "in1d")
        if alias:
            np.in1d = _in1d  # noqa: NPY201 - for pyNastran's import only
        try:
            for name in modules:
                importlib.import_module(name)
        except (ImportError, AttributeError) as exc:
            # AttributeError: an installed pyNastran that binds another name numpy removed
            raise ImportError(
                f"pyNastran is not available ({exc}); install it with: {PYNASTRAN_INSTALL} "
                f"(--no-deps because pyNastran 1.4.1, its latest release, pins numpy < 2 and "
                f"would downgrade numpy; telewing uses it with numpy 2)") from None
        finally:
            if alias:
                del np.in1d  # noqa: NPY201
    return sys.modules[modules[-1]]


def _bdf_class():
    """pyNastran's ``BDF`` class (the modules the writer and the reader use are imported;
    :func:`import_pynastran`)."""
    import_pynastran(*_PYNASTRAN_MODULES)
    return sys.modules["pyNastran.bdf.bdf"].BDF


def pynastran_missing() -> str | None:
    """Why Nastran decks cannot be written in this environment, or None if they can.

    Returns
    -------
    str or None
        One line: the import error and the install command (:data:`PYNASTRAN_INSTALL`).
    """
    try:
        _bdf_class()
    except ImportError as exc:
        return str(exc)
    return None


def _check_dialect(dialect: str) -> None:
    if dialect not in DIALECTS:
        raise ValueError(f"dialect must be one of {DIALECTS}; got {dialect!r}")


def build_bdf(model: StructuralModel, n_modes: int, flutter: FlutterDeck | None = None,
              title: str = "telewing model", dialect: str = "msc",
              eigen_range_hz: tuple[float, float] | None = None, matrix_input: bool = False,
              eigen_method: str | None = None):
    """The pyNastran ``BDF`` of a structure, its modes and optionally its flutter deck.

    Parameters
    ----------
    model : StructuralModel
    n_modes : int
        Modes of the eigenvalue solution (EIGRL ND; for NASTRAN-95 EIGR FEER ND = 2 n_modes,
        or EIGR INV NE = 2 n_modes, ND = n_modes).
    flutter : FlutterDeck, optional
        With it the deck is SOL 145 (flutter), without it SOL 103 (modes); for NASTRAN-95
        APP AERO SOL 10 (K method) and APP DISP SOL 3.
    title : str
    dialect : {"msc", "nastran95"}
        MSC / NX Nastran (default) or NASTRAN-95 (:func:`_build_bdf_nastran95`; print it with
        ``deck_text(..., dialect="nastran95")``).
    eigen_range_hz : (float, float), optional
        NASTRAN-95 only: use its inverse power method (EIGR INV) on this frequency range [Hz]
        instead of FEER (the default, faster). Ignored by the MSC dialect (EIGRL).
    eigen_method : {"FEER", "INV", "GIV"}, optional
        NASTRAN-95 only: its eigenvalue method (default FEER, or INV when ``eigen_range_hz``
        is given). GIV (Givens, dense: small models with a non-singular mass) takes every root
        in ``eigen_range_hz`` and ``n_modes`` eigenvectors.
    matrix_input : bool
        NASTRAN-95 only: no element cards; the stiffness and mass are telewing's assembled
        matrices, read from a tape (:mod:`.matrices`: write it with
        :func:`~telewing.io.nastran.matrices.write_matrix_tape`, run with
        ``run_nastran95(..., tapes={15: path})``) by a rigid-format alter, without resequencing
        (``NASTRAN BANDIT = -1``).

    A NASTRAN-95 flutter deck with more than 100 K-method loops (density x Mach x k) carries
    the alter of :func:`~telewing.io.nastran.flutter_cards.loop_alter` and MAXLINES in its case
    control (docs/nastran.md, "More than 100 loops").

    The model's point masses (``StructuralModel.point_masses``) are CONM2 cards
    (:func:`add_point_masses`; MSC dialect only).

    Returns
    -------
    (BDF, dict)
        The model and its card counts (:func:`add_structure`, MSC: ``conm2``,
        :func:`add_flutter`).
    """
    _check_dialect(dialect)
    bdf = _bdf_class()(debug=None)
    if dialect == "nastran95":
        return _build_bdf_nastran95(bdf, model, n_modes, flutter, title, eigen_range_hz,
                                    matrix_input, eigen_method)
    if matrix_input or eigen_method is not None:
        raise ValueError("matrix_input and eigen_method are NASTRAN-95 options "
                         "(dialect='nastran95')")
    from pyNastran.bdf.case_control_deck import CaseControlDeck

    sol = 145 if flutter is not None else 103
    bdf.sol = sol
    bdf.executive_control_lines = [f"SOL {sol}", "CEND"]
    cases = [f"TITLE = {title}"[:72], "ECHO = NONE", "SUBCASE 1", f"  SPC = {SPC_SID}",
             f"  MPC = {MPC_SID}", f"  METHOD = {EIGRL_SID}"]
    if flutter is not None:
        cases.append(f"  FMETHOD = {FLUTTER_SID}")
        if flutter.structural_damping_g > 0.0:
            cases.append(f"  SDAMP = {TABDMP_SID}")
    else:
        cases.append("  DISPLACEMENT(PLOT) = ALL")
    bdf.case_control_deck = CaseControlDeck(cases)
    counts = add_structure(bdf, model)
    counts["conm2"] = add_point_masses(bdf, model, counts["elements"] + 1)
    bdf.add_eigrl(EIGRL_SID, nd=int(n_modes), norm="MASS",
                  comment="lowest modes, mass-normalised")
    bdf.add_param("COUPMASS", [1])
    if flutter is not None:
        counts.update(add_flutter(bdf, model, flutter))
    return bdf, counts


def _build_bdf_nastran95(bdf, model: StructuralModel, n_modes: int,
                         flutter: FlutterDeck | None, title: str,
                         eigen_range_hz: tuple[float, float] | None = None,
                         matrix_input: bool = False, eigen_method: str | None = None):
    """The NASTRAN-95 ``BDF``: the structure of :func:`add_structure` (shells and rods only;
    with ``matrix_input`` no element cards, any element kind, and the alter of
    :func:`~telewing.io.nastran.matrices.matrix_alter`, and DIAG 43 with FEER), EIGR instead of
    EIGRL (FEER, INV or GIV, :func:`_eigr_card`; mass normalised), PARAM COUPMASS (element
    decks), and the flutter cards of :func:`add_flutter_nastran95`. The executive and case
    control are kept as plain lines in ``bdf.executive_control_lines`` and
    ``bdf.case_control_lines`` (:func:`deck_text` prints them; pyNastran's case-control object
    is not used)."""
    if model.point_masses is not None and model.point_masses.n_masses:
        raise ValueError("the NASTRAN-95 dialect writes no point masses (CONM2); the model has "
                         f"{model.point_masses.n_masses}")
    kinds = {b.kind for b in model.mesh.blocks} - set(NASTRAN95_KINDS)
    if kinds and not matrix_input:
        raise ValueError(f"the NASTRAN-95 dialect writes shells and rods only; the model has "
                         f"{', '.join(sorted(kinds))} (NASTRAN-95 has no CHEXA / CPENTA / "
                         f"PSOLID; matrix_input=True gives telewing's assembled matrices)")
    if matrix_input:
        g_set_rows(model)  # the tape's limits: no rods, at most MAX_G_SET rows
    counts = add_structure(bdf, model, elements=not matrix_input)
    method = eigen_method or ("FEER" if eigen_range_hz is None else "INV")
    bdf.reject_cards.append(_eigr_card(method, n_modes, eigen_range_hz))
    if not matrix_input:
        bdf.add_param("COUPMASS", [1])
    if flutter is not None:
        counts.update(add_flutter_nastran95(bdf, model, flutter))
    app, sol = ("AERO", "10,0") if flutter is not None else ("DISP", "3,0")
    executive = ["ID    TELEWING,DECK", f"APP   {app}", f"SOL   {sol}", "TIME  600"]
    alters = loop_alter(counts.get("loops", 0))  # more than 100 K-method loops
    if matrix_input:
        # DIAG 43: FEER's older vector iteration (FEER3X), which does not save file positions:
        # the saved ones hold the block number in 16 bits, and the wing's factor takes more
        # than 65535 blocks ("I/O SUBSYSTEM ERROR 102 / 121 ... ON FILE PHIA"; docs/nastran.md)
        diag = ["DIAG  43"] if method == "FEER" else []
        executive = ["NASTRAN BANDIT=-1", *executive, *diag]
        alters = [*matrix_alter_statements(app), *alters]  # in the rigid format's order
    bdf.executive_control_lines = [*executive, *alters, *(["ENDALTER"] if alters else []),
                                   "CEND"]
    cases = [f"TITLE = {title}"[:72].upper(), "ECHO = NONE"]
    if counts.get("loops", 0) > NASTRAN95_MAX_LOOPS:
        cases.append(f"MAXLINES = {NASTRAN95_MAX_LINES}")
    if counts["spc1"]:
        cases.append(f"SPC = {SPC_SID}")
    if counts["mpc"]:
        cases.append(f"MPC = {MPC_SID}")
    cases.append(f"METHOD = {EIGRL_SID}")
    if flutter is not None:
        cases += [f"FMETHOD = {FLUTTER_SID}", f"CMETHOD = {EIGC_SID}"]
        if flutter.structural_damping_g > 0.0:
            cases.append(f"SDAMPING = {TABDMP_SID}")
    bdf.case_control_lines = cases
    bdf.case_control_deck = None
    return bdf, counts


def add_point_masses(bdf, model: StructuralModel, first_eid: int) -> int:
    """Add a CONM2 card per point mass of ``model`` (deck units); returns their count.

    CID = 0: the offset X1-X3 [mm] from the GRID to the centre of gravity and the inertia
    about the centre of gravity [t mm^2] in basic axes, as
    :class:`telewing.fem.point_masses.PointMasses` holds them; Nastran's I21, I31, I32 are
    minus the off-diagonal terms of that tensor (``[[I11, -I21, -I31], [-I21, I22, -I32],
    [-I31, -I32, I33]]``). The element ids are the masses' labels (a user's CONM2 EIDs) when
    they are distinct and all at least ``first_eid``, so that they clash with no element of the
    deck; otherwise they are numbered from ``first_eid`` and the comment names the labels
    (the order of the masses is kept either way).

    Parameters
    ----------
    bdf : pyNastran.bdf.bdf.BDF
    model : StructuralModel
        ``point_masses`` (None or empty: nothing is written).
    first_eid : int
        The lowest element id that no element of the deck has.

    Returns
    -------
    int
    """
    pm = model.point_masses
    if pm is None or pm.n_masses == 0:
        return 0
    labels = np.asarray(pm.labels, np.int64)
    keep = bool(labels.min() >= first_eid and np.unique(labels).size == labels.size)
    eids = labels if keep else first_eid + np.arange(pm.n_masses)
    grids = model.node_grid_ids[pm.nodes]
    offset_mm = pm.offset_m * MM_PER_M
    j = pm.inertia_kgm2 * TMM2_PER_KGM2
    comment = ("point masses (CONM2, CID 0): mass [t], offset X1-X3 [mm] from the GRID to "
               "the centre of gravity, inertia about it [t mm^2], basic axes; "
               + ("EIDs as in the source deck" if keep else
                  f"renumbered from {first_eid} (the source's EIDs "
                  f"{', '.join(map(str, labels[:6]))}{', ...' if labels.size > 6 else ''} are "
                  f"not all distinct and above the deck's element ids)"))
    for k in range(pm.n_masses):
        i = j[k]
        bdf.add_conm2(int(eids[k]), int(grids[k]), float(pm.mass_kg[k] * T_PER_KG), cid=0,
                      X=[float(v) for v in offset_mm[k]],
                      I=[float(v) for v in (i[0, 0], -i[1, 0], i[1, 1], -i[2, 0], -i[2, 1],
                                            i[2, 2])],
                      comment=comment if k == 0 else "")
    return int(pm.n_masses)


#: NASTRAN-95 eigenvalue methods the dialect writes (EIGR).
EIGEN_METHODS = ("FEER", "INV", "GIV")


def _eigr_card(method: str, n_modes: int,
               eigen_range_hz: tuple[float, float] | None) -> list:
    """The NASTRAN-95 EIGR card (mass normalisation) of ``method``.

    FEER from 0 Hz and INV on ``eigen_range_hz`` ask for twice the roots wanted: asked for
    exactly ``n_modes``, FEER missed one root of a repeated pair and (on a cantilever plate, 8
    asked) returned inaccurate roots, INV with NE = ``n_modes`` skipped the first torsion mode;
    with twice as many both found every root (docs/nastran.md). GIV (dense) takes every root in
    ``eigen_range_hz`` and ``n_modes`` vectors.
    """
    if method not in EIGEN_METHODS:
        raise ValueError(f"eigen_method must be one of {EIGEN_METHODS}; got {method!r}")
    if method == "FEER":
        fields = [0.0, None, None, 2 * int(n_modes)]
    else:
        if eigen_range_hz is None:
            raise ValueError(f"EIGR {method} needs eigen_range_hz")
        f1, f2 = (float(f) for f in eigen_range_hz)
        if not 0.0 <= f1 < f2:
            raise ValueError(f"eigen_range_hz must have 0 <= f1 < f2; got {eigen_range_hz}")
        fields = [f1, f2, 2 * int(n_modes), int(n_modes)] if method == "INV" \
            else [f1, f2, None, int(n_modes)]
    return ["EIGR", EIGRL_SID, method, *fields, None, None, "MASS"]


#: Card containers whose pyNastran 1.4 writers ignore the field size (always 8 characters,
#: about 7 significant digits); :func:`deck_text` prints them with pyNastran's large-field
#: printer instead, so that every card of the deck carries about 12 significant digits.
_SMALL_FIELD_ONLY = ("caeros", "paeros", "splines", "aefacts")
#: NASTRAN-95's input processor rejects these cards in large fields (FLFACT, SET1 and PAERO5:
#: "FORMAT ERROR" / "ILLEGAL DATA"; PARAM: "IMPROPER PARAM CARD"), so its deck prints them
#: in small fields; the other aerodynamic cards are printed in large fields as for MSC.
_NASTRAN95_SMALL = ("params", "flfacts", "sets", "paeros")
_NASTRAN95_LARGE = ("caeros", "splines", "aefacts")


def deck_text(bdf, header: Sequence[str] = (), dialect: str = "msc") -> str:
    """The deck as text: ``$`` header lines, then the bulk data of ``bdf`` in large fields.

    Parameters
    ----------
    bdf : pyNastran.bdf.bdf.BDF
    header : sequence of str
        Comment lines written first (each prefixed by ``$``).
    dialect : {"msc", "nastran95"}
        As ``bdf`` was built (:func:`build_bdf`). NASTRAN-95: the executive and case control of
        the build, the bulk data with a unique label on every continuation
        (:func:`label_continuations`), the header after BEGIN BULK.
    """
    _check_dialect(dialect)
    if dialect == "nastran95":
        return _deck_text_nastran95(bdf, header)

    buf = io.StringIO()
    _write_bulk(bdf, buf)
    buf.write("ENDDATA\n")
    lines = [f"$ {h}".rstrip() for h in header]
    return "\n".join(lines) + ("\n" if lines else "") + buf.getvalue()


def _write_bulk(bdf, buf, large=_SMALL_FIELD_ONLY, small=()) -> None:
    """pyNastran's large-field text of ``bdf`` (executive and case control, bulk data) into
    ``buf``; the cards of the containers ``large`` (default :data:`_SMALL_FIELD_ONLY`) and
    MKAERO1 printed by pyNastran's large-field printer at the end, those of ``small`` by its
    small-field printer after them; no ENDDATA."""
    from pyNastran.bdf.field_writer_8 import print_card_8
    from pyNastran.bdf.field_writer_16 import print_card_16

    held = {name: getattr(bdf, name) for name in (*large, *small)}
    mkaeros = bdf.mkaeros
    try:
        for name in held:
            setattr(bdf, name, {})
        bdf.mkaeros = []
        bdf.write_bdf(buf, size=16, is_double=False, enddata=False, close=False)
    finally:
        for name, cards in held.items():
            setattr(bdf, name, cards)
        bdf.mkaeros = mkaeros
    cards = [card for name in large for _, card in sorted(held[name].items())]
    cards += list(mkaeros)
    if cards:
        buf.write("$AERO (large field)\n")
        for card in cards:
            buf.write(card.comment + print_card_16(card.repr_fields()))
    cards = [card for name in small for _, card in sorted(held[name].items())]
    if cards:
        buf.write("$small field\n")
        for card in cards:
            buf.write(card.comment + print_card_8(card.repr_fields()))


def label_continuations(text: str, prefix: str = "C") -> str:
    """Bulk data with a unique label on every continuation, as NASTRAN-95 requires.

    pyNastran leaves field 10 of a continued card and field 1 of its continuation blank (``*``
    for a large-field continuation). Each continued physical line gets ``+`` / ``*`` and a
    unique seven-character label in columns 73-80 (``*`` when the next line is a large-field
    continuation), and the continuation the same label in columns 1-8. Empty continuations
    that end a card are dropped (empty ones inside a card are kept: they hold the positions of
    the fields after them), except that a large-field card keeps an even number of physical
    lines: each pair of them is one card image of fields 1-10, and NASTRAN-95 rejects a card
    that ends on the first half of an image (an MPC with an odd number of terms: "FORMAT ERROR
    ON BULK DATA CARD MPC"). Comment lines are cut to 80 columns.

    Parameters
    ----------
    text : str
        Bulk data lines (no executive or case control).
    prefix : str
        First character of the labels.

    Returns
    -------
    str
    """
    lines = text.splitlines()

    def is_card(line: str) -> bool:
        return bool(line) and not line.startswith("$")

    def is_cont(line: str) -> bool:
        return is_card(line) and line[0] in "*+ "

    # drop empty continuations that end a card (pyNastran's trailing blank fields); empty ones
    # inside a card keep the positions of the fields after them
    keep = [True] * len(lines)
    for i in range(len(lines) - 1, -1, -1):
        line = lines[i]
        following = next((j for j in range(i + 1, len(lines)) if keep[j]), None)
        ends = following is None or not is_cont(lines[following])
        if is_cont(line) and not line[8:].strip() and ends:
            keep[i] = False
    lines = _even_large_field_cards([line for line, k in zip(lines, keep, strict=True) if k],
                                    is_card, is_cont)
    out: list[str] = []
    count = 0
    last = None  # index in out of the last physical card line
    for line in lines:
        if line.startswith("$"):
            out.append(line[:80].rstrip())
            continue
        if is_cont(line):
            if last is None:
                raise ValueError(f"continuation without a card: {line!r}")
            count += 1
            label = f"{prefix}{count:06d}"
            if len(label) > 7:
                raise ValueError("more than 999999 continuations")
            mark = "*" if line[0] == "*" else "+"
            parent = out[last]
            if len(parent.rstrip()) > 72:
                raise ValueError(f"card line longer than 72 characters: {parent!r}")
            out[last] = f"{parent[:72].rstrip():72s}{mark}{label}"
            line = f"{mark}{label}" + line[8:]
        if is_card(line):
            last = len(out)
        out.append(line.rstrip())
    return "\n".join(out) + "\n"


def _even_large_field_cards(lines: list[str], is_card, is_cont) -> list[str]:
    """``lines`` with an empty large-field continuation (``*``) added to every large-field card
    (name ending in ``*``) that has an odd number of physical lines."""
    out: list[str] = []
    large, n_lines = False, 0

    def close() -> None:
        if large and n_lines % 2:
            # after the card's last physical line (comments may follow it)
            at = len(out)
            while at > 0 and not is_card(out[at - 1]):
                at -= 1
            out.insert(at, "*")

    for line in lines:
        if is_card(line) and not is_cont(line):
            close()
            large, n_lines = line[:8].rstrip().endswith("*"), 1
        elif is_cont(line):
            n_lines += 1
        out.append(line)
    close()
    return out


def _deck_text_nastran95(bdf, header: Sequence[str]) -> str:
    """The NASTRAN-95 deck text of a :func:`_build_bdf_nastran95` ``BDF``."""
    executive = list(bdf.executive_control_lines)
    cases = list(getattr(bdf, "case_control_lines", []))
    buf = io.StringIO()
    bdf.executive_control_lines = []
    try:
        _write_bulk(bdf, buf, large=_NASTRAN95_LARGE, small=_NASTRAN95_SMALL)
    finally:
        bdf.executive_control_lines = executive
    bulk = [line for line in buf.getvalue().splitlines() if not line.startswith("$pyNastran")]
    head = [f"$ {h}".rstrip() for h in header]
    return ("\n".join(executive + cases) + "\nBEGIN BULK\n"
            + ("\n".join(head) + "\n" if head else "")
            + label_continuations("\n".join(bulk)) + "ENDDATA\n")
