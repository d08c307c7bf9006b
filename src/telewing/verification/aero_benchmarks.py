"""Verification cases of the aerodynamics and flutter stage (issue 6).

- U.S. Standard Atmosphere 1976 table values.
- Supersonic panel flutter with first-order piston theory on one face, aerodynamic damping
  neglected, on our shell model (MITC4 quadrilaterals) with our panels, spline and p-method:
  a simply supported square plate (lambda = 2 q a^3 / (M D) = 512.65) and a simply supported
  two-dimensional panel in cylindrical bending (343.36).

The two-dimensional panel is a plate strip of chord a = 1 m and width 0.1 m, simply supported at
x = 0 and x = a, held in cylindrical bending: every node's uz is tied to the uz of the node at the
same x on the edge y = 0, and rx (the spanwise slope) is zero everywhere, so w = w(x) with the
plate stiffness D = E h^3 / (12 (1 - nu^2)) (plane strain). Four elements across the width give
the spline points five rows (two rows make the spline bulge between them).

Both plates: E = 71 GPa, nu = 0.33, rho = 2800 kg/m^3, h = 2 mm, in-plane DOFs and drilling
rotations fixed (bending only). Flutter is found by the p-method over lambda = 100 ... 1000 (step
10) at 20 km and refined by bisection; the critical lambda is the refined speed times
rho a a^3 / D (lambda = rho U a_sound a^3 / D since 2 q / M = rho U a_sound).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from functools import cache

import numpy as np

from ..aero.atmosphere import standard_atmosphere
from ..aero.panels import build_panels
from ..aero.piston import PistonTheory, PistonTheoryValidityWarning
from ..flutter import (
    ModalBasis,
    find_flutter_points,
    flutter_method,
    flutter_system,
    refine_flutter_points,
)

YOUNGS_PA, POISSON, DENSITY_KGM3, THICKNESS_M = 71e9, 0.33, 2800.0, 0.002
PANEL_ALTITUDE_M = 20000.0

#: Meshes of the benchmarks: (elements along the flow, across, modes, panels along, across).
SQUARE_MESH = (24, 24, 30, 30, 30)
STRIP_MESH = (32, 4, 10, 40, 4)
STRIP_WIDTH_M = 0.1


def plate_rigidity_nm() -> float:
    """D = E h^3 / (12 (1 - nu^2)) [N m] of the benchmark plates."""
    return YOUNGS_PA * THICKNESS_M**3 / (12.0 * (1.0 - POISSON**2))


def simply_supported_plate_modes(n_flow: int, n_span: int, chord_m: float, width_m: float,
                                 n_modes: int, cylindrical: bool) -> ModalBasis:
    """Mass-normalised bending modes of a simply supported flat plate (shell FE model).

    Parameters
    ----------
    n_flow, n_span : int
        Quadrilateral elements along x (flow) and y.
    chord_m, width_m : float
        Plate size along x and y [m].
    n_modes : int
    cylindrical : bool
        Simply supported on x = 0 and x = chord only, held in cylindrical bending (see the
        module docstring); otherwise simply supported on all four edges.

    Returns
    -------
    ModalBasis
        All nodes as spline points (w = 0 on the supports).
    """
    import scipy.sparse as sp

    from ..fem.assembly import assemble
    from ..fem.constraints import LinearConstraints, build_reduction, fix
    from ..fem.dofs import build_dof_map
    from ..fem.materials import IsotropicMaterial
    from ..fem.mesh import ElementBlock, Mesh
    from ..fem.modal import solve_modes
    from ..fem.structured import grid_quads

    x = np.linspace(0.0, chord_m, n_flow + 1)
    y = np.linspace(0.0, width_m, n_span + 1)
    gx, gy = np.meshgrid(x, y, indexing="ij")
    nodes = np.column_stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)])
    grid = np.arange(nodes.shape[0]).reshape(gx.shape)
    quads = grid_quads(grid)
    material = IsotropicMaterial(YOUNGS_PA, POISSON, DENSITY_KGM3)
    block = ElementBlock("quad4_shell", quads, material,
                         thickness_m=np.full(quads.shape[0], THICKNESS_M), name="plate")
    mesh = Mesh(nodes, (block,))
    dofmap = build_dof_map(mesh)
    k, m = assemble(mesh, dofmap)
    every = np.arange(nodes.shape[0])
    constraints = []
    if cylindrical:
        supports = np.r_[grid[0, :], grid[-1, :]]
        prescribed = [fix(dofmap, supports, (2,)), fix(dofmap, every, (0, 1, 3, 5))]
        slaves = dofmap.index[grid[1:-1, 1:].ravel(), 2]
        masters = dofmap.index[np.repeat(grid[1:-1, 0], n_span), 2]
        rows = np.arange(slaves.size)
        tie = sp.csr_matrix((np.r_[np.ones(rows.size), -np.ones(rows.size)],
                             (np.r_[rows, rows], np.r_[slaves, masters])),
                            shape=(rows.size, dofmap.n_dofs))
        constraints.append(LinearConstraints(tie, slaves))
    else:
        supports = np.unique(np.r_[grid[0, :], grid[-1, :], grid[:, 0], grid[:, -1]])
        prescribed = [fix(dofmap, supports, (2,)), fix(dofmap, every, (0, 1, 5))]
    reduction = build_reduction(dofmap.n_dofs, prescribed=prescribed, constraints=constraints)
    modes = solve_modes(k, m, reduction, n_modes)
    return ModalBasis(nodes, modes.phi[dofmap.index[:, 2], :], modes.frequencies_hz)


def panel_flutter_lambda(mesh: tuple[int, int, int, int, int], width_m: float,
                         cylindrical: bool) -> float:
    """Critical lambda = 2 q a^3 / (M D) of a simply supported panel (see module docstring)."""
    n_flow, n_span, n_modes, p_flow, p_span = mesh
    chord = 1.0
    basis = simply_supported_plate_modes(n_flow, n_span, chord, width_m, n_modes, cylindrical)
    panels = build_panels(0.0, width_m, chord, airfoil=lambda xc: (0.0 * xc, 0.0 * xc),
                          n_span=p_span, n_chord=p_flow, spacing="uniform")
    theory = PistonTheory(faces="upper", include_damping=False)
    system = flutter_system(basis, panels, PANEL_ALTITUDE_M, 0.0, theory)
    to_lambda = system.density_kgm3 * system.sound_speed_mps * chord**3 / plate_rigidity_nm()
    speeds = np.arange(100.0, 1000.0 + 1e-9, 10.0) / to_lambda
    with warnings.catch_warnings():
        # The benchmark is a linear first-order law: its Mach range is immaterial.
        warnings.simplefilter("ignore", PistonTheoryValidityWarning)
        result = flutter_method("p").solve(system, speeds)
    points = refine_flutter_points(find_flutter_points(result), result, system)
    if not points.has_flutter:
        return float("nan")
    return points.flutter_speed_mps * to_lambda


@cache
def square_plate_lambda(mesh: tuple[int, int, int, int, int] = SQUARE_MESH) -> float:
    """Critical lambda of the simply supported square plate."""
    return panel_flutter_lambda(mesh, 1.0, cylindrical=False)


@cache
def strip_lambda(mesh: tuple[int, int, int, int, int] = STRIP_MESH) -> float:
    """Critical lambda of the simply supported two-dimensional panel (cylindrical bending)."""
    return panel_flutter_lambda(mesh, STRIP_WIDTH_M, cylindrical=True)


def _atmosphere(altitude_m: float, field: str) -> Callable[[], float]:
    return lambda: float(getattr(standard_atmosphere(altitude_m), field))


CASES: dict[str, Callable[[], float]] = {
    "atmosphere_20km_density": _atmosphere(20000.0, "density_kgm3"),
    "atmosphere_20km_pressure": _atmosphere(20000.0, "pressure_pa"),
    "atmosphere_20km_temperature": _atmosphere(20000.0, "temperature_k"),
    "atmosphere_20km_sound_speed": _atmosphere(20000.0, "speed_of_sound_mps"),
    "atmosphere_22km_density": _atmosphere(22000.0, "density_kgm3"),
    "atmosphere_22km_sound_speed": _atmosphere(22000.0, "speed_of_sound_mps"),
    "atmosphere_86km_pressure": _atmosphere(86000.0, "pressure_pa"),
    "atmosphere_86km_temperature": _atmosphere(86000.0, "temperature_k"),
    "panel_flutter_square_plate": square_plate_lambda,
    "panel_flutter_2d_panel": strip_lambda,
}
