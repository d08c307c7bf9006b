"""Writing the outputs of a finished study into its run folder (the only file-writing step
besides the stage cache).

Order: VTU files, Nastran decks, the NASTRAN-95 deck of the reference state and its run
(``[output] nastran95``, :mod:`telewing.study.nastran95`: minutes when NASTRAN-95 runs), figures,
``flutter.csv``, ``report.md`` and last ``summary.json``, every file atomically;
``summary.json`` exists only once everything else is complete, so a run folder with a
``summary.json`` is a finished run (:func:`telewing.study.runner.run_study` removes a stale one
when it starts).

The run folder's ``manifest.json`` (:data:`MANIFEST`, written atomically at the end of
:func:`write_outputs`) lists the files the last run wrote (paths relative to the folder) with
the key of its configuration (:func:`config_key`). It makes the folder trustworthy:

- a file the previous manifest lists that the current settings no longer produce (a
  ``vg_e2000.png`` after 2000 mm left the extensions, ``vtu/`` after ``[output] vtu = false``)
  is removed at the end of the outputs (:func:`remove_stale`). Removed, not moved aside: every
  listed file is a product of telewing, rebuilt in seconds from the cache by rerunning the
  settings that made it, and a ``stale/`` folder would keep results of another configuration
  looking like results, would grow with every change and itself need a manifest;
- results of another configuration (``report.md``, ``flutter.csv``, ``summary.json``) are
  removed before the outputs are written (:func:`retire_results`; ``telewing run`` calls it
  before the first stage), so a run that fails never leaves another configuration's results
  looking current;
- :func:`is_run_folder`: ``telewing run`` writes only into a new or empty folder or one with a
  manifest (or the ``cache/`` of an earlier version, whose output files are recognised by
  their names, :data:`OUTPUT_PATTERNS`); files the manifest does not list are never touched.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable, Iterable
from fnmatch import fnmatchcase
from pathlib import Path, PurePosixPath

import numpy as np

from ..equivalence.wing import build_equivalent_model
from ..fem.dofs import build_dof_map
from ..io.files import write_atomic
from ..io.study_files import summary_record, write_flutter_csv, write_summary_json
from ..io.vtu import write_vtu
from .cache import settings_key
from .nastran95 import FOLDER, run_reference_deck


def write_vtus(result, out_dir) -> list[Path]:
    """Meshes, static fields and mode shapes for ParaView (``vtu/``).

    - ``reference_e<mm>.vtu``: the wing at the reference extension with the static
      displacements of both models [m] and the reference's mode shapes;
    - ``equivalent_e<mm>.vtu``: the wing at each extension with the equivalent model's mode
      shapes (mass-normalised translations).
    """
    folder = Path(out_dir) / "vtu"
    folder.mkdir(exist_ok=True)
    ref = result.reference
    corr = result.identification.correlation
    model = result.wing.at_extension(ref.extension_m)
    dofmap = build_dof_map(model.mesh)
    fields = {"u_reference_m": dofmap.translations(corr.u_reference),
              "u_equivalent_m": dofmap.translations(corr.u_equivalent)}
    shapes = dofmap.translations(ref.modes.phi)
    for k, f in enumerate(ref.modes.frequencies_hz):
        fields[f"mode_{k + 1}_{f:.3f}Hz"] = shapes[k]
    written = [write_vtu(folder / f"reference_e{1e3 * ref.extension_m:g}.vtu", model.mesh,
                         fields)]
    for s in result.states:
        mesh = result.wing.at_extension(s.extension_m).mesh
        data = {f"mode_{k + 1}_{f:.3f}Hz": np.asarray(s.mode_shapes_m[k])
                for k, f in enumerate(s.frequencies_hz)}
        written.append(write_vtu(folder / f"equivalent_e{1e3 * s.extension_m:g}.vtu", mesh,
                                 data))
    return written


def write_nastran_decks(result, out_dir) -> list[Path]:
    """Each state's rod-equivalent model with its SOL 145 flutter deck at the reference
    condition (``nastran/equivalent_e<mm>.bdf``, :func:`telewing.io.nastran.write_equivalent_deck`).
    """
    from ..io.nastran import write_equivalent_deck

    folder = Path(out_dir) / "nastran"
    folder.mkdir(exist_ok=True)
    c = result.config
    written = []
    for s in result.states:
        eq = build_equivalent_model(result.wing.at_extension(s.extension_m), s.parameters,
                                    c.supports.support_settings(),
                                    area_m2=c.identification.rod_area_m2,
                                    wing_side_move=c.identification.wing_side_move,
                                    matrices=False)
        written.append(write_equivalent_deck(folder / f"equivalent_e{1e3 * s.extension_m:g}.bdf",
                                             eq, c, frequencies_hz=s.frequencies_hz))
    return written


def _write_files(result, out: Path, say: Callable[[str], None]) -> list[Path]:
    """Write every output file of a study into ``out`` (see the module notes); returns the
    paths written. :func:`write_outputs` adds the manifest and the stale-file clean-up."""
    outputs = result.config.output
    written: list[Path] = []
    if outputs.vtu:
        written += write_vtus(result, out)
    skipped = []

    def skip(message: str) -> None:
        skipped.append(message)
        print(f"telewing: warning: {message}", file=sys.stderr, flush=True)

    missing = None
    if outputs.nastran or outputs.nastran95:
        from ..io.nastran import pynastran_missing

        # pyNastran is optional (not a dependency of the package, docs/nastran.md): without
        # it the run still writes everything else and says once what it left out and why
        missing = pynastran_missing()
    if outputs.nastran:
        if missing is None:
            written += write_nastran_decks(result, out)
        else:
            skip(f"Nastran bulk-data decks (nastran/*.bdf) not written: {missing}")
    comparison = None
    if outputs.nastran95:
        if missing is None:
            files, comparison = run_reference_deck(result, out, say)
            written += files
            if comparison.status in ("not run", "failed"):
                skip(f"NASTRAN-95 deck {comparison.deck} written, {comparison.status}: "
                     f"{comparison.message}")
            elif comparison.status != "flutter":
                skipped.append(f"NASTRAN-95 ({comparison.deck}): {comparison.status}: "
                               f"{comparison.message}")
        else:
            skip(f"NASTRAN-95 deck ({FOLDER}/reference_e*.dat) not written: {missing}")
    figures: list[Path] = []
    if outputs.figures:
        from ..report.study_report import write_figures

        figures = write_figures(result, out)
        written += figures
    record = summary_record(result, nastran95=comparison)
    record["warnings"] += skipped
    written.append(write_flutter_csv(out / "flutter.csv", record["flutter"]))
    if outputs.report:
        from ..report.study_report import write_report

        written.append(write_report(out / "report.md", record, figures))
    written.append(write_summary_json(out / "summary.json", record))
    return written


# ------------------------------------------------------------------ manifest and stale files

#: The manifest of a run folder: the files the last run wrote.
MANIFEST = "manifest.json"

#: Marks a manifest as telewing's (a ``manifest.json`` of someone else does not count).
MANIFEST_FORMAT = "telewing run folder manifest"

#: The results that describe one configuration: removed before a run of another one writes.
RESULT_FILES = ("report.md", "flutter.csv", "summary.json")

#: Names of the files the outputs write (relative to the run folder), to recognise them in a
#: folder of an earlier version, one with a ``cache/`` but no manifest.
OUTPUT_PATTERNS = (*RESULT_FILES, "static_maps.png", "pso_convergence.png", "mac.png",
                   "vg_e*.png", "vf_e*.png", "flutter_vs_extension_*.png", "modes_e*.png",
                   "modes_reference_e*.png", "flutter_rods_vs_reference.png",
                   "vtu/reference_e*.vtu", "vtu/equivalent_e*.vtu", "nastran/equivalent_e*.bdf",
                   "nastran95/reference_e*.dat", "nastran95/reference_e*.op4",
                   "nastran95/reference_e*.out")

#: The sub-folders the outputs write into.
OUTPUT_FOLDERS = ("vtu", "nastran", "nastran95")


def config_key(config) -> str:
    """Key of a whole configuration (and the software version), as in the manifest."""
    return settings_key("config", config)


def _safe_relative(name) -> str | None:
    """``name`` as a relative POSIX path inside the run folder, or None when it is not one
    (absolute, ``..``, the cache or the manifest itself)."""
    if not isinstance(name, str) or not name or "\\" in name:
        return None
    path = PurePosixPath(name)
    if path.is_absolute() or ".." in path.parts or path.parts[0] in ("cache", MANIFEST):
        return None
    return path.as_posix()


def read_manifest(folder) -> dict | None:
    """The manifest of a run folder, or None when it has none (or an unreadable one, or one
    that is not telewing's). Its ``files`` are filtered to relative paths inside the folder.
    """
    path = Path(folder) / MANIFEST
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("format") != MANIFEST_FORMAT \
            or not isinstance(data.get("files"), list):
        return None
    data["files"] = sorted({p for p in map(_safe_relative, data["files"]) if p is not None})
    return data


def write_manifest(folder, config, files: Iterable[str], *, complete: bool = True) -> Path:
    """Write ``manifest.json`` atomically: ``files`` (relative paths), the configuration's key,
    the software version and whether the outputs were complete (False: a failed outputs stage,
    listing what the folder may hold from it and from the run before)."""
    from .. import __version__

    record = {"format": MANIFEST_FORMAT, "version": __version__,
              "config_key": config_key(config), "complete": bool(complete),
              "files": sorted(set(files))}
    return write_atomic(Path(folder) / MANIFEST, json.dumps(record, indent=2) + "\n")


def output_files(folder) -> list[str]:
    """The files in a run folder where the outputs go (the folder itself, ``vtu/``,
    ``nastran/``) as relative paths; not the cache, the manifest or temporary files."""
    folder = Path(folder)
    out = []
    for sub in (None, *OUTPUT_FOLDERS):
        where = folder if sub is None else folder / sub
        if not where.is_dir():
            continue
        for p in where.iterdir():
            if p.is_file() and not (p.name.startswith(".") and p.name.endswith(".tmp")):
                name = p.name if sub is None else f"{sub}/{p.name}"
                if name != MANIFEST:
                    out.append(name)
    return sorted(out)


def previous_files(folder, manifest: dict | None = None) -> list[str]:
    """The files an earlier run wrote into ``folder``: its manifest's list, or in a folder of an
    earlier version (a ``cache/`` and no manifest) the files named like outputs
    (:data:`OUTPUT_PATTERNS`); empty otherwise."""
    folder = Path(folder)
    manifest = read_manifest(folder) if manifest is None else manifest
    if manifest is not None:
        return list(manifest["files"])
    if not (folder / "cache").is_dir():
        return []
    return [name for name in output_files(folder)
            if any(fnmatchcase(name, pattern) for pattern in OUTPUT_PATTERNS)]


def is_run_folder(folder) -> bool:
    """Whether telewing may write into ``folder``: it does not exist, is empty, or holds a
    telewing manifest or a ``cache/`` folder (a run folder of an earlier version)."""
    folder = Path(folder)
    if not folder.exists():
        return True
    if not folder.is_dir():
        return False
    if not any(folder.iterdir()):
        return True
    return read_manifest(folder) is not None or (folder / "cache").is_dir()


def _remove(folder: Path, names: Iterable[str]) -> list[str]:
    """Remove the files ``names`` (relative paths) that exist, then the output sub-folders they
    leave empty; returns the names removed."""
    removed = []
    root = folder.resolve()
    for name in sorted(set(names)):
        rel = _safe_relative(name)
        if rel is None:
            continue
        path = folder / rel
        try:
            if not path.resolve().is_relative_to(root) or not path.is_file():
                continue
            path.unlink()
        except OSError:
            continue
        removed.append(rel)
    for sub in {PurePosixPath(n).parts[0] for n in removed if "/" in n}:
        try:
            (folder / sub).rmdir()  # only when empty
        except OSError:
            pass
    return removed


def remove_stale(folder, previous: Iterable[str], current: Iterable[str]) -> list[str]:
    """Remove the files of ``previous`` (an earlier run's list) that are not in ``current``
    (this run's); returns the relative paths removed (sorted)."""
    return _remove(Path(folder), set(previous) - set(current))


def retire_results(folder, config, manifest: dict | None = None) -> list[str]:
    """Remove the results of another configuration (``report.md``, ``flutter.csv``,
    ``summary.json``) from a run folder, so that a run that stops early never leaves them
    looking current; returns the names removed.

    They are removed when the manifest lists them under another configuration key, or, in a
    folder of an earlier version (``cache/`` and no manifest), always. Nothing is removed from
    a folder without either, nor when the configuration is the manifest's.
    """
    folder = Path(folder)
    manifest = read_manifest(folder) if manifest is None else manifest
    if manifest is None:
        if not (folder / "cache").is_dir():
            return []
        names = RESULT_FILES
    elif manifest.get("config_key") == config_key(config):
        return []
    else:
        names = [n for n in RESULT_FILES if n in manifest["files"]]
    return _remove(folder, names)


def _relative(folder: Path, path) -> str:
    path = Path(path)
    try:
        return path.relative_to(folder).as_posix()
    except ValueError:
        return path.resolve().relative_to(folder.resolve()).as_posix()


def write_outputs(result, out_dir=None, *,
                  progress: Callable[[str], None] | None = None) -> list[Path]:
    """Write every output of a study (see the module notes); returns the paths written.

    Results of another configuration are removed first (:func:`retire_results`); at the end
    the files the previous manifest lists that this run did not write are removed
    (:func:`remove_stale`) and the manifest is rewritten. When writing fails the manifest
    lists what the folder may now hold from this run and the previous one
    (``"complete": false``), so the next run still cleans it up.

    Parameters
    ----------
    result : StudyResult
    out_dir : path, optional
        Default ``result.run_dir``.
    progress : callable, optional
        ``progress(message)``: one line when stale files were removed, and the NASTRAN-95
        run's lines (start, every minute, result).
    """
    say = progress or (lambda message: None)
    out = Path(result.run_dir if out_dir is None else out_dir)
    out.mkdir(parents=True, exist_ok=True)
    manifest = read_manifest(out)
    previous = previous_files(out, manifest)
    retired = retire_results(out, result.config, manifest)
    if retired:
        say(f"outputs: removed {', '.join(retired)} of a run with other settings")
    before = set(output_files(out))
    try:
        written = _write_files(result, out, say)
    except BaseException:
        present = set(output_files(out))
        write_manifest(out, result.config,
                       (set(previous) & present) | (present - before), complete=False)
        raise
    files = [_relative(out, p) for p in written]
    stale = remove_stale(out, previous, files)
    write_manifest(out, result.config, files)
    if stale:
        shown = ", ".join(stale[:6]) + (", ..." if len(stale) > 6 else "")
        say(f"outputs: removed {len(stale)} stale file(s) the settings no longer produce: "
            f"{shown}")
    return written
