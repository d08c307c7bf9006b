"""gmsh meshing of the telescopic wing (the only module that touches gmsh's global state).

Construction (OpenCASCADE kernel, wing-local coordinates, metres):

1. The section in the plane y = 0 is seven faces that share their edges: the leading-edge cell
   (x in [0, front spar]), the cell between the front spar and the actuator, the upper actuator
   part, the middle slot, the lower actuator part, the cell between the actuator and the rear
   spar, and the trailing-edge cell. The contour is one interpolating spline per chord interval
   through the NACA formula (:mod:`telewing.geometry.naca`); the airfoil contour is the skins'
   mid-surface, and spars, ribs and the actuator parts reach up to it.
2. Each rib bay is one OCC extrusion of all seven faces along y. OCC sweeps the shared edges
   once, so neighbouring cells share their lateral faces: the skin-spar, skin-rib, spar-rib and
   skin-actuator junctions are conforming by construction (the same effect as a
   BooleanFragments of separately built parts, at a fraction of its cost: docs/geometry.md).
   The top faces of a bay are the bottom faces of the next bay and the ribs of that station.
3. Faces and volumes get their part from the cells that own them: a lateral face owned by one
   cell is skin (upper or lower by its centroid) or the trailing-edge web, a face shared by the
   leading-edge cell and the next is the front spar web, and so on. Air cells are removed, and so
   is the middle slot, which the separately meshed middle part fills.
4. Skins, spar webs and the actuator parts are transfinite (structured quadrilaterals and
   hexahedra); ribs are quad-dominant (Frontal-Delaunay for quads, simple recombination) or
   triangles. With ``skin_elements = "tri"`` the skin patches are triangulated except the strips
   joined to the actuator parts, which stay structured.
5. The middle part is a transfinite box in its own gmsh model, with its own sizes: its contact
   faces do not match the upper and lower parts' (docs/method.md §2).

References: C. Geuzaine and J.-F. Remacle, "Gmsh: a 3-D finite element mesh generator with
built-in pre- and post-processing facilities", Int. J. Numer. Meth. Engng 79(11), 2009;
W. J. Gordon and C. A. Hall, "Construction of curvilinear co-ordinate systems and applications
to mesh generation", Int. J. Numer. Meth. Engng 7(4), 1973 (transfinite interpolation).

gmsh is initialised and finalised inside :func:`mesh_parts`; nothing outside this module calls
it.
"""

from __future__ import annotations

import signal
import threading
import time
from dataclasses import dataclass

import numpy as np

from ..fem.faces import face_areas, face_normals
from ..fem.kinds import ELEMENT_KINDS
from .layout import WingLayout, build_layout
from .settings import WingSettings

#: Cell roles of the section, in construction order.
CELLS = ("le", "front", "act_u", "slot", "act_l", "rear", "te")
#: gmsh element type -> telewing kind, of the shells and solids read back (gmsh meshes no rods).
_GMSH_KINDS = {k.gmsh_type: k for k in ELEMENT_KINDS.values() if k.family != "rod"}
#: Node order reversal of a face (flips its right-hand normal).
_FLIP = {4: [0, 3, 2, 1], 3: [0, 2, 1]}
#: gmsh 2-D algorithms.
_FRONTAL_DELAUNAY, _FRONTAL_DELAUNAY_QUADS = 6, 8


@dataclass(frozen=True)
class RawMesh:
    """Mesh arrays read back from gmsh, before they become a telewing mesh.

    Attributes
    ----------
    nodes_m : ndarray, shape (n_nodes, 3)
        Coordinates [m] of the nodes used by the elements, ordered by gmsh node tag.
    parts : dict of str to dict of str to ndarray
        Part name -> element kind -> connectivity (node indices), shells oriented (skins
        outward, spars +x, ribs +y, trailing-edge web +x), solids with positive Jacobian.
    faces : dict of str to dict of str to ndarray
        Named surface -> face kind (``quad4_shell`` or ``tri3_shell``) -> faces (node indices),
        right-hand normals outward from their solid.
    """

    nodes_m: np.ndarray
    parts: dict
    faces: dict


