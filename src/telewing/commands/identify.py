"""``telewing identify``: rod-parameter identification and correlation at the reference state.

Meshes the default telescopic wing at a preset, solves the contact reference at e = 1000 mm
(1 Pa on the lower skin; modes about the loaded base state — the contact state of that static
solution — by default, or the touching state), identifies (E, h, alpha) of the rod-equivalent
model by the particle swarm (docs/method.md §5), correlates the two models (docs/method.md §6: the
first ``--n-modes`` out-of-plane wing modes of each, by their mode classes,
:mod:`telewing.modal.classes`) and scans the fitness around the optimum. Writes (file formats in
:mod:`telewing.io.identify_files`): ``parameters.json``, ``convergence.csv``,
``frequencies.csv``, ``mac.csv``, ``correlation.json``, ``static_error.csv``,
``sensitivity_h_alpha.csv``, ``sensitivity_modulus.csv``, ``identify.vtu`` (both displacement
fields and the error map) and the plots ``convergence.png``, ``mac.png``, ``error_map.png``,
``sensitivity.png``. Engineering units at the boundary (mm, MPa, Hz); SI inside.

With ``MODEL.toml`` (a file with a ``[model]`` table) the same is done for a user's structure
(:mod:`telewing.commands.identify_structure`; docs/structure.md, "telewing contact and
telewing identify"); the wing's own flags are refused there.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..contact.reference import BASE_STATES
from ..equivalence.fitness import DEFAULT_MEASURE, MEASURES
from ..equivalence.pso import WALLS
from ._common import config_from_flags, fail, make_out_dir
from ._shared import (
    labelled,
    pair_lines,
    swarm_progress,
    verdict,
    with_defaults,
    write_identification_plots,
)

PROG = "telewing identify"
#: The reference state of the identification [mm]: the default wing's extension_min
#: (docs/method.md §5).
REFERENCE_EXTENSION_MM = 1000.0
#: The wing's values of the flags that default to a [model] file's settings with MODEL.toml.
WING_DEFAULTS = {"preset": "coarse", "population": 50, "iterations": 50, "seed": 0,
                 "walls": "absorbing",
                 "n_modes": 4, "modes_computed": 12, "base_state": "loaded",
                 "measure": DEFAULT_MEASURE, "wing_side_move": "offset_rods", "rod_area": 1.0,
                 "grid": (11, 10, 26), "extension": ()}


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "identify",
        help="identify the rod parameters (E, h, alpha) by particle swarm at e = 1000 mm (or "
             "a [model] file's first position) and correlate the rod model with the contact "
             "reference",
        description="Rod-element contact equivalence of the default telescopic wing: contact "
                    "reference at e = 1000 mm, PSO identification of (E, h, alpha), static "
                    "and modal correlation, sensitivity scans; tables, VTU and PNG plots. "
                    "With MODEL.toml: the same for a user's structure described by the "
                    "file's [model] table, at its first position (docs/structure.md); the "
                    "flags then override the file's settings.",
    )
    p.add_argument("model", nargs="?", default=None, metavar="MODEL.toml",
                   help="a user's structure: a TOML file with a [model] table (docs/"
                        "structure.md); default: the built-in wing")
    p.add_argument("--preset", choices=("coarse", "medium", "paper"), default=None,
                   help="mesh preset of the wing (default coarse)")
    p.add_argument("--population", type=int, default=None, metavar="N",
                   help="swarm size (default 50; with MODEL.toml [model.identification] "
                        "n_particles)")
    p.add_argument("--iterations", type=int, default=None, metavar="N",
                   help="swarm iterations including the initial swarm (default 50; with "
                        "MODEL.toml [model.identification] n_iterations)")
    p.add_argument("--seed", type=int, default=None, metavar="N",
                   help="random seed of the swarm (default 0, with MODEL.toml the file's; the "
                        "same seed repeats the run)")
    p.add_argument("--walls", choices=tuple(WALLS), default=None,
                   help="how the swarm keeps to the search box (default absorbing: a "
                        "coordinate that leaves it is put on the bound, its velocity zeroed; "
                        "reflecting: mirrored back, its velocity reversed; with MODEL.toml "
                        "[model.identification] walls)")
    p.add_argument("--n-modes", type=int, default=None, metavar="N",
                   help="out-of-plane modes (bending, torsion) correlated (default 4, as "
                        "docs/method.md §6; with MODEL.toml [model] n_correlation_modes)")
    p.add_argument("--modes-computed", type=int, default=None, metavar="N",
                   help="modes computed per model, among which the out-of-plane ones are "
                        "found (>= --n-modes; default 12; with MODEL.toml [model] n_modes)")
    p.add_argument("--base-state", choices=tuple(BASE_STATES), default=None,
                   help="linearize the reference modes about the contact state of the static "
                        "solution (loaded; default) or the touching state (every overlap "
                        "point closed); with MODEL.toml default [model] base_state")
    p.add_argument("--fitness", "--measure", dest="measure", choices=tuple(MEASURES),
                   default=None,
                   help=f"fitness criterion (default {DEFAULT_MEASURE}: 1 - relative error "
                        "norm of the focus response; cosine: the article's, blind to the "
                        "response's size; cosine_magnitude: cosine times the norm ratio; with "
                        "MODEL.toml default [model.identification] fitness)")
    p.add_argument("--wing-side-move", choices=("offset_rods", "surface_nodes"),
                   default=None,
                   help="how the wing-side contact nodes are moved by h (default offset_rods: "
                        "rods only; surface_nodes: the mesh nodes, thinning the element layer)")
    p.add_argument("--rod-area", type=float, default=None, metavar="MM2",
                   help="rod cross-section area in mm^2 (default 1; with MODEL.toml "
                        "[model.identification] rod_area_mm2)")
    p.add_argument("--grid", type=int, nargs=3, default=None,
                   metavar=("N_H", "N_ALPHA", "N_E"),
                   help="sensitivity scan points of the wing: h, alpha and E (default 11 10 26)")
    p.add_argument("--extension", type=float, nargs="+", default=None, metavar="MM",
                   help="also solve the wing's contact reference at these extensions (mm, "
                        "within [1000, 2000]) and correlate the identified rods there "
                        "(states.json)")
    p.add_argument("--position", type=float, nargs="+", default=None, metavar="MM",
                   help="with MODEL.toml: also solve the contact reference at these morph "
                        "positions (mm) and correlate the identified rods there (states.json)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created)")
    p.add_argument("--no-plots", action="store_true", help="do not write the PNG plots")
    p.set_defaults(func=run)


def _fail(message: str) -> int:
    return fail(PROG, message)


def _say(message: str) -> None:
    print(f"{PROG}: {message}", flush=True)


def _config(args):
    """The study configuration that the arguments describe (validated as a study file: a bad
    value names its flag, the setting and the allowed range)."""
    if min(args.grid) < 2:
        raise ValueError(f"--grid counts must be >= 2; got {tuple(args.grid)}")
    return config_from_flags({
        "--preset": ("mesh", "preset", args.preset),
        "--population": ("identification", "n_particles", args.population),
        "--iterations": ("identification", "n_iterations", args.iterations),
        "--seed": ("identification", "seed", args.seed),
        "--walls": ("identification", "walls", args.walls),
        "--fitness": ("identification", "fitness", args.measure),
        "--wing-side-move": ("identification", "wing_side_move", args.wing_side_move),
        "--rod-area": ("identification", "rod_area_mm2", args.rod_area),
        "--modes-computed": ("modes", "n_modes", args.modes_computed),
        "--n-modes": ("modes", "n_correlation_modes", args.n_modes),
        "--base-state": ("reference", "modal_base_state", args.base_state),
        # the identification is at extension_min (1000 mm); the others are checked states
        "--extension": ("study", "extensions_mm", [REFERENCE_EXTENSION_MM, *args.extension]),
    })


def _labelled(frequencies_hz, classes) -> str:
    return ", ".join(labelled(frequencies_hz, classes))


def _say_pairs(corr) -> None:
    for line in pair_lines(corr):
        _say(line)


def _write_outputs(out_dir: Path, args, config, wing, ident, grid, modulus,
                   states=()) -> None:
    from ..fem.dofs import build_dof_map
    from ..io import identify_files as files

    c = config.identification
    e_mm = 1e3 * config.geometry.extension_min_m
    mesh = wing.at_extension(config.geometry.extension_min_m).mesh
    dofmap = build_dof_map(mesh)
    corr, swarm = ident.correlation, ident.identification
    files.write_json(out_dir / "parameters.json", files.parameters_record(
        swarm, e_mm, args.preset, c.rod_area_m2, c.wing_side_move, c.fitness,
        ident.reference_state.rod_statistics))
    files.write_correlation_files(out_dir, swarm, corr, mesh, dofmap,
                                  config.reference.modal_base_state)
    if states:
        files.write_json(out_dir / "states.json", files.states_record(states))
    files.write_text(out_dir / "sensitivity_h_alpha.csv",
                     files.sensitivity_h_alpha_csv_text(grid))
    files.write_text(out_dir / "sensitivity_modulus.csv",
                     files.sensitivity_modulus_csv_text(modulus))
    if args.no_plots:
        return
    from ..report import identify_plots as plots

    write_identification_plots(out_dir, swarm, corr, c.fitness,
                               plots.error_map_figure(corr, mesh.nodes_m))
    plots.save_png(plots.sensitivity_figure(grid, modulus), out_dir / "sensitivity.png")


def run(args) -> int:
    if args.model is not None:
        from .identify_structure import run_structure

        return run_structure(args)
    if args.position is not None:
        return _fail("--position is a morph position of a MODEL.toml structure; the wing's "
                     "states are --extension MM ...")
    args = with_defaults(args, WING_DEFAULTS)
    try:
        config = _config(args)
    except ValueError as exc:
        return _fail(str(exc))
    out_dir, error = make_out_dir(args.out)
    if error:
        return _fail(error)

    from ..contact.reference import contact_layout
    from ..equivalence.sensitivity import scan_gap_and_coefficient, scan_modulus
    from ..equivalence.states import ACCURACY_BOUNDS
    from ..equivalence.wing import prepare_wing_fitness
    from ..fem.dofs import build_dof_map
    from ..study.runner import check_task, reference_task
    from ..study.settings import CheckSettings, IdentificationStageSettings, ReferenceSettings
    from ..study.stages import identification_stage, mesh_stage

    t0 = time.perf_counter()
    wing = mesh_stage(config.wing_settings())
    e_mm = 1e3 * config.geometry.extension_min_m
    _say(f"{args.preset} wing at e = {e_mm:g} mm: {wing.mesh.n_nodes} nodes, "
         f"{build_dof_map(wing.mesh).n_dofs} DOFs ({time.perf_counter() - t0:.1f} s)")

    ref_settings = ReferenceSettings.of(config)
    reference = reference_task((wing, ref_settings), _say)
    if not reference.static_converged:
        return _fail("the contact reference did not converge")
    closed = reference.closed_fraction
    _say(f"contact reference solved: closed fraction upper {closed[0]:.1%}, lower "
         f"{closed[1]:.1%} ({time.perf_counter() - t0:.1f} s)")
    _say(f"reference modes ({reference.base_state} base state: "
         f"{BASE_STATES[reference.base_state]}): "
         f"{_labelled(reference.modes.frequencies_hz, reference.classes.classes)}")

    settings = IdentificationStageSettings.of(config)
    swarm = settings.swarm
    layout = contact_layout(wing.at_extension(reference.extension_m), ref_settings.supports)
    fitness = prepare_wing_fitness(layout, reference.u_m, swarm)
    _say(f"fast path ready: {fitness.fast.n_interface_dofs} interface DOFs "
         f"({fitness.setup_s:.1f} s set-up); swarm {args.population} x {args.iterations}, "
         f"seed {args.seed}, {args.walls} walls")
    try:
        ident = identification_stage(wing, reference, settings,
                                     swarm_progress(_say, args.iterations), fitness=fitness)
    except RuntimeError as exc:  # no out-of-plane mode to correlate
        return _fail(f"{exc} [--modes-computed {args.modes_computed}]")
    p = ident.parameters
    _say(f"identified E = {1e-6 * p.youngs_modulus_pa:.6g} MPa, h = {1e3 * p.gap_m:.4g} mm, "
         f"alpha = {p.length_coefficient:.4g}, F = {ident.fitness:.9f} "
         f"({1e3 * ident.identification.timings_s['per_evaluation_s']:.2f} ms per evaluation)")
    for note in ident.notes:
        _say(f"warning: {note}")
    state, corr = ident.reference_state, ident.correlation
    _say(f"equivalent modes: {_labelled(state.frequencies_hz, state.classes.classes)}")
    s = corr.summary()
    _say(f"correlation: {state.n_rods} rods, max static error "
         f"{s['max_static_error_percent']:.3f} % ({corr.static.normalisation}), frequency "
         f"errors {np.array2string(100 * corr.modal.relative_error, precision=2)} %, paired "
         f"MAC min {s['min_paired_mac']:.4f}, off-pair max {s['max_off_pair_mac']:.4f}")
    _say("criteria at the identified set: " + ", ".join(
        f"{k} {v:.6f}" for k, v in corr.criteria.items()))
    _say_pairs(corr)
    _say("accuracy bounds: " + verdict(ACCURACY_BOUNDS.misses(corr)))

    b = swarm.bounds
    n_h, n_a, n_e = args.grid
    grid = scan_gap_and_coefficient(fitness, p.youngs_modulus_pa, np.linspace(*b.gap_m, n_h),
                                    np.linspace(*b.length_coefficient, n_a))
    modulus = scan_modulus(fitness, np.geomspace(*b.youngs_modulus_pa, n_e), p.gap_m,
                           p.length_coefficient)
    fitness.fast.close()  # before the checks: each is a contact solve of its own

    states = []
    check = CheckSettings.of(config)
    for e_mm_state in args.extension:
        sc = check_task((wing, 1e-3 * e_mm_state, p, check, None), _say)
        c = sc.correlation
        _say(f"e = {e_mm_state:g} mm: {sc.n_rods} rods, contact closed "
             f"{sc.closed_fraction[0]:.1%} / {sc.closed_fraction[1]:.1%}, static error "
             f"{100 * c.static.max_abs_error:.3f} %, frequency errors "
             f"{np.array2string(100 * c.modal.relative_error, precision=2)} %, paired MAC min "
             f"{c.modal.pairing.min_paired_mac:.4f} ({sc.seconds:.1f} s)")
        _say_pairs(c)
        _say(f"e = {e_mm_state:g} mm accuracy bounds: " + verdict(sc.misses))
        states.append(sc)

    try:
        _write_outputs(out_dir, args, config, wing, ident, grid, modulus, states)
    except OSError as exc:
        return _fail(f"cannot write to --out {out_dir}: {exc}")
    _say(f"wrote {out_dir} ({time.perf_counter() - t0:.1f} s)")
    return 0
