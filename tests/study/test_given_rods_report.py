"""A study with the rods given (``[identification] method = "given"``, docs/study.md): the
outputs call them the given rods, not identified ones, and draw no swarm convergence.

One small study: a coarsened wing, the published rods, the reference extension only, with the
per-state check and the figures.
"""

import json

import pytest

from small_wing import MESH
from telewing.config import config_from_dict
from telewing.study import run_study, write_outputs

CONFIG = {
    "mesh": MESH,
    "identification": {"method": "given"},
    "modes": {"n_modes": 10},
    "flutter": {"n_speeds": 40, "spline_max_points": 150},
    "study": {"extensions_mm": [1000], "aoa_sweep_deg": [], "altitude_sweep_km": []},
    "output": {"vtu": False, "nastran": False},
}


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    run = tmp_path_factory.mktemp("given")
    result = run_study(config_from_dict(CONFIG), run, workers=1)
    write_outputs(result)
    summary = json.loads((run / "summary.json").read_text())
    return run, summary, (run / "report.md").read_text()


def test_the_report_names_the_rods_given_and_draws_no_swarm(outputs):
    run, summary, report = outputs
    ident = summary["identification"]
    assert ident["method"] == "given" and ident["n_evaluations"] == 0
    assert (ident["youngs_modulus_mpa"], ident["gap_mm"], ident["length_coefficient"]) == \
        pytest.approx((7412.85, 0.25, 4.14))
    assert ('- Rods given in the configuration ([identification] method = "given"): '
            "E = 7412.85 MPa, h = 0.25 mm, alpha = 4.14") in report
    assert f"fitness F = {ident['fitness']:.9f} (relative_error) at the given set, no search." \
        in report
    assert "- Every criterion at the given set: " in report
    assert "Identified rods" not in report and "identified set" not in report
    (state,) = summary["states"]
    assert state["check"]["identified_here"]
    assert "The rods given in the configuration, correlated at each extension" in report
    assert "| 1000 (reference) |" in report and "(identified)" not in report
    assert (run / "static_maps.png").is_file() and (run / "mac.png").is_file()
    assert not (run / "pso_convergence.png").exists()
    assert "pso_convergence.png" not in report
    assert "pso_convergence.png" not in json.loads((run / "manifest.json").read_text())["files"]
