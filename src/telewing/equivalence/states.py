"""The identified rods at other morph states, against the contact reference of each state.

The rods are identified once, at the reference extension, and then used at every extension
(docs/equivalence.md, "Every morph state"). Whether they still stand in for the contact there
is checked here: at extension e the contact reference is solved again (static case, modes about
its own base state) and the rod model of that state is correlated with it — static error on the
focus region, frequencies and MAC of the first out-of-plane wing modes — and the figures are
compared with the accuracy bounds (:data:`ACCURACY_BOUNDS`).

Nothing here prints or writes files.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..contact.reference import build_reference_model, reference_modes, reference_static
from ..contact.wing import DEFAULT_SUPPORTS, SupportSettings
from ..geometry.model import WingMesh
from ..modal.classes import ModeClasses, wing_mode_classes
from .correlation import ModeTranslations
from .fitness import DEFAULT_MEASURE
from .rods import DEFAULT_AREA_M2, RodParameters
from .wing import Correlation, build_equivalent_model, correlate, equivalent_modes


@dataclass(frozen=True)
class AccuracyBounds:
    """Accuracy the rod model must reach against its contact reference (docs/equivalence.md).

    Attributes
    ----------
    max_static_error : float
        Largest static error on the focus region, normalised by the largest reference
        displacement there (0.03 = 3 %).
    max_frequency_error : float
        Largest relative frequency error of the paired modes in magnitude (0.01 = 1 %).
    min_paired_mac : float
        Smallest MAC of a pair (0.99).
    max_off_pair_mac : float
        Largest MAC off the pairs (0.1).
    """

    max_static_error: float = 0.03
    max_frequency_error: float = 0.01
    min_paired_mac: float = 0.99
    max_off_pair_mac: float = 0.1

    def misses(self, corr: Correlation) -> tuple[str, ...]:
        """One line per bound that ``corr`` misses, with the figure and the bound."""
        out = []
        static = corr.static.max_abs_error
        if not static <= self.max_static_error:
            out.append(f"static error {100 * static:.2f} % > {100 * self.max_static_error:g} %")
        err = corr.modal.relative_error
        worst = int(np.argmax(np.abs(err)))
        if not abs(err[worst]) <= self.max_frequency_error:
            out.append(f"frequency error {100 * err[worst]:+.2f} % (pair {worst + 1}) beyond "
                       f"{100 * self.max_frequency_error:g} %")
        pairing = corr.modal.pairing
        if not pairing.min_paired_mac >= self.min_paired_mac:
            out.append(f"paired MAC {pairing.min_paired_mac:.4f} < {self.min_paired_mac:g}")
        if not pairing.max_off_pair_mac <= self.max_off_pair_mac:
            out.append(f"off-pair MAC {pairing.max_off_pair_mac:.4f} > "
                       f"{self.max_off_pair_mac:g}")
        return tuple(out)


#: The bounds of docs/equivalence.md (the article's accuracy, rounded: 3 %, 1 %, 0.99, 0.1).
ACCURACY_BOUNDS = AccuracyBounds()


@dataclass(frozen=True)
class StateCorrelation:
    """The rod model of one morph state against the contact reference of that state.

    Attributes
    ----------
    extension_m : float
        Extension e [m].
    correlation : Correlation
        Static error, frequencies, MAC and pairs (first ``n_modes`` out-of-plane wing modes).
    closed_fraction : tuple of float
        Closed share of each interface's contact points in the reference's static solution.
    n_rods : int
    misses : tuple of str
        The accuracy bounds missed (:meth:`AccuracyBounds.misses`); empty when all hold.
    base_state : {"loaded", "touching"}
        Base state of the reference's modes.
    seconds : float
        Wall time [s].
    reference_modes : ModeTranslations or None
        The contact reference's modes at this extension (all ``modes_computed`` of them, in
        the order of their frequencies), kept when asked (``keep_reference_modes``): the
        study flies them to compare the rods' flutter point with the contact's.
    """

    extension_m: float
    correlation: Correlation
    closed_fraction: tuple[float, ...]
    n_rods: int
    misses: tuple[str, ...]
    base_state: str
    seconds: float
    reference_modes: ModeTranslations | None = None


def correlate_state(
    wing: WingMesh,
    extension_m: float,
    parameters: RodParameters,
    supports: SupportSettings = DEFAULT_SUPPORTS,
    *,
    n_modes: int = 4,
    modes_computed: int = 12,
    base_state: str = "loaded",
    pressure_pa: float = 1.0,
    area_m2: float = DEFAULT_AREA_M2,
    wing_side_move: str = "offset_rods",
    measure: str = DEFAULT_MEASURE,
    bounds: AccuracyBounds = ACCURACY_BOUNDS,
    eq_modes: ModeTranslations | None = None,
    eq_classes: ModeClasses | None = None,
    keep_reference_modes: bool = False,
) -> StateCorrelation:
    """Solve the contact reference at ``extension_m`` and correlate the rod model there.

    Parameters
    ----------
    wing : WingMesh
        The meshed wing (:func:`telewing.geometry.wing_mesh.build_wing_mesh`).
    extension_m : float
        Extension e [m], within the wing's range.
    parameters : RodParameters
        The identified E [Pa], h [m], alpha [-].
    supports : SupportSettings
    n_modes : int
        Out-of-plane wing modes correlated.
    modes_computed : int
        Modes computed per model, among which the out-of-plane ones are found.
    base_state : {"loaded", "touching"}
        Base state of the reference's modes (loaded: the contact state of its static case).
    pressure_pa : float
        Lower-skin pressure of the static case [Pa].
    area_m2 : float
        Rod area A [m^2].
    wing_side_move : {"offset_rods", "surface_nodes"}
    measure : str
        Fitness criterion reported as ``correlation.fitness``.
    bounds : AccuracyBounds
    eq_modes : ModeTranslations, optional
        The rod model's modes at this extension, already computed with these parameters and
        settings (the study's morph state: ``StateResult.mode_shapes_m``), with their classes
        ``eq_classes``; solved here if not given (given, the check skips the rod model's
        eigensolution).
    eq_classes : ModeClasses, optional
        Classes of ``eq_modes`` (required with it).
    keep_reference_modes : bool
        Return the contact reference's modes too (``StateCorrelation.reference_modes``; at
        the paper size 12 modes of 202,171 nodes are 58 MB).

    Returns
    -------
    StateCorrelation

    Raises
    ------
    RuntimeError
        If the contact reference does not converge at this extension.
    ValueError
        If fewer than ``n_modes`` out-of-plane wing modes are among ``modes_computed``.
    """
    if base_state not in ("loaded", "touching"):
        raise ValueError(f"base_state must be 'loaded' or 'touching', got {base_state!r}")
    if (eq_modes is None) != (eq_classes is None):
        raise ValueError("correlate_state: eq_modes and eq_classes go together")
    t0 = time.perf_counter()
    model = wing.at_extension(extension_m)
    ref = build_reference_model(model, supports)
    static = reference_static(ref, pressure_pa)
    if not static.converged:
        raise RuntimeError(f"extension {1e3 * extension_m:g} mm: the contact reference did "
                           "not converge")
    ref_modes = reference_modes(ref, modes_computed, static if base_state == "loaded" else None)
    ref_classes = wing_mode_classes(model.mesh, ref.dofmap, ref.m, ref_modes.phi)
    eq = build_equivalent_model(model, parameters, supports, area_m2=area_m2,
                                wing_side_move=wing_side_move)
    if eq_modes is None:
        eq_modes = equivalent_modes(eq, modes_computed)
        eq_classes = wing_mode_classes(model.mesh, eq.dofmap, eq.m, eq_modes.phi)
    corr = correlate(ref, static.u, ref_modes, eq, n_modes, pressure_pa=pressure_pa,
                     eq_modes=eq_modes, ref_classes=ref_classes, eq_classes=eq_classes,
                     measure=measure)
    kept = None
    if keep_reference_modes:
        kept = ModeTranslations(ref_modes.frequencies_hz.copy(),
                                ref.dofmap.translations(ref_modes.phi))
    return StateCorrelation(
        extension_m=float(extension_m), correlation=corr,
        closed_fraction=tuple(float(s.closed.mean()) for s in static.interfaces),
        n_rods=eq.n_rods, misses=bounds.misses(corr), base_state=base_state,
        seconds=time.perf_counter() - t0, reference_modes=kept)
