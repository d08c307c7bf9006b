"""Flutter on the contact reference's own modes: the boundary the rods stand in for.

At every extension the study's state checks solve the contact reference and its modes about
its loaded base state (docs/equivalence.md, "Every morph state"); here those modes are flown
with the study's flutter settings at the reference flight condition, the same basis, spline,
piston theory and PK sweep as the rod model's state (docs/study.md, "The contact reference's
flutter point at every state"). The difference between the two flutter speeds is what the
equivalence costs at that state, in the number the study is for.

Nothing here prints or writes files.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..config import Config
from ..equivalence.correlation import ModeTranslations
from ..geometry.model import WingModel
from .flutter_stage import FlutterPointResult, exposed_planform, flutter_point, state_aerodynamics
from .settings import AeroSettings, BasisSettings, PlanformSettings, PointSettings
from .stages import state_basis


@dataclass(frozen=True)
class ReferenceFlutterSettings:
    """Flutter of the contact reference's modes: basis, aerodynamics and point settings (the
    study's), the exposed planform's geometry and the flight condition.

    Attributes
    ----------
    basis : BasisSettings
    aero : AeroSettings
    point : PointSettings
    planform : PlanformSettings
    altitude_m : float
        Geometric altitude [m] (``[study] reference_altitude``).
    aoa_rad : float
        Angle of attack [rad] (``[study] reference_aoa``).
    """

    basis: BasisSettings
    aero: AeroSettings
    point: PointSettings
    planform: PlanformSettings
    altitude_m: float
    aoa_rad: float

    @classmethod
    def of(cls, config: Config) -> ReferenceFlutterSettings:
        f = config.flutter
        return cls(BasisSettings.of(f), AeroSettings.of(f), PointSettings.of(f),
                   PlanformSettings.of(config), config.study.reference_altitude_m,
                   config.study.reference_aoa_rad)


def reference_flutter_point(model: WingModel, modes: ModeTranslations,
                            settings: ReferenceFlutterSettings) -> FlutterPointResult:
    """Flutter point of the contact reference's modes at the model's extension.

    Parameters
    ----------
    model : WingModel
        The wing at the extension of the modes (global coordinates) [m].
    modes : ModeTranslations
        The contact reference's modes there: frequencies (n_modes,) [Hz] and node translations
        (n_modes, n_nodes, 3) of the mass-normalised shapes [m]; the first
        ``settings.aero.n_modes`` enter the flutter equation, as for a rod model's state.
    settings : ReferenceFlutterSettings

    Returns
    -------
    FlutterPointResult

    Raises
    ------
    RuntimeError
        If fewer modes are given than the flutter equation needs.
    """
    e = float(model.extension_m)
    if modes.n_modes < settings.aero.n_modes:
        raise RuntimeError(f"extension {1e3 * e:g} mm: the contact reference has "
                           f"{modes.n_modes} modes, the flutter stage needs "
                           f"{settings.aero.n_modes}")
    basis = state_basis(model, modes.translations_m, np.asarray(modes.frequencies_hz),
                        settings.basis)
    planform = exposed_planform(settings.planform, e)
    aero = state_aerodynamics(basis, planform, settings.aero)
    return flutter_point(basis, planform, settings.altitude_m, settings.aoa_rad,
                         settings.point, e, aero)
