"""The flutter methods behind one interface: a name, a sweep and a one-speed step.

Every caller that lets a setting choose the method takes it from here (``flutter_method(name)``)
instead of choosing between the solvers itself:

    method = flutter_method(settings.method)         # "pk" or "p"
    result = method.solve(system, speeds_mps, tracking="mac")
    step = method.roots_at(system, speed_mps, previous, tracking="mac")

Both methods return the same types: :class:`~telewing.flutter.results.FlutterResult` for a sweep
(its ``method`` is the method's name, so a result says how to continue it) and
:class:`~telewing.flutter.results.RootsAt` for one speed. The options are the solvers' keyword
arguments; an option a method does not have is an error (``TypeError``).

- ``"pk"``: :func:`~telewing.flutter.pk.solve_pk` and :func:`~telewing.flutter.pk.pk_roots_at`
  (any aerodynamics, also frequency-dependent);
- ``"p"``: :func:`~telewing.flutter.pmethod.solve_p_method` and
  :func:`~telewing.flutter.pmethod.p_roots_at` (quasi-steady aerodynamics only).

(docs/aero_flutter.md, "Flutter methods"; docs/method.md §7.)
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

from .pk import pk_roots_at, solve_pk
from .pmethod import p_roots_at, solve_p_method
from .results import FlutterResult, RootsAt


@dataclass(frozen=True)
class FlutterMethod:
    """One flutter method: how to sweep a list of speeds and how to take one speed step.

    Attributes
    ----------
    name : str
        The setting's value (``[flutter] method``, ``telewing flutter --method``) and
        :attr:`FlutterResult.method` of its sweeps.
    description : str
        What it is, for people.
    quasi_steady_only : bool
        Whether it needs quasi-steady aerodynamics (the p-method: D(p) must be a polynomial).
    solve : callable
        ``solve(system, speeds_mps, **options) -> FlutterResult``: the roots of every branch
        over increasing speeds (n_speeds,) [m/s], branches starting from the structural modes.
    roots_at : callable
        ``roots_at(system, speed_mps, previous, guess=None, **options) -> RootsAt``: the
        branches' roots at one speed [m/s], continued from ``previous`` (a :class:`RootsAt`);
        ``guess`` (n_modes,) starts an iterative method (the PK method; default
        ``previous.roots``) and is ignored by the p-method.
    """

    name: str
    description: str
    quasi_steady_only: bool
    solve: Callable[..., FlutterResult]
    roots_at: Callable[..., RootsAt]


#: The flutter methods by name (read-only).
FLUTTER_METHODS: Mapping[str, FlutterMethod] = MappingProxyType({
    "pk": FlutterMethod("pk", "PK method, Nastran form, Hassig's determinant iteration", False,
                        solve_pk, pk_roots_at),
    "p": FlutterMethod("p", "p-method, eigenvalues of the state matrix", True,
                       solve_p_method, p_roots_at),
})


def flutter_method(name: str) -> FlutterMethod:
    """The flutter method called ``name``.

    Parameters
    ----------
    name : {"pk", "p"}

    Returns
    -------
    FlutterMethod

    Raises
    ------
    ValueError
        For an unknown name (the message lists the known ones).
    """
    try:
        return FLUTTER_METHODS[name]
    except (KeyError, TypeError):
        raise ValueError(f"flutter method must be one of {tuple(FLUTTER_METHODS)}; "
                         f"got {name!r}") from None
