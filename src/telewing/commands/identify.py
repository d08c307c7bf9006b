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
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..equivalence.fitness import DEFAULT_MEASURE, MEASURES
from ._common import fail, make_out_dir

PROG = "telewing identify"
#: The reference state of the identification [mm] (docs/method.md §5).
REFERENCE_EXTENSION_MM = 1000.0
#: Extensions of the default wing [mm] (``--extension`` must lie in it).
EXTENSION_RANGE_MM = (1000.0, 2000.0)
BASE_STATES = ("loaded", "touching")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "identify",
        help="identify the rod parameters (E, h, alpha) by particle swarm at e = 1000 mm and "
             "correlate the rod model with the contact reference",
        description="Rod-element contact equivalence of the default telescopic wing: contact "
                    "reference at e = 1000 mm, PSO identification of (E, h, alpha), static "
                    "and modal correlation, sensitivity scans; tables, VTU and PNG plots.",
    )
    p.add_argument("--preset", choices=("coarse", "medium", "paper"), default="coarse",
                   help="mesh preset (default coarse)")
    p.add_argument("--population", type=int, default=50, metavar="N",
                   help="swarm size (default 50)")
    p.add_argument("--iterations", type=int, default=50, metavar="N",
                   help="swarm iterations including the initial swarm (default 50)")
    p.add_argument("--seed", type=int, default=0, metavar="N",
                   help="random seed of the swarm (default 0; the same seed repeats the run)")
    p.add_argument("--n-modes", type=int, default=4, metavar="N",
                   help="out-of-plane wing modes (bending, torsion) correlated (default 4, as "
                        "docs/method.md §6)")
    p.add_argument("--modes-computed", type=int, default=12, metavar="N",
                   help="modes computed per model, among which the out-of-plane ones are "
                        "found (>= --n-modes; default 12)")
    p.add_argument("--base-state", choices=BASE_STATES, default="loaded",
                   help="linearize the reference modes about the contact state of the static "
                        "1 Pa solution (loaded; default) or the touching state (every overlap "
                        "point closed)")
    p.add_argument("--fitness", "--measure", dest="measure", choices=tuple(MEASURES),
                   default=DEFAULT_MEASURE,
                   help=f"fitness criterion (default {DEFAULT_MEASURE}: 1 - relative error "
                        "norm of the focus response; cosine: the article's, blind to the "
                        "response's size; cosine_magnitude: cosine times the norm ratio)")
    p.add_argument("--wing-side-move", choices=("offset_rods", "surface_nodes"),
                   default="offset_rods",
                   help="how the wing-side contact nodes are moved by h (default offset_rods: "
                        "rods only; surface_nodes: the mesh nodes, thinning the element layer)")
    p.add_argument("--rod-area", type=float, default=1.0, metavar="MM2",
                   help="rod cross-section area in mm^2 (default 1)")
    p.add_argument("--grid", type=int, nargs=3, default=(11, 10, 26),
                   metavar=("N_H", "N_ALPHA", "N_E"),
                   help="sensitivity scan points: h, alpha and E (default 11 10 26)")
    p.add_argument("--extension", type=float, nargs="+", default=(), metavar="MM",
                   help="also solve the contact reference at these extensions (mm, within "
                        "[1000, 2000]) and correlate the identified rods there (states.json)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created)")
    p.add_argument("--no-plots", action="store_true", help="do not write the PNG plots")
    p.set_defaults(func=run)


def _fail(message: str) -> int:
    return fail(PROG, message)


def _say(message: str) -> None:
    print(f"{PROG}: {message}", flush=True)


def _settings(args):
    from ..equivalence.pso import PSOSettings
    from ..equivalence.wing import IdentificationSettings

    if args.population < 1:
        raise ValueError(f"--population must be >= 1; got {args.population}")
    if args.iterations < 1:
        raise ValueError(f"--iterations must be >= 1; got {args.iterations}")
    if args.seed < 0:
        raise ValueError(f"--seed must be >= 0; got {args.seed}")
    if args.n_modes < 1:
        raise ValueError(f"--n-modes must be >= 1; got {args.n_modes}")
    if args.modes_computed < args.n_modes:
        raise ValueError(f"--modes-computed must be >= --n-modes = {args.n_modes}; got "
                         f"{args.modes_computed}")
    if min(args.grid) < 2:
        raise ValueError(f"--grid counts must be >= 2; got {tuple(args.grid)}")
    for e in args.extension:
        if not (np.isfinite(e) and EXTENSION_RANGE_MM[0] <= e <= EXTENSION_RANGE_MM[1]):
            raise ValueError(f"--extension must lie in [{EXTENSION_RANGE_MM[0]:g}, "
                             f"{EXTENSION_RANGE_MM[1]:g}] mm; got {e:g}")
    if not (np.isfinite(args.rod_area) and args.rod_area > 0.0):
        raise ValueError(f"--rod-area must be > 0 mm^2; got {args.rod_area:g}")
    update = "woodbury" if args.wing_side_move == "offset_rods" else "schur"
    return IdentificationSettings(
        pso=PSOSettings(n_particles=args.population, n_iterations=args.iterations,
                        seed=args.seed),
        area_m2=1e-6 * args.rod_area, wing_side_move=args.wing_side_move,
        measure=args.measure, update=update)


