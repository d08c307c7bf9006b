"""Correlation of the equivalent model with the reference (docs/method.md §6).

Dynamic
    The modal assurance criterion (Allemang & Brown 1982)

        MAC_ij = |phi_ref,i^T phi_eq,j|^2 / ((phi_ref,i^T phi_ref,i) (phi_eq,j^T phi_eq,j)),

    on a common set of DOFs (the translations of shared nodes; the rod model keeps the reference
    model's node numbering). Modes are paired one to one by the assignment that maximises the
    sum of the paired MAC values (Hungarian algorithm, Kuhn 1955; ``scipy.optimize.
    linear_sum_assignment``), not by frequency order. Reported: the paired MAC values and their
    minimum, the largest MAC off the pairs (within the paired rows and columns), and the
    relative frequency errors ``(f_eq - f_ref) / f_ref`` of the paired modes.

Static
    The error map per focus node of the displacement vectors (three translations) under the
    same load, with one of the normalisations

    - ``"focus_max"`` (default): ``|u_eq,i - u_ref,i| / max_k |u_ref,k|`` — the error vector's
      length relative to the largest reference displacement of the focus region (bounded,
      well defined where the reference is small);
    - ``"magnitude_focus_max"``: ``(|u_eq,i| - |u_ref,i|) / max_k |u_ref,k|`` — signed error of
      the displacement magnitude, same denominator;
    - ``"local"``: ``|u_eq,i - u_ref,i| / |u_ref,i|`` — node by node (unbounded near nodes that
      hardly move).

    and the maximum absolute value over the focus region.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linear_sum_assignment

from ..fem.dofs import DofMap
from ..fem.modal import ModalSolution
from ..modal.classes import ModeClasses
from .fitness import DEFAULT_MEASURE, MEASURES, all_criteria, focus_dofs

#: Allowed normalisations of :func:`static_error_map`.
NORMALISATIONS = ("focus_max", "magnitude_focus_max", "local")


@dataclass(frozen=True)
class ModeTranslations:
    """Stored modes: frequencies and the node translations of mass-normalised mode shapes,
    which is all the modal correlation reads (a morph state keeps its modes so:
    ``StateResult.mode_shapes_m``).

    Attributes
    ----------
    frequencies_hz : ndarray, shape (n_modes,)
        Natural frequencies [Hz].
    translations_m : ndarray, shape (n_modes, n_nodes, 3)
        ux, uy, uz of every node [m per unit modal coordinate].
    """

    frequencies_hz: np.ndarray
    translations_m: np.ndarray

    @property
    def n_modes(self) -> int:
        return int(self.frequencies_hz.shape[0])


def _shapes_on_translations(modes, dofmap: DofMap, modes_index: np.ndarray) -> np.ndarray:
    """(n_nodes * 3, k) node-major translations of the modes ``modes_index`` of a ModalSolution
    (its DOF vectors) or of :class:`ModeTranslations`."""
    if isinstance(modes, ModeTranslations):
        t = np.asarray(modes.translations_m)[modes_index]
        return t.reshape(t.shape[0], -1).T
    common = dofmap.dofs(np.arange(dofmap.index.shape[0]), (0, 1, 2))
    return modes.phi[np.ix_(common, modes_index)]


def mac_matrix(phi_ref: np.ndarray, phi_eq: np.ndarray) -> np.ndarray:
    """Modal assurance criterion matrix.

    Parameters
    ----------
    phi_ref : ndarray, shape (n_dofs, m_ref)
        Reference mode shapes on the common DOFs (columns).
    phi_eq : ndarray, shape (n_dofs, m_eq)
        Equivalent-model mode shapes on the same DOFs.

    Returns
    -------
    ndarray, shape (m_ref, m_eq), entries in [0, 1].
    """
    a = np.asarray(phi_ref, dtype=float)
    b = np.asarray(phi_eq, dtype=float)
    if a.ndim != 2 or b.ndim != 2 or a.shape[0] != b.shape[0]:
        raise ValueError(f"MAC: mode matrices must share the DOF axis, got {a.shape}, {b.shape}")
    cross = a.T @ b
    na = np.einsum("ij,ij->j", a, a)
    nb = np.einsum("ij,ij->j", b, b)
    return np.clip(cross**2 / np.outer(na, nb), 0.0, 1.0)


@dataclass(frozen=True)
class ModePairing:
    """One-to-one pairing of reference and equivalent modes.

    Attributes
    ----------
    reference_modes : int ndarray, shape (k,)
        Reference mode indices, ascending.
    equivalent_modes : int ndarray, shape (k,)
        The equivalent mode paired with each.
    paired_mac : ndarray, shape (k,)
    min_paired_mac : float
    max_off_pair_mac : float
        Largest MAC between a paired reference mode and a paired equivalent mode that are not
        each other's pair (0 for a single pair).
    """

    reference_modes: np.ndarray
    equivalent_modes: np.ndarray
    paired_mac: np.ndarray
    min_paired_mac: float
    max_off_pair_mac: float


def pair_modes(mac: np.ndarray) -> ModePairing:
    """Pair modes one to one by maximum total MAC (Hungarian algorithm).

    Parameters
    ----------
    mac : ndarray, shape (m_ref, m_eq)

    Returns
    -------
    ModePairing
        ``min(m_ref, m_eq)`` pairs.
    """
    mac = np.asarray(mac, dtype=float)
    rows, cols = linear_sum_assignment(mac, maximize=True)
    sub = mac[np.ix_(rows, cols)]
    off = sub[~np.eye(rows.size, dtype=bool)]
    paired = mac[rows, cols]
    return ModePairing(
        reference_modes=rows, equivalent_modes=cols, paired_mac=paired,
        min_paired_mac=float(paired.min()), max_off_pair_mac=float(off.max()) if off.size else 0.0,
    )


@dataclass(frozen=True)
class ModalCorrelation:
    """Frequencies, MAC and pairing of two mode sets.

    Attributes
    ----------
    mac : ndarray, shape (m_ref, m_eq)
    pairing : ModePairing
    reference_hz, equivalent_hz : ndarray, shape (k,)
        Frequencies of the paired modes [Hz].
    relative_error : ndarray, shape (k,)
        ``(f_eq - f_ref) / f_ref`` of the paired modes.
    max_abs_relative_error : float
    """

    mac: np.ndarray
    pairing: ModePairing
    reference_hz: np.ndarray
    equivalent_hz: np.ndarray
    relative_error: np.ndarray
    max_abs_relative_error: float


def correlate_modes(freq_ref_hz: np.ndarray, phi_ref: np.ndarray, freq_eq_hz: np.ndarray,
                    phi_eq: np.ndarray) -> ModalCorrelation:
    """MAC, one-to-one pairing and frequency errors of two mode sets.

    Parameters
    ----------
    freq_ref_hz : ndarray, shape (m_ref,)  [Hz]
    phi_ref : ndarray, shape (n_dofs, m_ref)
    freq_eq_hz : ndarray, shape (m_eq,)  [Hz]
    phi_eq : ndarray, shape (n_dofs, m_eq)
        Mode shapes on common DOFs.

    Returns
    -------
    ModalCorrelation
    """
    mac = mac_matrix(phi_ref, phi_eq)
    pairing = pair_modes(mac)
    f_ref = np.asarray(freq_ref_hz, dtype=float)[pairing.reference_modes]
    f_eq = np.asarray(freq_eq_hz, dtype=float)[pairing.equivalent_modes]
    rel = (f_eq - f_ref) / f_ref
    return ModalCorrelation(mac=mac, pairing=pairing, reference_hz=f_ref, equivalent_hz=f_eq,
                            relative_error=rel, max_abs_relative_error=float(np.abs(rel).max()))


@dataclass(frozen=True)
class StaticErrorMap:
    """Static displacement error per focus node.

    Attributes
    ----------
    error : ndarray, shape (n,)
        Relative error per node (see ``normalisation``) [-].
    normalisation : str
        One of :data:`NORMALISATIONS`.
    max_abs_error : float
        ``max |error|`` over the focus nodes.
    node_of_max : int
        Position (into the focus node list) of that maximum.
    reference_max_m : float
        ``max_k |u_ref,k|`` [m].
    """

    error: np.ndarray
    normalisation: str
    max_abs_error: float
    node_of_max: int
    reference_max_m: float


def static_error_map(u_ref: np.ndarray, u_eq: np.ndarray,
                     normalisation: str = "focus_max") -> StaticErrorMap:
    """Relative static displacement error per focus node.

    Parameters
    ----------
    u_ref, u_eq : ndarray, shape (n, 3) or (3 n,)
        Translations of the focus nodes (node-major when flat) of the reference and the
        equivalent model [m].
    normalisation : {"focus_max", "magnitude_focus_max", "local"}
        See the module notes.

    Returns
    -------
    StaticErrorMap
    """
    if normalisation not in NORMALISATIONS:
        raise ValueError(f"normalisation must be one of {NORMALISATIONS}, got {normalisation!r}")
    a = np.asarray(u_ref, dtype=float).reshape(-1, 3)
    b = np.asarray(u_eq, dtype=float).reshape(-1, 3)
    if a.shape != b.shape:
        raise ValueError(f"static error map: shapes {a.shape} and {b.shape} differ")
    ref_norm = np.linalg.norm(a, axis=1)
    ref_max = float(ref_norm.max())
    if not ref_max > 0.0:
        raise ValueError("static error map: the reference displacement is zero")
    diff = np.linalg.norm(b - a, axis=1)
    if normalisation == "focus_max":
        err = diff / ref_max
    elif normalisation == "magnitude_focus_max":
        err = (np.linalg.norm(b, axis=1) - ref_norm) / ref_max
    else:
        with np.errstate(divide="ignore", invalid="ignore"):
            err = np.where(ref_norm > 0.0, diff / ref_norm, np.where(diff > 0.0, np.inf, 0.0))
    k = int(np.argmax(np.abs(err)))
    return StaticErrorMap(error=err, normalisation=normalisation,
                          max_abs_error=float(abs(err[k])), node_of_max=k,
                          reference_max_m=ref_max)


@dataclass(frozen=True, eq=False)
class Correlation:
    """Static and modal correlation of the equivalent model with the reference (docs/method.md §6).

    Attributes
    ----------
    focus_nodes : int ndarray, shape (n_focus,)
    u_reference, u_equivalent : ndarray, shape (n_dofs,)
        Static solutions [m, rad].
    fitness : float
        The identification's criterion (``criterion``) of the two static responses on the
        focus nodes.
    static : StaticErrorMap
        Error per focus node (normalisation in ``static.normalisation``) and its maximum.
    modal : ModalCorrelation
        MAC (n_modes x n_modes), pairing, paired frequencies and relative errors.
    reference_hz, equivalent_hz : ndarray, shape (n_modes,)
        Frequencies of the compared modes of each model [Hz], ascending (the rows and the
        columns of ``modal.mac``).
    reference_mode_index, equivalent_mode_index : int ndarray, shape (n_modes,)
        Which modes were compared: 0-based indices into each model's full mode list, ascending
        (``modal.pairing`` indexes these subsets). ``arange(n_modes)`` without mode classes;
        the first ``n_modes`` out-of-plane wing modes with them.
    reference_classes, equivalent_classes : tuple of str
        Class of each compared mode (:data:`telewing.modal.classes.MODE_CLASSES`), empty when
        that model's classes were not given.
    selection : {"first", "out-of-plane"}
        How the compared modes were chosen.
    criterion : str
        Name of the criterion in ``fitness`` (:data:`telewing.equivalence.fitness.MEASURES`).
    criteria : dict of str to float
        The value of every criterion of ``MEASURES`` for the same two responses.
    """

    focus_nodes: np.ndarray
    u_reference: np.ndarray
    u_equivalent: np.ndarray
    fitness: float
    static: StaticErrorMap
    modal: ModalCorrelation
    reference_hz: np.ndarray
    equivalent_hz: np.ndarray
    reference_mode_index: np.ndarray
    equivalent_mode_index: np.ndarray
    reference_classes: tuple[str, ...] = ()
    equivalent_classes: tuple[str, ...] = ()
    selection: str = "first"
    criterion: str = DEFAULT_MEASURE
    criteria: dict = field(default_factory=dict)

    def pairs(self) -> list[dict]:
        """One record per pair of modes, ascending in the reference mode: ``reference_mode``,
        ``equivalent_mode`` (numbers from 1 in each model's full mode list), their classes
        (None when not known), frequencies [Hz], relative frequency error and MAC."""
        pr, mc = self.modal.pairing, self.modal
        out = []
        for k, (i, j) in enumerate(zip(pr.reference_modes, pr.equivalent_modes, strict=True)):
            out.append({
                "reference_mode": int(self.reference_mode_index[i]) + 1,
                "equivalent_mode": int(self.equivalent_mode_index[j]) + 1,
                "reference_class": self.reference_classes[i] if self.reference_classes
                else None,
                "equivalent_class": self.equivalent_classes[j] if self.equivalent_classes
                else None,
                "reference_hz": float(mc.reference_hz[k]),
                "equivalent_hz": float(mc.equivalent_hz[k]),
                "relative_error": float(mc.relative_error[k]),
                "mac": float(pr.paired_mac[k]),
            })
        return out

    def summary(self) -> dict[str, float]:
        """Headline figures (percent where named so): ``fitness`` is the identification's
        criterion, ``fitness_<name>`` every criterion."""
        return {
            "fitness": self.fitness,
            **{f"fitness_{k}": v for k, v in self.criteria.items()},
            "max_static_error_percent": 100.0 * self.static.max_abs_error,
            "max_abs_frequency_error_percent": 100.0 * self.modal.max_abs_relative_error,
            "min_paired_mac": self.modal.pairing.min_paired_mac,
            "max_off_pair_mac": self.modal.pairing.max_off_pair_mac,
        }


def correlate_responses(
    dofmap: DofMap,
    focus_nodes: np.ndarray,
    u_ref: np.ndarray,
    u_eq: np.ndarray,
    ref_modes: ModalSolution,
    modes: ModalSolution,
    n_modes: int,
    *,
    normalisation: str = "focus_max",
    ref_classes: ModeClasses | None = None,
    eq_classes: ModeClasses | None = None,
    measure: str = DEFAULT_MEASURE,
) -> Correlation:
    """Correlate two models on one DOF map, statically and modally (docs/method.md §6).

    Parameters
    ----------
    dofmap : DofMap
        Of both models (the rods connect existing nodes).
    focus_nodes : int ndarray, shape (n_focus,)
        Nodes of the static comparison.
    u_ref, u_eq : ndarray, shape (n_dofs,)
        Static solutions of the reference and the equivalent model [m, rad].
    ref_modes : ModalSolution
        Mass-normalised modes of the reference (at least ``n_modes``).
    modes : ModalSolution or ModeTranslations
        Mass-normalised modes of the equivalent model (only their translations are compared).
    n_modes : int
        Modes compared: the first ``n_modes`` of each, or with both ``ref_classes`` and
        ``eq_classes`` the first ``n_modes`` out-of-plane modes (bending, torsion) of each.
    normalisation : str
        One of :data:`NORMALISATIONS` (default ``"focus_max"``).
    ref_classes, eq_classes : ModeClasses, optional
        Classes of every mode of ``ref_modes`` and ``modes`` (:mod:`telewing.modal.classes`).
    measure : str
        The criterion reported as ``fitness``.

    Returns
    -------
    Correlation

    Raises
    ------
    ValueError
        If a model has fewer than ``n_modes`` modes (out-of-plane modes with classes), or the
        classes do not match the modes.
    """
    if normalisation not in NORMALISATIONS:
        raise ValueError(f"normalisation must be one of {NORMALISATIONS}, got {normalisation!r}")
    if ref_modes.n_modes < n_modes:
        raise ValueError(f"correlate: {n_modes} modes asked, the reference has "
                         f"{ref_modes.n_modes}")
    focus = np.asarray(focus_nodes, dtype=np.int64)
    out = focus_dofs(dofmap, focus)
    u_ref = np.asarray(u_ref, dtype=float)
    u_eq = np.asarray(u_eq, dtype=float)
    static = static_error_map(u_ref[out], u_eq[out], normalisation)
    if measure not in MEASURES:
        raise ValueError(f"correlate: measure must be one of {sorted(MEASURES)}, got {measure!r}")
    criteria = all_criteria(u_ref[out], u_eq[out])
    if modes.n_modes < n_modes:
        raise ValueError(f"correlate: only {modes.n_modes} equivalent modes converged")
    for name, c, m in (("ref_classes", ref_classes, ref_modes), ("eq_classes", eq_classes, modes)):
        if c is not None and len(c.classes) != m.n_modes:
            raise ValueError(f"correlate: {name} has {len(c.classes)} modes, the modes "
                             f"{m.n_modes}")
    if ref_classes is not None and eq_classes is not None:
        selection = "out-of-plane"
        i_ref, i_eq = ref_classes.out_of_plane[:n_modes], eq_classes.out_of_plane[:n_modes]
        for model, idx, total in (("reference", i_ref, ref_modes.n_modes),
                                  ("equivalent", i_eq, modes.n_modes)):
            if idx.size < n_modes:
                raise ValueError(f"correlate: {n_modes} out-of-plane wing modes asked, the "
                                 f"{model} model has {idx.size} among its {total} modes "
                                 "(compute more modes)")
    else:
        selection = "first"
        i_ref = i_eq = np.arange(n_modes)
    modal = correlate_modes(ref_modes.frequencies_hz[i_ref],
                            _shapes_on_translations(ref_modes, dofmap, np.asarray(i_ref)),
                            modes.frequencies_hz[i_eq],
                            _shapes_on_translations(modes, dofmap, np.asarray(i_eq)))
    return Correlation(focus_nodes=focus, u_reference=u_ref, u_equivalent=u_eq,
                       fitness=criteria[measure], criterion=measure, criteria=criteria,
                       static=static, modal=modal,
                       reference_hz=ref_modes.frequencies_hz[i_ref].copy(),
                       equivalent_hz=modes.frequencies_hz[i_eq].copy(),
                       reference_mode_index=np.array(i_ref, dtype=np.int64),
                       equivalent_mode_index=np.array(i_eq, dtype=np.int64),
                       reference_classes=() if ref_classes is None else
                       tuple(ref_classes.classes[i] for i in i_ref),
                       equivalent_classes=() if eq_classes is None else
                       tuple(eq_classes.classes[i] for i in i_eq),
                       selection=selection)
