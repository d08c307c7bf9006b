"""Calibration of the default wing against the published reference model (docs/calibration.md).

The article gives the reference model's first four natural frequencies (out-of-plane wing
modes at e = 1000 mm: 8.83, 55.26, 64.53, 126.91 Hz; mode 1 first bending, mode 2 torsion) and
its flutter point at 1000 mm / 20 km / 0 deg (1868.29 m/s, Mach 6.33, 37.50 Hz, modes 1 and 2
coupling), but not the dimensions that decide them. :func:`evaluate_wing` computes these
figures for one set of geometry settings on one mesh preset — the contact reference model
linearised about its static reference state, its mode classes, and the flutter point of its
own modes through the same spline / piston theory / PK chain as the study — and
:func:`calibration_error` scores them against :data:`TARGETS`.

Nothing here prints or writes files: ``benchmarks/calibrate.py`` runs the search, the
sensitivity table and writes the chosen set.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .config import FlutterConfig
from .contact.reference import build_reference_model, reference_modes, reference_static
from .contact.wing import DEFAULT_SUPPORTS, SupportSettings
from .fem.materials import ALUMINIUM, STEEL, TITANIUM
from .flutter.wing import wing_modal_basis
from .geometry.settings import GeometrySettings, preset
from .geometry.wing_mesh import build_wing_mesh
from .modal.classes import ModeClasses, wing_mode_classes
from .study.flutter_stage import exposed_planform, flutter_point


@dataclass(frozen=True)
class CalibrationTargets:
    """Published figures of the reference model (docs/calibration.md).

    Attributes
    ----------
    frequencies_hz : tuple of float
        First four out-of-plane wing modes at the smallest extension [Hz].
    flutter_speed_mps, flutter_mach, flutter_frequency_hz : float
        Flutter point at ``extension_m``, ``altitude_m``, ``aoa_rad``.
    coupled_modes : tuple of int
        1-based out-of-plane modes that couple.
    """

    frequencies_hz: tuple[float, ...] = (8.83, 55.26, 64.53, 126.91)
    flutter_speed_mps: float = 1868.29
    flutter_mach: float = 6.33
    flutter_frequency_hz: float = 37.50
    coupled_modes: tuple[int, ...] = (1, 2)
    extension_m: float = 1.0
    altitude_m: float = 20000.0
    aoa_rad: float = 0.0


TARGETS = CalibrationTargets()
#: Mode classes of the wing's first four out-of-plane modes in the article: first bending, then
#: torsion (the classes of modes 3 and 4 are not published).
TARGET_CLASSES = ("bending", "torsion")
#: Calibration tolerances: frequencies 3 %, flutter speed and frequency 5 %.
FREQUENCY_TOLERANCE = 0.03
FLUTTER_TOLERANCE = 0.05


@dataclass(frozen=True)
class WingEvaluation:
    """The calibration figures of one geometry on one preset.

    Attributes
    ----------
    frequencies_hz : ndarray, shape (n_modes,)
        All modes of the reference model (loaded base state by default) [Hz].
    classes : ModeClasses
    out_of_plane_hz : ndarray, shape (k,)
        The out-of-plane wing modes' frequencies, ascending [Hz].
    flutter_speed_mps, flutter_mach, flutter_frequency_hz : float
        NaN without flutter in the speed range.
    coupled_modes : tuple of int
        1-based indices (into all modes) of the modes participating in the flutter crossing.
    coupled_out_of_plane : tuple of int
        The same modes numbered among the out-of-plane wing modes (1 = first out-of-plane).
    mass_kg : float
        Total mass of the model.
    closed_fraction : tuple of float
        Closed share of each interface in the static reference state.
    seconds : float
    """

    frequencies_hz: np.ndarray
    classes: ModeClasses
    out_of_plane_hz: np.ndarray
    flutter_speed_mps: float
    flutter_mach: float
    flutter_frequency_hz: float
    coupled_modes: tuple[int, ...]
    coupled_out_of_plane: tuple[int, ...]
    mass_kg: float
    closed_fraction: tuple[float, ...]
    seconds: float


def evaluate_wing(
    geometry: GeometrySettings,
    preset_name: str = "coarse",
    *,
    supports: SupportSettings = DEFAULT_SUPPORTS,
    base_state: str = "loaded",
    n_modes: int = 12,
    flutter: FlutterConfig | None = None,
    targets: CalibrationTargets = TARGETS,
    extension_m: float | None = None,
    with_flutter: bool = True,
) -> WingEvaluation:
    """Modes, mode classes and reference flutter point of the contact reference model.

    Parameters
    ----------
    geometry : GeometrySettings
    preset_name : str
        Mesh preset.
    supports : SupportSettings
    base_state : {"loaded", "touching"}
        Base state of the modes.
    n_modes : int
        Modes computed; the first ``flutter.n_modes`` enter the flutter equation.
    flutter : FlutterConfig, optional
        Flutter settings (default: the study's).
    targets : CalibrationTargets
        The flight condition of the flutter point.
    extension_m : float, optional
        Extension [m] (default ``targets.extension_m``).
    with_flutter : bool
        Compute the flutter point (else its figures are NaN and no modes couple).
    """
    t0 = time.perf_counter()
    flutter = flutter or FlutterConfig()
    e = targets.extension_m if extension_m is None else extension_m
    model = build_wing_mesh(preset(preset_name, geometry)).at_extension(e)
    ref = build_reference_model(model, supports)
    static = reference_static(ref)
    modes = reference_modes(ref, max(n_modes, flutter.n_modes),
                            static if base_state == "loaded" else None)
    classes = wing_mode_classes(ref.model.mesh, ref.dofmap, ref.m, modes.phi)
    oop = classes.out_of_plane
    nan = float("nan")
    speed = mach = frequency = nan
    coupled: tuple[int, ...] = ()
    if with_flutter:
        basis = wing_modal_basis(model, ref.dofmap, modes, flutter.n_modes,
                                 flutter.structural_damping_g, flutter.spline_max_points)
        point = flutter_point(basis, exposed_planform(model.settings.geometry, e),
                              targets.altitude_m, targets.aoa_rad, flutter, e)
        pts = point.points
        coupled = point.coupled_modes
        if pts.has_flutter:
            speed, mach = float(pts.flutter_speed_mps), float(pts.flutter_mach)
            frequency = float(pts.flutter_frequency_hz)
    rank = {int(m) + 1: k + 1 for k, m in enumerate(oop)}
    closed = tuple(float(s.closed.mean()) for s in static.interfaces)
    mass = _total_mass_kg(ref)
    return WingEvaluation(
        frequencies_hz=modes.frequencies_hz, classes=classes,
        out_of_plane_hz=modes.frequencies_hz[oop],
        flutter_speed_mps=speed, flutter_mach=mach, flutter_frequency_hz=frequency,
        coupled_modes=tuple(coupled),
        coupled_out_of_plane=tuple(rank.get(m, 0) for m in coupled),
        mass_kg=mass, closed_fraction=closed, seconds=time.perf_counter() - t0)


def _total_mass_kg(ref) -> float:
    """Total mass [kg]: the X-translation block of M summed (rigid translation along X)."""
    dofs = ref.dofmap.index[:, 0]
    dofs = dofs[dofs >= 0]
    return float(ref.m[dofs][:, dofs].sum())


def calibration_error(ev: WingEvaluation, targets: CalibrationTargets = TARGETS,
                      flutter_weight: float = 1.0) -> float:
    """Score of an evaluation: the root mean square of the relative errors of the four
    out-of-plane frequencies and (weighted by ``flutter_weight``) of the flutter speed and
    frequency, plus a penalty of 1 for each wrong class of modes 1-2 and for a coupled pair
    other than the published one. Lower is better; 0 is the article."""
    f = ev.out_of_plane_hz[: len(targets.frequencies_hz)]
    tf = np.asarray(targets.frequencies_hz[: f.size])
    errors = list((f - tf) / tf)
    errors += [1.0] * (len(targets.frequencies_hz) - f.size)
    if np.isfinite(ev.flutter_speed_mps):
        errors += [flutter_weight * (ev.flutter_speed_mps / targets.flutter_speed_mps - 1.0),
                   flutter_weight * (ev.flutter_frequency_hz / targets.flutter_frequency_hz
                                     - 1.0)]
    else:
        errors += [flutter_weight, flutter_weight]
    penalty = 0.0
    oop_classes = [ev.classes.classes[i] for i in ev.classes.out_of_plane[:2]]
    penalty += sum(c != t for c, t in zip(oop_classes, TARGET_CLASSES, strict=False))
    if flutter_weight > 0.0 and set(ev.coupled_out_of_plane[:2]) != set(targets.coupled_modes):
        penalty += 1.0
    return float(np.sqrt(np.mean(np.square(errors)))) + penalty


def with_values(geometry: GeometrySettings, values: Mapping[str, float]) -> GeometrySettings:
    """``geometry`` with the named fields replaced (SI values)."""
    return dataclasses.replace(geometry, **{k: float(v) for k, v in values.items()})


@dataclass(frozen=True)
class CalibrationParameter:
    """One free value of the calibration, in the configuration file's units.

    Attributes
    ----------
    name : str
        Name in file units (``*_mm`` in mm, ``*_over_c`` a fraction of the chord).
    low, high : float
        The plausible range (docs/calibration.md gives the reason of each).
    why : str
        One line: why this range.
    """

    name: str
    low: float
    high: float
    why: str


#: The calibration's free values and their plausible ranges for a 1 m chord, 120 mm thick
#: aluminium wing with a steel telescopic actuator (docs/calibration.md).
PARAMETERS = (
    CalibrationParameter("middle_half_height_mm", 10.0, 35.0,
                         "middle (fixed) actuator part: Z in [-h, h]; a 20-70 mm tall slide "
                         "leaves upper and lower parts of 15-45 mm in the 120 mm section"),
    CalibrationParameter("actuator_width_mm", 40.0, 100.0,
                         "chordwise width of the actuator stack: 4-10 % of the chord"),
    CalibrationParameter("actuator_x_center_over_c", 0.25, 0.40,
                         "actuator centre near the section's thickest part (30 % chord)"),
    CalibrationParameter("front_spar_x_over_c", 0.10, 0.30,
                         "front spar of a two-spar box: 10-30 % chord"),
    CalibrationParameter("rear_spar_x_over_c", 0.45, 0.75,
                         "rear spar: 45-75 % chord (room for control surfaces behind it)"),
    CalibrationParameter("skin_thickness_mm", 1.0, 4.0,
                         "skins of a 1 m chord metal wing: 1-4 mm"),
    CalibrationParameter("spar_thickness_mm", 1.5, 6.0, "spar webs: 1.5-6 mm"),
    CalibrationParameter("rib_thickness_mm", 1.0, 3.0, "ribs: 1-3 mm"),
    CalibrationParameter("actuator_material", 0.0, 3.0 - 1e-9,
                         "the actuator's metal, a choice: [0, 1) aluminium, [1, 2) titanium, "
                         "[2, 3) steel (nearly the same E / rho: it sets the actuator's mass "
                         "and stiffness together)"),
)
#: The metals of the ``actuator_material`` choice, in its order.
ACTUATOR_MATERIALS = (ALUMINIUM, TITANIUM, STEEL)


def geometry_from_parameters(values: Mapping[str, float],
                             base: GeometrySettings | None = None) -> GeometrySettings:
    """Geometry settings from calibration values in file units (:data:`PARAMETERS` names).

    Raises
    ------
    ValueError
        For an unknown name or a combination that describes no wing (for example an actuator
        that does not lie between the spars).
    """
    base = base or GeometrySettings()
    known = {p.name for p in PARAMETERS}
    out: dict[str, float] = {}
    out_material = None
    for name, v in values.items():
        if name not in known:
            raise ValueError(f"unknown calibration parameter {name!r}; allowed: "
                             f"{', '.join(sorted(known))}")
        if name == "actuator_material":
            out_material = ACTUATOR_MATERIALS[min(max(int(v), 0), len(ACTUATOR_MATERIALS) - 1)]
            continue
        if name == "middle_half_height_mm":
            out["middle_part_z_min_m"] = -1e-3 * v
            out["middle_part_z_max_m"] = 1e-3 * v
        elif name.endswith("_mm"):
            out[name[:-3] + "_m"] = 1e-3 * v
        else:
            out[name] = v
    geometry = with_values(base, out)
    if out_material is not None:
        geometry = dataclasses.replace(geometry, actuator_material=out_material)
    return geometry


def parameters_of(geometry: GeometrySettings) -> dict[str, float]:
    """The calibration values (file units) of a geometry."""
    g = geometry
    return {"middle_half_height_mm": 1e3 * 0.5 * (g.middle_part_z_max_m - g.middle_part_z_min_m),
            "actuator_width_mm": 1e3 * g.actuator_width_m,
            "actuator_x_center_over_c": g.actuator_x_center_over_c,
            "front_spar_x_over_c": g.front_spar_x_over_c,
            "rear_spar_x_over_c": g.rear_spar_x_over_c,
            "skin_thickness_mm": 1e3 * g.skin_thickness_m,
            "spar_thickness_mm": 1e3 * g.spar_thickness_m,
            "rib_thickness_mm": 1e3 * g.rib_thickness_m,
            "actuator_material": float(next(
                (k for k, mat in enumerate(ACTUATOR_MATERIALS) if mat == g.actuator_material),
                len(ACTUATOR_MATERIALS) - 1))}
