"""The whole study: settings -> flutter boundaries of every morph state (issue 7).

:func:`run_study` runs the stages of :mod:`telewing.study.stages` in order, stores every result
in the run folder's cache (:class:`~telewing.study.cache.StageStore`) under a key derived from
the settings object the stage takes (:mod:`telewing.study.settings`), the keys of the stages
whose results it reads and its own arguments, and reuses what is still valid:

    mesh            key(WingSettings)
    reference       key(mesh, ReferenceSettings)
    identification  key(reference, IdentificationStageSettings)        (the swarm)
    state(e)        key(identification, e, StateSettings)
    check(e)        key(identification, e, CheckSettings)
    aero(e)         key(state(e), AeroSettings)
    point(e, h, a)  key(aero(e), PointSettings, altitude, angle of attack)

so a changed flutter setting recomputes at most the states' aerodynamic set-ups and the flutter
points (never the swarm), a changed extension list only the new states, and an interrupted run
(Ctrl-C, a killed process) starts again where it stopped: each finished state and sweep point
was written atomically as soon as it finished. A state's flutter basis (its modes at the spline
points, with the structural damping) is not part of its key: it is rebuilt from the stored modes
for the current ``[flutter]`` settings (:func:`telewing.study.stages.with_flutter_basis`).

Parallel execution: the morph states, their aerodynamic set-ups (the spline, once per state)
and the sweep points are tasks sent to an executor —
in-process (``workers=1``), a :class:`concurrent.futures.ProcessPoolExecutor` (``workers > 1``)
or a Dask distributed cluster (``scheduler="tcp://host:8786"``, through
``distributed.Client.get_executor``; optional dependency ``telewing[dask]``). A state's points
are submitted as soon as the state is done. Tasks receive and return plain pickles
(:func:`telewing.study.cache.dumps`); only the calling process writes files.

The mesh, the contact reference, the identification and the per-state contact checks are
single tasks. They run in the calling process (``isolate="never"``, the default); with
``isolate="always"`` the last three each run in a child process of their own
(:mod:`telewing.study.isolated`), which returns all of its memory when it ends
(docs/study.md, "Parallel execution"). Computation does not print: progress is reported
through ``progress(message)``.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from functools import partial
from pathlib import Path

from .. import __version__
from ..config import Config
from ..equivalence.correlation import ModeTranslations
from ..equivalence.pso import SwarmState
from ..fem.dofs import build_dof_map
from ..geometry.model import WingMesh
from .cache import StageStore, dumps, loads, settings_key
from .flutter_stage import FlutterPointResult, flutter_point, state_aerodynamics
from .isolated import isolation_wanted, run_stage
from .reference_flutter import ReferenceFlutterSettings, reference_flutter_point
from .settings import (
    AeroSettings,
    BasisSettings,
    CheckSettings,
    IdentificationStageSettings,
    PointSettings,
    ReferenceSettings,
    StateSettings,
)
from .stages import (
    IdentificationStageResult,
    ReferenceResult,
    StateResult,
    identification_stage,
    mesh_stage,
    reference_stage,
    state_stage,
    with_flutter_basis,
)

Progress = Callable[[str], None]


@dataclass(frozen=True)
class StudyResult:
    """Everything a study computed (or reused), in SI units.

    Attributes
    ----------
    config : Config
    run_dir : Path
    wing : WingMesh
    reference : ReferenceResult
    identification : IdentificationStageResult
    states : tuple of StateResult
        One per ``config.study.extensions_m``, in that order.
    points : tuple of FlutterPointResult
        One per (extension, condition), extensions outer, ``config.study.conditions()`` inner.
    reused : dict of str to bool
        Per stage (``mesh``, ``reference``, ``identification``, ``state <e mm>``, ``aero
        <e mm>`` (when a point of the state was computed), ``point <key>``): whether it was
        loaded from the cache.
    point_keys : tuple of str
        Cache key of each point (same order as ``points``).
    wall_s : dict of str to float
        Wall time of each stage in this run [s] (near zero for reused ones).
    version : str
    state_checks : tuple of StateCorrelation or None
        Per extension: the state's rod model against its own contact reference
        (:mod:`telewing.equivalence.states`); None at the identified extension and when
        ``[study] correlate_states`` is off.
    reference_points : tuple of FlutterPointResult or None
        Per extension: the flutter point of the contact reference's own modes at the
        reference flight condition (:mod:`telewing.study.reference_flutter`); empty when
        ``[study] correlate_states`` is off.
    """

    config: Config
    run_dir: Path
    wing: WingMesh
    reference: ReferenceResult
    identification: IdentificationStageResult
    states: tuple[StateResult, ...]
    points: tuple[FlutterPointResult, ...]
    reused: dict = field(default_factory=dict)
    point_keys: tuple[str, ...] = ()
    wall_s: dict = field(default_factory=dict)
    version: str = __version__
    state_checks: tuple = ()
    reference_points: tuple = ()

    def state(self, extension_m: float) -> StateResult:
        for s in self.states:
            if abs(s.extension_m - extension_m) < 1e-9:
                return s
        raise KeyError(f"no state at extension {extension_m} m")


# ------------------------------------------------------------------------------- executors


class _InlineExecutor(Executor):
    """Runs each task at submission, in the calling process (``workers=1``)."""

    def submit(self, fn, /, *args, **kwargs):
        future: Future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # noqa: BLE001 - delivered through the future
            if isinstance(exc, KeyboardInterrupt):
                raise
            future.set_exception(exc)
        return future


def _limit_threads() -> None:
    """Worker initializer: one BLAS / MKL thread per worker process (workers share the cores)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover
        return
    threadpool_limits(1)


