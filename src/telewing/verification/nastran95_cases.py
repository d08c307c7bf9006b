"""Verification against NASTRAN-95: telewing and NASA's Nastran on the same structure mesh and
the same aerodynamic assumptions (docs/nastran.md, "NASTRAN-95 comparison").

Check 1, panel flutter (:data:`CHECK1`): a simply supported square aluminium plate (300 x 300 x
1.5 mm, E = 71.7 GPa, nu = 0.33, rho = 2810 kg/m^3; bending only: in-plane translations and
drilling rotations held) wetted on its upper face by a supersonic flow along +x at sea level
(USSA76: rho = 1.225 kg/m^3, a = 340.294 m/s), Van Dyke's coefficients (C1 = 1/beta),
aerodynamic damping kept. Check 2 (:data:`CHECK2`): a clamped rectangular flat-plate wing
(chord 0.3 m along the flow, span 0.6 m, 3 mm) wetted on both faces, piston theory, 20 km,
Mach 6 to 7.

- Structure: the same mesh of four-node shells in both (telewing's MITC4 with consistent
  mass; NASTRAN-95's CQUAD4 with PARAM COUPMASS), written by telewing's Nastran writer in its
  ``"nastran95"`` dialect from the same :class:`~telewing.io.nastran.StructuralModel`.
- Aerodynamics: ``n_chord`` CAERO5 rows of ``n_span`` strips (NASTRAN-95 allows at most 30
  aerodynamic macro-elements); telewing on the same strips with the same rigid-chord
  idealisation (:func:`telewing.aero.strips.strip_piston_aerodynamics`), the same infinite plate
  spline on the same structural points and the same modes.
- Flutter: NASTRAN-95's K method over a reduced-frequency list at three Mach numbers; the
  matched point is where the V-g crossing speed equals M a
  (:func:`telewing.io.nastran.nastran95.matched_point`). telewing: p-method at the case's
  altitude, the Mach number following the speed, crossing refined by bisection.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..aero.atmosphere import standard_atmosphere
from ..aero.panels import AeroPanels, build_panels
from ..aero.piston import PistonTheory, PistonTheoryValidityWarning
from ..aero.strips import strip_piston_aerodynamics
from ..fem.assembly import assemble
from ..fem.constraints import build_reduction, fix
from ..fem.dofs import build_dof_map
from ..fem.materials import IsotropicMaterial
from ..fem.mesh import ElementBlock, Mesh
from ..fem.modal import solve_modes
from ..fem.structured import grid_quads
from ..flutter import (
    AeroelasticSystem,
    ModalBasis,
    find_flutter_points,
    flutter_method,
    refine_flutter_points,
)
from ..io.nastran.model import FlutterDeck, StructuralModel


@dataclass(frozen=True)
class PlateCase:
    """A simply supported flat plate in supersonic flow on one face (check 1).

    Attributes
    ----------
    length_m, width_m, thickness_m : float
        Plate size along the flow (x), across it (y), and thickness [m].
    material : IsotropicMaterial
    n_elements : int
        Shell elements along x (and along y unless ``n_elements_y`` is given).
    n_elements_y : int, optional
        Shell elements along y.
    spline_every : int
        Spline points: every ``spline_every``-th grid line of nodes in x and y (the same
        points for both codes; the spline solve grows with the cube of their number).
    n_chord, n_span : int
        Aerodynamic strips: chordwise rows (CAERO5 cards, <= 30) and strips per row.
    n_modes : int
        Modes of the flutter equation (must not split a pair of equal frequencies).
    altitude_m : float
        Flight altitude [m] (USSA76).
    machs : tuple of float
        Mach numbers of the NASTRAN-95 K-method loops (must bracket the matched point).
    reduced_frequencies : tuple of float
        K-method reduced frequencies k = omega b / V (b = half the plate length).
    van_dyke : bool
        Van Dyke's coefficients (NASTRAN-95 NTHRY = 2) instead of piston theory (0).
    supports : {"simple", "cantilever"}
        Simply supported on the four edges (check 1), or clamped at y = 0 and free on the
        other three edges (check 2: a flat-plate wing of chord ``length_m``, span
        ``width_m``).
    faces : {"upper", "both"}
        Wetted faces.
    """

    length_m: float = 0.3
    width_m: float = 0.3
    thickness_m: float = 1.5e-3
    material: IsotropicMaterial = field(
        default_factory=lambda: IsotropicMaterial(71.7e9, 0.33, 2810.0, "aluminium"))
    n_elements: int = 20
    n_elements_y: int | None = None
    spline_every: int = 1
    n_chord: int = 30
    n_span: int = 20
    n_modes: int = 16
    altitude_m: float = 0.0
    machs: tuple[float, ...] = (3.0, 3.15, 3.3)
    reduced_frequencies: tuple[float, ...] = tuple(np.round(np.linspace(0.12, 0.22, 33), 6))
    van_dyke: bool = True
    supports: str = "simple"
    faces: str = "upper"

    @property
    def grid_shape(self) -> tuple[int, int]:
        """Nodes along x and y."""
        ny = self.n_elements if self.n_elements_y is None else self.n_elements_y
        return self.n_elements + 1, ny + 1

    @property
    def theory(self) -> PistonTheory:
        """telewing's piston theory of the case (its faces, damping kept)."""
        return PistonTheory(faces=self.faces,
                            coefficients="van_dyke" if self.van_dyke else "piston",
                            include_damping=True)


