"""Typed settings of every stage of the study, loaded from TOML and validated (docs/method.md §9).

A study configuration is one TOML file with one table per stage::

    [mesh]            preset and optional element-size overrides (MeshSettings)
    [geometry]        the wing (GeometrySettings; materials as sub-tables)
    [supports]        forms of the wing's supports (SupportSettings)
    [reference]       the contact reference model: static load, base state of its modes
    [identification]  the particle swarm and the bounds of (E, h, alpha), the rod area
    [modes]           modal solution of every model, correlation
    [flutter]         panels, piston theory, PK / p-method, speed range
    [study]           extensions, reference flight condition, angle-of-attack / altitude sweeps
    [output]          VTU files, figures, report

Every field is declared once, in SI units, with :func:`telewing.geometry.settings.setting`
(default, unit, allowed range, description); the mesh and geometry tables reuse the declarations
of :class:`~telewing.geometry.settings.MeshSettings` and
:class:`~telewing.geometry.settings.GeometrySettings`. The file uses the case's engineering units
and every key names its unit: a field ``chord_m`` [m] is ``chord_mm`` in the file, ``*_pa``
[Pa] is ``*_mpa`` [MPa], ``*_m2`` [m^2] is ``*_mm2`` [mm^2], ``*_rad`` is ``*_deg``, and a field
may declare its own file unit (altitudes in km). Conversion to SI happens only in
:func:`load_config` / :func:`config_from_dict`; inside the code everything is SI.

Validation (:class:`ConfigError`, a ``ValueError``): unknown tables or keys, wrong types
(a string for a number, a float for an integer, ...) and values outside their range are errors
that name the field (``[flutter] speed_max_mps``), its value and the allowed range in file units;
then the stage settings' own checks of impossible combinations run.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

from .contact.reference import BASE_STATES
from .contact.wing import CHORDWISE_LIMITERS, SLAVE_SIDES, SPANWISE_LOCKS, SupportSettings
from .equivalence.fitness import DEFAULT_MEASURE, MEASURES
from .equivalence.pso import WALLS
from .equivalence.wing import WING_SIDE_MOVES
from .fem.materials import IsotropicMaterial
from .flutter.methods import FLUTTER_METHODS
from .geometry.settings import (
    _MATERIAL_UNITS,
    PRESETS,
    CombinationError,
    GeometrySettings,
    MeshSettings,
    WingSettings,
    _validate_fields,
    allowed_range,
    outside_range,
    setting,
)

#: SI unit -> (file unit, SI value of one file unit, field-name suffix SI -> file).
UNIT_CONVERSIONS = {
    "m": ("mm", 1.0e-3, ("_m", "_mm")),
    "Pa": ("MPa", 1.0e6, ("_pa", "_mpa")),
    "m^2": ("mm^2", 1.0e-6, ("_m2", "_mm2")),
    "rad": ("deg", math.pi / 180.0, ("_rad", "_deg")),
    # a material sub-table (MATERIAL_KEYS converts its values): E in MPa in the file
    # (youngs_modulus_mpa), not Pa as in IsotropicMaterial; the key keeps its name
    _MATERIAL_UNITS: ("MPa, -, kg/m^3", 1.0, ("_material", "_material")),
}
#: Other file units a field may declare with ``file_unit``.
_FILE_UNITS = {"km": ("m", 1.0e3, ("_m", "_km")), "Pa": ("Pa", 1.0, ("_pa", "_pa"))}
#: Altitude range of the U.S. Standard Atmosphere 1976 model [m].
ATMOSPHERE_RANGE_M = (0.0, 86000.0)


class ConfigError(ValueError):
    """A configuration that cannot be used; the message names the field and the allowed range."""


def study_setting(default, unit: str, description: str, low=None, high=None, *,
                  low_open=False, high_open=False, choices=None, allowed=None,
                  file_unit: str | None = None, min_items: int = 0):
    """Declare a study settings field (see :func:`telewing.geometry.settings.setting`).

    Parameters
    ----------
    file_unit : str, optional
        Unit of the value in the configuration file when it differs from the default
        conversion of ``unit`` (``"km"`` for altitudes, ``"Pa"`` to keep pascals).
    min_items : int
        For tuple-valued fields: the smallest allowed number of items.
    """
    base = setting(default, unit, description, low, high, low_open, high_open, choices, allowed)
    meta = dict(base.metadata)
    meta.update(file_unit=file_unit, min_items=min_items)
    return field(default=default, metadata=MappingProxyType(meta))


@dataclass(frozen=True)
class FileField:
    """How one settings field appears in the configuration file."""

    name: str
    key: str
    unit: str
    factor: float
    meta: Mapping
    default: Any


def file_field(f: dataclasses.Field) -> FileField:
    """The file key, file unit and SI factor of a declared settings field."""
    meta = f.metadata
    unit = meta["unit"]
    conversion = None
    if meta.get("file_unit"):
        conversion = _FILE_UNITS[meta["file_unit"]]
        conversion = (meta["file_unit"], conversion[1], conversion[2])
    elif unit in UNIT_CONVERSIONS:
        conversion = UNIT_CONVERSIONS[unit]
    key, file_unit, factor = f.name, unit, 1.0
    if conversion is not None:
        file_unit, factor, (si_suffix, file_suffix) = conversion
        if f.name.endswith(si_suffix):
            key = f.name[: -len(si_suffix)] + file_suffix
    return FileField(f.name, key, file_unit, factor, meta, f.default)


def file_fields(cls) -> list[FileField]:
    """The declared fields of a settings dataclass as they appear in the file."""
    return [file_field(f) for f in dataclasses.fields(cls) if "unit" in f.metadata]


def file_range(ff: FileField) -> str:
    """Allowed range of a field in file units, for example ``"(0, 100000] mm"``."""
    meta = dict(ff.meta)
    for bound in ("low", "high"):
        if meta.get(bound) is not None:
            meta[bound] = meta[bound] / ff.factor
    text = allowed_range(meta)
    return text if ff.unit == "-" or meta.get("choices") or meta.get("allowed") \
        else f"{text} {ff.unit}"


# ----------------------------------------------------------------------------- stage settings


@dataclass(frozen=True)
class MeshConfig:
    """Mesh density: a preset of :data:`telewing.geometry.settings.PRESETS`, with overrides.

    Every field of :class:`~telewing.geometry.settings.MeshSettings` may be given in the
    ``[mesh]`` table (lengths in mm) and then replaces the preset's value.
    """

    preset: str = study_setting("coarse", "-", "Mesh preset: coarse (tests, quick start), "
                                "medium, or paper (the published size, ~1.1 M DOFs).",
                                choices=tuple(PRESETS))
    overrides: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))

    def __post_init__(self) -> None:
        _validate_fields(self)
        object.__setattr__(self, "overrides", MappingProxyType(dict(self.overrides)))

    def mesh_settings(self) -> MeshSettings:
        """The preset with the overrides applied (SI units)."""
        return dataclasses.replace(PRESETS[self.preset], **dict(self.overrides))


@dataclass(frozen=True)
class SupportConfig:
    """Forms of the wing's supports (docs/method.md §2; :class:`~telewing.contact.wing.
    SupportSettings`)."""

    chordwise_limiter: str = study_setting(
        "relative_guide", "-", "Chordwise limiter: X of the wing side equals X of the middle "
        "part at every contact point, plus u_X = 0 on the wing's mid-plane nodes inside the "
        "fuselage (relative_guide); the tie alone (relative); or X fixed on the contact faces "
        "of both sides (absolute, locks torsion).",
        choices=CHORDWISE_LIMITERS)
    spanwise_lock: str = study_setting(
        "mean", "-", "Spanwise lock: mean Y displacement of the actuator parts' inner end faces "
        "is zero (mean, RBE3-like) or Y fixed on every node of those faces (every_node).",
        choices=SPANWISE_LOCKS)
    slave_side: str = study_setting("wing", "-", "Side of each interface that carries the "
                                    "mortar multipliers.", choices=SLAVE_SIDES)

    def __post_init__(self) -> None:
        _validate_fields(self)

    def support_settings(self) -> SupportSettings:
        return SupportSettings(self.chordwise_limiter, self.spanwise_lock, self.slave_side)


@dataclass(frozen=True)
class ReferenceConfig:
    """The contact reference model at the smallest extension (docs/method.md §3)."""

    pressure_pa: float = study_setting(
        1.0, "Pa", "Uniform pressure on the lower skin, pushing up, of the static cases.",
        0.0, 1.0e6, low_open=True, file_unit="Pa")
    modal_base_state: str = study_setting(
        "loaded", "-", "Base state of the reference modes: the contact state of the static "
        "solution (loaded: its closed points tied along the normal, open points free, as a "
        "linear perturbation step after the static step) or every contact point of the "
        "overlap closed (touching).",
        choices=tuple(BASE_STATES))

    def __post_init__(self) -> None:
        _validate_fields(self)


#: How the study obtains the rod parameters.
IDENTIFICATION_METHODS = ("swarm", "given")


@dataclass(frozen=True)
class IdentificationConfig:
    """Particle swarm identification of the rod parameters (docs/method.md §5).

    E is searched on a log10 scale, h and alpha linearly; by default a coordinate that leaves the
    box is put back on its boundary and that velocity component is set to zero (absorbing walls;
    ``walls = "reflecting"`` mirrors it back instead; see :mod:`telewing.equivalence.pso`).
    """

    n_particles: int = study_setting(50, "-", "Swarm size (population).", 1, 10000)
    n_iterations: int = study_setting(50, "-", "Iterations, including the initial swarm.",
                                      1, 10000)
    inertia: float = study_setting(0.7298, "-", "Inertia weight w.", 0.0, 1.0, high_open=True)
    cognitive: float = study_setting(1.49618, "-", "Cognitive coefficient c1.", 0.0, 10.0)
    social: float = study_setting(1.49618, "-", "Social coefficient c2.", 0.0, 10.0)
    seed: int = study_setting(0, "-", "Seed of the random generator (repeatable runs).",
                              0, 2**63 - 1)
    walls: str = study_setting(
        "absorbing", "-", "How the search box's bounds are enforced: 'absorbing' (a coordinate "
        "that leaves the box is put on the bound, its velocity set to zero) or 'reflecting' "
        "(mirrored back into the box, its velocity reversed); docs/equivalence.md.",
        choices=tuple(WALLS))
    youngs_modulus_min_pa: float = study_setting(
        1.0e7, "Pa", "Lower bound of the rod modulus E.", 0.0, None, low_open=True)
    youngs_modulus_max_pa: float = study_setting(
        1.0e12, "Pa", "Upper bound of the rod modulus E.", 0.0, None, low_open=True)
    gap_min_m: float = study_setting(5.0e-5, "m", "Lower bound of the contact surface "
                                     "distance h.", 0.0, None, low_open=True)
    gap_max_m: float = study_setting(1.0e-3, "m", "Upper bound of h.", 0.0, None,
                                     low_open=True)
    length_coefficient_min: float = study_setting(
        1.0, "-", "Lower bound of the element length coefficient alpha.", 1.0, None)
    length_coefficient_max: float = study_setting(10.0, "-", "Upper bound of alpha.", 1.0,
                                                  None)
    rod_area_m2: float = study_setting(1.0e-6, "m^2", "Cross-section area A of every rod "
                                       "(fixed, not identified).", 0.0, None, low_open=True)
    fitness: str = study_setting(
        DEFAULT_MEASURE, "-", "Fitness criterion of the swarm on the focus region's static "
        "response: 'relative_error' (1 - |u_eq - u_ref| / |u_ref|, the default: it scores 1 "
        "only for equal shape and size), 'cosine' (the article's criterion, blind to the size "
        "of the response) or 'cosine_magnitude' (cosine times the norm ratio); "
        "docs/equivalence.md.", choices=tuple(MEASURES))
    wing_side_move: str = study_setting(
        "offset_rods", "-", "How the wing-side contact nodes are moved by h: 'offset_rods' "
        "(the default: the rods start at x + h n, the mesh is unchanged; rods only change, "
        "Woodbury fast path) or 'surface_nodes' (docs/method.md §4 literally: the mesh nodes "
        "move, thinning the element layer next to the interface; dense Schur fast path, much "
        "slower); docs/equivalence.md.", choices=WING_SIDE_MOVES)
    method: str = study_setting(
        "swarm", "-", "How (E, h, alpha) are obtained: 'swarm' identifies them "
        "(docs/method.md §5); "
        "'given' takes given_youngs_modulus, given_gap and given_length_coefficient (for "
        "example parameters identified on another mesh) and only correlates.",
        choices=IDENTIFICATION_METHODS)
    given_youngs_modulus_pa: float = study_setting(
        7412.85e6, "Pa", "Rod modulus E used with method = 'given' (default: the published "
        "value).", 0.0, None, low_open=True)
    given_gap_m: float = study_setting(2.5e-4, "m", "Contact surface distance h used with "
                                       "method = 'given'.", 0.0, None, low_open=True)
    given_length_coefficient: float = study_setting(
        4.14, "-", "Element length coefficient alpha used with method = 'given'.", 1.0, None)

    def __post_init__(self) -> None:
        _validate_fields(self)
        for lo, hi in (("youngs_modulus_min_pa", "youngs_modulus_max_pa"),
                       ("gap_min_m", "gap_max_m"),
                       ("length_coefficient_min", "length_coefficient_max")):
            a, b = getattr(self, lo), getattr(self, hi)
            if not a < b:
                fa, fb = (file_field(f) for f in dataclasses.fields(self) if f.name in (lo, hi))
                unit = "" if fa.unit == "-" else f" {fa.unit}"
                raise ConfigError(
                    f"[identification] {fa.key} = {a / fa.factor:g}{unit} must be smaller than "
                    f"{fb.key} = {b / fb.factor:g}{unit} (reversed or empty bounds)")


@dataclass(frozen=True)
class ModesConfig:
    """Modal solutions of the reference and the equivalent models (docs/method.md §6)."""

    n_modes: int = study_setting(12, "-", "Modes computed per model (at least the flutter "
                                 "modes).", 1, 200)
    n_correlation_modes: int = study_setting(
        4, "-", "Leading out-of-plane wing modes (bending, torsion; docs/modal.md) of the "
        "reference paired one to one with the equivalent model's leading out-of-plane wing "
        "modes, found among the n_modes computed.", 1, 200)

    def __post_init__(self) -> None:
        _validate_fields(self)
        if self.n_correlation_modes > self.n_modes:
            raise ConfigError(f"[modes] n_correlation_modes = {self.n_correlation_modes} must "
                              f"be <= n_modes = {self.n_modes}")


@dataclass(frozen=True)
class FlutterConfig:
    """Aerodynamic panels, piston theory and the flutter solver (docs/method.md §7)."""

    n_modes: int = study_setting(10, "-", "Modes of the flutter equation (the first N).",
                                 1, 200)
    method: str = study_setting("pk", "-", "PK method (Nastran form) or p-method.",
                                choices=tuple(FLUTTER_METHODS))
    tracking: str = study_setting("mac", "-", "Mode tracking correlation.",
                                  choices=("mac", "mac_pole"))
    n_span_panels: int = study_setting(40, "-", "Panels spanwise (uniform) on the exposed "
                                       "wing.", 1, 1000)
    n_chord_panels: int = study_setting(15, "-", "Panels chordwise.", 1, 1000)
    spline_max_points: int = study_setting(
        8000, "-", "Cap on the structural points of the infinite plate spline (the exposed "
        "upper skin's nodes, thinned evenly when there are more: the spline is a dense solve "
        "of that order).", 3, 100000)
    chordwise_spacing: str = study_setting("cosine", "-", "Chordwise panel spacing (cosine: "
                                           "dense at the leading edge).",
                                           choices=("cosine", "uniform"))
    faces: str = study_setting("both", "-", "Wetted faces of piston theory.",
                               choices=("both", "upper", "lower"))
    coefficients: str = study_setting("piston", "-", "Third-order piston theory or Van Dyke's "
                                      "coefficients.", choices=("piston", "van_dyke"))
    aero_damping: bool = study_setting(True, "-", "Keep the aerodynamic damping term.",
                                       choices=(True, False))
    structural_damping_g: float = study_setting(0.0, "-", "Modal structural damping g of "
                                                "every mode.", 0.0, 1.0)
    speed_min_mps: float = study_setting(300.0, "m/s", "Lowest speed of the sweep.", 0.0,
                                         None, low_open=True)
    speed_max_mps: float = study_setting(6000.0, "m/s", "Highest speed V_max of the sweep "
                                         "(no crossing below it: no flutter below V_max).",
                                         0.0, None, low_open=True)
    n_speeds: int = study_setting(58, "-", "Speeds of the sweep (equally spaced; crossings are "
                                  "refined between them).", 2, 100000)
    refine: bool = study_setting(True, "-", "Refine every crossing between its bracketing "
                                 "speeds.", choices=(True, False))
    hump_peak_g: float = study_setting(
        0.01, "-", "Peak damping g above which a hump (a mode whose g crosses zero and is "
        "stable again within the speed range) is the flutter point; humps at or below it are "
        "listed and flagged, not taken (0: every hump counts). Default 0.01, the low end of the "
        "structural damping g = 0.01-0.03 of real structures (docs/aero_flutter.md, "
        "'Crossings and humps').", 0.0, 1.0)

    def __post_init__(self) -> None:
        _validate_fields(self)
        if not self.speed_min_mps < self.speed_max_mps:
            raise ConfigError(
                f"[flutter] empty speed range: speed_min_mps = {self.speed_min_mps:g} m/s must "
                f"be smaller than speed_max_mps = {self.speed_max_mps:g} m/s")


#: Largest |angle of attack| [rad] of the study: piston theory's expansion in M delta needs the
#: hypersonic similarity parameter M |delta| <= 1 (Ashley and Zartarian 1956;
#: ``PistonTheory.max_similarity``), and on both faces the flow deflection is |g'| + |aoa| >=
#: |aoa| on every panel, so beyond 1 / M_min = 1 / 4 rad (14.32 deg; M_min = 4, the lower end of
#: piston theory's Mach range) no Mach of the range represents the flow (docs/aero_flutter.md,
#: "Angle of attack").
AOA_LIMIT_RAD = 0.25


def _check_sweep(name: str, values, lo: float, hi: float, unit: str, scale: float) -> None:
    for v in values:
        if not lo <= v <= hi:
            raise ConfigError(f"[study] {name}: {v / scale:g} {unit} is outside the allowed "
                              f"range [{lo / scale:g}, {hi / scale:g}] {unit}")


@dataclass(frozen=True)
class StudyConfig:
    """Morph states and flight conditions of the study (docs/method.md §8).

    The flutter point at (reference altitude, reference angle of attack) is computed for every
    extension; the angle-of-attack sweep runs at the reference altitude and the altitude sweep
    at the reference angle of attack; a condition that appears twice is computed once.
    """

    extensions_m: tuple[float, ...] = study_setting(
        (1.0, 1.25, 1.5, 1.75, 2.0), "m", "Extension lengths e of the morph states (the first "
        "identification is always at the geometry's extension_min).",
        allowed="values in [extension_min, extension_max]", min_items=1)
    reference_altitude_m: float = study_setting(
        20000.0, "m", "Altitude of the reference flight condition.", *ATMOSPHERE_RANGE_M,
        file_unit="km")
    reference_aoa_rad: float = study_setting(
        0.0, "rad", "Angle of attack of the reference flight condition (|aoa| <= 1/4 rad = "
        "14.32 deg: piston theory needs M |flow deflection| <= 1 at Mach >= 4; "
        "docs/aero_flutter.md).", -AOA_LIMIT_RAD, AOA_LIMIT_RAD)
    aoa_sweep_rad: tuple[float, ...] = study_setting(
        tuple(math.radians(a) for a in (0, 2, 4, 6, 8, 10)), "rad",
        "Angles of attack of the sweep at the reference altitude (empty: no sweep; "
        "|aoa| <= 14.32 deg as for reference_aoa).",
        allowed=f"values in [{-math.degrees(AOA_LIMIT_RAD):g}, "
                f"{math.degrees(AOA_LIMIT_RAD):g}] deg")
    altitude_sweep_m: tuple[float, ...] = study_setting(
        (18000.0, 19000.0, 20000.0, 21000.0, 22000.0), "m",
        "Altitudes of the sweep at the reference angle of attack (empty: no sweep).",
        allowed="values in [0, 86] km", file_unit="km")
    correlate_states: bool = study_setting(
        True, "-", "Solve the contact reference at every other extension too and correlate "
        "that state's rod model with it (static error, frequencies, MAC against the accuracy "
        "bounds; docs/equivalence.md, 'Every morph state'). One contact solve per extension, "
        "run one at a time.", choices=(True, False))

    def __post_init__(self) -> None:
        _validate_fields(self)
        for name in ("extensions_m", "aoa_sweep_rad", "altitude_sweep_m"):
            object.__setattr__(self, name, tuple(float(v) for v in getattr(self, name)))
        if not self.extensions_m:
            raise ConfigError("[study] extensions_mm must list at least one extension")
        _check_sweep("altitude_sweep_km", self.altitude_sweep_m, *ATMOSPHERE_RANGE_M, "km", 1e3)
        limit = math.degrees(AOA_LIMIT_RAD)
        for a in self.aoa_sweep_rad:  # reference_aoa_rad: its declared range
            if not abs(a) <= AOA_LIMIT_RAD:
                raise ConfigError(
                    f"[study] aoa_sweep_deg: {math.degrees(a):g} deg is outside the allowed "
                    f"range [{-limit:g}, {limit:g}] deg (piston theory needs the hypersonic "
                    f"similarity parameter M |aoa| <= 1 at Mach >= 4; docs/aero_flutter.md)")

    def conditions(self) -> tuple[tuple[float, float], ...]:
        """Distinct flight conditions (altitude [m], aoa [rad]) in a stable order."""
        out = [(self.reference_altitude_m, self.reference_aoa_rad)]
        out += [(self.reference_altitude_m, a) for a in self.aoa_sweep_rad]
        out += [(h, self.reference_aoa_rad) for h in self.altitude_sweep_m]
        seen, unique = set(), []
        for h, a in out:
            key = (round(h, 6), round(a, 12))
            if key not in seen:
                seen.add(key)
                unique.append((h, a))
        return tuple(unique)


@dataclass(frozen=True)
class OutputConfig:
    """Files of the run folder besides summary.json and the flutter table."""

    vtu: bool = study_setting(True, "-", "Write VTU files (meshes, static fields, mode "
                              "shapes) for ParaView.", choices=(True, False))
    figures: bool = study_setting(True, "-", "Write the PNG figures.", choices=(True, False))
    report: bool = study_setting(True, "-", "Write the one-page Markdown report.",
                                 choices=(True, False))
    nastran: bool = study_setting(True, "-", "Write each state's rod-equivalent model with its "
                                  "SOL 145 flutter deck as a Nastran bulk data file.",
                                  choices=(True, False))
    nastran95: bool = study_setting(
        False, "-", "Write the NASTRAN-95 deck of the reference state (extension_min, reference "
        "altitude and angle of attack) and, when NASTRAN-95 is installed, run it: its flutter "
        "point beside telewing's in report.md and summary.json (docs/nastran.md; minutes).",
        choices=(True, False))
    nastran95_structure: str = study_setting(
        "modal", "-", "What the NASTRAN-95 deck gives of the structure: the exact modal "
        "reduction of the flutter basis onto the spline points (modal, about 5 min on the "
        "coarse mesh) or telewing's assembled K and M with the supports (matrices, about 15 "
        "min; docs/nastran.md).", choices=("modal", "matrices"))

    def __post_init__(self) -> None:
        _validate_fields(self)


@dataclass(frozen=True)
class Config:
    """Settings of the whole study, one attribute per stage (SI units)."""

    mesh: MeshConfig = field(default_factory=MeshConfig)
    geometry: GeometrySettings = field(default_factory=GeometrySettings)
    supports: SupportConfig = field(default_factory=SupportConfig)
    reference: ReferenceConfig = field(default_factory=ReferenceConfig)
    identification: IdentificationConfig = field(default_factory=IdentificationConfig)
    modes: ModesConfig = field(default_factory=ModesConfig)
    flutter: FlutterConfig = field(default_factory=FlutterConfig)
    study: StudyConfig = field(default_factory=StudyConfig)
    output: OutputConfig = field(default_factory=OutputConfig)

    def __post_init__(self) -> None:
        g = self.geometry
        for e in self.study.extensions_m:
            if not g.extension_min_m - 1e-12 <= e <= g.extension_max_m + 1e-12:
                raise ConfigError(
                    f"[study] extensions_mm: {1e3 * e:g} mm is outside the allowed range "
                    f"[{1e3 * g.extension_min_m:g}, {1e3 * g.extension_max_m:g}] mm "
                    f"([geometry] extension_min_mm, extension_max_mm)")
        if self.flutter.n_modes > self.modes.n_modes:
            raise ConfigError(f"[flutter] n_modes = {self.flutter.n_modes} must be <= [modes] "
                              f"n_modes = {self.modes.n_modes}")
        try:
            self.wing_settings()
        except CombinationError as exc:
            raise ConfigError(f"[mesh] {in_file_units(exc)}") from None
        except ValueError as exc:
            raise ConfigError(f"[mesh] {exc}") from None

    def wing_settings(self) -> WingSettings:
        """Geometry and mesh settings of the wing mesher."""
        return WingSettings(self.geometry, self.mesh.mesh_settings())


#: Tables of the file, in order, with the settings class of each.
SECTIONS: Mapping[str, type] = MappingProxyType({
    "mesh": MeshConfig, "geometry": GeometrySettings, "supports": SupportConfig,
    "reference": ReferenceConfig, "identification": IdentificationConfig,
    "modes": ModesConfig, "flutter": FlutterConfig, "study": StudyConfig,
    "output": OutputConfig,
})
#: Keys of a material sub-table (file units) -> IsotropicMaterial argument and SI factor.
MATERIAL_KEYS = {"youngs_modulus_mpa": ("youngs_modulus_pa", 1.0e6),
                 "poisson_ratio": ("poisson_ratio", 1.0),
                 "density_kgm3": ("density_kgm3", 1.0)}


# ----------------------------------------------------------------------------------- loading


def _type_name(value) -> str:
    return {bool: "boolean", int: "integer", float: "float", str: "string", list: "array",
            dict: "table"}.get(type(value), type(value).__name__)


def _convert_scalar(where: str, ff: FileField, value):
    """One file value -> SI value, checking its type and range (file units in messages)."""
    default = ff.default
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ConfigError(f"{where} must be a boolean (true or false), got "
                              f"{_type_name(value)} {value!r}")
        return value
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where} must be an integer, got {_type_name(value)} {value!r}")
    elif isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"{where} must be a number, got {_type_name(value)} {value!r}")
        value = float(value)
    elif isinstance(default, str):
        if not isinstance(value, str):
            raise ConfigError(f"{where} must be a string, got {_type_name(value)} {value!r}")
    meta = ff.meta
    if meta.get("choices"):
        if value not in meta["choices"]:
            raise ConfigError(f"{where} = {value!r}; allowed: {file_range(ff)}")
        return value
    if isinstance(value, int | float):
        si = to_si(value, ff.factor) if isinstance(value, float) else value
        if outside_range(si, meta):
            unit = "" if ff.unit == "-" else f" {ff.unit}"
            raise ConfigError(f"{where} = {value:g}{unit} is outside the allowed range "
                              f"{file_range(ff)}")
        return si
    return value


def _convert_value(where: str, ff: FileField, value):
    if isinstance(ff.default, tuple):
        if not isinstance(value, list):
            raise ConfigError(f"{where} must be an array of numbers, got {_type_name(value)} "
                              f"{value!r}")
        if len(value) < ff.meta.get("min_items", 0):
            raise ConfigError(f"{where} must have at least {ff.meta['min_items']} value(s)")
        out = []
        for v in value:
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise ConfigError(f"{where} must be an array of numbers, got an item "
                                  f"{_type_name(v)} {v!r}")
            out.append(to_si(float(v), ff.factor))
        return tuple(out)
    if isinstance(ff.default, IsotropicMaterial):
        if not isinstance(value, dict):
            raise ConfigError(f"{where} must be a table with keys {', '.join(MATERIAL_KEYS)}; "
                              f"got {_type_name(value)}")
        unknown = sorted(set(value) - set(MATERIAL_KEYS))
        if unknown:
            raise ConfigError(f"{where}: unknown key(s) {', '.join(unknown)}; allowed: "
                              f"{', '.join(MATERIAL_KEYS)}")
        kwargs = {"youngs_modulus_pa": ff.default.youngs_modulus_pa,
                  "poisson_ratio": ff.default.poisson_ratio,
                  "density_kgm3": ff.default.density_kgm3}
        for key, v in value.items():
            name, factor = MATERIAL_KEYS[key]
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise ConfigError(f"{where}.{key} must be a number, got {_type_name(v)} {v!r}")
            kwargs[name] = to_si(float(v), factor)
        try:
            return IsotropicMaterial(name=ff.default.name, **kwargs)
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"{where}: {exc}; allowed: {_MATERIAL_RANGE_FILE}") from None
    return _convert_scalar(where, ff, value)


_MATERIAL_RANGE_FILE = "youngs_modulus_mpa > 0, -1 < poisson_ratio < 0.5, density_kgm3 >= 0"


def read_section(name: str, cls, table) -> Any:
    """One section of a settings file as its dataclass, every key checked.

    Parameters
    ----------
    name : str
        The section's name in messages (``"identification"``, ``"model.flutter"``).
    cls : type
        A section dataclass of :data:`SECTIONS` (its :func:`file_fields` are the keys).
    table : dict
        The section's table as read from TOML, in the file's units (mm, MPa, Hz, km, deg).

    Raises
    ------
    ConfigError
        An unknown key (the allowed keys listed), a value of the wrong type or outside its
        range, or a combination the dataclass rejects; the message names ``[name] key``.
    """
    if not isinstance(table, dict):
        raise ConfigError(f"[{name}] must be a table, got {_type_name(table)}")
    table = dict(table)
    fields = {ff.key: ff for ff in file_fields(cls)}
    kwargs: dict[str, Any] = {}
    overrides = {}
    mesh_fields = {ff.key: ff for ff in file_fields(MeshSettings)} if cls is MeshConfig else {}
    for key, value in table.items():
        where = f"[{name}] {key}"
        if key in fields:
            kwargs[fields[key].name] = _convert_value(where, fields[key], value)
        elif key in mesh_fields:
            overrides[mesh_fields[key].name] = _convert_value(where, mesh_fields[key], value)
        else:
            allowed = sorted(fields) + sorted(mesh_fields)
            raise ConfigError(f"[{name}]: unknown key {key!r}; allowed keys: "
                              f"{', '.join(allowed)}")
    if cls is MeshConfig:
        kwargs["overrides"] = overrides
    try:
        return cls(**kwargs)
    except ConfigError:
        raise
    except CombinationError as exc:
        raise ConfigError(f"[{name}] {in_file_units(exc)}") from None
    except ValueError as exc:
        raise ConfigError(f"[{name}] {exc}") from None


def in_file_units(exc: CombinationError) -> str:
    """A geometry/mesh combination error worded with the file's keys and units (mm)."""
    keys = {ff.name: ff.key for cls in (GeometrySettings, MeshSettings) for ff in file_fields(cls)}
    return exc.render(field_name=lambda n: keys.get(n, n), length=lambda v: f"{1e3 * v:.6g} mm")


def config_from_dict(data: Mapping) -> Config:
    """Build and validate a :class:`Config` from parsed TOML (file units).

    Raises
    ------
    ConfigError
        Naming the table and key of the first invalid entry and its allowed range.
    """
    unknown = sorted(set(data) - set(SECTIONS))
    if unknown:
        raise ConfigError(f"unknown table(s) {', '.join(repr(u) for u in unknown)}; allowed: "
                          f"{', '.join(SECTIONS)}")
    parts = {name: read_section(name, cls, data[name]) for name, cls in SECTIONS.items()
             if name in data}
    try:
        return Config(**parts)
    except ConfigError:
        raise
    except ValueError as exc:
        raise ConfigError(str(exc)) from None


def load_config(path) -> Config:
    """Read and validate a TOML configuration file (see :func:`config_from_dict`).

    Raises
    ------
    ConfigError
        The file cannot be read, is not TOML, or holds an invalid setting.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"cannot read the configuration {path}: {exc}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path} is not a valid TOML file: {exc}") from None
    return config_from_dict(data)


def to_file_dict(config: Config) -> dict:
    """The configuration in file units and keys (the inverse of :func:`config_from_dict`);
    JSON- and TOML-ready. Mesh overrides appear as keys of the ``mesh`` table."""
    out: dict[str, dict] = {}
    for name, cls in SECTIONS.items():
        obj = getattr(config, name)
        table: dict[str, Any] = {}
        for ff in file_fields(cls):
            table[ff.key] = _to_file_value(ff, getattr(obj, ff.name))
        if cls is MeshConfig:
            mesh_fields = {ff.name: ff for ff in file_fields(MeshSettings)}
            for key, value in sorted(obj.overrides.items()):
                table[mesh_fields[key].key] = _to_file_value(mesh_fields[key], value)
        out[name] = table
    return out


def _to_file_value(ff: FileField, value):
    if isinstance(value, IsotropicMaterial):
        return {"youngs_modulus_mpa": value.youngs_modulus_pa / 1e6,
                "poisson_ratio": value.poisson_ratio, "density_kgm3": value.density_kgm3}
    if isinstance(value, tuple):
        return [_round(v / ff.factor) for v in value]
    if isinstance(value, float):
        return _round(value / ff.factor)
    return value


def to_si(value: float, factor: float) -> float:
    """``value`` in file units times ``factor`` (the SI value of one file unit), exact for
    decimal values of the decimal prefixes: 72 mm is 72 / 1000 = 0.072 m, not
    72 * 0.001 = 0.07200000000000001 m (so that a file written from the defaults reads back
    equal to them)."""
    inverse = 1.0 / factor
    if factor < 1.0 and inverse == round(inverse):
        return value / round(inverse)
    return value * factor


def _round(x: float) -> float:
    """Undo the round-off of the SI -> file unit conversion (12 significant digits)."""
    return float(f"{x:.12g}")