@contextmanager
def study_executor(workers: int = 1, scheduler: str | None = None):
    """The executor of the state and point tasks.

    Parameters
    ----------
    workers : int
        Processes on this machine (1: in the calling process).
    scheduler : str, optional
        Address of a Dask distributed scheduler; overrides ``workers``.

    Raises
    ------
    RuntimeError
        If ``scheduler`` is given but dask.distributed is not installed or cannot connect.
    """
    if scheduler:
        try:
            from distributed import Client
        except ImportError as exc:
            raise RuntimeError("--scheduler needs dask.distributed: pip install "
                               "'telewing[dask]'") from exc
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as exc:
            raise RuntimeError(f"cannot connect to the Dask scheduler {scheduler}: {exc}") \
                from exc
        try:
            yield client.get_executor(pure=False)
        finally:
            client.close()
        return
    if workers <= 1:
        yield _InlineExecutor()
        return
    pool = ProcessPoolExecutor(max_workers=workers, initializer=_limit_threads)
    try:
        yield pool
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


# ----------------------------------------------------------------------------------- tasks


def _state_task(payload: bytes) -> bytes:
    wing_payload, extension_m, parameters, settings = loads(payload)
    return dumps(state_stage(loads(wing_payload), extension_m, parameters, settings))


def _aero_task(payload: bytes) -> bytes:
    basis, planform, settings = loads(payload)
    return dumps(state_aerodynamics(basis, planform, settings))


def _point_task(payload: bytes) -> bytes:
    basis, planform, altitude_m, aoa_rad, settings, extension_m, aero = loads(payload)
    return dumps(flutter_point(basis, planform, altitude_m, aoa_rad, settings, extension_m,
                               aero))


# The single heavy tasks, ``task(payload, say) -> result``: run in this process or in a child
# (:func:`telewing.study.isolated.run_isolated`; ``telewing identify`` runs them too).


def reference_task(payload, say):
    """:func:`~telewing.study.stages.reference_stage` of ``payload = (wing, settings)``."""
    wing, settings = payload
    return reference_stage(wing, settings)


def identification_task(payload, say):
    """The resumable identification of ``payload = (wing, reference, settings, folder, key)``:
    the swarm's checkpoints go to the cache folder ``folder`` under ``key``, its progress to
    ``say``."""
    wing, reference, settings, folder, key = payload
    return _resumable_identification(wing, reference, settings, StageStore(folder, say), key,
                                     say)


def check_task(payload, say):
    """:func:`check_state` of ``payload = (wing, extension_m, parameters, settings, state)``
    (``state`` may be None)."""
    return check_state(*payload)


# ---------------------------------------------------------------------------------- driver


def stage_keys(config: Config) -> dict[str, str]:
    """Cache keys of the mesh, reference and identification stages of a configuration."""
    mesh = settings_key("mesh", config.wing_settings())
    reference = settings_key("reference", mesh, ReferenceSettings.of(config))
    identification = settings_key("identification", reference,
                                  IdentificationStageSettings.of(config))
    return {"mesh": mesh, "reference": reference, "identification": identification}


def state_key(config: Config, identification_key: str, extension_m: float) -> str:
    """Key of the morph state at ``extension_m`` [m] (its modes; not its flutter basis, which
    is rebuilt from them for the current flutter settings)."""
    return settings_key("state", identification_key, float(extension_m),
                        StateSettings.of(config))


