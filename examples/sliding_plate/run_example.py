"""Run the chain on the sliding plate (docs/structure.md, "Example") and print its figures;
``python run_example.py --write`` stores them in ``expected.json`` (what
tests/structure/test_example.py compares against). Regenerate the deck first with
``python make_deck.py`` if you change it."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from telewing.structure import load_structure_settings, read_structure, run_chain

HERE = Path(__file__).resolve().parent


def main(write: bool = False) -> dict:
    t0 = time.perf_counter()
    structure = read_structure(load_structure_settings(HERE / "study.toml"))
    summary = run_chain(structure).summary()
    print(json.dumps(summary, indent=2))
    print(f"{structure.dofmap.n_dofs} DOFs, {time.perf_counter() - t0:.1f} s")
    if write:
        (HERE / "expected.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


if __name__ == "__main__":
    main("--write" in sys.argv[1:])
