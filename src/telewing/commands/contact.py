"""``telewing contact``: the contact reference model of the wing — static case and modes.

Meshes the wing (a preset), places it at one extension, solves the static reference case of
docs/method.md §2 (1 Pa on the lower skin, frictionless hard contact, exact active set) and the
lowest modes about the loaded (default: the contact state of the static solution) or the
touching base state, classifies every mode by where its kinetic energy goes
(:mod:`telewing.modal.classes`: bending, torsion, in-plane, actuator-local, panel)
and writes ``contact_static.vtu``,
``contact_modes.vtu``, ``contact_summary.json``, ``contact_frequencies.csv`` and
``contact_interfaces.csv`` (formats in :mod:`telewing.io.contact_files`). Engineering units at
the boundary (mm, Hz, Pa), SI inside.

With ``MODEL.toml`` (a file with a ``[model]`` table) the same is done for a user's structure
(:mod:`telewing.commands.contact_structure`; docs/structure.md, "telewing contact and telewing
identify"); the wing's own flags are refused there.
"""

from __future__ import annotations

import sys
import time

from ..contact.reference import BASE_STATES, reference_modes, reference_static
from ..contact.solve import ContactNotConverged
from ..contact.staged import build_reference_model_timed
from ..contact.wing import CHORDWISE_LIMITERS, SPANWISE_LOCKS, SupportSettings
from ..geometry import PRESETS, build_wing_mesh, preset
from ..io.contact_files import (
    contact_record,
    interface_rows,
    write_contact_files,
    write_contact_json,
)
from ..modal.classes import wing_mode_classes
from ._common import fail, make_out_dir
from ._shared import done, interface_lines, iteration_lines, labelled, stage, with_defaults

PROG = "telewing contact"
#: Uniform pressure of the static reference case on the lower skin (docs/method.md §2) [Pa].
PRESSURE_PA = 1.0
#: The wing's values of the flags that default to a [model] file's settings with MODEL.toml.
WING_DEFAULTS = {"preset": "coarse", "modes": 10, "base_state": "loaded",
                 "chordwise_limiter": "relative_guide", "spanwise_lock": "mean"}


def register(subparsers) -> None:
    """Add the ``contact`` subcommand to an argparse subparsers object."""
    p = subparsers.add_parser(
        "contact",
        help="contact reference model: static case (1 Pa on the lower skin, or a [model] "
             "file's load) and modes",
        description="Solve the wing's contact reference model (frictionless hard contact "
                    "between the non-matching actuator meshes, exact active set) for 1 Pa on "
                    "the lower skin, and its lowest modes about the loaded or the touching "
                    "state with their classes; write VTU fields, a JSON summary and CSV "
                    "tables. With MODEL.toml: the same for a user's structure described by "
                    "the file's [model] table (docs/structure.md).",
    )
    p.add_argument("model", nargs="?", default=None, metavar="MODEL.toml",
                   help="a user's structure: a TOML file with a [model] table (docs/"
                        "structure.md); default: the built-in wing")
    p.add_argument("--preset", choices=tuple(PRESETS), default=None,
                   help="mesh density preset of the wing (default: coarse)")
    p.add_argument("--extension", type=float, default=None, metavar="MM",
                   help="extension length e of the wing in mm (default: the smallest, 1000 mm)")
    p.add_argument("--position", type=float, default=None, metavar="MM",
                   help="with MODEL.toml: morph position in mm (default: the first of [model] "
                        "positions_mm)")
    p.add_argument("--modes", type=int, default=None, metavar="N",
                   help="number of modes (>= 1; default 10; with MODEL.toml [model] n_modes)")
    p.add_argument("--base-state", choices=tuple(BASE_STATES), default=None,
                   help="linearize the modes about the contact state of the static solution "
                        "(loaded; default) or the touching state (every overlap point closed); "
                        "with MODEL.toml default [model] base_state")
    p.add_argument("--chordwise-limiter", choices=CHORDWISE_LIMITERS, default=None,
                   help="chordwise limiter form of the wing (default relative_guide)")
    p.add_argument("--spanwise-lock", choices=SPANWISE_LOCKS, default=None,
                   help="spanwise lock form of the wing (default mean)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created)")
    p.set_defaults(func=run)


def _fail(message: str) -> int:
    return fail(PROG, message)


