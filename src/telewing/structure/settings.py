"""Settings of a user's structure: the ``[model]`` table of a study file (docs/structure.md).

:func:`model_settings_from_toml` reads the table (file units: mm, MPa, Pa as the keys say) into
frozen dataclasses in SI units and checks every key: an unknown key, a value of the wrong type
or outside its range is a :class:`telewing.config.ConfigError` naming the table, the key and
what is allowed. The identification box and the swarm are telewing's ``[identification]``
settings (:class:`telewing.config.IdentificationConfig`, read from ``[model.identification]``)
and the flutter solver's are ``[flutter]``'s (:class:`telewing.config.FlutterConfig`, read from
``[model.flutter]``); they are not redefined here.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..aero.airfoil import Naca4
from ..aero.panels import TrapezoidPlanform
from ..config import ConfigError, FlutterConfig, IdentificationConfig, read_section
from ..contact.reference import BASE_STATES
from ..equivalence.identify import ParameterBounds
from ..equivalence.pso import PSOSettings
from ..equivalence.rod_fit import IdentificationSettings
from ..geometry.settings import setting
from ..io.nastran import UNIT_ALIASES, UNIT_SYSTEMS
from .fields import (
    bool_value,
    int_value,
    number_value,
    string_value,
    table_keys,
    type_name,
    vector_value,
)

#: Names of the global axes (normal and span axis of the mode classes).
AXES = {"x": 0, "y": 1, "z": 2}
#: Which side of a contact pair moves with the morph.
MOVING_SIDES = ("slave", "master")
#: Face-set keys of a BulkModel that a pair or a load may name.
FACE_SET_CARDS = ("BSURF", "BSURFS")

_MODEL_KEYS = ("bdf", "units", "ignore", "spc", "mpc", "contact", "moving", "guide",
               "positions_mm", "load", "focus", "n_modes", "n_correlation_modes", "base_state",
               "normal_axis", "span_axis", "correlate_positions", "aero", "identification",
               "flutter")
_AERO_KEYS = ("corners_mm", "use_deck", "caero_id", "n_chord", "n_span", "moves", "airfoil",
              "spline_nodes", "altitude_m", "density_kgm3", "sound_speed_mps")


@dataclass(frozen=True)
class FaceSetRef:
    """A face set of the deck: a BulkModel key (``"BSURF 1"``, ``"BSURFS 2"``) or faces given
    by (element id, face number) (docs/bulk_data.md, "Face numbering").

    Attributes
    ----------
    key : str or None
    faces : tuple of (int, int)
        (EID, face) pairs when ``key`` is None.
    """

    key: str | None = None
    faces: tuple[tuple[int, int], ...] = ()


@dataclass(frozen=True)
class ContactPair:
    """One frictionless contact interface.

    Attributes
    ----------
    name : str
    slave, master : FaceSetRef
        The mortar slave (make it the finer side) and master surfaces, outward normals.
    moving_side : {"slave", "master"}
        The side that belongs to the moving part; its rods' "wing side" (docs/equivalence.md).
    tie_directions : tuple of (float, float, float)
        Unit directions along which the two sides are tied at every contact point of the
        overlap (mortar-weighted, like the wing's chordwise tie, docs/contact.md); () none.
    """

    name: str
    slave: FaceSetRef
    master: FaceSetRef
    moving_side: str = "slave"
    tie_directions: tuple[tuple[float, float, float], ...] = ()


@dataclass(frozen=True)
class MovingPart:
    """A part that translates with the morph position.

    Attributes
    ----------
    node_set : str or None
        A node set of the deck (``"SET1 5"``).
    pids : tuple of int
        Or the property ids of its elements (every block ``"<card> PID <pid>"``).
    direction : (float, float, float)
        Unit direction of travel [-].
    """

    node_set: str | None
    pids: tuple[int, ...]
    direction: tuple[float, float, float]


@dataclass(frozen=True)
class Guide:
    """A support fixed in space while parts slide through it (``[[model.guide]]``): at every
    position, the components ``components`` of the nodes of ``node_set`` that lie strictly
    inside the slab ``min_m < x[axis] < max_m`` (coordinates at that position) are held at
    zero. The built-in wing's chordwise guide inside the fuselage is one: u_X = 0 on the wing's
    mid-plane nodes with Y < 0 (docs/structure.md, "Guides").

    Attributes
    ----------
    node_set : str
        A node set of the deck (``"SET1 40"``): the candidate nodes.
    components : tuple of int
        0-based DOF components (0-2 translations, 3-5 rotations); Nastran's 1-6 in the file.
    axis : int
        Global axis (0, 1, 2) of the slab.
    min_m, max_m : float
        The slab's bounds in basic coordinates [m]; -inf / inf where the file gives none.
    """

    node_set: str
    components: tuple[int, ...]
    axis: int
    min_m: float
    max_m: float


@dataclass(frozen=True)
class LoadSettings:
    """The static load of the identification: a deck load set or a pressure on a face set.

    Attributes
    ----------
    load_id : int or None
        LOAD / FORCE / MOMENT / PLOAD4 set id of the deck.
    pressure_pa : float or None
        Uniform pressure [Pa] acting against the faces' outward normals (pushing into the body).
    surface : FaceSetRef or None
    """

    load_id: int | None = None
    pressure_pa: float | None = None
    surface: FaceSetRef | None = None


@dataclass(frozen=True)
class AeroSurfaceSettings:
    """The aerodynamic surface: a trapezoidal planform in a plane Z = const with both chords
    along the flow +X (sweep and taper allowed; :class:`telewing.aero.panels.TrapezoidPlanform`).

    Attributes
    ----------
    corners_m : ndarray, shape (4, 3), or None
        Points 1-4 as on a CAERO5 (1 leading edge root, 2 trailing edge root, 3 trailing edge
        tip, 4 leading edge tip) [m], checked when read (chords 1-2 and 4-3 along +X with
        positive lengths, at different Y, the points in one plane Z = const); None with
        ``use_deck`` (the CAERO5 is checked when the planform is built,
        :func:`telewing.structure.flutter.aero_planform`).
    use_deck : bool
        Take the deck's CAERO5 (``caero_id``, or the only one).
    caero_id : int or None
    n_chord : int
        Panels chordwise.
    n_span : int or None
        Panels spanwise (None: the CAERO5's strips, else required).
    moves : bool
        The planform travels with the moving part (the exposed surface slides out with it).
    airfoil : str
        ``"flat"`` (zero thickness and camber slopes) or a NACA 4-digit code whose slopes the
        panels carry (:func:`telewing.aero.panels.build_trapezoid_panels`).
    spline_nodes : str or None
        Node set of the spline points (default: the moving part's shell nodes over the
        planform, or all its nodes there without shells).
    altitude_m : float or None
        Geometric altitude of the air state [m] (U.S. Standard Atmosphere 1976) ...
    density_kgm3, sound_speed_mps : float or None
        ... or the air state itself [kg/m^3, m/s].
    """

    corners_m: np.ndarray | None
    use_deck: bool
    caero_id: int | None
    n_chord: int
    n_span: int | None
    moves: bool
    airfoil: str
    spline_nodes: str | None
    altitude_m: float | None
    density_kgm3: float | None
    sound_speed_mps: float | None


@dataclass(frozen=True)
class _Scalars:
    """Range declarations of the scalar keys (checked with ``outside_range``)."""

    n_modes: int = setting(8, "-", "Modes of each model.", 1, 200)
    n_correlation_modes: int = setting(4, "-", "Modes paired by the correlation.", 1, 200)
    n_chord: int = setting(8, "-", "Panels chordwise.", 1, 1000)
    n_span: int = setting(10, "-", "Panels spanwise.", 1, 1000)
    altitude_m: float = setting(0.0, "m", "Altitude.", 0.0, 86000.0)
    density_kgm3: float = setting(1.225, "kg/m^3", "Air density.", 0.0, None)
    sound_speed_mps: float = setting(340.0, "m/s", "Speed of sound.", 0.0, None, low_open=True)
    pressure_pa: float = setting(1.0, "Pa", "Load pressure.", -1e9, 1e9)
    position_mm: float = setting(0.0, "mm", "Morph position.", -1e6, 1e6)


_META = {f.name: f.metadata for f in dataclasses.fields(_Scalars)}


@dataclass(frozen=True)
class StructureSettings:
    """A user's structure and what to compute on it (docs/structure.md), SI units.

    Attributes
    ----------
    bdf_path : Path
        The bulk data deck (absolute).
    units : str
        Its unit system, a key of :data:`telewing.io.nastran.UNIT_SYSTEMS` (or ``"SI"``).
    ignore : tuple of str
        Card types dropped before reading.
    spc_id, mpc_id : int or None
        The SPC and MPC sets of the supports (RBE2 / RBE3 always apply).
    contact : tuple of ContactPair
    moving : tuple of MovingPart
    guides : tuple of Guide
        Supports fixed in space (``[[model.guide]]``), applied at every position to the nodes
        inside them.
    positions_m : tuple of float
        Morph positions: translation of the moving parts along their directions [m]; 0 the
        deck's geometry. The first is the reference position (contact reference,
        identification, correlation).
    load : LoadSettings
    focus : str or None
        Node set of the static comparison (None: every node).
    n_modes, n_correlation_modes : int
    base_state : {"loaded", "touching"}
    normal_axis, span_axis : int
        Global axes (0, 1, 2) of the structure's normal and span for the mode classes.
    correlate_positions : bool
        Solve the contact reference at every position after the first and correlate the rod
        model there with it (default True; docs/structure.md, "The rods at every position").
    aero : AeroSurfaceSettings or None
        None: no flutter.
    identification : IdentificationSettings
        Box, swarm, rod area and criterion (from ``[model.identification]``).
    flutter : FlutterConfig
        Flutter solver, speeds, panel spacing, piston theory, damping (``[model.flutter]``).
    """

    bdf_path: Path
    units: str
    contact: tuple[ContactPair, ...]
    moving: tuple[MovingPart, ...]
    positions_m: tuple[float, ...]
    load: LoadSettings
    ignore: tuple[str, ...] = ()
    spc_id: int | None = None
    mpc_id: int | None = None
    focus: str | None = None
    n_modes: int = 8
    n_correlation_modes: int = 4
    base_state: str = "loaded"
    normal_axis: int = 2
    span_axis: int = 1
    correlate_positions: bool = True
    aero: AeroSurfaceSettings | None = None
    identification: IdentificationSettings = field(default_factory=IdentificationSettings)
    flutter: FlutterConfig = field(default_factory=FlutterConfig)
    guides: tuple[Guide, ...] = ()


def _face_set(where: str, value) -> FaceSetRef:
    if isinstance(value, str):
        card = value.split()[0] if value.split() else ""
        if card not in FACE_SET_CARDS or len(value.split()) != 2 or \
                not value.split()[1].isdigit():
            raise ConfigError(f"{where} = {value!r} is not a face set key: allowed "
                              f"'BSURF <id>', 'BSURFS <id>' or {{ faces = [[eid, face], ...] }}")
        return FaceSetRef(key=" ".join(value.split()))
    if isinstance(value, dict):
        table_keys(where, value, ("faces",))
        faces = value.get("faces")
        ok = isinstance(faces, list) and len(faces) > 0 and all(
            isinstance(p, list) and len(p) == 2
            and all(isinstance(x, int) and not isinstance(x, bool) and x > 0 for x in p)
            for p in faces)
        if not ok:
            raise ConfigError(f"{where}.faces must be a non-empty array of [element id, face "
                              f"number] pairs of positive integers, got {faces!r}")
        return FaceSetRef(faces=tuple((int(a), int(b)) for a, b in faces))
    raise ConfigError(f"{where} must be a face set key ('BSURF <id>', 'BSURFS <id>') or a "
                      f"table {{ faces = [[eid, face], ...] }}, got {type_name(value)} {value!r}")


def _tables(where: str, value, array: str, allowed: tuple[str, ...],
            required: tuple[str, ...]):
    """``(name, table)`` of every table of an array of tables (``[[model.<array>]]``), each
    checked for unknown and missing keys."""
    if not isinstance(value, list) or not value:
        raise ConfigError(f"{where} must be a non-empty array of tables ([[model.{array}]])")
    for i, t in enumerate(value):
        w = f"{where}[{i}]"
        table_keys(w, t, allowed)
        for key in required:
            if key not in t:
                raise ConfigError(f"{w}: missing key {key!r}")
        yield w, t


def _contact(where: str, value) -> tuple[ContactPair, ...]:
    out = []
    for w, t in _tables(where, value, "contact", ("name", "slave", "master", "moving_side",
                                                   "tie"), ("name", "slave", "master")):
        ties = t.get("tie", [])
        if not isinstance(ties, list):
            raise ConfigError(f"{w}.tie must be an array of unit vectors, got {type_name(ties)}")
        out.append(ContactPair(
            name=string_value(f"{w}.name", t["name"]), slave=_face_set(f"{w}.slave", t["slave"]),
            master=_face_set(f"{w}.master", t["master"]),
            moving_side=string_value(f"{w}.moving_side", t.get("moving_side", "slave"),
                                MOVING_SIDES),
            tie_directions=tuple(vector_value(f"{w}.tie[{k}]", d, unit=True)
                                 for k, d in enumerate(ties))))
    names = [p.name for p in out]
    if len(set(names)) != len(names):
        raise ConfigError(f"{where}: contact pair names must differ, got {names}")
    return tuple(out)


def _moving(where: str, value) -> tuple[MovingPart, ...]:
    out = []
    for w, t in _tables(where, value, "moving", ("nodes", "pids", "direction"), ("direction",)):
        if ("nodes" in t) == ("pids" in t):
            raise ConfigError(f"{w}: give exactly one of 'nodes' (a node set) or 'pids' "
                              f"(element property ids)")
        pids = t.get("pids", [])
        if "pids" in t and (not isinstance(pids, list) or not pids):
            raise ConfigError(f"{w}.pids must be a non-empty array of integers, got {pids!r}")
        out.append(MovingPart(
            node_set=string_value(f"{w}.nodes", t["nodes"]) if "nodes" in t else None,
            pids=tuple(int_value(f"{w}.pids", p) for p in pids),
            direction=vector_value(f"{w}.direction", t["direction"], unit=True)))
    return tuple(out)


def _guides(where: str, value) -> tuple[Guide, ...]:
    out = []
    for w, t in _tables(where, value, "guide", ("nodes", "components", "axis", "min_mm",
                                                 "max_mm"), ("nodes", "components", "axis")):
        comps = string_value(f"{w}.components", t["components"])
        if not comps or any(c not in "123456" for c in comps) or len(set(comps)) != len(comps):
            raise ConfigError(f"{w}.components = {comps!r}: Nastran component digits 1-6 "
                              f"(1-3 translations, 4-6 rotations), each at most once, e.g. '1'")
        if "min_mm" not in t and "max_mm" not in t:
            raise ConfigError(f"{w}: give min_mm, max_mm or both (the slab, fixed in space, "
                              f"inside which the guide holds the nodes)")
        lo = (1e-3 * number_value(f"{w}.min_mm", t["min_mm"], _META["position_mm"])
              if "min_mm" in t else -np.inf)
        hi = (1e-3 * number_value(f"{w}.max_mm", t["max_mm"], _META["position_mm"])
              if "max_mm" in t else np.inf)
        if not lo < hi:
            raise ConfigError(f"{w}: min_mm = {1e3 * lo:g} must be below max_mm = {1e3 * hi:g}")
        out.append(Guide(node_set=string_value(f"{w}.nodes", t["nodes"]),
                         components=tuple(sorted(int(c) - 1 for c in comps)),
                         axis=AXES[string_value(f"{w}.axis", t["axis"], tuple(AXES))],
                         min_m=lo, max_m=hi))
    return tuple(out)


def _load(where: str, value) -> LoadSettings:
    if isinstance(value, int) and not isinstance(value, bool):
        return LoadSettings(load_id=int_value(where, value))
    if isinstance(value, dict):
        table_keys(where, value, ("pressure_pa", "surface"))
        for key in ("pressure_pa", "surface"):
            if key not in value:
                raise ConfigError(f"{where}: missing key {key!r}")
        p = number_value(f"{where}.pressure_pa", value["pressure_pa"], _META["pressure_pa"])
        if p == 0.0:
            raise ConfigError(f"{where}.pressure_pa must be non-zero")
        return LoadSettings(pressure_pa=p, surface=_face_set(f"{where}.surface",
                                                              value["surface"]))
    raise ConfigError(f"{where} must be a load set id (integer) or a table "
                      f"{{ pressure_pa, surface }}, got {type_name(value)} {value!r}")


def _aero(where: str, t) -> AeroSurfaceSettings:
    table_keys(where, t, _AERO_KEYS)
    use_deck = t.get("use_deck", False)
    if not isinstance(use_deck, bool):
        raise ConfigError(f"{where} use_deck must be a boolean, got {type_name(use_deck)}")
    corners = None
    if use_deck == ("corners_mm" in t):
        raise ConfigError(f"{where}: give exactly one of corners_mm (four points) or "
                          f"use_deck = true")
    if "corners_mm" in t:
        c = t["corners_mm"]
        if not isinstance(c, list) or len(c) != 4:
            raise ConfigError(f"{where} corners_mm must be an array of 4 points [x, y, z] [mm]")
        corners = 1e-3 * np.array([vector_value(f"{where} corners_mm[{k}]", p, unit=False)
                                   for k, p in enumerate(c)])
        try:
            TrapezoidPlanform(corners)
        except ValueError as exc:
            raise ConfigError(f"{where} corners_mm: {exc}") from None
    if "n_span" not in t and not use_deck:
        raise ConfigError(f"{where}: missing key 'n_span' (panels spanwise)")
    air = [k for k in ("altitude_m", "density_kgm3", "sound_speed_mps") if k in t]
    if air not in (["altitude_m"], ["density_kgm3", "sound_speed_mps"]):
        raise ConfigError(f"{where}: the air state is altitude_m or density_kgm3 and "
                          f"sound_speed_mps, one of the two; got {air or 'neither'}")
    num = {k: number_value(f"{where} {k}", t[k], _META[k]) for k in air}
    return AeroSurfaceSettings(
        corners_m=corners, use_deck=use_deck,
        caero_id=int_value(f"{where} caero_id", t["caero_id"]) if "caero_id" in t else None,
        n_chord=int_value(f"{where} n_chord", t.get("n_chord", 8), _META["n_chord"]),
        n_span=int_value(f"{where} n_span", t["n_span"], _META["n_span"]) if "n_span" in t
        else None,
        moves=bool_value(f"{where} moves", t.get("moves", True)),
        airfoil=_airfoil(f"{where} airfoil", t.get("airfoil", "flat")),
        spline_nodes=string_value(f"{where} spline_nodes", t["spline_nodes"])
        if "spline_nodes" in t else None,
        altitude_m=num.get("altitude_m"), density_kgm3=num.get("density_kgm3"),
        sound_speed_mps=num.get("sound_speed_mps"))


def _airfoil(where: str, value) -> str:
    code = string_value(where, value)
    if code == "flat":
        return code
    try:
        Naca4.from_code(code)
    except (ValueError, IndexError) as exc:
        raise ConfigError(f"{where} = {code!r} is not 'flat' or a NACA 4-digit code ({exc})") \
            from None
    return code


#: Keys of ``[identification]`` and ``[flutter]`` that a user's structure does not take, and
#: why (docs/structure.md).
NOT_FOR_A_STRUCTURE = {
    "model.identification": dict.fromkeys(
        ("wing_side_move", "method", "given_youngs_modulus_mpa", "given_gap_mm",
         "given_length_coefficient"),
        "a user's structure is identified by the swarm with offset rods"),
    "model.flutter": dict.fromkeys(
        ("n_span_panels", "n_chord_panels"),
        "the panels of a user's structure are [model.aero] n_span and n_chord"),
}


def _reused_section(name: str, cls, table):
    """A ``[model.<name>]`` table read as telewing's own section ``cls``, without the keys that
    do not apply to a user's structure."""
    if isinstance(table, dict):
        for key in table:
            if key in NOT_FOR_A_STRUCTURE[name]:
                raise ConfigError(f"[{name}] {key}: not used here ("
                                  f"{NOT_FOR_A_STRUCTURE[name][key]})")
    try:
        return read_section(name, cls, table)
    except ConfigError as exc:  # a combination check of cls names its own table
        own = f"[{name.split('.')[-1]}]"
        text = str(exc)
        raise ConfigError(f"[{name}]{text[len(own):]}" if text.startswith(own) else text) \
            from None


def identification_settings(cfg: IdentificationConfig) -> IdentificationSettings:
    """The identification of a user's structure from ``[model.identification]``'s values (the
    swarm; offset rods, Woodbury fast path; docs/structure.md)."""
    return IdentificationSettings(
        pso=PSOSettings(cfg.n_particles, cfg.n_iterations, cfg.inertia, cfg.cognitive,
                        cfg.social, cfg.seed, cfg.walls),
        bounds=ParameterBounds((cfg.youngs_modulus_min_pa, cfg.youngs_modulus_max_pa),
                               (cfg.gap_min_m, cfg.gap_max_m),
                               (cfg.length_coefficient_min, cfg.length_coefficient_max)),
        area_m2=cfg.rod_area_m2, measure=cfg.fitness)


def model_settings_from_toml(table: dict, base_dir) -> StructureSettings:
    """The ``[model]`` table of a study file as :class:`StructureSettings` (docs/structure.md).

    Parameters
    ----------
    table : dict
        The parsed ``[model]`` table (``tomllib``), file units (mm, Pa as the keys say).
    base_dir : str or Path
        Directory the ``bdf`` path is relative to (the TOML file's).

    Returns
    -------
    StructureSettings

    Raises
    ------
    ConfigError
        Naming the key, its value and what is allowed.
    """
    w = "[model]"
    table_keys(w, table, _MODEL_KEYS)
    for key in ("bdf", "units", "contact", "moving", "positions_mm", "load"):
        if key not in table:
            raise ConfigError(f"{w}: missing key {key!r}")
    bdf = Path(base_dir) / string_value(f"{w} bdf", table["bdf"])
    if not bdf.is_file():
        raise ConfigError(f"{w} bdf = {table['bdf']!r}: no such file ({bdf})")
    units = string_value(f"{w} units", table["units"], (*UNIT_SYSTEMS, *UNIT_ALIASES))
    ignore = table.get("ignore", [])
    if not isinstance(ignore, list) or not all(isinstance(c, str) for c in ignore):
        raise ConfigError(f"{w} ignore must be an array of card names, got {ignore!r}")
    positions = table["positions_mm"]
    if not isinstance(positions, list) or not positions:
        raise ConfigError(f"{w} positions_mm must be a non-empty array of numbers [mm]")
    pos_m = tuple(1e-3 * number_value(f"{w} positions_mm", p, _META["position_mm"])
                  for p in positions)
    if len(set(pos_m)) != len(pos_m):
        raise ConfigError(f"{w} positions_mm has repeated values: {positions}")
    axes = {k: AXES[string_value(f"{w} {k}", table.get(k, d), tuple(AXES))]
            for k, d in (("normal_axis", "z"), ("span_axis", "y"))}
    if axes["normal_axis"] == axes["span_axis"]:
        raise ConfigError(f"{w} normal_axis and span_axis must differ")
    n_modes = int_value(f"{w} n_modes", table.get("n_modes", 8), _META["n_modes"])
    n_corr = int_value(f"{w} n_correlation_modes", table.get("n_correlation_modes", 4),
                  _META["n_correlation_modes"])
    if n_corr > n_modes:
        raise ConfigError(f"{w} n_correlation_modes = {n_corr} must not exceed n_modes = "
                          f"{n_modes}")
    ident = _reused_section("model.identification", IdentificationConfig,
                            table.get("identification", {}))
    flutter = _reused_section("model.flutter", FlutterConfig, table.get("flutter", {}))
    return StructureSettings(
        bdf_path=bdf.resolve(), units=units, ignore=tuple(ignore),
        spc_id=int_value(f"{w} spc", table["spc"]) if "spc" in table else None,
        mpc_id=int_value(f"{w} mpc", table["mpc"]) if "mpc" in table else None,
        contact=_contact(f"{w} contact", table["contact"]),
        moving=_moving(f"{w} moving", table["moving"]), positions_m=pos_m,
        guides=_guides(f"{w} guide", table["guide"]) if "guide" in table else (),
        load=_load(f"{w} load", table["load"]),
        focus=string_value(f"{w} focus", table["focus"]) if "focus" in table else None,
        n_modes=n_modes, n_correlation_modes=n_corr,
        base_state=string_value(f"{w} base_state", table.get("base_state", "loaded"),
                           tuple(BASE_STATES)),
        normal_axis=axes["normal_axis"], span_axis=axes["span_axis"],
        correlate_positions=bool_value(f"{w} correlate_positions",
                                       table.get("correlate_positions", True)),
        aero=_aero("[model.aero]", table["aero"]) if "aero" in table else None,
        identification=identification_settings(ident), flutter=flutter)


def load_structure_settings(path) -> StructureSettings:
    """Read the ``[model]`` table of the TOML file ``path`` (:func:`model_settings_from_toml`,
    the deck relative to the file)."""
    import tomllib

    path = Path(path)
    with path.open("rb") as fh:
        data = tomllib.load(fh)
    if "model" not in data:
        raise ConfigError(f"{path}: no [model] table")
    return model_settings_from_toml(data["model"], path.parent)
