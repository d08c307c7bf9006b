"""Diagnostics through :mod:`logging`, switched on by ``--verbose`` (README, "Repository
layout")."""

from __future__ import annotations

import logging

import numpy as np
import scipy.sparse as sp

from telewing import cli
from telewing.fem.linsolve import factorize


def _factorize_small():
    a = sp.diags([np.full(9, -1.0), np.full(10, 4.0), np.full(9, -1.0)], [-1, 0, 1]).tocsr()
    factorize(a, backend="scipy").close()


def test_verbose_shows_the_debug_lines_and_quiet_hides_them(caplog):
    caplog.set_level(logging.NOTSET)
    cli.configure_logging(True)
    with caplog.at_level(logging.DEBUG, logger="telewing"):
        _factorize_small()
    assert any(r.name == "telewing.fem.linsolve" and "factorize 10 x 10" in r.getMessage()
               for r in caplog.records)
    caplog.clear()
    cli.configure_logging(False)
    _factorize_small()
    assert not [r for r in caplog.records if r.name.startswith("telewing")]
    handlers = [h for h in logging.getLogger("telewing").handlers
                if getattr(h, "_telewing_cli", False)]
    assert len(handlers) == 1  # configuring twice adds no second handler


def test_verbose_is_accepted_before_and_after_the_command():
    parser = cli.build_parser()
    assert parser.parse_args(["-v", "mesh", "--out", "x"]).verbose
    assert parser.parse_args(["mesh", "--out", "x", "--verbose"]).verbose
    assert not parser.parse_args(["mesh", "--out", "x"]).verbose
