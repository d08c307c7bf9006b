"""``[output] nastran95 = true``: the study writes the NASTRAN-95 deck of the reference state
and, with NASTRAN-95 installed, runs it and puts its flutter point beside telewing's in
summary.json and report.md (telewing.study.nastran95; docs/nastran.md, "The study's NASTRAN-95
deck").

One small study (module fixture): a coarsened wing, the published rods (no swarm), one
extension (the reference e = 1000 mm) at 20 km, 0 deg, the spline thinned to 144 points so
that NASTRAN-95's run (the exact modal reduction, 99 K-method loops about telewing's point)
takes seconds. NASTRAN-95's matched point must lie within check 3's 2 % of telewing's
(measured -0.03 % in speed and frequency), its modes of the reduction equal the flutter
basis's to its printed seven digits; a second write of the outputs reuses the cached run; without
the executable the deck is written, not run, and the run says so.
"""

import json

import pytest

from small_wing import MESH
from telewing.config import config_from_dict
from telewing.study import run_study, write_outputs

pytestmark = pytest.mark.optional("pynastran")

CONFIG = {
    "mesh": MESH,
    "identification": {"method": "given"},
    "modes": {"n_modes": 10},
    "flutter": {"n_speeds": 40, "spline_max_points": 150},
    "study": {"extensions_mm": [1000], "aoa_sweep_deg": [], "altitude_sweep_km": [],
              "correlate_states": False},
    "output": {"vtu": False, "figures": False, "nastran": False, "nastran95": True},
}
DECK = "nastran95/reference_e1000.dat"


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    run = tmp_path_factory.mktemp("study95")
    return run_study(config_from_dict(CONFIG), run, workers=1)


@pytest.fixture(scope="module")
def outputs(study):
    """The outputs with NASTRAN-95's run (its tests are marked ``optional("nastran95")``)."""
    messages = []
    write_outputs(study, progress=messages.append)
    summary = json.loads((study.run_dir / "summary.json").read_text())
    return summary, (study.run_dir / "report.md").read_text(), messages


@pytest.mark.optional("nastran95")
def test_nastran95_flutter_point_beside_telewings_in_the_summary(outputs):
    summary, _, messages = outputs
    n = summary["nastran95"]
    assert n["status"] == "flutter", n["message"]
    assert (n["structure"], n["deck"], n["n_loops"]) == ("modal", DECK, 99)
    (row,) = [r for r in summary["flutter"] if "reference" in r["sweeps"]]
    ours, theirs = n["telewing"], n["nastran95"]
    assert ours["flutter_speed_mps"] == row["flutter_speed_mps"]
    assert ours["flutter_frequency_hz"] == row["flutter_frequency_hz"]
    # check 3's tolerance: 2 % (docs/nastran.md)
    assert theirs["flutter_speed_mps"] == pytest.approx(row["flutter_speed_mps"], rel=0.02)
    assert theirs["flutter_frequency_hz"] == pytest.approx(row["flutter_frequency_hz"],
                                                           rel=0.02)
    assert n["speed_difference_percent"] == pytest.approx(
        100 * (row["flutter_speed_mps"] / theirs["flutter_speed_mps"] - 1), abs=1e-4)
    machs = n["k_method_machs"]
    assert machs[0] < theirs["flutter_mach"] < machs[-1]
    # the reduction is exact: NASTRAN-95's modes are the basis's to its printed digits
    assert n["max_mode_difference_percent"] < 2e-4
    assert len(n["nastran95_modes_hz"]) == len(n["telewing_modes_hz"]) == 10
    assert any(m.startswith("nastran95: running NASTRAN-95 on " + DECK) for m in messages)
    assert any(m.startswith("nastran95: done") for m in messages)


@pytest.mark.optional("nastran95")
def test_report_and_run_folder(study, outputs):
    summary, report, _ = outputs
    n = summary["nastran95"]
    assert "## NASTRAN-95: a second opinion on the reference point" in report
    assert (f"| NASTRAN-95 (K method, matched point) | "
            f"{n['nastran95']['flutter_speed_mps']:.1f} |") in report
    assert f"| telewing (flutter stage) | {n['telewing']['flutter_speed_mps']:.1f} |" in report
    assert f"| telewing / NASTRAN-95 - 1 [%] | {n['speed_difference_percent']:+.3f} |" in report
    files = json.loads((study.run_dir / "manifest.json").read_text())["files"]
    for suffix in (".dat", ".op4", ".out"):
        assert DECK.replace(".dat", suffix) in files
    assert "FLUTTER  SUMMARY" in (study.run_dir / DECK).with_suffix(".out").read_text()


@pytest.mark.optional("nastran95")
def test_a_second_write_reuses_the_cached_run(study, outputs):
    first = outputs[0]["nastran95"]
    messages = []
    write_outputs(study, progress=messages.append)
    again = json.loads((study.run_dir / "summary.json").read_text())["nastran95"]
    assert again["reused"] is True and first["reused"] is False
    assert again["nastran95"] == first["nastran95"]
    assert not any(m.startswith("nastran95: running") for m in messages)
    assert (study.run_dir / DECK).with_suffix(".out").is_file()


def test_without_the_executable_the_deck_is_written_not_run(study, tmp_path, monkeypatch,
                                                           capsys):
    from telewing.io.nastran.nastran95 import ENV_VARIABLE

    monkeypatch.setenv(ENV_VARIABLE, str(tmp_path / "nowhere"))
    out = tmp_path / "run"
    write_outputs(study, out)
    summary = json.loads((out / "summary.json").read_text())
    n = summary["nastran95"]
    assert n["status"] == "not run" and "not found" in n["message"]
    assert n["nastran95"]["flutter_speed_mps"] is None
    assert n["telewing"]["flutter_speed_mps"] is not None
    assert (out / DECK).is_file() and (out / DECK).with_suffix(".op4").is_file()
    assert not (out / DECK).with_suffix(".out").exists()
    warning = next(w for w in summary["warnings"] if w.startswith("NASTRAN-95 deck"))
    assert warning.startswith(f"NASTRAN-95 deck {DECK} written, not run: ")
    assert f"telewing: warning: {warning}" in capsys.readouterr().err
    assert "**Not compared**: the deck was written, NASTRAN-95 not run" in \
        (out / "report.md").read_text()