def check_key(config: Config, identification_key: str, extension_m: float) -> str:
    """Key of the correlation of the state at ``extension_m`` [m] with its own contact
    reference (:func:`telewing.equivalence.states.correlate_state`)."""
    return settings_key("check", identification_key, float(extension_m),
                        CheckSettings.of(config))


def check_state(wing: WingMesh, extension_m: float, parameters, settings: CheckSettings,
                state: StateResult | None = None):
    """The rod model of the state at ``extension_m`` [m] against that state's contact
    reference (a :class:`~telewing.equivalence.states.StateCorrelation`).

    ``state``: the study's morph state at this extension (same parameters and settings); its
    stored modes and classes are correlated instead of solving the rod model's modes again.
    """
    from ..equivalence.correlation import ModeTranslations
    from ..equivalence.states import correlate_state

    st = settings.state
    stored = {} if state is None else {
        "eq_modes": ModeTranslations(state.frequencies_hz, state.mode_shapes_m),
        "eq_classes": state.classes}
    return correlate_state(
        wing, extension_m, parameters, st.supports,
        n_modes=settings.n_correlation_modes, modes_computed=st.n_modes,
        base_state=settings.base_state, pressure_pa=settings.pressure_pa,
        area_m2=st.area_m2, wing_side_move=st.wing_side_move, measure=settings.fitness,
        keep_reference_modes=settings.keep_reference_modes, **stored)


def aero_key(config: Config, state_key_: str) -> str:
    """Key of a state's aerodynamic set-up (panels, spline, piston theory)."""
    return settings_key("aero", state_key_, AeroSettings.of(config.flutter))


def point_key(config: Config, state_key_: str, altitude_m: float, aoa_rad: float) -> str:
    """Key of the flutter point of a state at altitude ``altitude_m`` [m] and angle of attack
    ``aoa_rad`` [rad] (it reads the state's aerodynamic set-up: :func:`aero_key`)."""
    return settings_key("point", aero_key(config, state_key_), PointSettings.of(config.flutter),
                        float(altitude_m), float(aoa_rad))


def flutter_state(state: StateResult, wing: WingMesh, config: Config) -> StateResult:
    """A morph state (computed or from the cache) with its flutter basis rebuilt for
    ``config.flutter`` (:func:`telewing.study.stages.with_flutter_basis`).

    Raises
    ------
    RuntimeError
        If the state has fewer modes than ``[flutter] n_modes``.
    """
    if state.frequencies_hz.size < config.flutter.n_modes:
        raise RuntimeError(f"extension {1e3 * state.extension_m:g} mm: only "
                           f"{state.frequencies_hz.size} modes converged, the flutter stage "
                           f"needs {config.flutter.n_modes}")
    return with_flutter_basis(state, wing, BasisSettings.of(config.flutter))


def _timed(wall: dict, name: str, fn):
    t0 = time.perf_counter()
    out = fn()
    wall[name] = time.perf_counter() - t0
    return out


