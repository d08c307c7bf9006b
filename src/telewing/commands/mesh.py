"""``telewing mesh``: mesh the telescopic wing at one extension length and write it as VTU."""

from __future__ import annotations

from ..fem.kinds import element_kind
from ..geometry import PRESETS, build_wing_mesh, preset
from ..geometry.quality import mesh_quality
from ..io.vtu import part_names, write_vtu
from ._common import fail, make_out_dir


def register(subparsers) -> None:
    """Add the ``mesh`` subcommand to an argparse subparsers object."""
    p = subparsers.add_parser(
        "mesh",
        help="mesh the telescopic wing (gmsh) and write it as VTU for ParaView",
        description="Mesh the built-in telescopic wing (docs/method.md §2) with a mesh preset, "
                    "place it at one extension length and write the mesh, its parts and its "
                    "named sets as a VTU file; print the counts and the quality report.",
    )
    p.add_argument("--preset", choices=tuple(PRESETS), default="coarse",
                   help="mesh density preset (default: coarse)")
    p.add_argument("--extension", type=float, default=None, metavar="MM",
                   help="extension length e in mm (default: the smallest, 1000 mm)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created)")
    p.set_defaults(func=run)


def _fail(message: str) -> int:
    return fail("telewing mesh", message)


def run(args) -> int:
    """Mesh, place at the extension, write the VTU, print the report; exit code (2: bad input)."""
    try:
        settings = preset(args.preset)
        g = settings.geometry
        e_m = g.extension_min_m if args.extension is None else 1e-3 * args.extension
        g.check_extension(e_m)
    except ValueError as exc:
        return _fail(str(exc))
    out_dir, error = make_out_dir(args.out)
    if error:
        return _fail(error)

    try:
        wing = build_wing_mesh(settings)
        model = wing.at_extension(e_m)
    except ValueError as exc:
        return _fail(str(exc))
    mesh = model.mesh
    n_elem = sum(b.n_elements for b in mesh.blocks)
    path = out_dir / f"wing_{args.preset}_e{1e3 * e_m:g}mm.vtu"
    write_vtu(path, mesh)

    print(f"telewing mesh: preset {args.preset}, extension {1e3 * e_m:g} mm, "
          f"meshed in {wing.meshing_seconds:.1f} s")
    print(f"nodes {mesh.n_nodes}, elements {n_elem}; contact overlap "
          f"{1e3 * model.overlap_length_m:g} mm (Y in [{1e3 * model.overlap_range_m[0]:g}, "
          f"{1e3 * model.overlap_range_m[1]:g}] mm)")
    print(f"\n{'id':>2s} {'part':16s} {'elements':28s} {'nodes':>7s} {'min SJ':>7s} "
          f"{'max AR':>7s}")
    names = part_names(mesh)
    for q in mesh_quality(mesh):
        kinds = ", ".join(f"{n} {element_kind(k).label}" for k, n in q.element_counts.items())
        print(f"{names.index(q.part):2d} {q.part:16s} {kinds:28s} {q.n_nodes:7d} "
              f"{q.min_scaled_jacobian:7.3f} {q.max_aspect_ratio:7.2f}")
    print("\nface sets (faces): " + ", ".join(f"{k} {f.n_faces}"
                                              for k, f in model.face_sets.items()))
    print("node sets (nodes): " + ", ".join(f"{k} {len(v)}" for k, v in mesh.node_sets.items()))
    print(f"\nwrote {path}")
    return 0