def _labelled(frequencies_hz, classes) -> str:
    return ", ".join(f"{f:.3f} Hz {c}" for f, c in zip(frequencies_hz, classes, strict=True))


def _progress(n_iterations: int):
    t0 = time.perf_counter()

    def callback(iteration, best, params):
        _say(f"iteration {iteration}/{n_iterations}: best F = {best:.9f} at "
             f"E = {1e-6 * params.youngs_modulus_pa:.6g} MPa, h = {1e3 * params.gap_m:.4g} mm, "
             f"alpha = {params.length_coefficient:.4g} ({time.perf_counter() - t0:.1f} s)")
    return callback


def _say_pairs(corr) -> None:
    for pair in corr.pairs():
        _say(f"  reference mode {pair['reference_mode']} ({pair['reference_hz']:.3f} Hz "
             f"{pair['reference_class']}) ~ equivalent mode {pair['equivalent_mode']} "
             f"({pair['equivalent_hz']:.3f} Hz {pair['equivalent_class']}): MAC "
             f"{pair['mac']:.4f}, error {100 * pair['relative_error']:+.2f} %")


def _verdict(misses) -> str:
    return "all hold" if not misses else "MISSED: " + "; ".join(misses)


def _write_outputs(out_dir: Path, args, settings, ref, result, eq, corr, grid, modulus,
                   states=()) -> None:
    from ..io import identify_files as files
    from ..io.vtu import write_vtu

    nodes = ref.model.mesh.nodes_m
    files.write_json(out_dir / "parameters.json", files.parameters_record(
        result, REFERENCE_EXTENSION_MM, args.preset, settings.area_m2, settings.wing_side_move,
        settings.measure, eq.rod_statistics()))
    files.write_text(out_dir / "convergence.csv", files.convergence_csv_text(result))
    files.write_text(out_dir / "frequencies.csv", files.frequencies_csv_text(corr))
    files.write_text(out_dir / "mac.csv", files.mac_csv_text(corr))
    files.write_json(out_dir / "correlation.json",
                     files.correlation_record(corr, args.base_state))
    if states:
        files.write_json(out_dir / "states.json", files.states_record(states))
    files.write_text(out_dir / "static_error.csv",
                     files.static_error_csv_text(corr, nodes, ref.dofmap))
    files.write_text(out_dir / "sensitivity_h_alpha.csv",
                     files.sensitivity_h_alpha_csv_text(grid))
    files.write_text(out_dir / "sensitivity_modulus.csv",
                     files.sensitivity_modulus_csv_text(modulus))
    error = np.zeros(ref.model.mesh.n_nodes)
    error[corr.focus_nodes] = 100.0 * corr.static.error
    write_vtu(out_dir / "identify.vtu", ref.model.mesh, point_data={
        "u_reference_m": ref.dofmap.nodal_field(corr.u_reference)[:, :3],
        "u_equivalent_m": ref.dofmap.nodal_field(corr.u_equivalent)[:, :3],
        "static_error_percent": error,
    })
    if args.no_plots:
        return
    from ..report import identify_plots as plots

    plots.save_png(plots.convergence_figure(result, settings.measure), out_dir / "convergence.png")
    plots.save_png(plots.mac_figure(corr), out_dir / "mac.png")
    plots.save_png(plots.error_map_figure(corr, nodes), out_dir / "error_map.png")
    plots.save_png(plots.sensitivity_figure(grid, modulus), out_dir / "sensitivity.png")


