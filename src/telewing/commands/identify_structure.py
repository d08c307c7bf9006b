"""``telewing identify MODEL.toml``: rod identification and correlation of a user's structure
described by the file's ``[model]`` table (docs/structure.md, "telewing contact and telewing
identify").

At the first of ``[model] positions_mm``: the contact reference
(:func:`telewing.structure.chain.contact_reference`), the swarm
(:func:`~telewing.structure.chain.identify_structure`, its progress printed every iteration),
the rod model (:func:`~telewing.structure.chain.equivalent_solution`) and the correlation
(:func:`~telewing.structure.chain.correlate_structure`) with the accuracy verdict
(:data:`telewing.equivalence.states.ACCURACY_BOUNDS`); identified parameters on a bound of the
search box and a swarm still improving at its end are warned
(:func:`telewing.equivalence.identify.identification_notes`). With
``--position MM ...`` the identified rods are also correlated at those positions against a
contact reference solved there (``states.json``). The flags override the file's
``[model.identification]`` and ``[model]`` values, validated as the file's keys; the wing's
own flags are refused (:mod:`telewing.commands.contact_structure`).

Files (formats in :mod:`telewing.io.identify_files`): ``parameters.json``, ``convergence.csv``,
``frequencies.csv``, ``mac.csv``, ``correlation.json``, ``static_error.csv``, ``identify.vtu``,
``states.json`` (with ``--position``) and the plots ``convergence.png``, ``mac.png``,
``error_map.png`` (the focus nodes in the plane normal to ``[model] normal_axis``). Exit codes:
0 done, 2 bad input, 1 the contact active set did not converge.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from ..config import ConfigError
from ._common import fail, make_out_dir
from ._shared import labelled, pair_lines, swarm_progress, verdict, write_identification_plots
from .contact_structure import deck_record, model_settings, read_user_structure, refuse_wing_flags

PROG = "telewing identify"
#: The wing's flags of ``telewing identify`` (argparse dest -> flag), refused with MODEL.toml.
WING_FLAGS = {"preset": "--preset", "extension": "--extension",
              "wing_side_move": "--wing-side-move", "grid": "--grid"}


def _say(message: str) -> None:
    print(f"{PROG}: {message}", flush=True)


def _overrides(args) -> list:
    """The flags as values of the file's keys (:func:`.contact_structure.model_settings`);
    ``--position`` adds positions after the file's first, the reference position."""
    extra = args.position
    return [
        ("--population", "identification", "n_particles", args.population),
        ("--iterations", "identification", "n_iterations", args.iterations),
        ("--seed", "identification", "seed", args.seed),
        ("--walls", "identification", "walls", args.walls),
        ("--fitness", "identification", "fitness", args.measure),
        ("--rod-area", "identification", "rod_area_mm2", args.rod_area),
        ("--modes-computed", None, "n_modes", args.modes_computed),
        ("--n-modes", None, "n_correlation_modes", args.n_modes),
        ("--base-state", None, "base_state", args.base_state),
        ("--position", None, "positions_mm", None if extra is None else
         lambda file: [file[0], *extra] if isinstance(file, list) and file else file),
    ]


def _correlation_line(n_rods: int, corr) -> str:
    s = corr.summary()
    return (f"{n_rods} rods, max static error {s['max_static_error_percent']:.3f} % "
            f"({corr.static.normalisation}), frequency errors "
            f"{np.array2string(100 * corr.modal.relative_error, precision=2)} %, paired MAC "
            f"min {s['min_paired_mac']:.4f}, off-pair max {s['max_off_pair_mac']:.4f}")


