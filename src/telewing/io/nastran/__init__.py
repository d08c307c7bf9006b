"""Nastran bulk data deck of a structural model and its SOL 145 piston-theory flutter deck.

docs/method.md §8 asks for "the equivalent model with its flutter deck as a Nastran bulk data file".
:func:`write_equivalent_deck` writes one deck per morph state: the rod-equivalent structure of
:func:`telewing.equivalence.wing.build_equivalent_model` (GRID, CQUAD4 / CTRIA3 / CHEXA / CPENTA /
CROD, PSHELL / PSOLID / PROD, MAT1, SPC1, MPC), the modal solution (EIGRL) and the flutter set-up
of docs/method.md §7 at one flight condition (AERO, CAERO5 + PAERO5 piston-theory strips, AEFACT,
SPLINE1 on a SET1, MKAERO1, FLFACT, FLUTTER PKNL), with its executive and case control, so that it
runs as is in MSC / NX Nastran SOL 145. ``docs/nastran.md`` maps every card to telewing and lists
what the deck does not represent.

The same model objects also give a NASTRAN-95 deck (NASA's open-source Nastran, APP AERO SOL 10,
K method): ``build_bdf(..., dialect="nastran95")`` and ``deck_text(..., dialect="nastran95")``;
:mod:`.nastran95` runs it and reads the printed tables (docs/nastran.md, "NASTRAN-95"). With
``matrix_input=True`` the deck has no element cards and NASTRAN-95 reads telewing's assembled
stiffness and mass instead (:mod:`.matrices`; docs/nastran.md, "Check 3"): that is how a morph
state of the wing goes to NASTRAN-95, ``write_equivalent_deck(..., dialect="nastran95")``
(:mod:`.equivalent`; docs/nastran.md, "The study's NASTRAN-95 deck").

Cards are built and written with pyNastran (S. Doyle, https://github.com/SteveDoyle2/pyNastran),
large-field (16 characters, about 12 significant digits), atomically (temporary file, then
:func:`os.replace`).

Units
-----
The deck uses the consistent system mm, tonne, s, N, MPa (density t/mm^3, velocity mm/s,
``PARAM,VREF,1000.`` makes Nastran print velocities in m/s). Conversion happens here only:
length x 1e3, modulus x 1e-6, density x 1e-12, area x 1e6.

Numbering
---------
telewing node ``i`` is GRID ``i + 1``. A rod end that does not sit on its node (the offset rods
of ``wing_side_move="offset_rods"``: the wing end at ``x + h n``) becomes an extra GRID numbered
after the nodes, tied to its node by three MPC equations ``u_end,c - u_node,c = 0`` (c = 1, 2, 3,
the end dependent): exactly telewing's rod, whose stiffness is built on the shifted coordinates
and scattered onto the node's translations (the lever arm ``h`` times a rotation is neglected).
Elements are numbered from 1 in block order, rods last. Rotations that telewing does not have
(nodes of solids and rods only, the offset GRIDs) are constrained by SPC1 456, so the Nastran
model has exactly telewing's degrees of freedom (no AUTOSPC needed); drilling rotations of shell
nodes stay free (telewing's shells have a drilling stiffness, Nastran's CQUAD4 its K6ROT).

Node orders
-----------
gmsh's orders are Nastran's: CQUAD4 / CTRIA3 G1-G4 counter-clockwise (same normal), CHEXA G1-G4
on one face and G5-G8 opposite (G5 above G1), CPENTA G1-G3 and G4-G6 (G4 above G1); the
connectivity is written unpermuted (telewing's wedge is *not* VTK's, see
:mod:`telewing.io.vtu`).

References
----------
MSC Nastran Aeroelastic Analysis User's Guide (strip theory and piston theory, surface splines,
PK flutter solution); COSMIC NASTRAN User's Manual, section 2.4 (CAERO5 / PAERO5 field
definitions and the thickness integrals I1-I6); W. P. Rodden, E. F. Farkas, H. A. Malcom,
Aerodynamic influence coefficients from piston theory: analytical development and computational
procedure, Aerospace Corp. TDR-169(3230-11)TN-2, 1962 (the piston theory behind CAERO5).

Modules
-------
:mod:`.units` the unit factors; :mod:`.model` the plain data written (:class:`StructuralModel`,
:class:`FlutterDeck`, set ids); :mod:`.structure_cards` and :mod:`.flutter_cards` the cards of
each; :mod:`.deck` the whole deck and its text; :mod:`.equivalent` the deck of a morph state
(both dialects) and its atomic write; :mod:`.reader` the structure read back; :mod:`.bulk` a
user's bulk data deck read into telewing's objects in a declared unit system
(docs/bulk_data.md), with :mod:`.set_cards` the SET1 / BSURF / BSURFS cards of named sets;
:mod:`.nastran95` running NASTRAN-95 and reading its output; :mod:`.matrices` telewing's
assembled K and M (or the exact modal reduction of a flutter basis) as NASTRAN-95 input (an
OUTPUT4 tape read by INPUTT4).
"""

