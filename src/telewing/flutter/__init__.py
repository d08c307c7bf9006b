"""Flutter analysis in modal coordinates: the aeroelastic system, the PK method (Nastran form,
Hassig's determinant iteration), the p-method, mode tracking by eigenvector correlation and
flutter / divergence point detection (docs/method.md §7). Callers choose the method by name
through :func:`flutter_method` (docs/aero_flutter.md, "Flutter methods")."""

from .basis import ModalBasis, merge_coincident_points
from .methods import FLUTTER_METHODS, FlutterMethod, flutter_method
from .pk import solve_pk
from .pmethod import solve_p_method
from .points import FlutterPoints, find_flutter_points, refine_flutter_points
from .results import FlutterResult, RootsAt, is_real_root, root_damping_g
from .system import AeroelasticSystem, flutter_system, state_matrix
from .tracking import assign, complex_mac

__all__ = [
    "FLUTTER_METHODS",
    "AeroelasticSystem",
    "FlutterMethod",
    "FlutterPoints",
    "FlutterResult",
    "ModalBasis",
    "RootsAt",
    "assign",
    "complex_mac",
    "find_flutter_points",
    "flutter_method",
    "flutter_system",
    "is_real_root",
    "merge_coincident_points",
    "refine_flutter_points",
    "root_damping_g",
    "solve_p_method",
    "solve_pk",
    "state_matrix",
]
