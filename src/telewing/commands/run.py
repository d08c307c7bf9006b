"""``telewing run [CONFIG.toml] [--out DIR] [--workers N] [--scheduler ADDRESS]``: the study.

Mesh -> contact reference at the smallest extension -> identification of (E, h, alpha) and
correlation -> for every extension: equivalent model, modes, flutter at the reference condition
and the angle-of-attack and altitude sweeps -> outputs (summary.json, flutter.csv, PNG, VTU,
report.md). Without CONFIG the built-in default case runs (coarse mesh). Rerunning in the same
folder reuses every stage result whose settings did not change and resumes an interrupted
sweep. Exit codes: 0 done, 2 bad input (message names the field; nothing written), 1 a failure
during the computation, 130 interrupted (finished points are kept; the message gives the
command that resumes).

The run folder must be a telewing run folder (new, empty, or holding the ``manifest.json`` of
an earlier run or its ``cache/``); any other folder is refused unless ``--force``. Files the
settings no longer produce are removed at the end (:mod:`telewing.study.outputs`).
"""

from __future__ import annotations

import gc
import json
import os
import shlex
import sys
import time
from pathlib import Path

from ..config import Config, ConfigError, load_config
from ._common import check_run_folder, check_writable, fail

PROG = "telewing run"


def default_workers() -> int:
    """Worker processes by default: the cores this process may use, at most 2."""
    try:
        n = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        n = os.cpu_count() or 1
    return max(1, min(2, n))


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "run", help="the whole study: flutter boundaries of every morph state",
        description="Run the study of a configuration (default: the built-in case on the "
                    "coarse mesh): identification, correlation, modes and flutter sweeps of "
                    "every extension; resumes an interrupted run in the same folder.")
    p.add_argument("config", nargs="?", metavar="CONFIG.toml",
                   help="study configuration (see `telewing init`); default: built-in case")
    p.add_argument("--out", default="telewing-run", metavar="DIR",
                   help="run folder (created; default ./telewing-run)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help=f"worker processes for the states and sweep points (default "
                        f"{default_workers()})")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="Dask distributed scheduler (tcp://host:port) instead of local "
                        "processes; needs telewing[dask]")
    from ..study.isolated import ISOLATE_CHOICES

    p.add_argument("--isolate", default="never", choices=ISOLATE_CHOICES,
                   help="always: run the contact reference, the identification and the "
                        "per-state checks in child processes, each returning all of its memory "
                        "when it ends (default never: in this process)")
    p.add_argument("--quiet", action="store_true", help="print only the final table")
    p.add_argument("--force", action="store_true",
                   help="write into a folder that is not a telewing run folder (one with "
                        "other files and neither manifest.json nor cache/)")
    p.set_defaults(func=run)


def _fail(message: str) -> int:
    return fail(PROG, message)


def check_scheduler(address: str, timeout: float = 10.0) -> None:
    """Connect to the Dask scheduler at ``address`` once (and disconnect), before any stage.

    Parameters
    ----------
    address : str
        ``tcp://host:port``.
    timeout : float
        Seconds to wait for the connection.

    Raises
    ------
    ConfigError
        dask.distributed is missing, the address is malformed, or the scheduler does not
        answer.
    """
    try:
        from distributed import Client
    except ImportError:
        raise ConfigError("--scheduler needs dask.distributed: pip install "
                          "'telewing[dask]'") from None
    try:
        client = Client(address, timeout=f"{timeout:g}s")
    except Exception as exc:  # noqa: BLE001 - any failure: the scheduler cannot be used
        text = " ".join(str(exc).split()) or type(exc).__name__
        failed = True
    else:
        failed = False
    if failed:
        # The half-built Client sits in a reference cycle; left to the cyclic collector, its
        # __del__ (close, LoopRunner.stop) can run inside the next Client's thread start and
        # wait there forever (seen in the test suite: Client.__init__ -> Thread.__init__ ->
        # Client.__del__ -> LoopRunner.stop). Collect it here, outside any other Client.
        gc.collect()
        raise ConfigError(f"--scheduler {address}: cannot connect to the Dask scheduler: "
                          f"{text}")
    client.close()


def config_is_empty(path) -> bool:
    """Whether the TOML file ``path`` sets nothing (blank or only comments)."""
    import tomllib

    try:
        return not tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return False


def resume_command(args) -> str:
    """The ``telewing run`` command line of ``args`` (shell-quoted): it resumes the run."""
    parts = ["telewing", "run"]
    if args.config is not None:
        parts.append(str(args.config))
    parts += ["--out", str(args.out)]
    if args.workers is not None:
        parts += ["--workers", str(args.workers)]
    if args.scheduler:
        parts += ["--scheduler", args.scheduler]
    if getattr(args, "isolate", "never") != "never":
        parts += ["--isolate", args.isolate]
    parts += [flag for flag, on in (("--quiet", args.quiet), ("--force", args.force)) if on]
    return shlex.join(parts)


