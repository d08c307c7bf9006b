"""The whole default study at a mesh preset (default ``paper``): time and peak memory per stage.

Runs the stages of :mod:`telewing.study` one after the other in this process (the sweep through
:func:`telewing.study.run_study` with ``--workers``), in a run folder (default a temporary one),
and prints for every stage its wall time, this process's peak resident memory after it
(``ru_maxrss``) and the peak of the whole process tree so far: with ``--isolate always`` the
study runs its heavy stages in child processes (:mod:`telewing.study.isolated`; default
``never``), so the memory that counts is the sum of the resident sets of this process and its
children, sampled every second from ``/proc`` (Linux). Issue 7's target
at ``paper``: under 60 minutes and under 16 GB (read as 16 GiB, the RAM of a "16 GB" laptop)
on the 2-core machine.

Run:  python benchmarks/study_scale.py [--preset paper] [--workers 1] [--out DIR] [--config FILE]
                                       [--isolate never|always]

With ``--out DIR`` an interrupted run continues where it stopped (the study's run folder: the
mesh and reference reused, the swarm from its last checkpointed iteration; the times printed
are then this run's).

``--config FILE`` starts from a study configuration (its preset is replaced by ``--preset``);
for example ``[identification] method = "given"`` with parameters identified on a smaller mesh
times every other stage at the paper size.
"""

from __future__ import annotations

import argparse
import os
import resource
import tempfile
import threading
import time
from dataclasses import replace
from pathlib import Path

from telewing.config import Config, load_config
from telewing.study import run_study, write_outputs
from telewing.study.isolated import ISOLATE_CHOICES


def _peak_gb(who=resource.RUSAGE_SELF) -> float:
    return resource.getrusage(who).ru_maxrss / 1024**2  # kB on Linux -> GiB


def _tree_rss_gib(root: int) -> float:
    """Sum of the resident sets of process ``root`` and its descendants [GiB] (from /proc)."""
    parent, rss = {}, {}
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
            status = (d / "status").read_text()
        except OSError:  # the process ended meanwhile
            continue
        parent[int(d.name)] = int(stat.rsplit(")", 1)[1].split()[1])
        rss[int(d.name)] = next((int(line.split()[1]) for line in status.splitlines()
                                 if line.startswith("VmRSS:")), 0)
    tree, grew = {root}, True
    while grew:
        more = {p for p, pp in parent.items() if pp in tree} - tree
        tree |= more
        grew = bool(more)
    return sum(rss.get(p, 0) for p in tree) / 1024**2  # kB -> GiB


class TreeMemory:
    """Peak of :func:`_tree_rss_gib` of this process, sampled every ``period_s`` seconds in
    a thread (a peak shorter than the period can be missed; ``ru_maxrss`` bounds it from below)."""

    def __init__(self, period_s: float = 1.0):
        self.peak_gib = 0.0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._sample, args=(period_s,), daemon=True)
        self._thread.start()

    def _sample(self, period_s: float) -> None:
        while not self._stop.wait(period_s):
            self.peak_gib = max(self.peak_gib, _tree_rss_gib(os.getpid()))

    def stop(self) -> float:
        self._stop.set()
        self._thread.join()
        return self.peak_gib


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="paper", choices=("coarse", "medium", "paper"))
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--out", default=None, help="run folder (default: temporary)")
    parser.add_argument("--config", default=None, help="study configuration (TOML)")
    parser.add_argument("--isolate", default="never", choices=ISOLATE_CHOICES,
                        help="heavy stages in child processes (default never)")
    args = parser.parse_args(argv)
    config = Config() if args.config is None else load_config(args.config)
    config = replace(config, mesh=replace(config.mesh, preset=args.preset))
    out = args.out or tempfile.mkdtemp(prefix="telewing-study-")
    t0 = time.perf_counter()
    last = [t0]
    tree = TreeMemory()

    def progress(message: str) -> None:
        now = time.perf_counter()
        if message.split(":")[0] in ("mesh", "reference", "identification") and \
                any(w in message for w in ("done", "reused", "iteration", "resuming")) \
                or message.startswith(("state", "check")):
            print(f"{now - t0:8.1f} s  (+{now - last[0]:7.1f} s)  peak {_peak_gb():6.2f} GiB, "
                  f"tree {tree.peak_gib:6.2f} GiB  {message}", flush=True)
            last[0] = now

    result = run_study(config, out, workers=args.workers, progress=progress,
                       isolate=args.isolate)
    t_sweep = time.perf_counter()
    write_outputs(result)
    t_end = time.perf_counter()
    n_dofs = 6 * result.wing.mesh.nodes_m.shape[0]
    print(f"preset {args.preset}: {result.wing.mesh.nodes_m.shape[0]} nodes (<= {n_dofs} DOFs), "
          f"{len(result.states)} states, {len(result.points)} flutter points")
    for name, seconds in result.wall_s.items():
        print(f"  {name:16s} {seconds:9.1f} s")
    print(f"  {'outputs':16s} {t_end - t_sweep:9.1f} s")
    tree_peak = tree.stop()
    print(f"total {t_end - t0:.1f} s ({(t_end - t0) / 60:.1f} min); peak memory "
          f"{tree_peak:.2f} GiB (this process and its children, sampled every second); "
          f"{_peak_gb():.2f} GiB this process, {_peak_gb(resource.RUSAGE_CHILDREN):.2f} GiB "
          f"its largest child; run folder {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