#: Check 1: simply supported square plate, one face, Van Dyke, sea level (docs/nastran.md).
CHECK1 = PlateCase(n_elements=48, spline_every=3, n_chord=30, n_span=20, n_modes=15)
#: Check 1 at coarser strips (chordwise rows -> Mach numbers bracketing the matched point), for
#: the extrapolation of NASTRAN-95's strips to zero width.
CHECK1_COARSE_MACHS = {10: (3.6, 3.75, 3.9), 15: (3.25, 3.4, 3.55)}
#: Check 2: clamped rectangular flat-plate wing (chord 0.3 m, span 0.6 m, 3 mm), both faces,
#: piston theory, 20 km, Mach 6.3 to 7.2.
CHECK2 = PlateCase(length_m=0.3, width_m=0.6, thickness_m=3.0e-3, n_elements=24,
                   n_elements_y=48, spline_every=3, n_chord=30, n_span=20, n_modes=6,
                   altitude_m=20000.0, machs=(6.3, 6.75, 7.2),
                   reduced_frequencies=tuple(np.round(np.linspace(0.014, 0.006, 33), 6)),
                   van_dyke=False, supports="cantilever", faces="both")


def plate_structure(case: PlateCase) -> tuple[StructuralModel, object, object]:
    """The plate as a :class:`StructuralModel` with telewing's stiffness and mass matrices.

    Returns
    -------
    model : StructuralModel
        Quadrilateral shells on the (n_x + 1) x (n_y + 1) grid, node ``i * (n_y + 1) + j``
        at (x_i, y_j); u_z held on the four edges (``"simple"``) or u_z and both rotations on the
        root y = 0 (``"cantilever"``); u_x, u_y and the drilling rotation held at every node.
    k, m : scipy.sparse matrices, shape (n_dofs, n_dofs)
    """
    nx, ny = case.grid_shape
    x = np.linspace(0.0, case.length_m, nx)
    y = np.linspace(0.0, case.width_m, ny)
    gx, gy = np.meshgrid(x, y, indexing="ij")
    nodes = np.column_stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)])
    grid = np.arange(nodes.shape[0]).reshape(gx.shape)
    quads = grid_quads(grid)
    block = ElementBlock("quad4_shell", quads, case.material,
                         thickness_m=np.full(quads.shape[0], case.thickness_m), name="plate")
    mesh = Mesh(nodes, (block,))
    dofmap = build_dof_map(mesh)
    every = np.arange(nodes.shape[0])
    if case.supports == "simple":
        edges = np.unique(np.r_[grid[0, :], grid[-1, :], grid[:, 0], grid[:, -1]])
        held, name = fix(dofmap, edges, (2,)), "simple supports: u_z on the edges"
    elif case.supports == "cantilever":
        held, name = fix(dofmap, grid[:, 0], (2, 3, 4)), "clamped root y = 0: u_z, rotations"
    else:
        raise ValueError(f"supports must be 'simple' or 'cantilever'; got {case.supports!r}")
    prescribed = (held, fix(dofmap, every, (0, 1, 5)))
    k, m = assemble(mesh, dofmap)
    model = StructuralModel(mesh, dofmap, prescribed, (),
                            prescribed_names=(name, "bending only: u_x, u_y, drilling rotation"))
    return model, k, m