def _keep_sigpipe_ignored() -> None:
    """Ignore SIGPIPE again after ``gmsh.initialize``.

    gmsh's initialisation resets SIGPIPE to its default action (terminate) in the C library,
    behind Python's back: Python still reports it ignored. From then on, writing to a pipe
    whose reader has exited — a subprocess's stdin, as the NASTRAN-95 runner does — killed
    the whole process with signal 13 instead of raising BrokenPipeError (measured: the test
    suite died at the NASTRAN-95 runner's test after the meshing tests). ``signal.signal``
    sets the handler in the C library again.
    """
    if hasattr(signal, "SIGPIPE") and threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGPIPE, signal.SIG_IGN)  # only the main thread may set it


def mesh_parts(settings: WingSettings, layout: WingLayout | None = None):
    """Mesh the wing (wing-local coordinates) and the middle part (global coordinates).

    Parameters
    ----------
    settings : WingSettings
    layout : WingLayout, optional
        Precomputed :func:`~telewing.geometry.layout.build_layout` of ``settings``.

    Returns
    -------
    wing, middle : RawMesh
    seconds : float
        Wall time of geometry construction, meshing and read-back.
    """
    import gmsh

    layout = layout or build_layout(settings)
    t0 = time.perf_counter()
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    _keep_sigpipe_ignored()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.NumThreads", settings.mesh.gmsh_threads)
        gmsh.option.setNumber("Mesh.RecombineAll", 0)
        # simple recombination: on the ribs (the only unstructured quad-dominant surfaces) it
        # gives min scaled Jacobians 0.321 / 0.325 (coarse / medium) where Blossom gave
        # 0.299 / 0.181 with the calibrated section (docs/geometry.md)
        gmsh.option.setNumber("Mesh.RecombinationAlgorithm", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
        gmsh.option.setNumber("Mesh.MeshSizeMax", settings.mesh.shell_element_size_m)
        gmsh.option.setNumber("Mesh.RandomSeed", 1)
        gmsh.model.add("telewing_wing")
        wing = _WingBuilder(gmsh, settings, layout).run()
        gmsh.clear()
        gmsh.model.add("telewing_middle")
        middle = _mesh_middle(gmsh, settings, layout)
    finally:
        gmsh.finalize()
    return wing, middle, time.perf_counter() - t0


class _WingBuilder:
    """Builds, classifies and meshes the wing model in the current gmsh model."""

    def __init__(self, gmsh, settings: WingSettings, layout: WingLayout):
        self.gmsh = gmsh
        self.occ = gmsh.model.occ
        self.settings = settings
        self.layout = layout
        self.g = settings.geometry
        self.airfoil = settings.geometry.airfoil

    def run(self) -> RawMesh:
        section, curve_roles = self._section()
        station_faces, bay_volumes = self._extrude(section)
        self.occ.synchronize()
        classes = self._classify(station_faces, bay_volumes)
        self._constrain(classes, curve_roles)
        self.gmsh.model.mesh.generate(3)
        return self._read(classes)

    # -- geometry ----------------------------------------------------------------------------
    def _section(self):
        """Faces of the section at y = 0 and the endpoint coordinates of every curve role."""
        occ, lay, g = self.occ, self.layout, self.g
        up, lo = lay.upper_xz_m, lay.lower_xz_m
        closed_te = bool(np.allclose(up[5], lo[5]))
        pu = [occ.addPoint(up[k, 0], 0.0, up[k, 1]) for k in range(6)]
        pl = [pu[0]] + [occ.addPoint(lo[k, 0], 0.0, lo[k, 1]) for k in range(1, 5)]
        pl.append(pu[5] if closed_te else occ.addPoint(lo[5, 0], 0.0, lo[5, 1]))
        xa0, xa1 = lay.chord_x_m[2], lay.chord_x_m[3]
        z0, z1 = g.middle_part_z_min_m, g.middle_part_z_max_m
        pa, pb = occ.addPoint(xa0, 0.0, z0), occ.addPoint(xa1, 0.0, z0)
        pc, pd = occ.addPoint(xa1, 0.0, z1), occ.addPoint(xa0, 0.0, z1)
        c = {}
        for side, pts in (("upper", pu), ("lower", pl)):
            for k in range(5):
                c[f"{side}{k}"] = self._contour_spline(side, k, pts[k], pts[k + 1])
        c["front_spar"] = occ.addLine(pl[1], pu[1])
        c["rear_spar"] = occ.addLine(pl[4], pu[4])
        c["a0_low"], c["a0_mid"], c["a0_up"] = (occ.addLine(pl[2], pa), occ.addLine(pa, pd),
                                                occ.addLine(pd, pu[2]))
        c["a1_low"], c["a1_mid"], c["a1_up"] = (occ.addLine(pl[3], pb), occ.addLine(pb, pc),
                                                occ.addLine(pc, pu[3]))
        c["h_low"], c["h_up"] = occ.addLine(pa, pb), occ.addLine(pd, pc)
        loops = {
            "le": ["upper0", "front_spar", "lower0"],
            "front": ["upper1", "a0_up", "a0_mid", "a0_low", "lower1", "front_spar"],
            "act_u": ["h_up", "a1_up", "upper2", "a0_up"],
            "slot": ["h_low", "a1_mid", "h_up", "a0_mid"],
            "act_l": ["lower2", "a1_low", "h_low", "a0_low"],
            "rear": ["upper3", "rear_spar", "lower3", "a1_low", "a1_mid", "a1_up"],
            "te": ["upper4", "lower4", "rear_spar"],
        }
        if not closed_te:
            c["te_web"] = occ.addLine(pl[5], pu[5])
            loops["te"] = ["upper4", "te_web", "lower4", "rear_spar"]
        faces = {cell: occ.addPlaneSurface([occ.addCurveLoop([c[n] for n in loops[cell]])])
                 for cell in CELLS}
        # endpoint coordinates (x, z) of each curve role, to recognise copies at other stations
        xz = {"le": up[0], "te_u": up[5], "te_l": lo[5], "A": (xa0, z0), "B": (xa1, z0),
              "C": (xa1, z1), "D": (xa0, z1)}
        ends = {f"upper{k}": (up[k], up[k + 1]) for k in range(5)}
        ends.update({f"lower{k}": (lo[k], lo[k + 1]) for k in range(5)})
        ends.update({"front_spar": (lo[1], up[1]), "rear_spar": (lo[4], up[4]),
                     "a0_low": (lo[2], xz["A"]), "a0_mid": (xz["A"], xz["D"]),
                     "a0_up": (xz["D"], up[2]), "a1_low": (lo[3], xz["B"]),
                     "a1_mid": (xz["B"], xz["C"]), "a1_up": (xz["C"], up[3]),
                     "h_low": (xz["A"], xz["B"]), "h_up": (xz["D"], xz["C"])})
        if not closed_te:
            ends["te_web"] = (lo[5], up[5])
        return faces, {k: np.array(v, dtype=float) for k, v in ends.items()}

    def _contour_spline(self, side: str, k: int, p_start: int, p_end: int) -> int:
        """Interpolating spline of the contour between chord stations k and k+1."""
        occ, af, lay = self.occ, self.airfoil, self.layout
        x = lay.chord_x_m
        st = [0.0 if i == 0 else (self.g.chord_m if i == 5 else float(af.station_at(x[i], side)))
              for i in (k, k + 1)]
        s = np.linspace(0.0, 1.0, self.settings.mesh.spline_points)
        # quadratic clustering at the nose, where z grows like sqrt(x)
        xs = st[0] + (st[1] - st[0]) * (s**2 if k == 0 else s)
        px, pz = (af.upper if side == "upper" else af.lower)(xs[1:-1])
        inner = [occ.addPoint(float(a), 0.0, float(b)) for a, b in zip(px, pz, strict=True)]
        tag = occ.addSpline([p_start, *inner, p_end])
        occ.remove([(0, t) for t in inner])
        return tag

    def _extrude(self, section: dict):
        """One extrusion of the seven section faces per bay."""
        ys = self.layout.span_y_m
        station_faces = [dict(section)]
        bay_volumes = []
        for j in range(len(ys) - 1):
            bottom = station_faces[-1]
            out = self.occ.extrude([(2, bottom[cell]) for cell in CELLS], 0.0, ys[j + 1] - ys[j],
                                   0.0)
            vol_at = [i for i, (dim, _) in enumerate(out) if dim == 3]
            if len(vol_at) != len(CELLS) or any(out[i - 1][0] != 2 for i in vol_at):
                raise RuntimeError("unexpected output of the OCC extrusion")
            station_faces.append({cell: out[i - 1][1] for cell, i in zip(CELLS, vol_at,
                                                                          strict=True)})
            bay_volumes.append({cell: out[i][1] for cell, i in zip(CELLS, vol_at, strict=True)})
        return station_faces, bay_volumes

    # -- classification ----------------------------------------------------------------------
    def _classify(self, station_faces, bay_volumes) -> dict:
        """Part or named set of every kept surface and volume; remove the others."""
        model = self.gmsh.model
        lay, g = self.layout, self.g
        owners: dict[int, list[tuple[int, str]]] = {}
        for j, vols in enumerate(bay_volumes):
            ends = {station_faces[j][cell] for cell in CELLS} | {
                station_faces[j + 1][cell] for cell in CELLS}
            for cell, vol in vols.items():
                for _, s in model.getBoundary([(3, vol)], oriented=False, recursive=False):
                    if s not in ends:
                        owners.setdefault(s, []).append((j, cell))
        shells: dict[str, list[int]] = {p: [] for p in ("upper_skin", "lower_skin", "front_spar",
                                                          "rear_spar", "ribs", "trailing_edge")}
        named: dict[str, list[int]] = {"contact_upper_wing": [], "contact_lower_wing": [],
                                       "inner_end_upper": [], "inner_end_lower": []}
        solids: dict[str, list[int]] = {"actuator_upper": [], "actuator_lower": []}
        for s, own in owners.items():
            cells = {cell for _, cell in own}
            j = own[0][0]
            act = bool(lay.actuator_bay[j])
            if len(own) == 1:
                shells[self._single_owner_part(s, own[0][1])].append(s)
            elif cells == {"le", "front"}:
                shells["front_spar"].append(s)
            elif cells == {"rear", "te"}:
                shells["rear_spar"].append(s)
            elif act and cells == {"act_u", "slot"}:
                named["contact_upper_wing"].append(s)
            elif act and cells == {"act_l", "slot"}:
                named["contact_lower_wing"].append(s)
        for j, faces in enumerate(station_faces):
            if lay.is_rib[j]:
                cut = lay.rib_cut[j]
                shells["ribs"] += [faces[c] for c in CELLS
                                   if not (cut and c in ("act_u", "slot", "act_l"))]
        for j, vols in enumerate(bay_volumes):
            if lay.actuator_bay[j]:
                solids["actuator_upper"].append(vols["act_u"])
                solids["actuator_lower"].append(vols["act_l"])
        named["inner_end_upper"].append(station_faces[0]["act_u"])
        named["inner_end_lower"].append(station_faces[0]["act_l"])

        keep_vol = set(solids["actuator_upper"]) | set(solids["actuator_lower"])
        solid_faces = {s for v in keep_vol
                       for _, s in model.getBoundary([(3, v)], oriented=False, recursive=False)}
        keep_surf = solid_faces | {s for tags in shells.values() for s in tags}
        model.removeEntities([(3, v) for _, v in model.getEntities(3) if v not in keep_vol])
        model.removeEntities([(2, s) for _, s in model.getEntities(2) if s not in keep_surf])
        if g.closed_trailing_edge:
            shells.pop("trailing_edge")
        return {"shells": shells, "named": named, "solids": solids, "solid_faces": solid_faces}

    def _single_owner_part(self, surface: int, cell: str) -> str:
        """Skin side or trailing-edge web of a face that bounds a single cell."""
        xmin, _, zmin, xmax, _, zmax = self.gmsh.model.getBoundingBox(2, surface)
        if cell == "te" and xmax - xmin < 0.02 * self.g.chord_m and xmin > 0.9 * self.g.chord_m:
            return "trailing_edge"
        x, _, z = self.occ.getCenterOfMass(2, surface)
        return "upper_skin" if z > float(self.airfoil.camber(x)) else "lower_skin"

    # -- mesh constraints --------------------------------------------------------------------
    def _constrain(self, classes: dict, curve_roles: dict) -> None:
        model, mesh, lay, m = self.gmsh.model, self.gmsh.model.mesh, self.layout, \
            self.settings.mesh
        counts = {f"{side}{k}": lay.chord_counts[k] for side in ("upper", "lower")
                  for k in range(5)}
        counts.update({"front_spar": lay.spar_counts[0], "rear_spar": lay.spar_counts[1],
                       "h_low": lay.chord_counts[2], "h_up": lay.chord_counts[2],
                       "te_web": lay.te_count})
        for pos in ("a0", "a1"):
            counts.update({f"{pos}_low": lay.actuator_counts[0],
                           f"{pos}_mid": lay.actuator_counts[1],
                           f"{pos}_up": lay.actuator_counts[2]})
        roles = list(curve_roles)
        ends = np.stack([curve_roles[r] for r in roles])  # (n_roles, 2, 2)
        ys = lay.span_y_m
        for _, curve in model.getEntities(1):
            pts = model.getBoundary([(1, curve)], oriented=False, recursive=False)
            xyz = np.array([model.getValue(0, p, []) for _, p in pts])
            if len(xyz) != 2:
                raise RuntimeError(f"curve {curve} has {len(xyz)} end points")
            if abs(xyz[1, 1] - xyz[0, 1]) > 1e-9:
                bay = int(np.searchsorted(ys, 0.5 * (xyz[0, 1] + xyz[1, 1])) - 1)
                mesh.setTransfiniteCurve(curve, lay.span_counts[bay])
                continue
            xz = xyz[:, [0, 2]]
            d = np.minimum(np.abs(ends - xz[None]).max(axis=(1, 2)),
                           np.abs(ends - xz[None, ::-1]).max(axis=(1, 2)))
            i = int(np.argmin(d))
            if d[i] > 1e-7:
                raise RuntimeError(f"curve {curve} at {xyz.tolist()} matches no section curve")
            mesh.setTransfiniteCurve(curve, counts[roles[i]])

        shells, solid_faces = classes["shells"], classes["solid_faces"]
        kind = {"upper_skin": m.skin_elements, "lower_skin": m.skin_elements,
                "front_spar": m.spar_elements, "rear_spar": m.spar_elements,
                "trailing_edge": m.spar_elements, "ribs": m.rib_elements}
        for part, tags in shells.items():
            for s in tags:
                if s in solid_faces:
                    continue
                if part == "ribs":
                    quad = kind[part] == "quad"
                    mesh.setAlgorithm(2, s, _FRONTAL_DELAUNAY_QUADS if quad else _FRONTAL_DELAUNAY)
                    if quad:
                        mesh.setRecombine(2, s)
                elif kind[part] == "quad":
                    mesh.setTransfiniteSurface(s)
                    mesh.setRecombine(2, s)
                else:
                    mesh.setAlgorithm(2, s, _FRONTAL_DELAUNAY)
        for s in solid_faces:
            mesh.setTransfiniteSurface(s)
            mesh.setRecombine(2, s)
        for v in classes["solids"]["actuator_upper"] + classes["solids"]["actuator_lower"]:
            mesh.setTransfiniteVolume(v)

    # -- read back ---------------------------------------------------------------------------
    def _read(self, classes: dict) -> RawMesh:
        reader = _Reader(self.gmsh)
        parts = {}
        directions = {"upper_skin": (0, 0, 1), "lower_skin": (0, 0, -1), "front_spar": (1, 0, 0),
                      "rear_spar": (1, 0, 0), "trailing_edge": (1, 0, 0), "ribs": (0, 1, 0)}
        for part, tags in classes["shells"].items():
            parts[part] = reader.surfaces(tags, directions[part])
        for part, tags in classes["solids"].items():
            parts[part] = reader.volumes(tags)
        out_dir = {"contact_upper_wing": (0, 0, -1), "contact_lower_wing": (0, 0, 1),
                   "inner_end_upper": (0, -1, 0), "inner_end_lower": (0, -1, 0)}
        faces = {name: reader.surfaces(tags, out_dir[name])
                 for name, tags in classes["named"].items()}
        return reader.finish(parts, faces)


class _Reader:
    """Reads gmsh elements into index arrays over the used nodes."""

    def __init__(self, gmsh):
        self.gmsh = gmsh
        tags, coords, _ = gmsh.model.mesh.getNodes()
        self.tags = np.asarray(tags, dtype=np.int64)
        self.xyz = np.asarray(coords, dtype=float).reshape(-1, 3)
        self.row = np.full(int(self.tags.max()) + 1, -1, dtype=np.int64)
        self.row[self.tags] = np.arange(len(self.tags))

    def _elements(self, dim: int, tags) -> dict[str, np.ndarray]:
        acc: dict[str, list[np.ndarray]] = {}
        for tag in tags:
            types, _, node_tags = self.gmsh.model.mesh.getElements(dim, tag)
            for t, nt in zip(types, node_tags, strict=True):
                if t not in _GMSH_KINDS:
                    raise RuntimeError(f"gmsh produced element type {t} on entity ({dim}, {tag})")
                kind = _GMSH_KINDS[t]
                acc.setdefault(kind.name, []).append(
                    self.row[np.asarray(nt, np.int64)].reshape(-1, kind.n_nodes))
        return {k: np.concatenate(v) for k, v in acc.items()}

    def surfaces(self, tags, direction) -> dict[str, np.ndarray]:
        """Shell elements of the surfaces, each surface flipped as a whole to face ``direction``.

        gmsh orients all elements of one surface alike; the surface is flipped when the
        area-weighted mean normal points against ``direction``.
        """
        acc: dict[str, list[np.ndarray]] = {}
        d = np.asarray(direction, dtype=float)
        for tag in tags:
            elems = self._elements(2, [tag])
            total = sum(float(np.sum(face_normals(self.xyz[c]) * face_areas(self.xyz[c])[:, None]
                                     @ d)) for c in elems.values())
            for kind, conn in elems.items():
                acc.setdefault(kind, []).append(conn[:, _FLIP[conn.shape[1]]] if total < 0
                                                else conn)
        return {k: np.concatenate(v) for k, v in acc.items()}

    def volumes(self, tags) -> dict[str, np.ndarray]:
        """Solid elements of the volumes with positive Jacobian at the centre."""
        out = {}
        for kind, conn in self._elements(3, tags).items():
            out[kind] = positive_solids(self.xyz, conn, kind)
        return out

    def finish(self, parts: dict, faces: dict) -> RawMesh:
        """Keep only the nodes used by elements; renumber everything."""
        used = np.unique(np.concatenate([c.ravel() for p in parts.values() for c in p.values()]))
        new = np.full(len(self.tags), -1, dtype=np.int64)
        new[used] = np.arange(len(used))
        parts = {p: {k: new[c] for k, c in kinds.items()} for p, kinds in parts.items()}
        faces = {n: {k: new[c] for k, c in kinds.items()} for n, kinds in faces.items()}
        for name, kinds in faces.items():
            if any(np.any(c < 0) for c in kinds.values()):
                raise RuntimeError(f"faces of {name} use nodes of no element")
        return RawMesh(self.xyz[used], parts, faces)


def positive_solids(nodes_m: np.ndarray, conn: np.ndarray, kind: str) -> np.ndarray:
    """Reorder hexahedra / wedges whose Jacobian at the centre is negative (swap the two ends).

    Parameters
    ----------
    nodes_m : ndarray, shape (n_nodes, 3)
    conn : int ndarray, shape (n, 8) for ``hex8`` or (n, 6) for ``wedge6`` (gmsh order)
    kind : {"hex8", "wedge6"}
    """
    xyz = nodes_m[conn]
    if kind == "hex8":
        dx = (xyz[:, [1, 2, 5, 6]] - xyz[:, [0, 3, 4, 7]]).mean(axis=1)
        dy = (xyz[:, [3, 2, 7, 6]] - xyz[:, [0, 1, 4, 5]]).mean(axis=1)
        dz = (xyz[:, 4:] - xyz[:, :4]).mean(axis=1)
        swap = [4, 5, 6, 7, 0, 1, 2, 3]
    else:
        dx = (xyz[:, [1, 4]] - xyz[:, [0, 3]]).mean(axis=1)
        dy = (xyz[:, [2, 5]] - xyz[:, [0, 3]]).mean(axis=1)
        dz = (xyz[:, 3:] - xyz[:, :3]).mean(axis=1)
        swap = [3, 4, 5, 0, 1, 2]
    det = np.einsum("ij,ij->i", np.cross(dx, dy), dz)
    out = conn.copy()
    out[det < 0] = conn[det < 0][:, swap]
    return out


def _mesh_middle(gmsh, settings: WingSettings, layout: WingLayout) -> RawMesh:
    """Transfinite hexahedral box of the middle part, global coordinates."""
    g = settings.geometry
    occ, model = gmsh.model.occ, gmsh.model
    xa0, xa1 = g.actuator_x_range_m
    z0, z1 = g.middle_part_z_min_m, g.middle_part_z_max_m
    box = occ.addBox(xa0, -g.middle_part_length_m, z0, xa1 - xa0, g.middle_part_length_m, z1 - z0)
    occ.synchronize()
    nx, ny, nz = layout.middle_counts
    for _, curve in model.getEntities(1):
        x0, y0, zz0, x1, y1, zz1 = model.getBoundingBox(1, curve)
        ext = np.array([x1 - x0, y1 - y0, zz1 - zz0])
        model.mesh.setTransfiniteCurve(curve, (nx, ny, nz)[int(np.argmax(ext))])
    named = {"contact_upper_middle": [], "contact_lower_middle": [], "clamp": []}
    for _, s in model.getEntities(2):
        model.mesh.setTransfiniteSurface(s)
        model.mesh.setRecombine(2, s)
        x, y, z = occ.getCenterOfMass(2, s)
        if abs(z - z1) < 1e-9:
            named["contact_upper_middle"].append(s)
        elif abs(z - z0) < 1e-9:
            named["contact_lower_middle"].append(s)
        elif abs(y + g.middle_part_length_m) < 1e-9:
            named["clamp"].append(s)
    model.mesh.setTransfiniteVolume(box)
    model.mesh.generate(3)
    reader = _Reader(gmsh)
    parts = {"actuator_middle": reader.volumes([box])}
    out_dir = {"contact_upper_middle": (0, 0, 1), "contact_lower_middle": (0, 0, -1),
               "clamp": (0, -1, 0)}
    faces = {n: reader.surfaces(tags, out_dir[n]) for n, tags in named.items()}
    return reader.finish(parts, faces)


def build_wing_mesh(settings: WingSettings | None = None):
    """Mesh the telescopic wing once (see the module docstring for the construction).

    Parameters
    ----------
    settings : WingSettings, optional
        Default: the built-in case (docs/method.md §2) with the ``coarse`` mesh preset.

    Returns
    -------
    WingMesh
        Call :meth:`~telewing.geometry.model.WingMesh.at_extension` for a morph state.

    Raises
    ------
    ValueError
        If the settings describe an impossible geometry or matching contact meshes.
    """
    from .model import assemble_wing_mesh

    settings = settings or WingSettings()
    layout = build_layout(settings)
    wing, middle, seconds = mesh_parts(settings, layout)
    return assemble_wing_mesh(settings, layout, wing, middle, seconds)