def run(args) -> int:
    """Run the static case and the modes, write the files; exit code (2 bad input, 1 no
    convergence of the active set, 0 success)."""
    if args.model is not None:
        from .contact_structure import run_structure

        return run_structure(args)
    if args.position is not None:
        return _fail("--position is the morph position of a MODEL.toml structure; the wing's "
                     "is --extension MM")
    args = with_defaults(args, WING_DEFAULTS)
    try:
        settings = preset(args.preset)
        g = settings.geometry
        e_m = g.extension_min_m if args.extension is None else 1e-3 * args.extension
        try:
            g.check_extension(e_m)
        except ValueError as exc:
            raise ValueError(f"--extension: {exc}") from None
        if args.modes < 1:
            raise ValueError(f"--modes must be >= 1; got {args.modes}")
        supports = SupportSettings(chordwise_limiter=args.chordwise_limiter,
                                   spanwise_lock=args.spanwise_lock)
    except ValueError as exc:
        return _fail(str(exc))
    out_dir, error = make_out_dir(args.out)
    if error:
        return _fail(error)

    timings: dict[str, float] = {}
    t = stage(1, 5, f"meshing the wing (preset {args.preset}) at e = {1e3 * e_m:g} mm")
    model = build_wing_mesh(settings).at_extension(e_m)
    timings["mesh"] = done(t, f": {model.mesh.n_nodes} nodes")

    t = stage(2, 5, "assembling K and M, pairing the contact interfaces, building the supports")
    ref, build_times = build_reference_model_timed(model, supports)
    timings.update(build_times)
    n_slave = sum(c.slave_nodes.size for c in ref.couplings.values())
    done(t, f": {ref.dofmap.n_dofs} DOFs, {n_slave} contact slave nodes "
            f"(assembly {build_times['assembly']:.1f} s, pairing {build_times['pairing']:.1f} s)")

    t = stage(3, 5, f"static reference case ({PRESSURE_PA:g} Pa on the lower skin), active set")
    status = 0
    mesh_nodes = ref.model.mesh.nodes_m  # lets the solver augment a spread subset of rows
    try:
        sol = reference_static(ref, PRESSURE_PA, nodes_m=mesh_nodes)
    except ContactNotConverged as exc:
        print(f"{PROG}: warning: {exc}; writing the last state", file=sys.stderr)
        sol, status = exc.solution, 1
    timings["static"] = done(t, f": {len(sol.history)} iterations, "
                                f"{'converged' if sol.converged else 'NOT converged'}")
    for note in sol.notes:
        print(f"      {note}")
    for key in ("factorization", "compliance"):
        if key in sol.timings_s:
            timings[f"static_{key}"] = sol.timings_s[key]
    timings["static_iterations"] = float(sum(sol.timings_s.get("iterations", ())))
    for line in iteration_lines(sol.history):
        print(line)

    t = stage(4, 5, f"{args.modes} modes about the {args.base_state} state")
    modes = reference_modes(ref, args.modes, sol if args.base_state == "loaded" else None)
    classes = wing_mode_classes(ref.model.mesh, ref.dofmap, ref.m, modes.phi)
    modes_text = labelled(modes.frequencies_hz, classes.classes)
    timings["modes"] = done(t, f": {', '.join(modes_text[:6])}"
                               f"{' ...' if modes.n_modes > 6 else ''}")

    t = stage(5, 5, f"writing files to {out_dir}")
    mesh = ref.model.mesh
    written = write_contact_files(out_dir, mesh, ref.dofmap, ref.couplings, sol, modes, classes,
                                  args.base_state)
    timings["writing"] = time.perf_counter() - t
    record = contact_record(
        ref.dofmap, ref.couplings, sol, modes, classes,
        preset=args.preset, extension_mm=1e3 * e_m, n_nodes=int(mesh.n_nodes),
        n_dofs=int(ref.dofmap.n_dofs), pressure_pa=PRESSURE_PA,
        base_state=args.base_state,
        supports={"chordwise_limiter": supports.chordwise_limiter,
                  "spanwise_lock": supports.spanwise_lock, "slave_side": supports.slave_side},
        timings_s=timings,
    )
    written.append(write_contact_json(out_dir / "contact_summary.json", record))
    done(t)

    for line in interface_lines(interface_rows(ref.couplings, sol)):
        print(line)
    print(f"modes ({args.base_state} base state, backend {modes.backend}): "
          + ", ".join(modes_text))
    for path in written:
        print(f"wrote {path}")
    return status
