"""The result files of a user's structure (docs/structure.md, "telewing run"): ``summary.json``
in engineering units, written atomically."""

from __future__ import annotations

import json
from pathlib import Path

from .files import write_atomic

#: The result file of a structure run.
STRUCTURE_SUMMARY = "summary.json"


def write_structure_summary(folder, summary: dict, deck, seconds: float) -> Path:
    """Write ``summary.json`` (the chain's :meth:`~telewing.structure.chain.ChainResult.summary`,
    the deck's path and the wall time [s]) into ``folder`` atomically; returns its path."""
    from .. import __version__

    record = {"telewing_version": __version__, "kind": "user structure", "deck": str(deck),
              "seconds": round(float(seconds), 3), **summary}
    return write_atomic(Path(folder) / STRUCTURE_SUMMARY, json.dumps(record, indent=2) + "\n")
