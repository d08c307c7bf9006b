"""The telescopic wing's contact interfaces and supports (docs/method.md §2), shared by the contact
reference model and the rod-equivalent model.

- Two interfaces, both planar with normal Z: the upper actuator part's lower face against the
  middle part's upper face, and the middle part's lower face against the lower part's upper
  face. The wing side is the mortar slave by default: the middle part's inner end is clamped,
  and a clamped node cannot also be the slave of a contact row.
- Clamp: the translations of the middle part's inner end face (Y = -2000 mm).
- Chordwise limiter, ``"relative_guide"`` (default): the relative tie below plus a chordwise
  guide inside the fuselage, u_X = 0 on the wing's nodes on its mid-plane (Z = 0) with Y < 0
  (node set ``midplane_guide``: leading and trailing edge, spar webs at mid-height). The guide
  stops the wing's yaw on the middle part's chordwise bending (an in-plane mode near 13 Hz with
  the tie alone) without restraining torsion: points on the plane of the twist axis do not move
  chordwise when the section twists. ``"relative"``: the tie alone — at every contact point of
  the overlap the X displacement of the wing side equals that of the middle part, built on the
  contact pairing (mortar-weighted, like the normal condition). ``"absolute"``: u_X = 0 on the
  contact nodes of both sides in the overlap (locks torsion). See docs/contact.md.
- Spanwise lock, ``"mean"`` (default): one RBE3-like row, the mean u_Y of the nodes of the inner
  end faces of the upper and lower actuator parts is zero. ``"every_node"``: u_Y = 0 on each of
  those nodes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..fem.constraints import LinearConstraints, Prescribed, fix
from ..fem.dofs import DofMap
from ..fem.loads import pressure_load
from ..geometry.model import WingModel
from .mortar import MortarCoupling, mortar_coupling
from .rows import directional_constraints

CHORDWISE_LIMITERS = ("relative_guide", "relative", "absolute")
SPANWISE_LOCKS = ("mean", "every_node")
SLAVE_SIDES = ("wing", "middle")

#: (wing-side face set, middle-part face set) of the two interfaces.
INTERFACES = {
    "upper": ("contact_upper_wing", "contact_upper_middle"),
    "lower": ("contact_lower_wing", "contact_lower_middle"),
}


@dataclass(frozen=True)
class SupportSettings:
    """Forms of the wing's supports (docs/method.md §2).

    Attributes
    ----------
    chordwise_limiter : {"relative_guide", "relative", "absolute"}
    spanwise_lock : {"mean", "every_node"}
    slave_side : {"wing", "middle"}
        Which side of each interface carries the mortar multipliers.
    """

    chordwise_limiter: str = "relative_guide"
    spanwise_lock: str = "mean"
    slave_side: str = "wing"

    def __post_init__(self) -> None:
        for name, allowed in (("chordwise_limiter", CHORDWISE_LIMITERS),
                              ("spanwise_lock", SPANWISE_LOCKS), ("slave_side", SLAVE_SIDES)):
            if getattr(self, name) not in allowed:
                raise ValueError(f"supports.{name} must be one of {allowed}, "
                                 f"got {getattr(self, name)!r}")


DEFAULT_SUPPORTS = SupportSettings()


def _single_kind(model: WingModel, name: str) -> np.ndarray:
    faces = model.face_sets[name]
    arrays = faces.arrays()
    if len(arrays) != 1:
        raise ValueError(f"contact surface {name!r} must be meshed with one face kind "
                         f"(quadrilaterals or triangles), got {len(arrays)}")
    return arrays[0]


def wing_couplings(model: WingModel, slave_side: str = "wing") -> dict[str, MortarCoupling]:
    """Mortar couplings of the upper and lower interfaces at the model's extension.

    Only the overlap takes part: slave nodes outside it have no weight and are left out.
    """
    out = {}
    for key, (wing_faces, middle_faces) in INTERFACES.items():
        a, b = _single_kind(model, wing_faces), _single_kind(model, middle_faces)
        slave, master = (a, b) if slave_side == "wing" else (b, a)
        out[key] = mortar_coupling(model.mesh.nodes_m, slave, master)
    return out


def lower_skin_load(model: WingModel, dofmap: DofMap, pressure_pa: float = 1.0) -> np.ndarray:
    """Consistent load of a uniform pressure ``pressure_pa`` [Pa] on the wing's lower skin,
    pushing up (the static case of docs/method.md §2) [N], shape (n_dofs,). The contact
    reference and the rod model use the same load (same DOF map)."""
    nodes = model.mesh.nodes_m
    return sum(pressure_load(nodes, dofmap, faces, pressure_pa)
               for faces in model.face_sets["lower_skin"].arrays())


@dataclass(frozen=True)
class WingSupports:
    """Single- and multipoint constraints of the wing's supports."""

    prescribed: tuple[Prescribed, ...]
    constraints: tuple[LinearConstraints, ...]
    settings: SupportSettings


def _mean_lock(dofmap: DofMap, nodes: np.ndarray, component: int) -> LinearConstraints:
    dofs = dofmap.dofs(nodes, [component])
    mat = sp.csr_matrix((np.full(dofs.size, 1.0 / dofs.size), (np.zeros(dofs.size, int), dofs)),
                        shape=(1, dofmap.n_dofs))
    return LinearConstraints(mat, dofs[:1])


def wing_supports(
    model: WingModel,
    dofmap: DofMap,
    couplings: dict[str, MortarCoupling],
    settings: SupportSettings = DEFAULT_SUPPORTS,
) -> WingSupports:
    """Clamp, chordwise limiter and spanwise lock of the wing (see the module docstring)."""
    sets = model.mesh.node_sets
    prescribed = [fix(dofmap, sets["clamp"], (0, 1, 2))]
    constraints: list[LinearConstraints] = []
    x_axis = np.array([1.0, 0.0, 0.0])
    if settings.chordwise_limiter in ("relative", "relative_guide"):
        for c in couplings.values():
            constraints.append(
                directional_constraints(c, dofmap, np.ones(c.slave_nodes.size, bool), x_axis))
        if settings.chordwise_limiter == "relative_guide":
            guide = sets["midplane_guide"]
            if guide.size == 0:
                raise ValueError("supports.chordwise_limiter = 'relative_guide': the wing has no "
                                 "node on its mid-plane (Z = 0) inside the fuselage")
            prescribed.append(fix(dofmap, guide, [0]))
    else:
        for c in couplings.values():
            touched = np.unique(np.concatenate([c.slave_nodes, c.master_nodes[
                np.unique(c.m.indices)]]))
            prescribed.append(fix(dofmap, touched, [0]))
    lock_nodes = sets["spanwise_lock"]
    if settings.spanwise_lock == "mean":
        constraints.append(_mean_lock(dofmap, lock_nodes, 1))
    else:
        prescribed.append(fix(dofmap, lock_nodes, [1]))
    return WingSupports(tuple(prescribed), tuple(constraints), settings)
