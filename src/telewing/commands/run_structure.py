"""``telewing run MODEL.toml`` when the file holds a ``[model]`` table: a user's Nastran
structure through the chain (docs/structure.md, "telewing run").

The deck is read first: a card telewing cannot represent stops the run with exit code 2 and a
message naming every such card and its ids, unless ``[model] ignore`` lists its type. Then the
chain runs with its stages stored in the run folder
(:func:`telewing.study.structure_runner.run_structure_chain`: contact reference, swarm,
correlation at the first position; rod model and flutter at every position), with the progress
of every stage and swarm iteration on the console, and the outputs are written
(:func:`telewing.study.structure_outputs.write_structure_outputs`: report.md, summary.json,
CSV and JSON tables, PNG figures, VTU files, manifest.json). A rerun with the same settings and
deck reuses every stage; an interrupted swarm continues from its last finished iteration. Exit
codes as ``telewing run``: 0 done, 2 bad input, 1 a failure during the computation, 130
interrupted (the finished stages and the swarm's checkpoint are kept).
"""

from __future__ import annotations

import json
import shlex
import sys
import time
import tomllib
from pathlib import Path

from ..config import ConfigError
from ._common import check_run_folder, check_writable, fail

PROG = "telewing run"


def has_model_table(path) -> bool:
    """Whether the TOML file ``path`` has a ``[model]`` table (False when it cannot be read:
    the study's loader then reports why)."""
    try:
        return "model" in tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return False


def unsupported_text(exc) -> str:
    """The reader's report of unsupported cards with the file's remedy instead of the Python
    one: the card types telewing does not read go into ``[model] ignore``."""
    from ..io.nastran.bulk import SUPPORTED_CARDS

    text = str(exc).split("\npass ignore=")[0]
    foreign = [c for c in dict.fromkeys(card for card, _ in exc.cards) if c not in SUPPORTED_CARDS]
    if foreign:
        text += ("\nto drop the card types telewing does not read (with a warning), add to "
                 f"[model]: ignore = [{', '.join(f'{c!r}' for c in foreign)}]".replace("'", '"'))
    return text


def position_table(record: dict) -> str:
    """One line per position: rods, the first three frequencies, the flutter point (speed,
    Mach, frequency, coupled modes; ``-`` without one)."""
    head = (f"{'position [mm]':>13} {'rods':>5} {'f1..f3 [Hz]':>26} {'V_f [m/s]':>10} "
            f"{'Mach':>6} {'f_f [Hz]':>9}  coupled modes")
    lines = [head, "-" * len(head)]
    for p in record["positions"]:
        f = " ".join(f"{x:8.3f}" for x in p["frequencies_hz"][:3])
        v, m = p.get("flutter_speed_mps"), p.get("flutter_mach")
        ff = p.get("flutter_frequency_hz")
        tail = " ".join(str(k) for k in p.get("coupled_modes", ()))
        if v is None and p.get("status"):
            tail = p["status"]
        lines.append(f"{p['position_mm']:13g} {p['n_rods']:5d} {f:>26} "
                     f"{'-' if v is None else f'{v:.1f}':>10} "
                     f"{'-' if m is None else f'{m:.3f}':>6} "
                     f"{'-' if ff is None else f'{ff:.3f}':>9}  {tail}")
    return "\n".join(lines)


def resume_command(args) -> str:
    """The command line that resumes the run of ``args`` (shell-quoted)."""
    parts = ["telewing", "run", str(args.config), "--out", str(args.out)]
    parts += [flag for flag, on in (("--quiet", args.quiet), ("--force", args.force)) if on]
    return shlex.join(parts)


