"""Flutter analysis in modal coordinates: the aeroelastic system, the PK method (Nastran form,
Hassig's determinant iteration), the p-method, mode tracking by eigenvector correlation and
flutter / divergence point detection (docs/method.md §7)."""

from .basis import ModalBasis, merge_coincident_points
from .pk import solve_pk
from .pmethod import solve_p_method
from .points import FlutterPoints, find_flutter_points, refine_flutter_points
from .results import FlutterResult
from .system import AeroelasticSystem, flutter_system, state_matrix
from .tracking import assign, complex_mac

__all__ = [
    "AeroelasticSystem",
    "FlutterPoints",
    "FlutterResult",
    "ModalBasis",
    "assign",
    "complex_mac",
    "find_flutter_points",
    "flutter_system",
    "merge_coincident_points",
    "refine_flutter_points",
    "solve_p_method",
    "solve_pk",
    "state_matrix",
]
