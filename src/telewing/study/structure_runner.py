"""The chain of a user's structure with its stages stored in the run folder (docs/structure.md,
"telewing run").

:func:`run_structure_chain` calls the stage functions of :mod:`telewing.structure.chain` in the
order :func:`~telewing.structure.chain.run_chain` does, so its result is ``run_chain``'s, and
keeps every stage result in the run folder's cache (:class:`~telewing.study.cache.StageStore`)
under a key of what the stage reads (:func:`stage_keys`):

    reference         key(deck digest, the structure's settings but those below, position 1)
    identification    key(deck digest, the same but the modes' settings, position 1,
                          [model.identification], focus)                      (the swarm)
    state <p>         key(identification, reference, p)                       (rod model)
    check <p>         key(deck digest, the reference's settings, p, state <p>,
                          n_correlation_modes)       (contact reference at p, correlation)
    flutter <p>       key(state <p>, [model.aero], [model.flutter])
    reference flutter <p>
                      key(reference (first position) or check <p>, [model.aero],
                          [model.flutter])        (the contact reference's own modes flown)

(``check <p>`` at every position after the first and ``reference flutter <p>`` at every
position with ``[model.aero]``, unless ``[model] correlate_positions = false``:
:func:`telewing.structure.chain.check_position` and
:func:`~telewing.structure.chain.reference_flutter`)

(the modes' settings, :data:`MODE_SETTINGS`: the number of modes, the contact state they are
linearised about and the axes of their classes; the swarm reads the static solution only)

The deck digest is the SHA-256 of the deck's bytes and its INCLUDE files
(:func:`telewing.io.structure_files.deck_digest`); the deck's path is not part of any key.
A setting of ``[model]`` reaches the reference's key unless :data:`NOT_READ_BY_THE_REFERENCE`
lists it, so a setting added to :class:`~telewing.structure.settings.StructureSettings`
reaches every key (it can only cause a recomputation, never a stale result) until it is
declared here as read by a later stage only. A changed flutter setting therefore
recomputes the flutter points only, a changed swarm setting the identification and what
follows, a changed number of modes the reference and the positions but not the swarm, a new
position only that position, and a changed deck everything.

The swarm is checkpointed after every iteration (``cache/identification-<key>.partial``,
:meth:`~telewing.study.cache.StageStore.save_checkpoint`): an interrupted run continues from
its last finished iteration and gives the uninterrupted run's result
(:func:`telewing.equivalence.pso.maximize`). Computation does not print: progress goes through
``progress(message)``.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from ..equivalence.pso import SwarmState
from ..structure.chain import (
    ChainResult,
    chain_result,
    check_position,
    contact_reference,
    equivalent_solution,
    identify_structure,
    position_flutter,
    reference_flutter,
)
from ..structure.model import StructureState, UserStructure
from .cache import StageStore, settings_key

Progress = Callable[[str], None]

#: Settings of ``[model]`` that the contact reference does not read (the later stages do, or
#: none: the deck's path, whose contents the digest stands for).
NOT_READ_BY_THE_REFERENCE = ("bdf_path", "positions_m", "focus", "n_correlation_modes",
                             "correlate_positions", "identification", "flutter", "aero")

#: Settings of ``[model]`` that only the modes read (of the reference and of the rod model),
#: not the static solution the swarm is identified against.
MODE_SETTINGS = ("n_modes", "base_state", "normal_axis", "span_axis")


def _reference_settings(settings, without=()) -> dict:
    """The fields of the structure's settings that reach the reference's key, by name (and
    not those in ``without``)."""
    return {f.name: getattr(settings, f.name) for f in dataclasses.fields(settings)
            if f.name not in NOT_READ_BY_THE_REFERENCE and f.name not in without}


def position_label(position_m: float) -> str:
    """``"<mm> mm"`` of a position [m] (the stages' labels; ten significant digits)."""
    return f"{1e3 * float(position_m):.10g} mm"


def stage_keys(settings, deck_sha256: str) -> dict[str, str]:
    """The cache key of every stage of a structure run (see the module notes).

    Parameters
    ----------
    settings : StructureSettings
    deck_sha256 : str
        :func:`telewing.io.structure_files.deck_digest` of the deck.

    Returns
    -------
    dict of str to str
        ``reference``, ``identification``, ``state <p> mm``, ``check <p> mm`` (positions after
        the first, with ``correlate_positions``) and ``flutter <p> mm`` (with
        ``[model.aero]``) and ``reference flutter <p> mm`` (with both) per position.
    """
    p0 = float(settings.positions_m[0])
    reference = settings_key("structure reference", deck_sha256, _reference_settings(settings),
                             p0)
    identification = settings_key("structure identification", deck_sha256,
                                  _reference_settings(settings, MODE_SETTINGS), p0,
                                  settings.identification, settings.focus)
    keys = {"reference": reference, "identification": identification}
    for p in settings.positions_m:
        state = settings_key("structure state", identification, reference, float(p))
        keys[f"state {position_label(p)}"] = state
        if settings.correlate_positions and float(p) != p0:
            keys[f"check {position_label(p)}"] = settings_key(
                "structure check", deck_sha256, _reference_settings(settings), float(p), state,
                settings.n_correlation_modes)
        if settings.aero is not None:
            keys[f"flutter {position_label(p)}"] = settings_key(
                "structure flutter", state, settings.aero, settings.flutter)
            if settings.correlate_positions:
                contact = (reference if float(p) == p0
                           else keys[f"check {position_label(p)}"])
                keys[f"reference flutter {position_label(p)}"] = settings_key(
                    "structure reference flutter", contact, settings.aero, settings.flutter)
    return keys


def run_key(settings, deck_sha256: str) -> dict:
    """What identifies a structure run as a whole (the manifest's configuration key,
    :func:`telewing.study.outputs.config_key`): every setting but the deck's path, and the
    deck digest."""
    return {"kind": "user structure", "deck_sha256": deck_sha256,
            "settings": {f.name: getattr(settings, f.name) for f in dataclasses.fields(settings)
                         if f.name != "bdf_path"}}


@dataclass(frozen=True, eq=False)
class StructureRun:
    """A structure run: the chain's result and how each stage was obtained.

    Attributes
    ----------
    result : ChainResult
    state0 : StructureState
        The structure at the first position (its couplings carry the contact state).
    deck_sha256 : str
    keys : dict of str to str
        :func:`stage_keys`.
    reused : dict of str to bool
        Per stage label (``reference``, ``identification``, ``state <p> mm``,
        ``check <p> mm``, ``flutter <p> mm``, ``reference flutter <p> mm``): loaded from the
        cache.
    wall_s : dict of str to float
        Wall time of each stage in this run [s].
    resumed_at : int or None
        The swarm iteration the identification continued from (None: not resumed).
    """

    result: ChainResult
    state0: StructureState
    deck_sha256: str
    keys: dict = field(default_factory=dict)
    reused: dict = field(default_factory=dict)
    wall_s: dict = field(default_factory=dict)
    resumed_at: int | None = None


def _resumable_identification(state0, reference, store: StageStore, key: str, say: Progress,
                              callback, resumed: list):
    """The swarm, checkpointed after every iteration under the identification's key; started
    from the stored checkpoint when it belongs to the same swarm (settings and box)."""
    settings = state0.structure.settings.identification
    start = store.load_checkpoint("identification", key)
    n_it = settings.pso.n_iterations
    if isinstance(start, SwarmState) and start.fits(settings.pso,
                                                    *settings.bounds.search_box()):
        say(f"identification: resuming the swarm at iteration {start.iteration}/{n_it}")
        resumed.append(start.iteration)
    else:
        start = None
    return identify_structure(
        state0, reference, callback=callback, start=start,
        on_state=lambda s: store.save_checkpoint("identification", key, s))


def run_structure_chain(structure: UserStructure, run_dir, deck_sha256: str, *,
                        progress: Progress | None = None,
                        callback: Callable | None = None) -> StructureRun:
    """Run (or resume) the chain of a user's structure in ``run_dir`` (see the module notes).

    Parameters
    ----------
    structure : UserStructure
    run_dir : path
        The run folder; the cache is ``run_dir/cache``. Its ``summary.json`` is removed first
        (a run folder with one is a finished run, as the study's).
    deck_sha256 : str
        :func:`telewing.io.structure_files.deck_digest` of the settings' deck.
    progress : callable, optional
        ``progress(message)``: one line per stage (reused or done, with its time) and on a
        resumed swarm.
    callback : callable, optional
        The swarm's ``callback(iteration, best_fitness, best_parameters)`` after every
        iteration it computes.

    Returns
    -------
    StructureRun
        ``result`` equals :func:`telewing.structure.chain.run_chain`'s for the same structure.
    """
    say = progress or (lambda message: None)
    store = StageStore.create(run_dir, report=say)
    (Path(run_dir) / "summary.json").unlink(missing_ok=True)  # not complete until rewritten
    s = structure.settings
    keys = stage_keys(s, deck_sha256)
    reused: dict[str, bool] = {}
    wall: dict[str, float] = {}

    def stage(label: str, name: str, compute, describe=None):
        t0 = time.perf_counter()
        value, hit = store.get_or_compute(name, keys[label], compute)
        wall[label] = time.perf_counter() - t0
        reused[label] = hit
        text = f": {describe(value)}" if describe is not None else ""
        say(f"{label}: {'reused' if hit else 'done'}{text} ({wall[label]:.1f} s)")
        return value

    p0 = s.positions_m[0]
    state0 = structure.at_position(p0)
    states_at: dict[float, StructureState] = {p0: state0}

    def at(p: float) -> StructureState:
        if p not in states_at:
            states_at[p] = structure.at_position(p)
        return states_at[p]

    if not store.has("reference", keys["reference"]):
        say(f"reference: contact static solve and {s.n_modes} modes at "
            f"{position_label(p0)} ({structure.dofmap.n_dofs} DOFs)")
    reference = stage("reference", "reference", lambda: contact_reference(state0),
                      lambda r: "closed contact points " + " / ".join(
                          str(int(i.closed.sum())) for i in r.static.interfaces))
    pso = s.identification.pso
    if not store.has("identification", keys["identification"]):
        say(f"identification: swarm of {pso.n_particles} x {pso.n_iterations}")
    resumed: list[int] = []
    ident = stage("identification", "identification", lambda: _resumable_identification(
        state0, reference, store, keys["identification"], say, callback, resumed),
        lambda r: f"F = {r.fitness:.9f}")
    store.drop_checkpoint("identification", keys["identification"])  # its result is stored

    states, flutter, checks, contact = [], [], [], []
    for p in s.positions_m:
        label = position_label(p)
        eq = stage(f"state {label}", "state", lambda p=p: equivalent_solution(
            at(p), ident.parameters), lambda e: f"{e.n_rods} rods, f1..3 = " + ", ".join(
            f"{f:.3f}" for f in e.modes.frequencies_hz[:3]) + " Hz")
        states.append(eq)
        if f"check {label}" in keys:
            checks.append(stage(f"check {label}", "check",
                                lambda p=p, eq=eq: check_position(at(p), eq), _check_text))
        if s.aero is not None:
            flutter.append(stage(f"flutter {label}", "flutter",
                                 lambda p=p, eq=eq: position_flutter(at(p), eq),
                                 _flutter_text))
        if f"reference flutter {label}" in keys:
            modes = reference.modes if p == p0 else checks[-1].reference_modes
            contact.append(stage(f"reference flutter {label}", "flutter",
                                 lambda p=p, modes=modes: reference_flutter(at(p), modes),
                                 _flutter_text))
    t0 = time.perf_counter()
    result = chain_result(state0, reference, ident, states, flutter, checks, contact)
    wall["correlation"] = time.perf_counter() - t0
    return StructureRun(result, state0, deck_sha256, keys, reused, wall,
                        resumed[0] if resumed else None)


def _check_text(check) -> str:
    s = check.correlation.summary()
    bounds = "all hold" if not check.misses else "missed: " + "; ".join(check.misses)
    return (f"against the contact reference there: static error "
            f"{s['max_static_error_percent']:.3g} %, frequency errors up to "
            f"{s['max_abs_frequency_error_percent']:.3g} %, paired MAC >= "
            f"{s['min_paired_mac']:.4f}; accuracy bounds {bounds}")


def _flutter_text(fl) -> str:
    p = fl.points
    if not p.has_flutter:
        return f"no flutter below {p.max_speed_mps:g} m/s"
    return (f"flutter {p.flutter_speed_mps:.1f} m/s, Mach {p.flutter_mach:.3f}, "
            f"{p.flutter_frequency_hz:.2f} Hz")

