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

The mesh, the contact reference and the identification run in the calling process (they are
single tasks). Computation does not print: progress is reported through ``progress(message)``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path

from .. import __version__
from ..config import Config
from ..equivalence.pso import SwarmState
from ..geometry.model import WingMesh
from .cache import StageStore, dumps, loads, settings_key
from .flutter_stage import FlutterPointResult, flutter_point, state_aerodynamics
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


def check_state(wing: WingMesh, extension_m: float, parameters, settings: CheckSettings):
    """The rod model of the state at ``extension_m`` [m] against that state's contact
    reference (a :class:`~telewing.equivalence.states.StateCorrelation`)."""
    from ..equivalence.states import correlate_state

    st = settings.state
    return correlate_state(
        wing, extension_m, parameters, st.supports,
        n_modes=settings.n_correlation_modes, modes_computed=st.n_modes,
        base_state=settings.base_state, pressure_pa=settings.pressure_pa,
        area_m2=st.area_m2, measure=settings.fitness)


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
              progress: Progress | None = None) -> StudyResult:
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

    Returns
    -------
    StudyResult
    """
    say = progress or (lambda message: None)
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
    say(f"mesh: {wing.mesh.nodes_m.shape[0]} nodes")
    say("reference: contact static solve and modes at "
        f"e = {1e3 * config.geometry.extension_min_m:g} mm")
    reference = stage("reference", lambda: reference_stage(wing, ReferenceSettings.of(config)))

    n_it = config.identification.n_iterations

    def swarm_progress(iteration, best, params):
        if iteration == 1 or iteration % max(1, n_it // 10) == 0 or iteration == n_it:
            say(f"identification: iteration {iteration}/{n_it}, best F = {best:.8f} "
                f"(E {params.youngs_modulus_pa / 1e6:.6g} MPa, h {1e3 * params.gap_m:.4g} mm, "
                f"alpha {params.length_coefficient:.4g})")

    say(f"identification: swarm of {config.identification.n_particles} x {n_it}")

    def identify_from_checkpoint():
        # the swarm is checkpointed after every iteration under the stage's key; an interrupted
        # swarm continues from its last completed iteration (docs/study.md)
        key = keys["identification"]
        start = store.load_checkpoint("identification", key)
        settings = IdentificationStageSettings.of(config)
        swarm = settings.swarm
        if (swarm is not None and isinstance(start, SwarmState)
                and start.fits(swarm.pso, *swarm.bounds.search_box())):
            say(f"identification: resuming the swarm at iteration {start.iteration}/{n_it}")
        else:
            start = None
        return identification_stage(
            wing, reference, settings, swarm_progress, start=start,
            on_state=lambda state: store.save_checkpoint("identification", key, state))

    ident = stage("identification", identify_from_checkpoint)
    store.drop_checkpoint("identification", keys["identification"])  # its result is stored
    ident = replace(ident, reference_state=flutter_state(ident.reference_state, wing, config))

    extensions = config.study.extensions_m
    conditions = config.study.conditions()
    s_keys = [state_key(config, keys["identification"], e) for e in extensions]
    states: dict[int, StateResult] = {}
    points: dict[tuple[int, int], FlutterPointResult] = {}
    a_keys = [aero_key(config, k) for k in s_keys]
    p_keys = {(i, j): point_key(config, s_keys[i], h, a)
              for i in range(len(extensions)) for j, (h, a) in enumerate(conditions)}
    n_points = len(p_keys)
    t_sweep = time.perf_counter()
    wing_payload = None
    with study_executor(workers, scheduler) as executor:
        pending: dict[Future, tuple] = {}

        aeros: dict[int, object] = {}

        def submit_points(i: int) -> None:
            s = states[i]
            todo = []
            for j in range(len(conditions)):
                cached = store.load("point", p_keys[(i, j)])
                if cached is not None:
                    points[(i, j)] = cached
                    reused[f"point {p_keys[(i, j)]}"] = True
                else:
                    todo.append(j)
            if not todo:
                return
            if i not in aeros:
                aeros[i] = store.load("aero", a_keys[i])
                reused[f"aero {1e3 * extensions[i]:g}"] = aeros[i] is not None
            if aeros[i] is None:  # the spline first, then the points
                payload = dumps((s.basis, s.planform, AeroSettings.of(config.flutter)))
                pending[executor.submit(_aero_task, payload)] = ("aero", i, None)
                return
            for j in todo:
                h, a = conditions[j]
                payload = dumps((s.basis, s.planform, h, a, PointSettings.of(config.flutter),
                                 s.extension_m, aeros[i]))
                pending[executor.submit(_point_task, payload)] = ("point", i, j)

        def finish_state(i: int, s: StateResult, hit: bool) -> None:
            s = states[i] = flutter_state(s, wing, config)
            reused[f"state {1e3 * extensions[i]:g}"] = hit
            say(f"state e = {1e3 * extensions[i]:g} mm: {'reused' if hit else 'done'}, "
                f"f1..3 = {', '.join(f'{f:.3f}' for f in s.frequencies_hz[:3])} Hz "
                f"({s.seconds:.1f} s)")
            submit_points(i)

        for i, e in enumerate(extensions):
            cached = store.load("state", s_keys[i])
            if cached is None and abs(e - ident.reference_state.extension_m) < 1e-12:
                cached = ident.reference_state
                store.save("state", s_keys[i], cached)
            if cached is not None:
                finish_state(i, cached, True)
                continue
            if wing_payload is None:
                wing_payload = dumps(wing)
            payload = dumps((wing_payload, e, ident.parameters, StateSettings.of(config)))
            pending[executor.submit(_state_task, payload)] = ("state", i, None)

        while pending:
            done, _ = wait(list(pending), return_when=FIRST_COMPLETED)
            for future in done:
                kind, i, j = pending.pop(future)
                value = loads(future.result())
                if kind == "state":
                    store.save("state", s_keys[i], value)
                    finish_state(i, value, False)
                elif kind == "aero":
                    store.save("aero", a_keys[i], value)
                    aeros[i] = value
                    reused[f"aero {1e3 * extensions[i]:g}"] = False
                    submit_points(i)
                else:
                    store.save("point", p_keys[(i, j)], value)
                    points[(i, j)] = value
                    reused[f"point {p_keys[(i, j)]}"] = False
                    v = value.points.flutter_speed_mps
                    text = ("no flutter below "
                            f"{value.points.max_speed_mps:.0f} m/s" if v is None
                            else f"flutter {v:.1f} m/s, {value.points.flutter_frequency_hz:.2f} Hz")
                    say(f"point {len(points)}/{n_points}: e = {1e3 * extensions[i]:g} mm, "
                        f"{value.altitude_m / 1e3:g} km, {value.aoa_rad * 57.29577951308232:g} "
                        f"deg: {text}")
    wall["sweep"] = time.perf_counter() - t_sweep
    checks = _state_checks(config, store, keys["identification"], wing, ident, reused, wall, say)
    order = sorted(points)
    return StudyResult(
        config=config, run_dir=run_dir, wing=wing, reference=reference, identification=ident,
        states=tuple(states[i] for i in range(len(extensions))),
        points=tuple(points[k] for k in order), reused=reused,
        point_keys=tuple(p_keys[k] for k in order), wall_s=wall, state_checks=checks)


def _state_checks(config, store, identification_key, wing, ident, reused, wall, say) -> tuple:
    """The correlation of every state but the identified one with its own contact reference
    (``[study] correlate_states``), one at a time in this process (each is a contact solve:
    at the paper size about 9 GiB). None for the identified extension (its correlation is the
    identification's) and for every state when the check is off."""
    extensions = config.study.extensions_m
    if not config.study.correlate_states:
        return (None,) * len(extensions)
    t0 = time.perf_counter()
    out = []
    for e in extensions:
        if abs(e - ident.reference_state.extension_m) < 1e-12:
            out.append(None)
            continue
        name = f"check {1e3 * e:g}"
        value, hit = store.get_or_compute(
            "check", check_key(config, identification_key, e),
            lambda e=e: check_state(wing, e, ident.parameters, CheckSettings.of(config)))
        reused[name] = hit
        verdict = "all bounds hold" if not value.misses else "; ".join(value.misses)
        say(f"{name} mm: {'reused' if hit else 'done'} against the contact reference there: "
            f"{verdict} ({value.seconds:.1f} s)")
        out.append(value)
    wall["state_checks"] = time.perf_counter() - t0
    return tuple(out)
