"""The plain data of a Nastran deck, in SI units: the structure (:class:`StructuralModel`, its
:class:`RodSet`) and the flutter set-up at one flight condition (:class:`FlutterDeck`), with the
deck's element cards and set ids (unit factors: :mod:`.units`). No file I/O, no pyNastran."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...aero.atmosphere import standard_atmosphere
from ...aero.panels import AeroPanels
from ...fem.constraints import LinearConstraints, Prescribed
from ...fem.dofs import DofMap
from ...fem.kinds import ELEMENT_KINDS
from ...fem.materials import IsotropicMaterial
from ...fem.mesh import Mesh
from ...fem.point_masses import PointMasses

#: Nastran element card of each telewing element kind (:attr:`ElementKind.nastran_card
#: <telewing.fem.kinds.ElementKind.nastran_card>`).
NASTRAN_ELEMENTS = {name: k.nastran_card for name, k in ELEMENT_KINDS.items()}
#: Node set of the spline points (the same as telewing.study.flutter_stage.SPLINE_NODE_SET and
#: telewing.flutter.wing.wing_modal_basis: the upper skin outside the fuselage).
SPLINE_NODE_SET = "outside_fuselage_upper_skin"
#: Set identification numbers of the deck.
SPC_SID, MPC_SID, EIGRL_SID, FLUTTER_SID, TABDMP_SID, SPLINE_SET_SID = 100, 200, 10, 30, 40, 50
FLFACT_DENSITY, FLFACT_MACH, FLFACT_VELOCITY = 31, 32, 33


@dataclass(frozen=True)
class RodSet:
    """Two-node rods of the deck whose ends may be offset from the nodes they load.

    Attributes
    ----------
    node_pairs : int ndarray, shape (n_rods, 2)
        Nodes (indices into the mesh) whose translations each rod end follows.
    ends_m : ndarray, shape (n_rods, 2, 3)
        Coordinates of the rod ends [m]; the rod's length and direction come from them. An end
        away from its node becomes an offset GRID tied to the node (notes of the package).
    area_m2 : ndarray, shape (n_rods,)
        Cross-section area [m^2].
    material : IsotropicMaterial
    name : str
    """

    node_pairs: np.ndarray
    ends_m: np.ndarray
    area_m2: np.ndarray
    material: IsotropicMaterial
    name: str = "rods"

    def __post_init__(self) -> None:
        pairs = np.asarray(self.node_pairs, dtype=np.int64).reshape(-1, 2)
        ends = np.asarray(self.ends_m, dtype=float).reshape(pairs.shape[0], 2, 3)
        area = np.broadcast_to(np.asarray(self.area_m2, dtype=float), (pairs.shape[0],)).copy()
        if np.any(~np.isfinite(area) | (area <= 0.0)):
            raise ValueError(f"rod set {self.name!r}: area_m2 must be > 0")
        object.__setattr__(self, "node_pairs", pairs)
        object.__setattr__(self, "ends_m", ends)
        object.__setattr__(self, "area_m2", area)

    @property
    def n_rods(self) -> int:
        return int(self.node_pairs.shape[0])


@dataclass(frozen=True)
class StructuralModel:
    """A linear structure as the deck represents it (SI units).

    Attributes
    ----------
    mesh : Mesh
        Nodes [m] and element blocks (any kind of :data:`telewing.fem.kinds.ELEMENT_KINDS`).
    dofmap : DofMap
        telewing's DOF map of the structure (the rods connect nodes that have translations).
    prescribed : tuple of Prescribed
        Single-point constraints (zero values only: the deck has no enforced motion).
    constraints : tuple of LinearConstraints
        Homogeneous multipoint constraints; row r becomes one MPC with ``slave_dofs[r]``
        dependent and the row's coefficients as they are. A row of translations only reads the
        same in any length unit; a row that mixes translations and rotations (an RBE2 or RBE3
        of a user's deck) must give its rotation coefficients per deck length unit
        (:func:`telewing.io.nastran.structure_deck.deck_constraints`).
    rods : tuple of RodSet
    prescribed_names, constraint_names : tuple of str
        Labels written as comments before the cards of each entry (optional).
    grid_ids : int ndarray, shape (n_nodes,), optional
        GRID id of each node (distinct, > 0); default node ``i`` is GRID ``i + 1``. Offset rod
        ends are numbered after the largest. NASTRAN-95 orders its degrees of freedom by GRID
        id, which sets the profile of its matrices (:mod:`.matrices`).
    point_masses : PointMasses, optional
        Concentrated masses at nodes (a user's CONM2, SI, global axes), written as CONM2
        (:func:`telewing.io.nastran.deck.build_bdf`); None or empty: none (the wing).
    """

    mesh: Mesh
    dofmap: DofMap
    prescribed: tuple[Prescribed, ...] = ()
    constraints: tuple[LinearConstraints, ...] = ()
    rods: tuple[RodSet, ...] = ()
    prescribed_names: tuple[str, ...] = ()
    constraint_names: tuple[str, ...] = ()
    grid_ids: np.ndarray | None = None
    point_masses: PointMasses | None = None

    def __post_init__(self) -> None:
        if self.grid_ids is None:
            return
        n = self.mesh.n_nodes
        ids = np.asarray(self.grid_ids, dtype=np.int64).copy()
        if ids.shape != (n,) or np.any(ids <= 0) or np.unique(ids).size != n:
            raise ValueError(f"grid_ids must be {n} distinct positive integers (one per node)")
        ids.setflags(write=False)
        object.__setattr__(self, "grid_ids", ids)

    @property
    def node_grid_ids(self) -> np.ndarray:
        """GRID id of each node, shape (n_nodes,): ``grid_ids``, or ``i + 1``."""
        if self.grid_ids is None:
            return np.arange(1, self.mesh.n_nodes + 1, dtype=np.int64)
        return self.grid_ids

    @property
    def first_offset_id(self) -> int:
        """GRID id of the first offset rod end (after the largest node GRID id)."""
        return int(self.node_grid_ids.max(initial=0)) + 1


def offset_rod_sets(rod_sets, names, rod_nodes_m: np.ndarray, youngs_modulus_pa: float,
                    area_m2: float) -> tuple[RodSet, ...]:
    """The deck's rod sets of a rod-equivalent model: one :class:`RodSet` per interface that
    has rods, its ends on the shifted coordinates (offset rods), massless.

    Parameters
    ----------
    rod_sets : sequence of telewing.equivalence.rods.RodSet
        The rods of each interface (``node_pairs`` (wing-side node, middle-part node)).
    names : sequence of str
        The interfaces' names (``"rods, <name> interface"`` in the deck's comments).
    rod_nodes_m : ndarray, shape (n_nodes, 3)
        Node coordinates with the moved nodes shifted by h
        (:func:`telewing.equivalence.rods.shifted_nodes`) [m].
    youngs_modulus_pa : float
        E of the rods [Pa] (nu = 0, density 0).
    area_m2 : float
        Rod area [m^2].

    Returns
    -------
    tuple of RodSet
    """
    material = IsotropicMaterial(youngs_modulus_pa, 0.0, 0.0, "rods")
    return tuple(RodSet(rs.node_pairs, rod_nodes_m[rs.node_pairs], area_m2, material,
                        f"rods, {name} interface")
                 for name, rs in zip(names, rod_sets, strict=True) if rs.n_rods)


def equivalent_structure(eq) -> StructuralModel:
    """The rod-equivalent model of the wing as a :class:`StructuralModel`.

    Parameters
    ----------
    eq : telewing.equivalence.wing.EquivalentModel
        Continuum ``eq.mesh``, rods on ``eq.rod_nodes_m`` (massless, modulus E, area A),
        the clamp, the chordwise limiter and the spanwise lock of ``eq.supports``.
    """
    rods = offset_rod_sets(eq.rod_sets, [itf.name for itf in eq.interfaces], eq.rod_nodes_m,
                           eq.parameters.youngs_modulus_pa, eq.area_m2)
    s = eq.supports.settings
    keys = list(eq.couplings)
    pnames = ["clamp: translations of the middle part's inner end face"]
    cnames = []
    if s.chordwise_limiter in ("relative", "relative_guide"):
        cnames += [f"chordwise limiter ({s.chordwise_limiter}), {k} interface: wing-side u_X = "
                   f"middle part's u_X at every contact point" for k in keys]
        if s.chordwise_limiter == "relative_guide":
            pnames.append("chordwise guide: u_X = 0 on the wing's mid-plane nodes inside the "
                          "fuselage")
    else:
        pnames += [f"chordwise limiter (absolute), {k} interface: u_X = 0" for k in keys]
    if s.spanwise_lock == "mean":
        cnames.append("spanwise lock (mean): mean u_Y of the actuator parts' inner end faces = 0")
    else:
        pnames.append("spanwise lock (every node): u_Y = 0 on the actuator parts' inner end faces")
    return StructuralModel(eq.mesh, eq.dofmap, tuple(eq.supports.prescribed),
                           tuple(eq.supports.constraints), rods, tuple(pnames), tuple(cnames))


@dataclass(frozen=True)
class FlutterDeck:
    """The SOL 145 flutter set-up at one flight condition (SI units).

    Attributes
    ----------
    panels : AeroPanels
        The aerodynamic panels (structured: ``n_chord`` chordwise rows of ``n_span`` strips,
        numbering ``k = i_span * n_chord + i_chord``); each chordwise row becomes one CAERO5.
    spline_nodes : int ndarray, shape (n_points,)
        Structural nodes of the infinite plate spline (SET1 of SPLINE1).
    altitude_m, density_kgm3, sound_speed_mps : float
        Flight condition (U.S. Standard Atmosphere 1976 at the altitude).
    aoa_rad : float
        Angle of attack [rad].
    speeds_mps : ndarray, shape (n_speeds,)
        Speeds of the PK sweep [m/s]; Mach = V / a at each.
    reference_chord_m : float
        REFC of the AERO card (the chord; Nastran's reduced frequency is omega REFC / 2V, i.e.
        telewing's reference semichord).
    n_modes : int
        Modes of the flutter equation (PARAM,LMODES).
    van_dyke : bool
        Van Dyke's coefficients (CAERO5 NTHRY = 1) instead of piston theory (0).
    structural_damping_g : float
        Modal damping g of every mode (TABDMP1 TYPE G, SDAMP) [-].
    max_frequency_hz : float
        Highest frequency the reduced-frequency list of MKAERO1 must cover [Hz].
    not_represented : tuple of str
        telewing settings the deck cannot represent (written as warnings in its header).
    faces : {"both", "upper", "lower"}
        Wetted faces of telewing's piston theory. The MSC deck is always for both faces (the
        setting is then in ``not_represented``); the NASTRAN-95 deck represents one face of a
        flat, unloaded section by half the density (docs/nastran.md).
    reduced_frequencies : tuple of float
        Reduced frequencies k = omega b / V of the K method (NASTRAN-95 deck); empty: 60
        values spread geometrically over the range the speeds and frequencies need.
    """

    panels: AeroPanels
    spline_nodes: np.ndarray
    altitude_m: float
    density_kgm3: float
    sound_speed_mps: float
    aoa_rad: float
    speeds_mps: np.ndarray
    reference_chord_m: float
    n_modes: int
    van_dyke: bool = False
    structural_damping_g: float = 0.0
    max_frequency_hz: float = 1000.0
    not_represented: tuple[str, ...] = field(default_factory=tuple)
    faces: str = "both"
    reduced_frequencies: tuple[float, ...] = field(default_factory=tuple)

    @property
    def machs(self) -> np.ndarray:
        """Mach number V / a of each speed, shape (n_speeds,)."""
        return np.asarray(self.speeds_mps, dtype=float) / self.sound_speed_mps


def not_represented(flutter_config) -> tuple[str, ...]:
    """The settings of ``[flutter]`` (or ``[model.flutter]``) that a SOL 145 deck cannot
    represent, one warning each (docs/nastran.md, "What the deck does not represent")."""
    c = flutter_config
    missing = []
    if c.faces != "both":
        missing.append(f"faces = {c.faces!r}: Nastran's CAERO5 piston theory wets both faces; "
                       f"the deck is for both faces")
    if not c.aero_damping:
        missing.append("aero_damping = false: Nastran's piston theory always keeps the "
                       "aerodynamic damping (w_t / U) term")
    return tuple(missing)


def panel_flutter_deck(flutter_config, panels: AeroPanels, spline_nodes, *,
                       density_kgm3: float, sound_speed_mps: float, altitude_m: float,
                       aoa_rad: float, reference_chord_m: float, n_modes: int | None = None,
                       max_frequency_hz: float = 1000.0) -> FlutterDeck:
    """The flutter set-up on given panels and a given air state (any structure).

    Parameters
    ----------
    flutter_config : telewing.config.FlutterConfig
        Piston-theory options, modes, speeds ``linspace(speed_min, speed_max, n_speeds)``
        [m/s], structural damping.
    panels : AeroPanels
        Chordwise rows of spanwise strips (:class:`FlutterDeck`).
    spline_nodes : int array_like
        Structural nodes of the spline.
    density_kgm3, sound_speed_mps : float
        The air state [kg/m^3, m/s].
    altitude_m : float
        Its altitude [m] (NaN: the air state was given, not a standard atmosphere).
    aoa_rad : float
        Angle of attack [rad].
    reference_chord_m : float
        REFC of the AERO card [m].
    n_modes : int, optional
        Modes of the flutter equation; default ``flutter_config.n_modes``.
    max_frequency_hz : float
        Upper frequency of the MKAERO1 reduced frequencies [Hz].

    Returns
    -------
    FlutterDeck
    """
    c = flutter_config
    return FlutterDeck(
        panels=panels, spline_nodes=np.asarray(spline_nodes, dtype=np.int64),
        altitude_m=float(altitude_m), density_kgm3=float(density_kgm3),
        sound_speed_mps=float(sound_speed_mps), aoa_rad=float(aoa_rad),
        speeds_mps=np.linspace(c.speed_min_mps, c.speed_max_mps, c.n_speeds),
        reference_chord_m=float(reference_chord_m),
        n_modes=int(c.n_modes if n_modes is None else n_modes),
        van_dyke=c.coefficients == "van_dyke", structural_damping_g=float(c.structural_damping_g),
        max_frequency_hz=float(max_frequency_hz), not_represented=not_represented(c),
        faces=c.faces)


def flutter_deck(flutter_config, planform, spline_nodes, altitude_m: float, aoa_rad: float,
                 *, max_frequency_hz: float = 1000.0) -> FlutterDeck:
    """The flutter set-up of a morph state at one flight condition, as telewing runs it.

    Parameters
    ----------
    flutter_config : telewing.config.FlutterConfig
        Panels, piston-theory options, modes, speeds ``linspace(speed_min, speed_max,
        n_speeds)`` [m/s], structural damping.
    planform : WingPlanform
        Exposed planform of the state (:func:`telewing.flutter.wing.wing_planform`).
    spline_nodes : int array_like
        Spline nodes (the exposed upper skin).
    altitude_m : float
        Geometric altitude [m].
    aoa_rad : float
        Angle of attack [rad].
    max_frequency_hz : float
        Upper frequency of the MKAERO1 reduced frequencies [Hz].

    Returns
    -------
    FlutterDeck
    """
    c = flutter_config
    state = standard_atmosphere(altitude_m)
    return panel_flutter_deck(
        c, planform.panels(c.n_span_panels, c.n_chord_panels, c.chordwise_spacing),
        spline_nodes, density_kgm3=state.density_kgm3,
        sound_speed_mps=state.speed_of_sound_mps, altitude_m=altitude_m, aoa_rad=aoa_rad,
        reference_chord_m=planform.chord_m, max_frequency_hz=max_frequency_hz)
