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

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

#: Allowed normalisations of :func:`static_error_map`.
NORMALISATIONS = ("focus_max", "magnitude_focus_max", "local")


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
