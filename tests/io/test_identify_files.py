"""Correlation files of ``telewing identify``: mode numbers of the compared subsets, classes,
paired frequencies and the reference's base state."""

import csv
import io

import numpy as np

from telewing.equivalence.correlation import StaticErrorMap, correlate_modes
from telewing.equivalence.wing import Correlation
from telewing.io.identify_files import (
    correlation_record,
    frequencies_csv_text,
    mac_csv_text,
)


def _correlation():
    """Reference modes 1, 2, 4 against equivalent modes 1, 3, 6 (0-based 0, 2, 5), the last
    two crossed: reference mode 2 looks like equivalent mode 6 and mode 4 like mode 3."""
    e = np.eye(6)
    phi_ref = e[:, [0, 1, 2]]
    phi_eq = np.column_stack([e[:, 0], 0.2 * e[:, 1] + e[:, 2], e[:, 1] + 0.1 * e[:, 3]])
    f_ref = np.array([5.0, 40.0, 60.0])
    f_eq = np.array([4.5, 58.0, 42.0])
    modal = correlate_modes(f_ref, phi_ref, f_eq, phi_eq)
    z = np.zeros(3)
    return Correlation(
        focus_nodes=np.arange(2), u_reference=z, u_equivalent=z, fitness=1.0,
        static=StaticErrorMap(np.zeros(2), "focus_max", 0.0, 0, 1.0), modal=modal,
        reference_hz=f_ref, equivalent_hz=f_eq,
        reference_mode_index=np.array([0, 1, 3]), equivalent_mode_index=np.array([0, 2, 5]),
        reference_classes=("bending", "bending", "torsion"),
        equivalent_classes=("bending", "torsion", "bending"), selection="out-of-plane")


def test_pairs_carry_the_full_mode_numbers_classes_and_paired_frequencies():
    corr = _correlation()
    np.testing.assert_array_equal(corr.modal.pairing.equivalent_modes, [0, 2, 1])
    rows = list(csv.DictReader(io.StringIO(frequencies_csv_text(corr))))
    assert [(r["reference_mode"], r["equivalent_mode"]) for r in rows] == [
        ("1", "1"), ("2", "6"), ("4", "3")]
    assert [(r["reference_class"], r["equivalent_class"]) for r in rows] == [
        ("bending", "bending"), ("bending", "bending"), ("torsion", "torsion")]
    assert [float(r["equivalent_hz"]) for r in rows] == [4.5, 42.0, 58.0]
    assert float(rows[1]["error_percent"]) == (42.0 - 40.0) / 40.0 * 100.0
    header = mac_csv_text(corr).splitlines()[0]
    assert header == "reference_mode,equivalent_1,equivalent_3,equivalent_6"
    assert [line.split(",")[0] for line in mac_csv_text(corr).splitlines()[1:]] == [
        "1", "2", "4"]


def test_correlation_record_names_the_base_state_used():
    corr = _correlation()
    for state in ("loaded", "touching"):
        record = correlation_record(corr, state)
        assert record["modal_base_state"] == state
        assert record["modal_base_state_definition"].startswith(
            f"reference linearised about the {state} state: ")
    record = correlation_record(corr, "touching")
    assert "every contact point of the overlap closed" in record["modal_base_state_definition"]
    assert record["reference_modes"] == [1, 2, 4] and record["equivalent_modes"] == [1, 3, 6]
    assert record["pairs"][2] == {"reference_mode": 4, "equivalent_mode": 3,
                                  "reference_class": "torsion", "equivalent_class": "torsion",
                                  "reference_hz": 60.0, "equivalent_hz": 58.0,
                                  "error_percent": record["pairs"][2]["error_percent"],
                                  "mac": record["pairs"][2]["mac"]}
    assert record["pairs"][2]["mac"] > 0.9 and record["mode_selection"] == "out-of-plane"