def run_study(config: Config, run_dir, *, workers: int = 1, scheduler: str | None = None,
              progress: Progress | None = None, isolate: str = "never") -> StudyResult:
    """Run (or resume) the whole study in ``run_dir``.

    Parameters
    ----------
    config : Config
    run_dir : path
        Run folder (created); the cache lives in ``run_dir/cache``.
    workers : int
        Worker processes for the states and sweep points (1: in this process).
    scheduler : str, optional
        Dask distributed scheduler address (see :func:`study_executor`).
    progress : callable, optional
        ``progress(message)`` for every stage, swarm iteration block, state and point.
    isolate : {"never", "always"}
        Whether the contact reference, the identification and each per-state check run in a
        child process of their own (``always``). The results are the same.

    Returns
    -------
    StudyResult

    Raises
    ------
    ValueError
        If ``isolate`` is not one of the two choices.
    """
    say = progress or (lambda message: None)
    apart = isolation_wanted(isolate)  # a bad choice fails before anything runs
    run_dir = Path(run_dir)
    store = StageStore.create(run_dir, report=say)  # an unusable cache file: one line
    (run_dir / "summary.json").unlink(missing_ok=True)  # not complete until rewritten
    keys = stage_keys(config)
    reused: dict[str, bool] = {}
    wall: dict[str, float] = {}

    def stage(name, compute):
        value, hit = _timed(wall, name, lambda: store.get_or_compute(name, keys[name], compute))
        reused[name] = hit
        say(f"{name}: {'reused' if hit else 'done'} ({wall[name]:.1f} s)")
        return value

    say("mesh: meshing the wing" if not store.has("mesh", keys["mesh"]) else "mesh: cached")
    wing = stage("mesh", lambda: mesh_stage(config.wing_settings()))
    n_nodes = wing.mesh.nodes_m.shape[0]
    say(f"mesh: {n_nodes} nodes" + (
        "; the reference, the identification and the state checks run in child processes "
        "(their solvers' memory is returned when each ends)" if apart else ""))

    heavy = partial(run_stage, say=say, isolated=apart)

    say("reference: contact static solve and modes at "
        f"e = {1e3 * config.geometry.extension_min_m:g} mm")
    reference = stage("reference", lambda: heavy(
        "reference", reference_task, (wing, ReferenceSettings.of(config))))

    say(f"identification: swarm of {config.identification.n_particles} x "
        f"{config.identification.n_iterations}")
    ident = stage("identification", lambda: heavy(
        "identification", identification_task,
        (wing, reference, IdentificationStageSettings.of(config), store.folder,
         keys["identification"])))
    store.drop_checkpoint("identification", keys["identification"])  # its result is stored
    ident = replace(ident, reference_state=flutter_state(ident.reference_state, wing, config))

    t_sweep = time.perf_counter()
    tasks, wanted = _sweep_tasks(config, keys["identification"], wing, ident)
    for i, e in enumerate(config.study.extensions_m):  # the identification's state is stored
        task = tasks[("state", (i,))]
        if abs(e - ident.reference_state.extension_m) < 1e-12 and not store.has("state", task.key):
            store.save("state", task.key, ident.reference_state)
    n_points = sum(1 for stage, _ in tasks if stage == "point")
    done: dict = {}

    def finished(task: _Task, value, hit: bool):
        reused[task.label] = hit
        if task.stage == "state":
            value = flutter_state(value, wing, config)
            say(f"state e = {1e3 * value.extension_m:g} mm: {'reused' if hit else 'done'}, f1..3 = "
                f"{', '.join(f'{f:.3f}' for f in value.frequencies_hz[:3])} Hz "
                f"({value.seconds:.1f} s)")
        elif task.stage == "point" and not hit:
            v = value.points.flutter_speed_mps
            text = (f"no flutter below {value.points.max_speed_mps:.0f} m/s" if v is None
                    else f"flutter {v:.1f} m/s, {value.points.flutter_frequency_hz:.2f} Hz")
            n_done = 1 + sum(1 for (stage, _) in done if stage == "point")
            say(f"point {n_done}/{n_points}: e = {1e3 * value.extension_m:g} mm, "
                f"{value.altitude_m / 1e3:g} km, {value.aoa_rad * 57.29577951308232:g} "
                f"deg: {text}")
        return value

    with study_executor(workers, scheduler) as executor:
        run_tasks(tasks, wanted, store, executor, finished, done)
    wall["sweep"] = time.perf_counter() - t_sweep
    states = [done[("state", (i,))] for i in range(len(config.study.extensions_m))]
    checks = _state_checks(config, store, keys["identification"], wing, ident, states, reused,
                           wall, say, heavy)
    reference_points = _reference_points(config, store, keys, wing, reference, checks, reused,
                                         wall, say)
    points = [ref for ref in wanted if ref[0] == "point"]
    return StudyResult(
        config=config, run_dir=run_dir, wing=wing, reference=reference, identification=ident,
        states=tuple(states), points=tuple(done[ref] for ref in points), reused=reused,
        point_keys=tuple(tasks[ref].key for ref in points), wall_s=wall, state_checks=checks,
        reference_points=reference_points)


# ------------------------------------------------------------------------------ the sweep


@dataclass(frozen=True)
class _Task:
    """One cached task of the sweep.

    Attributes
    ----------
    stage : {"state", "aero", "point"}
    index : tuple of int
        ``(i,)`` for extension i, ``(i, j)`` for its flight condition j.
    key : str
        Cache key (:func:`state_key`, :func:`aero_key`, :func:`point_key`).
    label : str
        Its entry in :attr:`StudyResult.reused`.
    needs : tuple of (stage, index)
        The tasks whose results it reads.
    worker : callable
        ``worker(payload: bytes) -> bytes``, run in a worker process.
    payload : callable
        ``payload(done) -> bytes`` from the finished results ``done`` of ``needs``.
    """

    stage: str
    index: tuple
    key: str
    label: str
    needs: tuple
    worker: Callable[[bytes], bytes]
    payload: Callable[[dict], bytes]


