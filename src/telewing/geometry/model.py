"""The meshed telescopic wing and its morph states (extension lengths).

:class:`WingMesh` is meshed once (:func:`telewing.geometry.build_wing_mesh`): the wing's nodes in
wing-local coordinates (y from the wing's inner end) and the middle actuator part's nodes in
global coordinates. :meth:`WingMesh.at_extension` turns it into the :class:`WingModel` of one
extension length e by translating the wing's nodes along Y by ``e - span``; connectivity, node
numbering, element sizes and face sets are the same for every e, only the contact overlap and
the part of the wing outside the fuselage change.

Node numbering: wing nodes first (``0 .. n_wing_nodes - 1``), then the middle part's nodes.
The upper and lower actuator parts share their nodes with the skins (one gmsh model, conforming
faces), so no tie constraints are needed to join them.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ..fem.kinds import ELEMENT_KINDS
from ..fem.mesh import ElementBlock, Mesh
from .layout import WingLayout
from .sets import FaceSet
from .settings import WingSettings

#: Parts in block order; ``trailing_edge`` exists only with an open trailing edge.
PART_ORDER = ("upper_skin", "lower_skin", "front_spar", "rear_spar", "ribs", "trailing_edge",
              "actuator_upper", "actuator_middle", "actuator_lower")
SOLID_PARTS = ("actuator_upper", "actuator_middle", "actuator_lower")
#: Distance from the plane Z = 0 within which a wing node lies on the mid-plane [m].
MIDPLANE_TOL_M = 1e-6

#: Face sets (outward right-hand normals): the four contact surfaces, the lower skin (pressure
#: load), the inner end faces of the upper and lower parts (spanwise lock), the clamp face.
FACE_SETS = {
    "contact_upper_wing": "upper actuator part's lower face (normal -Z), wing side of the upper "
                          "interface; also the wing side of the chordwise limiter",
    "contact_upper_middle": "middle part's upper face (normal +Z)",
    "contact_lower_middle": "middle part's lower face (normal -Z)",
    "contact_lower_wing": "lower actuator part's upper face (normal +Z), wing side of the lower "
                          "interface; also the wing side of the chordwise limiter",
    "lower_skin": "all lower-skin elements, normals outward (down): a positive pressure "
                  "p pushes up (traction -p n)",
    "inner_end_upper": "inner end face (y = 0) of the upper actuator part (normal -Y)",
    "inner_end_lower": "inner end face (y = 0) of the lower actuator part (normal -Y)",
    "clamp": "middle part's inner end face, Y = -middle_part_length (normal -Y)",
}


@dataclass(frozen=True)
class WingMesh:
    """The telescopic wing meshed once, independent of the extension length.

    Attributes
    ----------
    settings : WingSettings
    layout : WingLayout
        Stations and node counts used by the mesher.
    mesh : Mesh
        Wing nodes in wing-local coordinates (Y = y), middle-part nodes in global coordinates
        [m]; one block per part and element kind (block ``name`` = part); node sets as listed in
        ``docs/geometry.md``.
    n_wing_nodes : int
        Nodes ``0 .. n_wing_nodes - 1`` belong to the wing and move with the extension.
    face_sets : mapping of str to FaceSet
        The face sets of :data:`FACE_SETS`.
    meshing_seconds : float
        Wall time of the gmsh stage [s].
    """

    settings: WingSettings
    layout: WingLayout
    mesh: Mesh
    n_wing_nodes: int
    face_sets: Mapping[str, FaceSet]
    meshing_seconds: float = 0.0

    @property
    def parts(self) -> tuple[str, ...]:
        """Part names present, in block order."""
        return tuple(dict.fromkeys(b.name for b in self.mesh.blocks))

    def at_extension(self, extension_m: float) -> WingModel:
        """The model at extension length ``extension_m`` [m] (in the settings' range).

        Raises
        ------
        ValueError
            If ``extension_m`` is outside ``[extension_min_m, extension_max_m]``.
        """
        g = self.settings.geometry
        e = g.check_extension(extension_m)
        nodes = self.mesh.nodes_m.copy()
        nodes[: self.n_wing_nodes, 1] += g.wing_offset_m(e)
        sets = dict(self.mesh.node_sets)
        outside = np.flatnonzero(nodes[: self.n_wing_nodes, 1] >= -1e-9)
        sets["outside_fuselage"] = outside
        sets["outside_fuselage_upper_skin"] = np.intersect1d(outside, sets["upper_skin"])
        wing = nodes[: self.n_wing_nodes]
        sets["midplane_guide"] = np.flatnonzero(
            (np.abs(wing[:, 2]) <= MIDPLANE_TOL_M) & (wing[:, 1] < -1e-9))
        mesh = Mesh(nodes, self.mesh.blocks, sets)
        return WingModel(self.settings, e, mesh, self.n_wing_nodes, self.face_sets)


@dataclass(frozen=True)
class WingModel:
    """The telescopic wing at one extension length, global coordinates.

    Attributes
    ----------
    settings : WingSettings
    extension_m : float
        Extension length e [m]: the wing occupies Y in [e - span, e].
    mesh : Mesh
        Global coordinates [m]; node sets of :class:`WingMesh` plus ``outside_fuselage`` (wing
        nodes with Y >= 0) and ``outside_fuselage_upper_skin`` (its upper-skin nodes: one node
        per (x, y) point, as the infinite-plate spline needs) and ``midplane_guide`` (wing
        nodes on the mid-plane Z = 0 inside the fuselage, Y < 0: leading and trailing edge,
        spar webs at mid-height, rib nodes on Z = 0; the chordwise guide of the supports).
    n_wing_nodes : int
    face_sets : mapping of str to FaceSet
    """

    settings: WingSettings
    extension_m: float
    mesh: Mesh
    n_wing_nodes: int
    face_sets: Mapping[str, FaceSet]

    @property
    def wing_offset_m(self) -> float:
        """Global Y of the wing's inner end, ``e - span`` [m]."""
        return self.settings.geometry.wing_offset_m(self.extension_m)

    @property
    def overlap_range_m(self) -> tuple[float, float]:
        """Global Y range [m] where the middle part overlaps the upper and lower parts."""
        return self.settings.geometry.overlap_range_m(self.extension_m)

    @property
    def overlap_length_m(self) -> float:
        """Spanwise length [m] of both contact overlaps."""
        lo, hi = self.overlap_range_m
        return hi - lo


def assemble_wing_mesh(settings: WingSettings, layout: WingLayout, wing, middle,
                       seconds: float = 0.0) -> WingMesh:
    """Join the gmsh read-backs of the wing and the middle part into a :class:`WingMesh`.

    Parameters
    ----------
    settings : WingSettings
    layout : WingLayout
    wing, middle : RawMesh
        From :func:`telewing.geometry.wing_mesh.mesh_parts`.
    seconds : float
        Meshing wall time [s], stored for reports.
    """
    g = settings.geometry
    n_wing = len(wing.nodes_m)
    nodes = np.vstack([wing.nodes_m, middle.nodes_m])
    parts = {p: dict(k) for p, k in wing.parts.items()}
    parts.update({p: {k: c + n_wing for k, c in kinds.items()}
                  for p, kinds in middle.parts.items()})
    faces = {n: dict(k) for n, k in wing.faces.items()}
    faces.update({n: {k: c + n_wing for k, c in kinds.items()}
                  for n, kinds in middle.faces.items()})
    faces["lower_skin"] = parts["lower_skin"]

    material = {"upper_skin": g.skin_material, "lower_skin": g.skin_material,
                "front_spar": g.spar_material, "rear_spar": g.spar_material,
                "trailing_edge": g.spar_material, "ribs": g.rib_material}
    thickness = {"upper_skin": g.skin_thickness_m, "lower_skin": g.skin_thickness_m,
                 "front_spar": g.spar_thickness_m, "rear_spar": g.spar_thickness_m,
                 "trailing_edge": g.spar_thickness_m, "ribs": g.rib_thickness_m}
    blocks = []
    node_sets: dict[str, np.ndarray] = {}
    for part in PART_ORDER:
        if part not in parts:
            continue
        for kind in ELEMENT_KINDS:  # blocks of a part in the registry's order
            conn = parts[part].get(kind)
            if conn is None or len(conn) == 0:
                continue
            if part in SOLID_PARTS:
                blocks.append(ElementBlock(kind, conn, g.actuator_material, name=part))
            else:
                blocks.append(ElementBlock(kind, conn, material[part],
                                           thickness_m=thickness[part], name=part))
        node_sets[part] = np.unique(np.concatenate([c.ravel() for c in parts[part].values()]))

    face_sets = {}
    for name in FACE_SETS:
        kinds = faces[name]
        face_sets[name] = FaceSet.from_faces(nodes, quads=kinds.get("quad4_shell"),
                                             triangles=kinds.get("tri3_shell"))
        node_sets[name] = face_sets[name].nodes
    node_sets["wing"] = np.arange(n_wing)
    node_sets["middle"] = np.arange(n_wing, len(nodes))
    y_ext = g.segments_m["external"][0]
    node_sets["focus"] = np.flatnonzero(wing.nodes_m[:, 1] >= y_ext - 1e-9)
    node_sets["spanwise_lock"] = np.union1d(node_sets["inner_end_upper"],
                                            node_sets["inner_end_lower"])
    node_sets["chordwise_limiter_wing"] = np.union1d(node_sets["contact_upper_wing"],
                                                     node_sets["contact_lower_wing"])
    mesh = Mesh(nodes, tuple(blocks), node_sets)
    return WingMesh(settings, layout, mesh, n_wing, MappingProxyType(face_sets), seconds)
