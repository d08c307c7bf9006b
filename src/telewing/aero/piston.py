"""Third-order piston theory, linearised about the steady state of thickness and angle of attack.

Sign conventions: z up, the free stream along +x at speed U, pressure positive when it pushes the
surface (compression), net pressure ``dp`` positive upward (lower-face minus upper-face pressure),
angle of attack ``aoa`` positive nose up, displacement ``w`` positive up.

Each wetted face sees the flow deflection (the local slope of the face against the stream,
positive into the flow, i.e. compressive)

    upper face  delta_u = g' + c' - aoa + (w_x + w_t / U)
    lower face  delta_l = g' - c' + aoa - (w_x + w_t / U)

with g' the half-thickness slope and c' the camber slope. The face pressure is the third-order
law ``p - p_inf = 2 q (C1 delta + C2 delta^2 + C3 delta^3)`` with q = rho U^2 / 2 and

    piston theory (Ashley and Zartarian 1956):  C1 = 1/M, C2 = (gamma+1)/4, C3 = (gamma+1) M / 12
    Van Dyke option:  C1 = 1/beta, C2 = ((gamma+1) M^4 - 4 beta^2) / (4 beta^4), C3 as piston
                      (Busemann's second-order coefficients with piston theory's cubic term;
                      beta = sqrt(M^2 - 1))

Linearised in the small motion, both faces together give docs/method.md §7:

    dp = -(4 q / M) F (w_x + w_t / U),
    F  = (M / 2) sum_faces (C1 + 2 C2 delta_0 + 3 C3 delta_0^2),

which for piston theory on both faces is F = 1 + (gamma+1)/2 M g' + (gamma+1)/4 M^2 (g'^2 + a^2),
a = aoa - c'. On one face only the sum has one term (a flat plate wetted on one side has F = 1/2,
i.e. dp = -(2 q / M)(w_x + w_t / U)). Since 4 q / M = 2 rho a U, the pressure has a part
proportional to U (stiffness, from w_x) and a part independent of U (damping, from w_t); there is
no aerodynamic mass.

References: H. Ashley and G. Zartarian, Piston theory - a new aerodynamic tool for the
aeroelastician, J. Aeronaut. Sci. 23 (1956) 1109-1118; M. J. Lighthill, Oscillating airfoils at
high Mach number, J. Aeronaut. Sci. 20 (1953) 402-406; M. D. Van Dyke, A study of second-order
supersonic flow theory, NACA Report 1081 (1952).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

FACES = ("both", "upper", "lower")
COEFFICIENTS = ("piston", "van_dyke")


class PistonTheoryValidityWarning(UserWarning):
    """Piston theory is used outside its range of validity (low or very high Mach number, or a
    hypersonic similarity parameter M * flow angle that is no longer small)."""


@dataclass(frozen=True)
class PistonTheory:
    """Settings of the piston-theory aerodynamics.

    Attributes
    ----------
    faces : {"both", "upper", "lower"}
        Wetted faces (default both; one face for panels wetted on one side only).
    coefficients : {"piston", "van_dyke"}
        Pressure-law coefficients: third-order piston theory (default) or Van Dyke's
        (Busemann second-order plus the piston cubic term; needs M > 1).
    gamma : float
        Ratio of specific heats (1.4).
    include_damping : bool
        Keep the w_t / U term (aerodynamic damping); False drops it (classical panel-flutter
        benchmarks "with aerodynamic damping neglected").
    min_mach, max_mach : float
        Mach range of validity; outside it a :class:`PistonTheoryValidityWarning` is issued
        (defaults 4 and 20).
    max_similarity : float
        Largest allowed hypersonic similarity parameter M |delta_0| on a wetted face before a
        warning (default 1.0).
    """

    faces: str = "both"
    coefficients: str = "piston"
    gamma: float = 1.4
    include_damping: bool = True
    min_mach: float = 4.0
    max_mach: float = 20.0
    max_similarity: float = 1.0

    def __post_init__(self) -> None:
        if self.faces not in FACES:
            raise ValueError(f"faces must be one of {FACES}; got {self.faces!r}")
        if self.coefficients not in COEFFICIENTS:
            raise ValueError(
                f"coefficients must be one of {COEFFICIENTS}; got {self.coefficients!r}"
            )
        if not 1.0 < self.gamma < 2.0:
            raise ValueError(f"gamma must be in (1, 2); got {self.gamma}")
        if not self.max_similarity > 0.0:
            raise ValueError(f"max_similarity must be > 0; got {self.max_similarity}")


#: The default settings (third-order piston theory on both faces).
DEFAULT_THEORY = PistonTheory()


def _check_mach(mach: float) -> float:
    mach = float(mach)
    if not np.isfinite(mach) or mach <= 0.0:
        raise ValueError(f"mach must be > 0; got {mach}")
    return mach


def law_coefficients(mach: float,
                     theory: PistonTheory = DEFAULT_THEORY) -> tuple[float, float, float]:
    """Coefficients (C1, C2, C3) of ``p - p_inf = 2 q (C1 d + C2 d^2 + C3 d^3)``.

    Parameters
    ----------
    mach : float
        Free-stream Mach number (> 0; > 1 for Van Dyke's coefficients).
    theory : PistonTheory

    Returns
    -------
    c1, c2, c3 : float
    """
    mach = _check_mach(mach)
    g = theory.gamma
    c3 = (g + 1.0) * mach / 12.0
    if theory.coefficients == "piston":
        return 1.0 / mach, (g + 1.0) / 4.0, c3
    if mach <= 1.0:
        raise ValueError(f"mach must be > 1 for Van Dyke's coefficients; got {mach}")
    beta2 = mach**2 - 1.0
    return 1.0 / np.sqrt(beta2), ((g + 1.0) * mach**4 - 4.0 * beta2) / (4.0 * beta2**2), c3


def steady_deflections(thickness_slope, camber_slope, aoa_rad) -> tuple[np.ndarray, np.ndarray]:
    """Steady flow deflections (delta_u, delta_l) of the upper and lower faces [rad].

    Parameters
    ----------
    thickness_slope, camber_slope : array_like, shape (n_panels,)
        g' and c' (dimensionless).
    aoa_rad : float
        Angle of attack [rad], positive nose up.
    """
    g = np.asarray(thickness_slope, dtype=float)
    c = np.asarray(camber_slope, dtype=float)
    return g + c - aoa_rad, g - c + aoa_rad


def _wetted(theory: PistonTheory) -> tuple[bool, bool]:
    return theory.faces in ("both", "upper"), theory.faces in ("both", "lower")


def pressure_factor(mach: float, thickness_slope, camber_slope, aoa_rad: float,
                    theory: PistonTheory = DEFAULT_THEORY) -> np.ndarray:
    """The factor F of the linearised law ``dp = -(4 q / M) F (w_x + w_t / U)`` per panel.

    Parameters
    ----------
    mach : float
        Free-stream Mach number.
    thickness_slope, camber_slope : array_like, shape (n_panels,)
        Half-thickness slope g' and camber slope c' at the panels.
    aoa_rad : float
        Angle of attack [rad].
    theory : PistonTheory

    Returns
    -------
    F : ndarray, shape (n_panels,)
        Dimensionless; for piston theory on both faces
        F = 1 + (gamma+1)/2 M g' + (gamma+1)/4 M^2 (g'^2 + (aoa - c')^2) (docs/method.md §7).
    """
    c1, c2, c3 = law_coefficients(mach, theory)
    d_u, d_l = steady_deflections(thickness_slope, camber_slope, aoa_rad)
    upper, lower = _wetted(theory)
    total = np.zeros_like(d_u)
    if upper:
        total = total + (c1 + 2.0 * c2 * d_u + 3.0 * c3 * d_u**2)
    if lower:
        total = total + (c1 + 2.0 * c2 * d_l + 3.0 * c3 * d_l**2)
    return 0.5 * float(mach) * total


def face_pressure(mach: float, dynamic_pressure_pa: float, deflection,
                  theory: PistonTheory = DEFAULT_THEORY) -> np.ndarray:
    """Full (nonlinear) third-order face pressure ``p - p_inf`` [Pa] for a flow deflection [rad]."""
    c1, c2, c3 = law_coefficients(mach, theory)
    d = np.asarray(deflection, dtype=float)
    return 2.0 * dynamic_pressure_pa * d * (c1 + d * (c2 + d * c3))


def net_pressure(mach: float, dynamic_pressure_pa: float, thickness_slope, camber_slope,
                 aoa_rad: float, normalwash, theory: PistonTheory = DEFAULT_THEORY) -> np.ndarray:
    """Full third-order net upward pressure [Pa] (lower minus upper face) for a normalwash.

    Parameters
    ----------
    normalwash : array_like, shape (n_panels,)
        w_x + w_t / U of the small motion (dimensionless).

    Returns
    -------
    ndarray, shape (n_panels,)
        Nonlinear in ``normalwash``; its derivative at 0 is -(4 q / M) F (checked by the tests).
    """
    d_u, d_l = steady_deflections(thickness_slope, camber_slope, aoa_rad)
    eps = np.asarray(normalwash, dtype=float)
    upper, lower = _wetted(theory)
    dp = np.zeros(np.broadcast(d_u, eps).shape)
    if upper:
        dp = dp - face_pressure(mach, dynamic_pressure_pa, d_u + eps, theory)
    if lower:
        dp = dp + face_pressure(mach, dynamic_pressure_pa, d_l - eps, theory)
    return dp


def check_validity(mach, thickness_slope, camber_slope, aoa_rad: float,
                   theory: PistonTheory = DEFAULT_THEORY, stacklevel: int = 2) -> list[str]:
    """Warn (:class:`PistonTheoryValidityWarning`) where piston theory is outside its range.

    Parameters
    ----------
    mach : float or array_like
        Mach number(s) of the analysis (for example those of a speed sweep).
    thickness_slope, camber_slope : array_like, shape (n_panels,)
    aoa_rad : float
    theory : PistonTheory
    stacklevel : int
        Passed to :func:`warnings.warn`.

    Returns
    -------
    list of str
        The warning messages issued (empty when all is in range).
    """
    machs = np.atleast_1d(np.asarray(mach, dtype=float))
    messages = []
    if machs.min() < theory.min_mach:
        messages.append(
            f"piston theory below its validity range: Mach {machs.min():.3g} < "
            f"{theory.min_mach:g} (for all panels)")
    if machs.max() > theory.max_mach:
        messages.append(
            f"piston theory above its validity range: Mach {machs.max():.3g} > "
            f"{theory.max_mach:g} (for all panels)")
    d_u, d_l = steady_deflections(thickness_slope, camber_slope, aoa_rad)
    upper, lower = _wetted(theory)
    angle = np.zeros_like(d_u)
    if upper:
        angle = np.maximum(angle, np.abs(d_u))
    if lower:
        angle = np.maximum(angle, np.abs(d_l))
    similarity = machs.max() * angle
    bad = np.flatnonzero(similarity > theory.max_similarity)
    if bad.size:
        shown = ", ".join(f"{k} ({similarity[k]:.4g})" for k in bad[:10])
        more = f" and {bad.size - 10} more" if bad.size > 10 else ""
        messages.append(
            f"piston theory: M * |flow angle| > {theory.max_similarity:g} at Mach "
            f"{machs.max():.3g} on {bad.size} panel(s): {shown}{more}")
    for text in messages:
        warnings.warn(text, PistonTheoryValidityWarning, stacklevel=stacklevel)
    return messages