def _sweep_tasks(config: Config, identification_key: str, wing: WingMesh,
                 ident: IdentificationStageResult):
    """The sweep as declared tasks: every state (its modes), every state's aerodynamic
    set-up, every (state, flight condition) point. Returns ``(tasks, wanted)``: the tasks by
    ``(stage, index)`` and the ones the study's result holds (states, then points, in order)."""
    extensions, conditions = config.study.extensions_m, config.study.conditions()
    state_settings = StateSettings.of(config)
    aero_settings = AeroSettings.of(config.flutter)
    point_settings = PointSettings.of(config.flutter)
    wing_payload: list[bytes] = []

    def state_payload(e):
        def build(done):
            if not wing_payload:
                wing_payload.append(dumps(wing))
            return dumps((wing_payload[0], e, ident.parameters, state_settings))
        return build

    def aero_payload(i):
        def build(done):
            s = done[("state", (i,))]
            return dumps((s.basis, s.planform, aero_settings))
        return build

    def point_payload(i, h, a):
        def build(done):
            s = done[("state", (i,))]
            return dumps((s.basis, s.planform, h, a, point_settings, s.extension_m,
                          done[("aero", (i,))]))
        return build

    tasks: dict[tuple, _Task] = {}
    wanted = []
    for i, e in enumerate(extensions):
        s_key = state_key(config, identification_key, e)
        a_key = aero_key(config, s_key)
        tasks[("state", (i,))] = _Task("state", (i,), s_key, f"state {1e3 * e:g}", (),
                                       _state_task, state_payload(e))
        tasks[("aero", (i,))] = _Task("aero", (i,), a_key, f"aero {1e3 * e:g}",
                                      (("state", (i,)),), _aero_task, aero_payload(i))
        wanted.append(("state", (i,)))
    for i in range(len(extensions)):
        s_key = tasks[("state", (i,))].key
        for j, (h, a) in enumerate(conditions):
            p_key = point_key(config, s_key, h, a)
            tasks[("point", (i, j))] = _Task(
                "point", (i, j), p_key, f"point {p_key}", (("state", (i,)), ("aero", (i,))),
                _point_task, point_payload(i, h, a))
            wanted.append(("point", (i, j)))
    return tasks, wanted


def run_tasks(tasks: Mapping, wanted, store: StageStore, executor: Executor,
              finished: Callable, done: dict) -> dict:
    """Run the ``wanted`` tasks of ``tasks`` (``(stage, index) -> _Task``), demand-driven.

    Each wanted task is read from the cache or, if missing, run once the tasks it needs are
    finished; a task that is needed only as an input (an aerodynamic set-up) is resolved only
    when a task that reads it must run. Tasks whose inputs are finished are submitted to
    ``executor`` together; every result is stored (atomically) as soon as it arrives, so an
    interrupted sweep resumes where it stopped. ``finished(task, value, reused)`` post-processes
    each result (progress, the state's flutter basis) and returns what ``done`` keeps.
    Returns ``done``: ``(stage, index) -> value``.
    """
    todo: list = []

    def demand(ref) -> None:
        if ref in done or ref in todo:
            return
        task = tasks[ref]
        cached = store.load(task.stage, task.key)
        if cached is not None:
            done[ref] = finished(task, cached, True)
            return
        todo.append(ref)
        for need in task.needs:
            demand(need)

    for ref in wanted:
        demand(ref)
    pending: dict[Future, tuple] = {}
    while todo or pending:
        ready = [ref for ref in todo if all(n in done for n in tasks[ref].needs)]
        for ref in ready:
            todo.remove(ref)
            pending[executor.submit(tasks[ref].worker, tasks[ref].payload(done))] = ref
        if not pending:
            raise RuntimeError(f"study: tasks wait for inputs that never come: {todo}")
        finished_now, _ = wait(list(pending), return_when=FIRST_COMPLETED)
        for future in finished_now:
            ref = pending.pop(future)
            task = tasks[ref]
            value = loads(future.result())
            store.save(task.stage, task.key, value)
            done[ref] = finished(task, value, False)
    return done


