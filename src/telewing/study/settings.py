"""What each stage of the study reads: one frozen settings object per stage.

A stage function takes its upstream results and its settings object, nothing else; its cache
key hashes that same object (:func:`telewing.study.cache.settings_key`), the keys of its
upstream stages and its own arguments. A setting therefore reaches a key exactly when the stage
reads it: no hand-kept list can forget one or hold one too many. Each object is built from the
:class:`~telewing.config.Config` by its ``of(config)`` in one place (docs/study.md, "Stages and
keys"). SI units, as in the configuration.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..config import Config, FlutterConfig
from ..contact.wing import SupportSettings
from ..equivalence.identify import ParameterBounds
from ..equivalence.pso import PSOSettings
from ..equivalence.rods import RodParameters
from ..equivalence.wing import IdentificationSettings


@dataclass(frozen=True)
class PlanformSettings:
    """The wing geometry that a morph state's exposed planform reads: span, chord [m] and
    NACA designation (:func:`telewing.study.flutter_stage.exposed_planform`)."""

    span_m: float
    chord_m: float
    naca_designation: str

    @classmethod
    def of(cls, config: Config) -> PlanformSettings:
        g = config.geometry
        return cls(g.span_m, g.chord_m, g.naca_designation)


@dataclass(frozen=True)
class ReferenceSettings:
    """The contact reference stage: extension [m], supports, static pressure [Pa], modal base
    state and number of modes."""

    extension_m: float
    supports: SupportSettings
    pressure_pa: float
    base_state: str
    n_modes: int

    @classmethod
    def of(cls, config: Config) -> ReferenceSettings:
        return cls(config.geometry.extension_min_m, config.supports.support_settings(),
                   config.reference.pressure_pa, config.reference.modal_base_state,
                   config.modes.n_modes)


@dataclass(frozen=True)
class StateSettings:
    """A morph state's rod model and modes: supports, rod area [m^2], number of modes, the
    exposed planform's geometry and how the wing side is moved by h (``offset_rods`` or
    ``surface_nodes``, :func:`telewing.equivalence.wing.build_equivalent_model`)."""

    supports: SupportSettings
    area_m2: float
    n_modes: int
    planform: PlanformSettings
    wing_side_move: str = "offset_rods"

    @classmethod
    def of(cls, config: Config) -> StateSettings:
        c = config.identification
        return cls(config.supports.support_settings(), c.rod_area_m2, config.modes.n_modes,
                   PlanformSettings.of(config), c.wing_side_move)


@dataclass(frozen=True)
class IdentificationStageSettings:
    """The identification stage: how the rods are obtained (``method``: the swarm with
    ``swarm``, or the ``given`` parameters), the correlation that follows and the state it
    leaves at the reference extension.

    Attributes
    ----------
    method : {"swarm", "given"}
    swarm : IdentificationSettings or None
        The swarm, its search box and fitness (``method = "swarm"``).
    given : RodParameters or None
        ``method = "given"``.
    state : StateSettings
    pressure_pa : float
        Static load of the correlation [Pa].
    n_correlation_modes : int
    fitness : str
        Criterion reported at the identified set (:data:`telewing.equivalence.fitness.MEASURES`).
    """

    method: str
    swarm: IdentificationSettings | None
    given: RodParameters | None
    state: StateSettings
    pressure_pa: float
    n_correlation_modes: int
    fitness: str

    @classmethod
    def of(cls, config: Config) -> IdentificationStageSettings:
        c = config.identification
        swarm = given = None
        if c.method == "given":
            given = RodParameters(c.given_youngs_modulus_pa, c.given_gap_m,
                                  c.given_length_coefficient)
        else:
            swarm = swarm_settings(config)
        return cls(c.method, swarm, given, StateSettings.of(config), config.reference.pressure_pa,
                   config.modes.n_correlation_modes, c.fitness)


def swarm_settings(config: Config) -> IdentificationSettings:
    """The swarm identification's settings from the configuration."""
    c = config.identification
    return IdentificationSettings(
        pso=PSOSettings(c.n_particles, c.n_iterations, c.inertia, c.cognitive, c.social,
                        c.seed, c.walls),
        bounds=ParameterBounds((c.youngs_modulus_min_pa, c.youngs_modulus_max_pa),
                               (c.gap_min_m, c.gap_max_m),
                               (c.length_coefficient_min, c.length_coefficient_max)),
        area_m2=c.rod_area_m2, pressure_pa=config.reference.pressure_pa, measure=c.fitness,
        wing_side_move=c.wing_side_move,
        update="woodbury" if c.wing_side_move == "offset_rods" else "schur")


@dataclass(frozen=True)
class CheckSettings:
    """A morph state's rod model against its own contact reference
    (:func:`telewing.equivalence.states.correlate_state`); ``keep_reference_modes``: the
    check returns the reference's modes, which the study flies (its reference flutter
    points, docs/study.md)."""

    state: StateSettings
    base_state: str
    pressure_pa: float
    n_correlation_modes: int
    fitness: str
    keep_reference_modes: bool = True

    @classmethod
    def of(cls, config: Config) -> CheckSettings:
        return cls(StateSettings.of(config), config.reference.modal_base_state,
                   config.reference.pressure_pa, config.modes.n_correlation_modes,
                   config.identification.fitness)


@dataclass(frozen=True)
class BasisSettings:
    """A state's flutter basis, rebuilt from its stored modes: modes the flutter stage needs,
    spline points cap and structural damping g (:func:`telewing.study.stages.
    with_flutter_basis`)."""

    n_modes: int
    spline_max_points: int
    structural_damping_g: float

    @classmethod
    def of(cls, flutter: FlutterConfig) -> BasisSettings:
        return cls(flutter.n_modes, flutter.spline_max_points, flutter.structural_damping_g)


@dataclass(frozen=True)
class AeroSettings:
    """A state's aerodynamic set-up (panels, spline, piston theory): the number of modes, the
    spline points cap of the basis it is given, panel counts and spacing, faces, coefficients
    and the aerodynamic damping switch (:func:`telewing.study.flutter_stage.
    state_aerodynamics`)."""

    n_modes: int
    spline_max_points: int
    n_span_panels: int
    n_chord_panels: int
    chordwise_spacing: str
    faces: str
    coefficients: str
    aero_damping: bool

    @classmethod
    def of(cls, flutter: FlutterConfig) -> AeroSettings:
        return cls(flutter.n_modes, flutter.spline_max_points, flutter.n_span_panels,
                   flutter.n_chord_panels, flutter.chordwise_spacing, flutter.faces,
                   flutter.coefficients, flutter.aero_damping)


@dataclass(frozen=True)
class PointSettings:
    """One flutter point on a state's aerodynamic set-up: the basis's structural damping, the
    speeds [m/s], the method, tracking, refinement and hump threshold
    (:func:`telewing.study.flutter_stage.flutter_point`)."""

    structural_damping_g: float
    speed_min_mps: float
    speed_max_mps: float
    n_speeds: int
    method: str
    tracking: str
    refine: bool
    hump_peak_g: float

    @classmethod
    def of(cls, flutter: FlutterConfig) -> PointSettings:
        return cls(flutter.structural_damping_g, flutter.speed_min_mps, flutter.speed_max_mps,
                   flutter.n_speeds, flutter.method, flutter.tracking, flutter.refine,
                   flutter.hump_peak_g)