def run_structure(args) -> int:
    """``telewing identify MODEL.toml`` (``args`` of :mod:`telewing.commands.identify`); exit
    code (2 bad input, 1 no convergence of a contact reference, 0 success)."""
    try:
        refuse_wing_flags(args, WING_FLAGS)
        settings = model_settings(args.model, _overrides(args), PROG)
    except ConfigError as exc:
        return fail(PROG, str(exc))
    t0 = time.perf_counter()
    try:
        structure = read_user_structure(settings, args.model)
    except ConfigError as exc:
        return fail(PROG, str(exc))
    out_dir, error = make_out_dir(args.out)
    if error:
        return fail(PROG, error)

    from ..contact.reference import BASE_STATES
    from ..contact.solve import ContactNotConverged
    from ..equivalence.identify import identification_notes
    from ..equivalence.states import ACCURACY_BOUNDS
    from ..structure.chain import (
        check_position,
        contact_reference,
        correlate_structure,
        equivalent_solution,
        identify_structure,
    )

    p0 = settings.positions_m[0]
    state = structure.at_position(p0)
    _say(f"{settings.bdf_path.name} at position {1e3 * p0:g} mm: {state.mesh.n_nodes} nodes, "
         f"{state.dofmap.n_dofs} DOFs, {len(state.couplings)} contact interfaces "
         f"({time.perf_counter() - t0:.1f} s)")
    try:
        reference = contact_reference(state)
    except ContactNotConverged as exc:
        print(f"{PROG}: error: the contact reference at {1e3 * p0:g} mm did not converge "
              f"({exc})", file=sys.stderr)
        return 1
    closed = ", ".join(f"{name} {st.closed.mean():.1%}" for name, st in
                       zip(state.couplings, reference.static.interfaces, strict=True))
    _say(f"contact reference solved: closed fraction {closed}, largest displacement "
         f"{1e3 * reference.max_displacement_m:.4g} mm ({time.perf_counter() - t0:.1f} s)")
    _say(f"reference modes ({reference.base_state} base state: "
         f"{BASE_STATES[reference.base_state]}): "
         f"{', '.join(labelled(reference.modes.frequencies_hz, reference.classes.classes))}")

    ids = settings.identification
    pso = ids.pso
    _say(f"swarm {pso.n_particles} x {pso.n_iterations}, seed {pso.seed}, {pso.walls} walls, "
         f"fitness {ids.measure}")
    ident = identify_structure(state, reference, ids, swarm_progress(_say, pso.n_iterations))
    p, tm = ident.parameters, ident.timings_s
    _say(f"identified E = {1e-6 * p.youngs_modulus_pa:.6g} MPa, h = {1e3 * p.gap_m:.4g} mm, "
         f"alpha = {p.length_coefficient:.4g}, F = {ident.fitness:.9f} "
         f"({1e3 * tm['per_evaluation_s']:.2f} ms per evaluation; fast path "
         f"{int(tm['n_interface_dofs'])} interface DOFs, {tm['setup_s']:.1f} s set-up)")
    notes = identification_notes(ident)
    for note in notes:
        _say(f"warning: {note}")

    equivalent = equivalent_solution(state, p)
    try:
        corr = correlate_structure(state, reference, equivalent)
    except ValueError as exc:  # fewer out-of-plane modes than asked
        return fail(PROG, f"{exc} ([model] n_modes = {settings.n_modes}: --modes-computed)")
    _say("equivalent modes: " + ", ".join(labelled(equivalent.modes.frequencies_hz,
                                                   equivalent.classes.classes)))
    _say("correlation: " + _correlation_line(equivalent.n_rods, corr))
    _say("criteria at the identified set: " + ", ".join(
        f"{k} {v:.6f}" for k, v in corr.criteria.items()))
    for line in pair_lines(corr):
        _say(line)
    _say("accuracy bounds: " + verdict(ACCURACY_BOUNDS.misses(corr)))

    from ..io import identify_files as files

    states = []  # the rods at the other positions, against a contact reference solved there
    for position_m in settings.positions_m[1:] if args.position else ():
        where = f"position {1e3 * position_m:g} mm"
        st = structure.at_position(position_m)
        eq_p = equivalent_solution(st, p)
        try:
            check = check_position(st, eq_p)
        except ContactNotConverged as exc:
            print(f"{PROG}: error: {exc}", file=sys.stderr)
            return 1
        except ValueError as exc:
            return fail(PROG, f"{exc} ([model] n_modes = {settings.n_modes}: --modes-computed)")
        c = check.correlation
        _say(f"{where}: contact closed "
             f"{' / '.join(f'{f:.1%}' for f in check.closed_fraction)}, "
             f"{_correlation_line(check.n_rods, c)} ({check.seconds:.1f} s)")
        for line in pair_lines(c):
            _say(line)
        _say(f"{where} accuracy bounds: " + verdict(check.misses))
        states.append(files.state_record({"position_mm": 1e3 * position_m}, check.n_rods,
                                         check.closed_fraction, check.misses, c,
                                         check.base_state))

    rods = {pair.name: rs.statistics() for pair, rs in
            zip(settings.contact, equivalent.rod_sets, strict=True)}
    try:
        files.write_json(out_dir / "parameters.json", files.identification_record(
            ident, ids.area_m2, ids.measure, rods, where=deck_record(args.model, settings, p0),
            notes=list(notes)))
        files.write_correlation_files(out_dir, ident, corr, state.mesh, state.dofmap,
                                      reference.base_state)
        if states:
            files.write_json(out_dir / "states.json", {"states": states})
        if not args.no_plots:
            from ..report.identify_plots import plane_error_map_figure

            write_identification_plots(
                out_dir, ident, corr, ids.measure,
                plane_error_map_figure(corr, state.mesh.nodes_m, settings.normal_axis,
                                       settings.span_axis))
    except OSError as exc:
        return fail(PROG, f"cannot write to --out {out_dir}: {exc}")
    _say(f"wrote {out_dir} ({time.perf_counter() - t0:.1f} s)")
    return 0