def _resumable_identification(wing: WingMesh, reference: ReferenceResult,
                              settings: IdentificationStageSettings, store: StageStore, key: str,
                              say: Progress) -> IdentificationStageResult:
    """The identification stage with the swarm checkpointed after every iteration under the
    stage's key: an interrupted swarm continues from its last completed iteration (the result
    equals the uninterrupted run's; docs/study.md)."""
    start = store.load_checkpoint("identification", key)
    swarm = settings.swarm
    n_it = swarm.pso.n_iterations if swarm is not None else 0
    if (swarm is not None and isinstance(start, SwarmState)
            and start.fits(swarm.pso, *swarm.bounds.search_box())):
        say(f"identification: resuming the swarm at iteration {start.iteration}/{n_it}")
    else:
        start = None

    def swarm_progress(iteration, best, params):
        if iteration == 1 or iteration % max(1, n_it // 10) == 0 or iteration == n_it:
            say(f"identification: iteration {iteration}/{n_it}, best F = {best:.8f} "
                f"(E {params.youngs_modulus_pa / 1e6:.6g} MPa, h {1e3 * params.gap_m:.4g} mm, "
                f"alpha {params.length_coefficient:.4g})")

    return identification_stage(
        wing, reference, settings, swarm_progress, start=start,
        on_state=lambda state: store.save_checkpoint("identification", key, state))


def _state_checks(config, store, identification_key, wing, ident, states, reused, wall, say,
                  heavy) -> tuple:
    """The correlation of every state but the identified one with its own contact reference
    (``[study] correlate_states``), one at a time (each is a contact solve: at the paper size
    about 9 GiB), each through ``heavy(name, task, payload)`` (in this process or a child),
    with the modes of that state from ``states`` (not solved again). None for the identified
    extension (its correlation is the identification's) and for every state when the check
    is off."""
    extensions = config.study.extensions_m
    if not config.study.correlate_states:
        return (None,) * len(extensions)
    t0 = time.perf_counter()
    out = []
    for e, state in zip(extensions, states, strict=True):
        if abs(e - ident.reference_state.extension_m) < 1e-12:
            out.append(None)
            continue
        name = f"check {1e3 * e:g}"
        value, hit = store.get_or_compute(
            "check", check_key(config, identification_key, e),
            lambda e=e, name=name, state=state: heavy(
                name, check_task, (wing, e, ident.parameters, CheckSettings.of(config), state)))
        reused[name] = hit
        verdict = "all bounds hold" if not value.misses else "; ".join(value.misses)
        say(f"{name} mm: {'reused' if hit else 'done'} against the contact reference there: "
            f"{verdict} ({value.seconds:.1f} s)")
        out.append(value)
    wall["state_checks"] = time.perf_counter() - t0
    return tuple(out)


def _reference_points(config, store, keys, wing, reference, checks, reused, wall,
                      say) -> tuple:
    """The flutter point of the contact reference's own modes at the reference flight condition
    at every extension (docs/study.md): the reference stage's modes at the identified
    extension, the state check's elsewhere. Empty when the checks are off; None for a check
    stored without the reference's modes. Each point is cached; it runs in this process
    (one spline solve and one speed sweep)."""
    if not config.study.correlate_states:
        return ()
    settings = ReferenceFlutterSettings.of(config)
    t0 = time.perf_counter()
    out = []
    for e, check in zip(config.study.extensions_m, checks, strict=True):
        model = wing.at_extension(e)
        if check is None:  # the identified extension: the reference stage's modes
            source = keys["reference"]

            def modes(model=model, phi=reference.modes):
                return ModeTranslations(phi.frequencies_hz,
                                        build_dof_map(model.mesh).translations(phi.phi))
        elif check.reference_modes is None:
            out.append(None)
            continue
        else:
            source = check_key(config, keys["identification"], e)

            def modes(check=check):
                return check.reference_modes
        name = f"reference flutter {1e3 * e:g}"
        t = time.perf_counter()
        value, hit = store.get_or_compute(
            "reference_point", settings_key("reference_point", source, float(e), settings),
            lambda model=model, modes=modes: reference_flutter_point(model, modes(), settings))
        reused[name] = hit
        v = value.points.flutter_speed_mps
        say(f"{name} mm: {'reused' if hit else 'done'}, on the contact reference's modes: "
            + (f"no flutter below {value.points.max_speed_mps:.0f} m/s" if v is None
               else f"{v:.1f} m/s") + f" ({time.perf_counter() - t:.1f} s)")
        out.append(value)
    wall["reference_points"] = time.perf_counter() - t0
    return tuple(out)
