"""Run one heavy stage in a child process, so that the memory its solvers keep goes with it.

A child process that ends returns all of its memory to the system, whatever the C libraries
(allocator pools, sparse-solver data) kept. The study can run its heavy stages (the contact
reference, the identification, each per-state check) in a child of its own
(``isolate="always"``). The default is ``"never"``: since every factorization releases all of
its PARDISO memory when closed (docs/fem.md, "Solvers"), a stage leaves no memory behind that
a child would return, and the paper-size study runs faster and no larger in one process
(docs/study.md, "Parallel execution" and "Performance at the paper size").

The child is started with the ``spawn`` method (a fresh interpreter: forking a process whose
MKL / OpenMP threads already run is not safe). It receives its input as a pickle through a
pipe (a child that dies before it has read it is reported too, not waited for), reports
progress lines back through a pipe and returns its result as a pickle; an exception raised in
the child is raised again in the caller, and a child that dies (killed by the system when
memory runs out) is reported as a :class:`RuntimeError` naming the stage and the exit code.
A child whose parent is gone (killed outright) ends itself within a second.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
from collections.abc import Callable

from .cache import dumps, loads

ISOLATE_CHOICES = ("never", "always")


def isolation_wanted(isolate: str) -> bool:
    """Whether the heavy stages run in child processes.

    Parameters
    ----------
    isolate : {"never", "always"}

    Raises
    ------
    ValueError
        If ``isolate`` is not one of :data:`ISOLATE_CHOICES`.
    """
    if isolate not in ISOLATE_CHOICES:
        raise ValueError(f"isolate must be one of {', '.join(ISOLATE_CHOICES)}; got {isolate!r}")
    return isolate == "always"


def _exit_with_parent(parent_pid: int, period_s: float = 1.0) -> None:
    """(Thread of the child.) End the child when its parent is gone: a parent killed outright
    (SIGKILL, the OOM killer) cannot stop it, and an orphan would compute on, holding its
    memory, for nothing."""
    while True:
        time.sleep(period_s)
        if os.getppid() != parent_pid:
            os._exit(1)


def _child(target: Callable, inbox, connection, parent_pid: int) -> None:
    """The child's side: read the payload from ``inbox``, run ``target(loads(payload), say)``
    and send back its result (as :func:`~telewing.study.cache.dumps` bytes: the meshes hold
    mapping proxies, which plain pickle refuses) or its error."""
    threading.Thread(target=_exit_with_parent, args=(parent_pid,), daemon=True).start()

    def say(message: str) -> None:
        connection.send(("progress", message))

    try:
        try:
            payload = inbox.recv_bytes()
        finally:
            inbox.close()
        result = dumps(target(loads(payload), say))
    except BaseException as exc:  # noqa: BLE001 - delivered to the parent
        try:
            connection.send(("error", exc))
        except Exception:  # noqa: BLE001 - an exception that cannot be pickled
            connection.send(("error", RuntimeError(f"{type(exc).__name__}: {exc}")))
    else:
        connection.send(("result", result))
    finally:
        connection.close()


def run_isolated(name: str, target: Callable, payload, say: Callable[[str], None]):
    """``target(payload, say)`` in a fresh child process; its return value.

    Parameters
    ----------
    name : str
        The stage, for the error message of a child that dies.
    target : callable
        A module-level function ``target(payload, say) -> result``; ``payload`` and the result
        must pickle, ``say(message)`` sends a progress line to the caller.
    payload
        The input of ``target``.
    say : callable
        ``say(message)`` in the caller, for every progress line of the child.

    Raises
    ------
    RuntimeError
        If the child ends without a result (killed, out of memory).
    BaseException
        What ``target`` raised in the child.
    """
    context = multiprocessing.get_context("spawn")
    receive, send = context.Pipe(duplex=False)
    inbox, outbox = context.Pipe(duplex=False)
    process = context.Process(target=_child, args=(target, inbox, send, os.getpid()),
                              name=f"telewing {name}")
    process.start()
    # The child holds the only other ends: its death ends recv() with EOFError and send_bytes()
    # with BrokenPipeError. The payload goes through a pipe of our own, not the process's
    # arguments: multiprocessing writes those from start() while it holds a reading end of that
    # pipe itself, so a child that died at start-up (a target it cannot import, the system out
    # of memory) would block start() for ever once they exceed the pipe's buffer.
    send.close()
    inbox.close()
    try:
        try:
            outbox.send_bytes(dumps(payload))
        except BrokenPipeError:
            pass  # the child is gone: recv() below says so
        finally:
            outbox.close()
        while True:
            try:
                kind, value = receive.recv()
            except EOFError:
                process.join()
                raise RuntimeError(
                    f"{name}: its child process ended without a result (exit code "
                    f"{process.exitcode}; a negative code is the signal that killed it, "
                    f"-9 usually the system running out of memory)") from None
            if kind == "progress":
                say(value)
                continue
            process.join()
            if kind == "error":
                raise value
            return loads(value)
    except BaseException:
        if process.is_alive():
            process.terminate()
        process.join()
        raise
    finally:
        receive.close()


def run_stage(name: str, task: Callable, payload, say: Callable[[str], None], *,
              isolated: bool):
    """``task(payload, say)``: in a child process (:func:`run_isolated`) when ``isolated``, else
    in this process; the same result either way."""
    return run_isolated(name, task, payload, say) if isolated else task(payload, say)
