"""The contact reference model on the default wing (coarse preset), e = 1000 and 2000 mm."""

import numpy as np
import pytest

from telewing.contact.reference import (
    build_reference_model,
    contact_layout,
    reference_modes,
    reference_static,
)
from telewing.contact.wing import SupportSettings
from telewing.geometry.settings import preset
from telewing.geometry.wing_mesh import build_wing_mesh


@pytest.fixture(scope="module")
def wing_mesh():
    return build_wing_mesh(preset("coarse"))


@pytest.mark.parametrize("extension_m", [1.0, 1.25, 1.5, 1.75, 2.0])
def test_static_reference_converges_and_satisfies_signorini(wing_mesh, extension_m):
    ref = build_reference_model(wing_mesh.at_extension(extension_m))
    # only the overlap takes part: contact area = overlap length x actuator width
    overlap = ref.model.overlap_length_m
    width = ref.model.settings.geometry.actuator_width_m
    for c in ref.couplings.values():
        assert c.area_m2 == pytest.approx(overlap * width, rel=1e-9)
    sol = reference_static(ref)
    assert sol.converged and sol.history[-1][1] == 0
    # the solution says what the augmentation of the condensed solve did
    assert sol.notes and "K_0 augmented on" in sol.notes[0]
    scale = np.abs(sol.u).max()
    for st in sol.interfaces:
        assert 0.0 < st.closed.mean() < 1.0
        assert np.all(st.pressure_pa[st.closed] >= 0.0)
        assert np.all(st.gap_m[~st.closed] >= -1e-9 * scale)
    # the 1 Pa on the lower skin pushes the wing up
    uz_focus = ref.dofmap.nodal_field(sol.u)[ref.model.mesh.node_sets["focus"], 2]
    assert uz_focus.mean() > 0.0


def test_touching_state_modes_and_loaded_base_state(wing_mesh):
    ref = build_reference_model(wing_mesh.at_extension(1.0))
    touching = reference_modes(ref, 4)
    assert touching.converged and touching.n_rigid_body_modes == 0
    loaded = reference_modes(ref, 4, reference_static(ref))
    # opening part of the interface lowers every frequency
    assert np.all(loaded.frequencies_hz <= touching.frequencies_hz * (1 + 1e-9))


def test_support_forms_are_validated():
    with pytest.raises(ValueError, match="supports.spanwise_lock must be one of"):
        SupportSettings(spanwise_lock="all")


def test_the_layout_is_the_reference_without_its_matrices(wing_mesh):
    model = wing_mesh.at_extension(1.5)
    ref, layout = build_reference_model(model), contact_layout(model)
    assert not hasattr(layout, "k") and ref.k.shape == (ref.dofmap.n_dofs,) * 2
    np.testing.assert_array_equal(layout.dofmap.index, ref.dofmap.index)
    assert layout.couplings.keys() == ref.couplings.keys()
    for name, c in ref.couplings.items():
        assert layout.couplings[name].area_m2 == c.area_m2
    for a, b in zip(layout.supports.prescribed, ref.supports.prescribed, strict=True):
        np.testing.assert_array_equal(a.dofs, b.dofs)
    for a, b in zip(layout.supports.constraints, ref.supports.constraints, strict=True):
        assert abs(a.matrix - b.matrix).max() == 0.0
    np.testing.assert_array_equal(layout.lower_skin_pressure(2.0), ref.lower_skin_pressure(2.0))
