"""The wing's contact reference model built stage by stage, with the wall time of each stage.

Same result as :func:`telewing.contact.reference.build_reference_model`; the command line and
the paper-size benchmark use this form to report where the time goes.
"""

from __future__ import annotations

import time

from ..fem.assembly import assemble
from ..fem.dofs import build_dof_map
from ..geometry.model import WingModel
from .reference import ContactLayout, ReferenceModel, with_matrices
from .wing import DEFAULT_SUPPORTS, SupportSettings, wing_couplings, wing_supports


def build_reference_model_timed(
    model: WingModel, supports: SupportSettings = DEFAULT_SUPPORTS
) -> tuple[ReferenceModel, dict[str, float]]:
    """Assemble, pair the interfaces and build the supports; returns the model and the times.

    Returns
    -------
    ReferenceModel
    dict of str to float
        Wall times [s] of ``assembly`` (DOF map, K and M), ``pairing`` (mortar couplings of
        both interfaces) and ``supports``.
    """
    t0 = time.perf_counter()
    dofmap = build_dof_map(model.mesh)
    k, m = assemble(model.mesh, dofmap)
    t1 = time.perf_counter()
    couplings = wing_couplings(model, supports.slave_side)
    t2 = time.perf_counter()
    sup = wing_supports(model, dofmap, couplings, supports)
    t3 = time.perf_counter()
    ref = with_matrices(ContactLayout(model, dofmap, couplings, sup), k, m)
    return ref, {"assembly": t1 - t0, "pairing": t2 - t1, "supports": t3 - t2}
