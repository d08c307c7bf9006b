"""An interrupted swarm resumes at its last completed iteration (issue 15).

The small setting of tests/study/test_study.py (coarsened mesh, 8 x 6 swarm) with one morph
state and one flight condition: the identification is interrupted at iteration 3 (Ctrl-C from
the progress callback), the study is run again in the same folder and gives exactly the result
of an uninterrupted run in another folder.
"""

import shutil

import numpy as np
import pytest

from telewing.config import load_config
from telewing.study import run_study
from telewing.study.cache import StageStore
from telewing.study.runner import stage_keys

SMALL = """
[mesh]
shell_element_size_mm = 80
span_element_size_mm = 80
actuator_element_size_mm = 30
middle_element_size_mm = 25
middle_span_element_size_mm = 90

[identification]
n_particles = 8
n_iterations = 6

[modes]
n_modes = 10

[flutter]
n_speeds = 40

[study]
extensions_mm = [1000]
aoa_sweep_deg = []
altitude_sweep_km = []
"""


def _iterations(messages):
    return [int(m.split()[2].split("/")[0]) for m in messages
            if m.startswith("identification: iteration ")]


def test_interrupted_swarm_resumes_and_equals_the_uninterrupted_run(tmp_path):
    cfg = tmp_path / "small.toml"
    cfg.write_text(SMALL)
    config = load_config(cfg)
    key = stage_keys(config)["identification"]
    run = tmp_path / "interrupted"
    first = []

    def stop_at_iteration_3(message):
        first.append(message)
        if message.startswith("identification: iteration 3/"):
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_study(config, run, progress=stop_at_iteration_3)
    store = StageStore(run / "cache")
    assert _iterations(first) == [1, 2, 3]
    assert not store.has("identification", key)
    state = store.load_checkpoint("identification", key)
    assert state.iteration == 3 and state.history_best.shape == (3,)

    # the uninterrupted run in another folder, from the same mesh and reference
    whole_dir = tmp_path / "whole"
    (whole_dir / "cache").mkdir(parents=True)
    for stage in ("mesh", "reference"):
        for p in (run / "cache").glob(f"{stage}-*.pkl"):
            shutil.copy2(p, whole_dir / "cache" / p.name)
    whole = run_study(config, whole_dir)
    assert whole.reused["reference"] and not whole.reused["identification"]
    assert not StageStore(whole_dir / "cache").checkpoint_path("identification", key).exists()

    again = []
    resumed = run_study(config, run, progress=again.append)
    assert "identification: resuming the swarm at iteration 3/6" in again
    assert _iterations(again) == [4, 5, 6]  # the first three iterations are not rerun
    assert resumed.reused["mesh"] and resumed.reused["reference"]
    assert not resumed.reused["identification"]
    assert store.has("identification", key)
    assert not store.checkpoint_path("identification", key).exists()  # dropped once stored
    assert not list(run.rglob("*.tmp"))

    a, b = resumed.identification, whole.identification
    assert a.parameters == b.parameters
    # the fitness values to round-off: ``whole`` computes the same sets again, and MKL's
    # threaded kernels need not sum in the same order twice (2e-11 seen on a loaded machine
    # in the structure run's resume test); the first three are the checkpoint's, exactly
    assert a.fitness == pytest.approx(b.fitness, rel=1e-9)
    np.testing.assert_allclose(a.history_best, b.history_best, rtol=1e-9)
    assert a.n_evaluations == b.n_evaluations == 8 * 6
    np.testing.assert_array_equal(a.history_best[:3], state.history_best)
    # after the swarm the modes come from ARPACK (random start vector): equal to its tolerance
    assert [p.points.flutter_speed_mps for p in resumed.points] == pytest.approx(
        [p.points.flutter_speed_mps for p in whole.points], rel=1e-9)

    # a third run reuses the stored identification and says nothing of a swarm to resume
    third = []
    assert run_study(config, run, progress=third.append).reused["identification"]
    assert not any("resuming" in m for m in third)
