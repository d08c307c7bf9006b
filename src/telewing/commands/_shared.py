"""What ``telewing contact`` and ``telewing identify`` share between the built-in wing and a
user's structure (docs/structure.md, "telewing contact and telewing identify"): the flags'
defaults, and the console lines — stages with their wall time, modes with their classes, the
contact interfaces, the swarm's progress, the correlation's pairs, the accuracy verdict —
and the plots every identification has. No numerics."""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path


def with_defaults(args: argparse.Namespace, defaults: Mapping[str, object]) -> argparse.Namespace:
    """A copy of ``args`` whose attributes that are None (flags not given) take ``defaults``.

    The flags that a ``[model]`` file can also set default to None, so that a user's structure
    takes the file's value when the flag is not given; the wing fills in its own defaults.
    """
    values = dict(vars(args))
    values.update({k: v for k, v in defaults.items() if values.get(k) is None})
    return argparse.Namespace(**values)


def stage(i: int, n: int, text: str) -> float:
    """Print ``[i/n] text ...`` and return the start time [s] (:func:`time.perf_counter`)."""
    print(f"[{i}/{n}] {text} ...", flush=True)
    return time.perf_counter()


def done(t0: float, extra: str = "") -> float:
    """Print the stage's wall time since ``t0`` and return it [s]."""
    dt = time.perf_counter() - t0
    print(f"      done in {dt:.1f} s{extra}", flush=True)
    return dt


def labelled(frequencies_hz: Sequence[float], classes: Sequence[str]) -> list[str]:
    """``"22.688 Hz bending"`` per mode: frequency [Hz] and class."""
    return [f"{f:.3f} Hz {c}" for f, c in zip(frequencies_hz, classes, strict=True)]


def iteration_lines(history: Iterable[tuple[int, int]]) -> list[str]:
    """One line per active-set iteration: closed points and points that changed."""
    return [f"      iteration {i + 1:2d}: {n_closed} closed, {n_changed} changed"
            for i, (n_closed, n_changed) in enumerate(history)]


def interface_lines(rows: Iterable[dict]) -> list[str]:
    """One line per contact interface from the rows of
    :func:`telewing.io.contact_files.interface_rows`."""
    return [f"interface {row['interface']}: {row['n_closed']} of {row['n_slave_nodes']} "
            f"slave nodes closed ({100 * row['closed_fraction']:.1f} %), max pressure "
            f"{row['max_pressure_pa']:.4g} Pa" for row in rows]


def swarm_progress(say: Callable[[str], None],
                   n_iterations: int) -> Callable[[int, float, object], None]:
    """The swarm's callback ``(iteration, best_fitness, best_parameters)``: one line per
    iteration with the best set (E [MPa], h [mm], alpha) and the time since this call [s]."""
    t0 = time.perf_counter()

    def callback(iteration, best, params):
        say(f"iteration {iteration}/{n_iterations}: best F = {best:.9f} at "
            f"E = {1e-6 * params.youngs_modulus_pa:.6g} MPa, h = {1e3 * params.gap_m:.4g} mm, "
            f"alpha = {params.length_coefficient:.4g} ({time.perf_counter() - t0:.1f} s)")
    return callback


def pair_lines(corr) -> list[str]:
    """One line per pair of modes of a :class:`telewing.equivalence.correlation.Correlation`:
    both modes with frequency and class, the MAC and the frequency error."""
    return [f"  reference mode {p['reference_mode']} ({p['reference_hz']:.3f} Hz "
            f"{p['reference_class']}) ~ equivalent mode {p['equivalent_mode']} "
            f"({p['equivalent_hz']:.3f} Hz {p['equivalent_class']}): MAC "
            f"{p['mac']:.4f}, error {100 * p['relative_error']:+.2f} %" for p in corr.pairs()]


def verdict(misses: Sequence[str]) -> str:
    """``"all hold"`` or the accuracy bounds missed
    (:meth:`telewing.equivalence.states.AccuracyBounds.misses`)."""
    return "all hold" if not misses else "MISSED: " + "; ".join(misses)


def write_identification_plots(out_dir: Path, swarm, corr, measure: str, error_map) -> None:
    """``convergence.png``, ``mac.png`` and ``error_map.png`` of an identification
    (:mod:`telewing.report.identify_plots`).

    Parameters
    ----------
    out_dir : Path
    swarm : IdentificationResult
    corr : Correlation
    measure : str
        The fitness criterion (names ``1 - F`` on the convergence plot).
    error_map : matplotlib.figure.Figure
        The static error map (the wing's planform, or a structure's plane).
    """
    from ..report import identify_plots as plots

    plots.save_png(plots.convergence_figure(swarm, measure), out_dir / "convergence.png")
    plots.save_png(plots.mac_figure(corr), out_dir / "mac.png")
    plots.save_png(error_map, out_dir / "error_map.png")
