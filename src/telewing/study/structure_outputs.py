"""Writing the outputs of a user's structure run into its run folder (docs/structure.md,
"telewing run").

Order: the VTU files, the Nastran deck of the rod model at every position
(``nastran/equivalent_p<mm>.bdf``, :func:`write_structure_decks`; skipped with a warning
without pyNastran), the tables (``flutter.csv``, ``frequencies.csv``, ``correlation.json``,
``mac.csv``, ``convergence.csv``, ``static_error.csv``), the figures
(:mod:`telewing.report.structure_plots`), ``report.md``
(:mod:`telewing.report.structure_report`) and last ``summary.json``, each atomically, so a
folder with a ``summary.json`` holds a finished run. The run folder works as the study's
(:mod:`telewing.study.outputs`): the manifest lists the files of the last run with the key of
its settings and deck (:func:`telewing.study.structure_runner.run_key`), the files the previous
manifest lists that this run did not write are removed at the end, and a failed write leaves a
manifest with ``"complete": false``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

from ..io.identify_files import (
    convergence_csv_text,
    correlation_record,
    mac_csv_text,
    static_error_csv_text,
    write_json,
    write_text,
)
from ..io.structure_files import (
    STRUCTURE_SUMMARY,
    flutter_csv_text,
    frequencies_csv_text,
    structure_record,
    write_structure_summary,
    write_structure_vtus,
)
from .outputs import (
    MANIFEST,
    output_files,
    previous_files,
    read_manifest,
    remove_stale,
    write_manifest,
)
from .structure_runner import StructureRun, run_key


def _relative(folder: Path, path: Path) -> str:
    return Path(path).resolve().relative_to(folder.resolve()).as_posix()


#: The folder of the Nastran decks in a run folder.
NASTRAN_FOLDER = "nastran"


def write_structure_decks(out_dir, structure, states: Sequence, state0=None) -> list[Path]:
    """The Nastran deck of the rod model at every position, ``nastran/equivalent_p<mm>.bdf``
    (SOL 145 with ``[model.aero]``, else SOL 103; mm-t-s-N-MPa;
    :func:`telewing.io.nastran.structure_deck.write_structure_deck`).

    Parameters
    ----------
    out_dir : path
        The run folder (``nastran/`` is created in it).
    structure : UserStructure
    states : sequence of EquivalentSolution
        The rod model of every position (``ChainResult.states``).
    state0 : StructureState, optional
        The structure at one of those positions, already built (the first's); the others are
        built with :meth:`~telewing.structure.model.UserStructure.at_position`.

    Returns
    -------
    list of Path
    """
    from ..io.nastran.structure_deck import structure_deck_name, write_structure_deck

    folder = Path(out_dir) / NASTRAN_FOLDER
    folder.mkdir(exist_ok=True)
    written = []
    for eq in states:
        state = (state0 if state0 is not None and state0.position_m == eq.position_m
                 else structure.at_position(eq.position_m))
        written.append(write_structure_deck(folder / structure_deck_name(eq.position_m),
                                            state, eq))
    return written


def _write_files(run: StructureRun, structure, out: Path, seconds: float,
                 say: Callable[[str], None]) -> list[Path]:
    from ..io.nastran import pynastran_missing
    from ..report.structure_plots import write_structure_figures
    from ..report.structure_report import write_structure_report

    result = run.result
    corr = result.correlation
    p0 = result.reference.position_m
    written = write_structure_vtus(out, result, structure, list(run.state0.couplings.values()))
    skipped = []
    missing = pynastran_missing()  # optional (docs/nastran.md): the rest is written without it
    if missing is None:
        written += write_structure_decks(out, structure, result.states, run.state0)
    else:
        skipped.append(f"Nastran decks of the rod model ({NASTRAN_FOLDER}/equivalent_p*.bdf) "
                       f"not written: {missing}")
        say(f"warning: {skipped[-1]}")
    record = structure_record(result, structure, deck_sha256=run.deck_sha256, seconds=seconds,
                              reused=run.reused, wall_s=run.wall_s, resumed_at=run.resumed_at)
    rows = record["flutter"]  # flutter_rows with the warnings of the rods and of the checks
    if rows:
        written.append(write_text(out / "flutter.csv", flutter_csv_text(rows)))
    written += [
        write_text(out / "frequencies.csv", frequencies_csv_text(result)),
        write_json(out / "correlation.json", correlation_record(corr, result.reference.base_state)),
        write_text(out / "mac.csv", mac_csv_text(corr)),
        write_text(out / "convergence.csv", convergence_csv_text(result.identification)),
        write_text(out / "static_error.csv", static_error_csv_text(
            corr, structure.nodes_at(p0), structure.dofmap)),
    ]
    written += write_structure_figures(result, structure, rows, out)
    record["warnings"] += skipped
    names = [_relative(out, p) for p in written]
    written.append(write_structure_report(out / "report.md", record, names))
    record["files"] = sorted({*names, "report.md", STRUCTURE_SUMMARY, MANIFEST})
    written.append(write_structure_summary(out, record))
    return written


def write_structure_outputs(run: StructureRun, structure, out_dir, *, seconds: float,
                            progress: Callable[[str], None] | None = None) -> list[Path]:
    """Write every output of a structure run (see the module notes); returns the paths.

    Parameters
    ----------
    run : StructureRun
    structure : UserStructure
    out_dir : path
        The run folder.
    seconds : float
        Wall time of the run so far [s] (``summary.json``, ``report.md``).
    progress : callable, optional
        ``progress(message)``: one line when stale files were removed, one when the Nastran
        decks are skipped (no pyNastran).
    """
    say = progress or (lambda message: None)
    out = Path(out_dir)
    key = run_key(structure.settings, run.deck_sha256)
    manifest = read_manifest(out)
    previous = previous_files(out, manifest)
    before = set(output_files(out))
    try:
        written = _write_files(run, structure, out, seconds, say)
    except BaseException:
        present = set(output_files(out))
        write_manifest(out, key, (set(previous) & present) | (present - before),
                       complete=False)
        raise
    files = [_relative(out, p) for p in written]
    stale = remove_stale(out, previous, files)
    write_manifest(out, key, files)
    if stale:
        say(f"outputs: removed {len(stale)} file(s) the settings no longer produce: "
            f"{', '.join(stale[:6])}{', ...' if len(stale) > 6 else ''}")
    return written