def correlation_lines(correlation, extension_m: float | None = None) -> list[str]:
    """The correlation's verdict against the accuracy bounds
    (:data:`telewing.equivalence.states.ACCURACY_BOUNDS`): one line, then one indented line per
    missed bound."""
    from ..equivalence.states import ACCURACY_BOUNDS as b

    misses = b.misses(correlation)
    where = "" if extension_m is None else f" at e = {1e3 * extension_m:g} mm"
    head = (f"correlation{where} against the accuracy bounds (static error "
            f"{100 * b.max_static_error:g} %, frequency errors {100 * b.max_frequency_error:g} "
            f"%, paired MAC {b.min_paired_mac:g}, off-pair MAC {b.max_off_pair_mac:g}): ")
    if not misses:
        return [head + "all hold"]
    return [head + f"{len(misses)} missed", *(f"  missed: {m}" for m in misses)]


def table_text(rows: list[dict]) -> str:
    """The flutter table as aligned text."""
    head = (f"{'e [mm]':>7} {'h [km]':>6} {'aoa':>5} {'V_f [m/s]':>10} {'Mach':>7} "
            f"{'f [Hz]':>8}  coupled modes")
    lines = [head, "-" * len(head)]
    for r in rows:
        if r["flutter_speed_mps"] is None:
            tail = f"{'-':>10} {'-':>7} {'-':>8}  {r['status']} ({r['max_speed_mps']:g} m/s)"
        else:
            tail = (f"{r['flutter_speed_mps']:10.1f} {r['flutter_mach']:7.3f} "
                    f"{r['flutter_frequency_hz']:8.3f}  "
                    f"{' '.join(str(m) for m in r['coupled_modes'])}")
        lines.append(f"{r['extension_mm']:7g} {r['altitude_km']:6g} {r['aoa_deg']:5g} {tail}")
    return "\n".join(lines)


def run(args) -> int:
    if args.config is not None:
        from .run_structure import has_model_table, run_structure

        if has_model_table(args.config):
            return run_structure(args)
    try:
        config = Config() if args.config is None else load_config(args.config)
        workers = default_workers() if args.workers is None else args.workers
        if workers < 1:
            raise ConfigError(f"--workers must be >= 1; got {workers}")
        out = Path(args.out)
        check_run_folder(out, args.force)
        if args.scheduler:
            check_scheduler(args.scheduler)
        check_writable(out)
    except ConfigError as exc:
        return _fail(str(exc))
    if args.config is not None and config_is_empty(args.config):
        print(f"{PROG}: warning: config {args.config} is empty: running the defaults",
              file=sys.stderr, flush=True)

    from ..study.outputs import retire_results, write_outputs
    from ..study.runner import run_study

    t0 = time.perf_counter()

    def progress(message: str) -> None:
        if not args.quiet:
            print(f"[{time.perf_counter() - t0:7.1f} s] {message}", flush=True)

    where = args.scheduler or f"{workers} worker process(es)"
    progress(f"run folder {out}, {where}, mesh preset {config.mesh.preset}")
    try:
        retired = retire_results(out, config)
        if retired:
            progress(f"run folder: removed {', '.join(retired)} of a run with other settings")
        result = run_study(config, out, workers=workers, scheduler=args.scheduler,
                           progress=progress, isolate=args.isolate)
        progress("writing outputs")
        written = write_outputs(result, progress=progress)
    except KeyboardInterrupt:
        print(f"interrupted: finished stages and sweep points are kept in {out / 'cache'}; "
              f"the same command resumes: {resume_command(args)}", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - a failed computation: report it, keep the cache
        print(f"{PROG}: error: the study failed ({type(exc).__name__}: {exc}); finished "
              f"stages and sweep points are kept in {out / 'cache'} and reused by the next "
              f"run", file=sys.stderr)
        return 1
    from ..io.study_files import summary_record

    rows = summary_record(result)["flutter"]
    ident = result.identification
    p = ident.parameters
    print("\n".join(correlation_lines(ident.correlation, config.geometry.extension_min_m)))
    print(f"identified: E = {p.youngs_modulus_pa / 1e6:.6g} MPa, h = {1e3 * p.gap_m:.4g} mm, "
          f"alpha = {p.length_coefficient:.4g}, fitness {ident.fitness:.9f} "
          f"({config.identification.fitness})")
    print(table_text(rows))
    n_warnings = len(json.loads((out / "summary.json").read_text())["warnings"])
    print(f"warnings: {sum(r['valid'] is False for r in rows)} of {len(rows)} flutter points "
          f"outside piston theory's range (Mach 4-20), {n_warnings} warnings in the summary "
          f"in all; see {'report.md' if config.output.report else 'summary.json'}")
    flagged = sum(not c["flutter"] for r in rows for c in r.get("crossings", ()))
    if flagged:
        print(f"humps: {flagged} crossing(s) of g = 0 whose peak g stays at or below "
              f"[flutter] hump_peak_g = {config.flutter.hump_peak_g:g} are listed, not taken "
              "as flutter (report.md, \"Humps\")")
    print(f"{len(written)} files in {out} (summary.json, flutter.csv, report.md); "
          f"{time.perf_counter() - t0:.1f} s")
    return 0

