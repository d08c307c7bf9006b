"""Isotropic linear-elastic materials (SI units)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class IsotropicMaterial:
    """Isotropic linear-elastic material.

    Attributes
    ----------
    youngs_modulus_pa : float
        Young's modulus E [Pa], > 0.
    poisson_ratio : float
        Poisson's ratio nu [-], in (-1, 0.5).
    density_kgm3 : float
        Mass density rho [kg/m^3], >= 0.
    name : str
        Label used in reports.
    """

    youngs_modulus_pa: float
    poisson_ratio: float
    density_kgm3: float
    name: str = ""

    def __post_init__(self) -> None:
        if not np.isfinite(self.youngs_modulus_pa) or self.youngs_modulus_pa <= 0.0:
            raise ValueError(
                f"material {self.name!r}: youngs_modulus_pa must be > 0, "
                f"got {self.youngs_modulus_pa}"
            )
        if not -1.0 < self.poisson_ratio < 0.5:
            raise ValueError(
                f"material {self.name!r}: poisson_ratio must be in (-1, 0.5), "
                f"got {self.poisson_ratio}"
            )
        if not np.isfinite(self.density_kgm3) or self.density_kgm3 < 0.0:
            raise ValueError(
                f"material {self.name!r}: density_kgm3 must be >= 0, got {self.density_kgm3}"
            )

    @property
    def shear_modulus_pa(self) -> float:
        """Shear modulus G = E / (2 (1 + nu)) [Pa]."""
        return self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson_ratio))

    def elasticity_3d(self) -> np.ndarray:
        """Isotropic 3-D elasticity matrix [Pa], shape (6, 6).

        Voigt order (xx, yy, zz, yz, xz, xy) with engineering shear strains.
        """
        e, nu = self.youngs_modulus_pa, self.poisson_ratio
        lam = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
        mu = self.shear_modulus_pa
        d = np.zeros((6, 6))
        d[:3, :3] = lam
        d[np.arange(3), np.arange(3)] += 2.0 * mu
        d[np.arange(3, 6), np.arange(3, 6)] = mu
        return d

    def plane_stress(self) -> np.ndarray:
        """Plane-stress elasticity matrix [Pa], shape (3, 3), Voigt order (xx, yy, xy)."""
        e, nu = self.youngs_modulus_pa, self.poisson_ratio
        c = e / (1.0 - nu * nu)
        return c * np.array([[1.0, nu, 0.0], [nu, 1.0, 0.0], [0.0, 0.0, 0.5 * (1.0 - nu)]])


STEEL = IsotropicMaterial(206e9, 0.3, 7850.0, "steel")
ALUMINIUM = IsotropicMaterial(71e9, 0.33, 2800.0, "aluminium")
#: Ti-6Al-4V (annealed): E = 114 GPa, nu = 0.34, rho = 4430 kg/m^3.
TITANIUM = IsotropicMaterial(114e9, 0.34, 4430.0, "titanium")
