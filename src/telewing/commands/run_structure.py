"""``telewing run MODEL.toml`` when the file holds a ``[model]`` table: a user's Nastran
structure through the chain (docs/structure.md, "telewing run").

The deck is read first: a card telewing cannot represent stops the run with exit code 2 and a
message naming every such card and its ids, unless ``[model] ignore`` lists its type. Then the
chain of :func:`telewing.structure.chain.run_chain` runs (contact reference, swarm,
correlation at the first position; rod model and flutter at every position), with the swarm's
progress on the console, and ``summary.json`` and ``manifest.json`` are written into the run
folder. Exit codes as ``telewing run``: 0 done, 2 bad input, 1 a failure during the
computation, 130 interrupted. Nothing is cached yet: a rerun computes everything again.
"""

from __future__ import annotations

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


def position_table(summary: dict) -> str:
    """One line per position: rods, the first three frequencies, the flutter point."""
    head = (f"{'position [mm]':>13} {'rods':>5} {'f1..f3 [Hz]':>26} {'V_f [m/s]':>10} "
            f"{'f_f [Hz]':>9}")
    lines = [head, "-" * len(head)]
    for p in summary["positions"]:
        f = " ".join(f"{x:8.3f}" for x in p["frequencies_hz"][:3])
        v = p.get("flutter_speed_mps")
        ff = p.get("flutter_frequency_hz")
        lines.append(f"{p['position_mm']:13g} {p['n_rods']:5d} {f:>26} "
                     f"{'-' if v is None else f'{v:.1f}':>10} "
                     f"{'-' if ff is None else f'{ff:.3f}':>9}")
    return "\n".join(lines)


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

    from ..io.structure_files import STRUCTURE_SUMMARY, write_structure_summary
    from ..structure.chain import run_chain
    from ..study.outputs import MANIFEST, write_manifest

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
        result = run_chain(structure, callback=swarm)
        summary = result.summary()
        write_structure_summary(out, summary, settings.bdf_path, time.perf_counter() - t0)
        write_manifest(out, settings, [STRUCTURE_SUMMARY])
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted; nothing of this run is kept (a [model] run has no cache "
              f"yet)", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - a failed computation: report it
        print(f"{PROG}: error: the chain failed ({type(exc).__name__}: {exc})",
              file=sys.stderr)
        return 1
    ident = summary["identification"]
    print(f"identified: E = {ident['youngs_modulus_mpa']:.6g} MPa, h = {ident['gap_mm']:.4g} "
          f"mm, alpha = {ident['length_coefficient']:.4g}, fitness {ident['fitness']:.9f}")
    for note in summary["notes"]:
        print(f"note: {note}")
    print(position_table(summary))
    print(f"{STRUCTURE_SUMMARY} and {MANIFEST} in {out}; {time.perf_counter() - t0:.1f} s")
    return 0