def run(args) -> int:
    try:
        settings = _settings(args)
    except ValueError as exc:
        return _fail(str(exc))
    out_dir, error = make_out_dir(args.out)
    if error:
        return _fail(error)

    from ..contact.reference import build_reference_model, reference_modes, reference_static
    from ..equivalence.identify import bound_notes
    from ..equivalence.sensitivity import scan_gap_and_coefficient, scan_modulus
    from ..equivalence.states import ACCURACY_BOUNDS, correlate_state
    from ..equivalence.wing import (
        build_equivalent_model,
        correlate,
        equivalent_modes,
        identify_wing,
        prepare_wing_fitness,
    )
    from ..geometry.settings import preset
    from ..geometry.wing_mesh import build_wing_mesh
    from ..io.identify_files import BASE_STATES as BASE_STATE_TEXT
    from ..modal.classes import wing_mode_classes

    t0 = time.perf_counter()
    wing = build_wing_mesh(preset(args.preset))
    model = wing.at_extension(1e-3 * REFERENCE_EXTENSION_MM)
    ref = build_reference_model(model)
    _say(f"{args.preset} wing at e = {REFERENCE_EXTENSION_MM:g} mm: {model.mesh.n_nodes} nodes, "
         f"{ref.dofmap.n_dofs} DOFs ({time.perf_counter() - t0:.1f} s)")
    static = reference_static(ref, settings.pressure_pa)
    if not static.converged:
        return _fail("the contact reference did not converge")
    closed = [float(s.closed.mean()) for s in static.interfaces]
    _say(f"contact reference solved: closed fraction upper {closed[0]:.1%}, lower "
         f"{closed[1]:.1%} ({time.perf_counter() - t0:.1f} s)")
    ref_modes = reference_modes(ref, args.modes_computed,
                                static if args.base_state == "loaded" else None)
    ref_classes = wing_mode_classes(model.mesh, ref.dofmap, ref.m, ref_modes.phi)
    _say(f"reference modes ({args.base_state} base state: {BASE_STATE_TEXT[args.base_state]}): "
         f"{_labelled(ref_modes.frequencies_hz, ref_classes.classes)}")

    fitness = prepare_wing_fitness(ref, static.u, settings)
    _say(f"fast path ready: {fitness.fast.n_interface_dofs} interface DOFs "
         f"({fitness.setup_s:.1f} s set-up); swarm {args.population} x {args.iterations}, "
         f"seed {args.seed}")
    result = identify_wing(ref, static.u, settings, _progress(args.iterations), fitness=fitness)
    p = result.parameters
    _say(f"identified E = {1e-6 * p.youngs_modulus_pa:.6g} MPa, h = {1e3 * p.gap_m:.4g} mm, "
         f"alpha = {p.length_coefficient:.4g}, F = {result.fitness:.9f} "
         f"({1e3 * result.timings_s['per_evaluation_s']:.2f} ms per evaluation)")
    for note in bound_notes(p, settings.bounds):
        _say(f"warning: {note}")

    eq = build_equivalent_model(model, p, ref.supports.settings, area_m2=settings.area_m2,
                                wing_side_move=settings.wing_side_move)
    eq_modes = equivalent_modes(eq, args.modes_computed)
    eq_classes = wing_mode_classes(model.mesh, eq.dofmap, eq.m, eq_modes.phi)
    _say(f"equivalent modes: {_labelled(eq_modes.frequencies_hz, eq_classes.classes)}")
    try:
        corr = correlate(ref, static.u, ref_modes, eq, args.n_modes,
                         pressure_pa=settings.pressure_pa, eq_modes=eq_modes,
                         ref_classes=ref_classes, eq_classes=eq_classes,
                         measure=settings.measure)
    except ValueError as exc:
        return _fail(f"{exc} [--modes-computed {args.modes_computed}]")
    s = corr.summary()
    _say(f"correlation: {eq.n_rods} rods, max static error {s['max_static_error_percent']:.3f} % "
         f"({corr.static.normalisation}), frequency errors "
         f"{np.array2string(100 * corr.modal.relative_error, precision=2)} %, paired MAC min "
         f"{s['min_paired_mac']:.4f}, off-pair max {s['max_off_pair_mac']:.4f}")
    _say("criteria at the identified set: " + ", ".join(
        f"{k} {v:.6f}" for k, v in corr.criteria.items()))
    _say_pairs(corr)
    _say("accuracy bounds: " + _verdict(ACCURACY_BOUNDS.misses(corr)))

    states = []
    for e_mm in args.extension:
        sc = correlate_state(wing, 1e-3 * e_mm, p, ref.supports.settings,
                             n_modes=args.n_modes, modes_computed=args.modes_computed,
                             base_state=args.base_state, pressure_pa=settings.pressure_pa,
                             area_m2=settings.area_m2, wing_side_move=settings.wing_side_move,
                             measure=settings.measure)
        c = sc.correlation
        _say(f"e = {e_mm:g} mm: {sc.n_rods} rods, contact closed {sc.closed_fraction[0]:.1%} / "
             f"{sc.closed_fraction[1]:.1%}, static error {100 * c.static.max_abs_error:.3f} %, "
             f"frequency errors {np.array2string(100 * c.modal.relative_error, precision=2)} %, "
             f"paired MAC min {c.modal.pairing.min_paired_mac:.4f} ({sc.seconds:.1f} s)")
        _say_pairs(c)
        _say(f"e = {e_mm:g} mm accuracy bounds: " + _verdict(sc.misses))
        states.append(sc)

    b = settings.bounds
    n_h, n_a, n_e = args.grid
    grid = scan_gap_and_coefficient(fitness, p.youngs_modulus_pa, np.linspace(*b.gap_m, n_h),
                                    np.linspace(*b.length_coefficient, n_a))
    modulus = scan_modulus(fitness, np.geomspace(*b.youngs_modulus_pa, n_e), p.gap_m,
                           p.length_coefficient)
    try:
        _write_outputs(out_dir, args, settings, ref, result, eq, corr, grid, modulus, states)
    except OSError as exc:
        return _fail(f"cannot write to --out {out_dir}: {exc}")
    _say(f"wrote {out_dir} ({time.perf_counter() - t0:.1f} s)")
    return 0
