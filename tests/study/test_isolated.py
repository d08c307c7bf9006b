"""Heavy stages in child processes (telewing.study.isolated): results, progress lines and
errors come back; a child that dies is reported, not waited for."""

import os
import signal

import numpy as np
import pytest

from telewing.study.isolated import isolation_wanted, run_isolated


def _square(payload, say):
    say(f"squaring {payload['x'].size} values in process {os.getpid()}")
    return {"y": payload["x"] ** 2, "pid": os.getpid()}


def _fails(payload, say):
    say("about to fail")
    raise ValueError(f"bad payload {payload}")


def _dies(payload, say):
    say("about to be killed")
    os.kill(os.getpid(), signal.SIGKILL)


def test_result_and_progress_come_back_from_a_child():
    lines = []
    x = np.arange(1e5)
    out = run_isolated("square", _square, {"x": x}, lines.append)
    assert out["pid"] != os.getpid()
    np.testing.assert_array_equal(out["y"], x**2)
    assert lines == [f"squaring 100000 values in process {out['pid']}"]


def test_an_exception_in_the_child_is_raised_in_the_caller():
    lines = []
    with pytest.raises(ValueError, match="bad payload 7"):
        run_isolated("fails", _fails, 7, lines.append)
    assert lines == ["about to fail"]


def test_a_child_that_dies_is_reported_with_its_signal():
    with pytest.raises(RuntimeError, match=r"dies: its child process ended without a "
                                           r"result \(exit code -9"):
        run_isolated("dies", _dies, None, lambda line: None)


def test_a_child_that_dies_before_reading_a_large_payload_is_reported():
    """A target the child cannot import (a module only this process has): the child dies at
    start-up, before it reads its 8 MB payload. The caller reports it instead of blocking in
    the payload's write (which it did while the payload went with the process's arguments)."""
    import sys
    import threading
    import types

    module = types.ModuleType("telewing_test_only_here")
    exec("def target(payload, say):\n    return payload", module.__dict__)
    sys.modules[module.__name__] = module
    outcome = []

    def call():
        try:
            run_isolated("unimportable", module.target, np.zeros(1_000_000), outcome.append)
        except RuntimeError as exc:
            outcome.append(exc)

    try:
        caller = threading.Thread(target=call, daemon=True)
        caller.start()
        caller.join(timeout=120.0)
        assert not caller.is_alive(), "run_isolated still waits for a child that is gone"
    finally:
        del sys.modules[module.__name__]
    (error,) = outcome
    assert "unimportable: its child process ended without a result (exit code 1" in str(error)


def test_when_stages_are_isolated():
    assert isolation_wanted("always") and not isolation_wanted("never")
    with pytest.raises(ValueError, match="isolate must be one of never, always; got 'auto'"):
        isolation_wanted("auto")


def _parent_of_a_long_child(payload, say):
    """Runs in a child: starts a grandchild that would sleep for a minute, reports its pid,
    then dies outright (SIGKILL: no clean-up of its own)."""
    import threading

    def report_then_die():
        import time
        time.sleep(3.0)  # the grandchild is running by now
        os.kill(os.getpid(), signal.SIGKILL)

    threading.Thread(target=report_then_die, daemon=True).start()
    return run_isolated("long", _long, payload, say)


def _long(payload, say):
    import time
    say(str(os.getpid()))
    time.sleep(60.0)


def test_a_child_ends_when_its_parent_is_killed():
    import time
    pids = []
    with pytest.raises(RuntimeError, match="exit code -9"):
        run_isolated("parent", _parent_of_a_long_child, None, pids.append)
    grandchild = int(pids[0])
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline:
        try:
            os.kill(grandchild, 0)
        except ProcessLookupError:
            break
        time.sleep(0.2)
    else:
        os.kill(grandchild, signal.SIGKILL)
        pytest.fail("the orphaned child was still running 10 s after its parent was killed")
