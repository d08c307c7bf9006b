"""The contact reference model of the telescopic wing (docs/method.md §3): static and modal
solutions."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..fem.assembly import assemble
from ..fem.constraints import LinearConstraints, Prescribed
from ..fem.dofs import DofMap, build_dof_map
from ..fem.modal import ModalSolution
from ..geometry.model import WingModel
from .modal import contact_modes
from .mortar import MortarCoupling
from .solve import ContactSolution, solve_contact
from .wing import (
    DEFAULT_SUPPORTS,
    SupportSettings,
    WingSupports,
    lower_skin_load,
    wing_couplings,
    wing_supports,
)

#: Base states of the reference's modes (docs/method.md §3) and what each means (console lines,
#: reports and files).
BASE_STATES = {
    "loaded": "the contact state of the static solution: its closed points tied along the "
              "normal, its open points free",
    "touching": "every contact point of the overlap closed",
}


@dataclass(frozen=True)
class ContactLayout:
    """The wing at one extension with its DOF map, contact pairings and supports: everything of
    the contact reference but its matrices.

    The identification's fast path and the correlation need only this; building it skips the
    assembly of K and M (1.2 GiB at the paper preset).

    Attributes
    ----------
    model : WingModel
    dofmap : DofMap
    couplings : dict of str to MortarCoupling
        ``"upper"`` and ``"lower"`` interfaces.
    supports : WingSupports
    """

    model: WingModel
    dofmap: DofMap
    couplings: dict[str, MortarCoupling]
    supports: WingSupports

    def lower_skin_pressure(self, pressure_pa: float = 1.0) -> np.ndarray:
        """Consistent load of a uniform pressure on the lower skin, pushing up [N], (n_dofs,)
        (:func:`telewing.contact.wing.lower_skin_load`)."""
        return lower_skin_load(self.model, self.dofmap, pressure_pa)


@dataclass(frozen=True)
class ReferenceModel(ContactLayout):
    """Assembled contact model of the wing at one extension length.

    Attributes
    ----------
    model, dofmap, couplings, supports
        As :class:`ContactLayout`.
    k, m : csr_matrix, shape (n_dofs, n_dofs)
        Stiffness [N/m] and mass [kg] without contact.
    """

    k: sp.csr_matrix
    m: sp.csr_matrix


def contact_layout(
    model: WingModel, supports: SupportSettings = DEFAULT_SUPPORTS
) -> ContactLayout:
    """Number the DOFs, pair the wing's contact interfaces and build its supports (no assembly)."""
    dofmap = build_dof_map(model.mesh)
    couplings = wing_couplings(model, supports.slave_side)
    return ContactLayout(model, dofmap, couplings,
                         wing_supports(model, dofmap, couplings, supports))


def with_matrices(layout: ContactLayout, k: sp.csr_matrix, m: sp.csr_matrix) -> ReferenceModel:
    """The reference model of ``layout`` with its assembled stiffness ``k`` [N/m] and mass ``m``
    [kg], shape (n_dofs, n_dofs)."""
    return ReferenceModel(layout.model, layout.dofmap, layout.couplings, layout.supports, k, m)


def build_reference_model(
    model: WingModel, supports: SupportSettings = DEFAULT_SUPPORTS
) -> ReferenceModel:
    """Assemble the wing, pair its contact interfaces and build its supports."""
    layout = contact_layout(model, supports)
    return with_matrices(layout, *assemble(model.mesh, layout.dofmap))


def loaded_static(k: sp.spmatrix, f: np.ndarray, dofmap: DofMap,
                  couplings: Sequence[MortarCoupling], prescribed: Sequence[Prescribed],
                  constraints: Sequence[LinearConstraints], *, nodes_m: np.ndarray | None,
                  **options) -> ContactSolution:
    """The static contact solution of any model (docs/contact.md): hard frictionless contact on
    ``couplings``, the augmentation of the condensed solve spread over ``nodes_m``.

    Parameters
    ----------
    k : sparse matrix, shape (n_dofs, n_dofs)
        Stiffness without contact [N/m].
    f : ndarray, shape (n_dofs,)
        Load [N, N m].
    dofmap : DofMap
    couplings : sequence of MortarCoupling
    prescribed, constraints : sequences of Prescribed and LinearConstraints
        The model's supports.
    nodes_m : ndarray, shape (n_nodes, 3), or None
        Node coordinates [m] (None: every contact row augmented).
    options : passed to :func:`telewing.contact.solve.solve_contact`
    """
    return solve_contact(k, f, dofmap, list(couplings), prescribed, constraints,
                         nodes_m=nodes_m, **options)


def linearised_modes(k: sp.spmatrix, m: sp.spmatrix, dofmap: DofMap,
                     couplings: Sequence[MortarCoupling], n_modes: int,
                     prescribed: Sequence[Prescribed], constraints: Sequence[LinearConstraints],
                     base_state: ContactSolution | None = None, **options) -> ModalSolution:
    """Modes of any contact model linearised about a loaded ``base_state`` (its closed points
    tied along the normal, docs/contact.md "Modes") or, with ``base_state=None``, the touching
    state.

    Parameters
    ----------
    k, m : sparse matrices, shape (n_dofs, n_dofs)
        Stiffness [N/m] and mass [kg] without contact.
    dofmap : DofMap
    couplings : sequence of MortarCoupling
        In the order of ``base_state.interfaces``.
    n_modes : int
    prescribed, constraints : the model's supports
    base_state : ContactSolution, optional
    options : passed to :func:`telewing.fem.modal.solve_modes`
    """
    closed = None if base_state is None else [s.closed for s in base_state.interfaces]
    return contact_modes(k, m, dofmap, list(couplings), n_modes, prescribed, constraints,
                         closed=closed, **options)


def reference_static(
    ref: ReferenceModel, pressure_pa: float = 1.0, **options
) -> ContactSolution:
    """The static reference case: uniform pressure on the lower skin with hard contact."""
    options.setdefault("nodes_m", ref.model.mesh.nodes_m)
    return loaded_static(ref.k, ref.lower_skin_pressure(pressure_pa), ref.dofmap,
                         list(ref.couplings.values()), ref.supports.prescribed,
                         ref.supports.constraints, **options)


def reference_modes(
    ref: ReferenceModel, n_modes: int, base_state: ContactSolution | None = None, **options
) -> ModalSolution:
    """Modes linearised about a loaded ``base_state`` (the method's default, docs/method.md §3:
    pass the static reference solution) or, with ``base_state=None``, the touching state."""
    return linearised_modes(ref.k, ref.m, ref.dofmap, list(ref.couplings.values()), n_modes,
                            ref.supports.prescribed, ref.supports.constraints, base_state,
                            **options)