def spline_nodes(case: PlateCase) -> np.ndarray:
    """Node indices of the spline points (every ``spline_every``-th grid line, edges kept)."""
    shape = case.grid_shape
    if any((n - 1) % case.spline_every for n in shape):
        raise ValueError(f"the element counts {shape[0] - 1} x {shape[1] - 1} are not multiples "
                         f"of spline_every = {case.spline_every}")
    grid = np.arange(shape[0] * shape[1]).reshape(shape)
    return grid[::case.spline_every, ::case.spline_every].ravel()


def plate_modes(case: PlateCase) -> tuple[StructuralModel, ModalBasis]:
    """The structural model and telewing's modes at the spline points (:func:`spline_nodes`)."""
    model, k, m = plate_structure(case)
    reduction = build_reduction(model.dofmap.n_dofs, prescribed=list(model.prescribed))
    modes = solve_modes(k, m, reduction, case.n_modes)
    nodes = spline_nodes(case)
    w = modes.phi[model.dofmap.index[nodes, 2], :]
    return model, ModalBasis(model.mesh.nodes_m[nodes], w, modes.frequencies_hz)


def plate_panels(case: PlateCase) -> AeroPanels:
    """The strips: ``n_chord`` uniform rows of ``n_span`` uniform strips, flat, unswept."""
    return build_panels(0.0, case.width_m, case.length_m,
                        airfoil=lambda xc: (0.0 * xc, 0.0 * xc), n_span=case.n_span,
                        n_chord=case.n_chord, spacing="uniform")


def plate_flutter_deck(case: PlateCase) -> FlutterDeck:
    """The NASTRAN-95 flutter set-up: K method, one density, the case's Mach numbers."""
    state = standard_atmosphere(case.altitude_m)
    a = float(state.speed_of_sound_mps)
    return FlutterDeck(
        panels=plate_panels(case),
        spline_nodes=spline_nodes(case),
        altitude_m=case.altitude_m, density_kgm3=float(state.density_kgm3), sound_speed_mps=a,
        aoa_rad=0.0, speeds_mps=np.asarray(case.machs) * a, reference_chord_m=case.length_m,
        n_modes=case.n_modes, van_dyke=case.van_dyke, faces=case.faces,
        reduced_frequencies=tuple(case.reduced_frequencies))


@dataclass(frozen=True)
class TelewingFlutter:
    """telewing's flutter point of the case.

    Attributes
    ----------
    frequencies_hz : ndarray, shape (n_modes,)
        Natural frequencies [Hz].
    speed_mps, frequency_hz, mach : float
        Flutter speed [m/s], frequency [Hz] and Mach number (NaN without flutter).
    """

    frequencies_hz: np.ndarray
    speed_mps: float
    frequency_hz: float
    mach: float


def telewing_flutter(case: PlateCase, basis: ModalBasis | None = None,
                     strips: bool = True, speeds_mps=None) -> TelewingFlutter:
    """telewing's p-method flutter point of the plate at the case's altitude.

    Parameters
    ----------
    case : PlateCase
    basis : ModalBasis, optional
        The modes (default :func:`plate_modes`).
    strips : bool
        Rigid-chord strips as NASTRAN's CAERO5 (default), or telewing's centroid panels on the
        same rectangles.
    speeds_mps : array_like, optional
        Sweep (default from 100 m/s, or Mach 1.1 with Van Dyke's coefficients, to 1.5 times
        the highest Mach number of the case, step 10 m/s).
    """
    if basis is None:
        basis = plate_modes(case)[1]
    panels = plate_panels(case)
    if strips:
        aero = strip_piston_aerodynamics(panels, basis.points_m, basis.w_modes_m, 0.0,
                                         case.theory)
    else:
        from ..aero.gaf import piston_aerodynamics

        aero = piston_aerodynamics(panels, basis.points_m, basis.w_modes_m, 0.0, case.theory)
    state = standard_atmosphere(case.altitude_m)
    system = AeroelasticSystem(basis.omega_rads, basis.damping_g, aero,
                               float(state.density_kgm3), float(state.speed_of_sound_mps),
                               reference_length_m=0.5 * case.length_m,
                               altitude_m=case.altitude_m)
    a = float(state.speed_of_sound_mps)
    low = 1.1 * a if case.van_dyke else 100.0  # Van Dyke's coefficients need M > 1
    speeds = np.arange(low, 1.5 * max(case.machs) * a, 10.0) if speeds_mps is None \
        else speeds_mps
    with warnings.catch_warnings():
        # Mach ~3 is below piston theory's stated range; the comparison is of the same model.
        warnings.simplefilter("ignore", PistonTheoryValidityWarning)
        result = flutter_method("p").solve(system, speeds)
        points = refine_flutter_points(find_flutter_points(result), result, system)
    if not points.has_flutter:
        return TelewingFlutter(basis.frequencies_hz, float("nan"), float("nan"), float("nan"))
    return TelewingFlutter(basis.frequencies_hz, float(points.flutter_speed_mps),
                           float(points.flutter_frequency_hz),
                           float(points.flutter_speed_mps / state.speed_of_sound_mps))