def run_structure(args) -> int:
    """``telewing run`` for a ``[model]`` file (``args`` of :mod:`telewing.commands.run`)."""
    from ..io.nastran.bulk_fields import UnsupportedCardsError
    from ..structure import load_structure_settings, read_structure

    out = Path(args.out)
    try:
        if args.workers is not None or args.scheduler:
            raise ConfigError("--workers and --scheduler do not apply to a [model] file yet "
                              "(the chain of a user's structure runs in this process)")
        settings = load_structure_settings(args.config)
        check_run_folder(out, args.force)
        check_writable(out)
        structure = read_structure(settings)
    except UnsupportedCardsError as exc:
        return fail(PROG, f"{args.config}: [model] bdf: {unsupported_text(exc)}")
    except (ConfigError, ValueError) as exc:
        return fail(PROG, str(exc))

    from ..io.structure_files import STRUCTURE_SUMMARY, deck_digest
    from ..study.outputs import MANIFEST, retire_results
    from ..study.structure_outputs import write_structure_outputs
    from ..study.structure_runner import run_key, run_structure_chain

    t0 = time.perf_counter()

    def say(message: str) -> None:
        if not args.quiet:
            print(f"[{time.perf_counter() - t0:7.1f} s] {message}", flush=True)

    n = structure.dofmap.n_dofs
    say(f"run folder {out}; deck {settings.bdf_path} ({n} DOFs), positions "
        f"{', '.join(f'{1e3 * p:g}' for p in settings.positions_m)} mm")

    def swarm(it, best, p):
        say(f"swarm iteration {it}: best F = {best:.9f} at E = {p.youngs_modulus_pa / 1e6:.6g} "
            f"MPa, h = {1e3 * p.gap_m:.4g} mm, alpha = {p.length_coefficient:.4g}")

    try:
        digest = deck_digest(settings.bdf_path)
        retired = retire_results(out, run_key(settings, digest))
        if retired:
            say(f"run folder: removed {', '.join(retired)} of a run with other settings")
        run = run_structure_chain(structure, out, digest, progress=say, callback=swarm)
        say("writing outputs")
        written = write_structure_outputs(run, structure, out,
                                          seconds=time.perf_counter() - t0, progress=say)
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted: the finished stages and the swarm's last finished "
              f"iteration are kept in {out / 'cache'}; the same command resumes: "
              f"{resume_command(args)}", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - a failed computation: report it, keep the cache
        print(f"{PROG}: error: the chain failed ({type(exc).__name__}: {exc}); finished stages "
              f"are kept in {out / 'cache'} and reused by the next run", file=sys.stderr)
        return 1
    record = json.loads((out / STRUCTURE_SUMMARY).read_text(encoding="utf-8"))
    ident = record["identification"]
    print(f"identified: E = {ident['youngs_modulus_mpa']:.6g} MPa, h = {ident['gap_mm']:.4g} "
          f"mm, alpha = {ident['length_coefficient']:.4g}, fitness {ident['fitness']:.9f} "
          f"({ident['fitness_criterion']})")
    c, missed = record["correlation"], record["bounds_missed"]
    print(f"correlation at {record['reference']['position_mm']:g} mm: static error "
          f"{c['max_static_error_percent']:.3g} %, frequency errors up to "
          f"{c['max_abs_frequency_error_percent']:.3g} %, paired MAC >= "
          f"{c['min_paired_mac']:.4f}; accuracy bounds: "
          f"{'all hold' if not missed else 'missed: ' + '; '.join(missed)}")
    for p in record["positions"][1:]:  # the rods against the contact reference there
        if p.get("check"):
            k = p["check"]
            err = max((abs(e) for e in k["paired_frequency_error_percent"]), default=0.0)
            print(f"check at {p['position_mm']:g} mm (contact reference solved there): static "
                  f"error {k['static_error_percent']:.3g} %, frequency errors up to "
                  f"{err:.3g} %, paired MAC >= {min(k['paired_mac']):.4f}; accuracy bounds: "
                  + ("all hold" if not k["bounds_missed"]
                     else "missed: " + "; ".join(k["bounds_missed"])))
    for p in record["positions"]:  # what the equivalence costs in the flutter speed
        r = p.get("reference_flutter")
        if r and r["difference_percent"] is not None:
            print(f"flutter at {p['position_mm']:g} mm: rods {r['rod_model_flutter_speed_mps']:.1f}"
                  f" m/s, contact reference's own modes {r['flutter_speed_mps']:.1f} m/s "
                  f"({r['difference_percent']:+.2f} %)")
    for note in record["notes"]:
        print(f"note: {note}")
    print(position_table(record))
    names = sorted(Path(p).relative_to(out).as_posix() for p in written)
    print(f"{len(names) + 1} files in {out}: {', '.join(names)}, {MANIFEST}; "
          f"{time.perf_counter() - t0:.1f} s")
    return 0