from .bulk import (
    SOLUTION_CARDS,
    SUPPORTED_CARDS,
    UNIT_ALIASES,
    UNIT_SYSTEMS,
    AeroStrips,
    BulkModel,
    Paero5,
    UnsupportedCardsError,
    element_face_set,
    read_bulk_data,
)
from .deck import (
    DIALECTS,
    PYNASTRAN_INSTALL,
    build_bdf,
    deck_text,
    label_continuations,
    pynastran_missing,
)
from .deck import _bdf_class as _bdf_class  # the pyNastran import shim (used by the tests)
from .equivalent import (
    STRUCTURES,
    Nastran95Deck,
    equivalent_nastran95_deck,
    k_method_around,
    write_equivalent_deck,
    write_nastran95_deck,
)
from .flutter_cards import add_flutter, add_flutter_nastran95
from .model import (
    EIGRL_SID,
    FLFACT_DENSITY,
    FLFACT_MACH,
    FLFACT_VELOCITY,
    FLUTTER_SID,
    MPC_SID,
    NASTRAN_ELEMENTS,
    SPC_SID,
    SPLINE_NODE_SET,
    SPLINE_SET_SID,
    TABDMP_SID,
    FlutterDeck,
    RodSet,
    StructuralModel,
    equivalent_structure,
    flutter_deck,
)
from .reader import DeckStructure, read_deck_structure
from .set_cards import WrittenSets, add_set_cards
from .structure_cards import add_structure
from .units import MM2_PER_M2, MM_PER_M, MPA_PER_PA, TMM3_PER_KGM3

__all__ = [
    "DIALECTS",
    "EIGRL_SID",
    "FLFACT_DENSITY",
    "FLFACT_MACH",
    "FLFACT_VELOCITY",
    "FLUTTER_SID",
    "MM2_PER_M2",
    "MM_PER_M",
    "MPA_PER_PA",
    "MPC_SID",
    "NASTRAN_ELEMENTS",
    "PYNASTRAN_INSTALL",
    "SOLUTION_CARDS",
    "SPC_SID",
    "SPLINE_NODE_SET",
    "SPLINE_SET_SID",
    "STRUCTURES",
    "SUPPORTED_CARDS",
    "TABDMP_SID",
    "TMM3_PER_KGM3",
    "UNIT_ALIASES",
    "UNIT_SYSTEMS",
    "AeroStrips",
    "BulkModel",
    "DeckStructure",
    "FlutterDeck",
    "Nastran95Deck",
    "Paero5",
    "RodSet",
    "StructuralModel",
    "UnsupportedCardsError",
    "WrittenSets",
    "add_flutter",
    "add_flutter_nastran95",
    "add_set_cards",
    "add_structure",
    "build_bdf",
    "deck_text",
    "element_face_set",
    "equivalent_nastran95_deck",
    "equivalent_structure",
    "flutter_deck",
    "k_method_around",
    "label_continuations",
    "pynastran_missing",
    "read_bulk_data",
    "read_deck_structure",
    "write_equivalent_deck",
    "write_nastran95_deck",
]