def write_plate_deck(case: PlateCase, path: Path, model: StructuralModel | None = None) -> Path:
    """Write the NASTRAN-95 deck of the case (the writer's ``"nastran95"`` dialect)."""
    from ..io.nastran.deck import build_bdf, deck_text

    if model is None:
        model = plate_structure(case)[0]
    bdf, _ = build_bdf(model, case.n_modes, plate_flutter_deck(case),
                       title=f"telewing vs NASTRAN-95: {case.supports} plate, piston theory",
                       dialect="nastran95")
    path = Path(path)
    path.write_text(deck_text(bdf, ["telewing vs NASTRAN-95 (docs/nastran.md)"],
                              dialect="nastran95"))
    return path


@dataclass(frozen=True)
class Comparison:
    """telewing vs NASTRAN-95 on one case.

    Attributes
    ----------
    telewing : TelewingFlutter
    nastran_frequencies_hz : ndarray, shape (n_eigen,)
        NASTRAN-95's natural frequencies [Hz].
    crossings : list of KCrossing
        NASTRAN-95's K-method V-g crossings (every Mach number).
    matched : KCrossing
        Its matched point (speed = M a).
    wall_time_s : float
        Wall-clock time of the NASTRAN-95 run [s].
    """

    telewing: TelewingFlutter
    nastran_frequencies_hz: np.ndarray
    crossings: list
    matched: object
    wall_time_s: float

    @property
    def mode_errors(self) -> np.ndarray:
        """telewing / NASTRAN-95 - 1 of the flutter modes, shape (n_modes,)."""
        f = self.telewing.frequencies_hz
        return f / self.nastran_frequencies_hz[:f.size] - 1.0

    @property
    def speed_error(self) -> float:
        """telewing / NASTRAN-95 - 1 of the flutter speed."""
        return self.telewing.speed_mps / self.matched.velocity - 1.0

    @property
    def frequency_error(self) -> float:
        """telewing / NASTRAN-95 - 1 of the flutter frequency."""
        return self.telewing.frequency_hz / self.matched.frequency_hz - 1.0


def compare_with_nastran95(case: PlateCase, folder: Path, speeds_mps=None,
                           timeout_s: float = 900.0) -> Comparison:
    """Run telewing and NASTRAN-95 on the case (deck and output in ``folder``).

    Parameters
    ----------
    case : PlateCase
    folder : Path
        Where ``plate.dat`` and ``plate.out`` are written (created if missing).
    speeds_mps : array_like, optional
        telewing's p-method sweep (default of :func:`telewing_flutter`).
    timeout_s : float
        Limit of the NASTRAN-95 run [s].

    Returns
    -------
    Comparison
    """
    from ..io.nastran import nastran95 as n95

    model, basis = plate_modes(case)
    ours = telewing_flutter(case, basis, speeds_mps=speeds_mps)
    Path(folder).mkdir(parents=True, exist_ok=True)
    deck = write_plate_deck(case, Path(folder) / "plate.dat", model)
    run = n95.run_nastran95(deck, timeout_s=timeout_s)
    modes = n95.read_real_eigenvalues(run.output_path)
    crossings = n95.k_method_crossings(n95.read_flutter_summaries(run.output_path))
    sound = float(standard_atmosphere(case.altitude_m).speed_of_sound_mps)
    return Comparison(ours, modes.frequency_hz, crossings, n95.matched_point(crossings, sound),
                      run.wall_time_s)
