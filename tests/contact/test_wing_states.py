"""Interface states and support forms of the wing's contact reference (coarse preset).

- With zero clearance the contact status does not depend on the size of the load, only on its
  distribution (docs/contact.md): 1 Pa and 1 kPa close the same points and the response scales.
- The chordwise mid-plane guide (default limiter) removes the in-plane yaw mode that the
  relative tie alone leaves, without changing bending or torsion (docs/contact.md).
- The augmented matrix of the condensed solve is judged singular by its refinement
  correction, not by a residual threshold that moves with the CPU's code path.
"""

import numpy as np
import pytest

from telewing.contact.condensed import SINGULAR_DRIFT, condense_contact
from telewing.contact.reference import build_reference_model, reference_modes, reference_static
from telewing.contact.wing import SupportSettings
from telewing.geometry.settings import preset
from telewing.geometry.wing_mesh import build_wing_mesh
from telewing.modal.classes import OUT_OF_PLANE, wing_mode_classes


@pytest.fixture(scope="module")
def wing_mesh():
    return build_wing_mesh(preset("coarse"))


@pytest.fixture(scope="module")
def reference(wing_mesh):
    return build_reference_model(wing_mesh.at_extension(1.0))


def test_the_closed_set_does_not_depend_on_the_size_of_the_load(reference):
    small = reference_static(reference, 1.0)
    large = reference_static(reference, 1000.0)
    for a, b in zip(small.interfaces, large.interfaces, strict=True):
        np.testing.assert_array_equal(a.closed, b.closed)
        assert 0.0 < a.closed.mean() < 1.0  # a loaded state, not the touching one
        # the solve is linear on a fixed active set: equal to the solver's round-off
        # (one refinement step, ~1e-8 of the largest value; measured 1.4e-8)
        np.testing.assert_allclose(b.pressure_pa, 1000.0 * a.pressure_pa, rtol=0,
                                   atol=1e-7 * np.abs(b.pressure_pa).max())
    np.testing.assert_allclose(large.u, 1000.0 * small.u, rtol=0,
                               atol=1e-7 * np.abs(large.u).max())


def _classes(ref, modes):
    return wing_mode_classes(ref.model.mesh, ref.dofmap, ref.m, modes.phi)


def _first(classes, modes, kind):
    return next(modes.frequencies_hz[i] for i, c in enumerate(classes.classes) if c == kind)


def test_the_midplane_guide_removes_the_inplane_mode_and_keeps_torsion(wing_mesh, reference):
    assert reference.supports.settings.chordwise_limiter == "relative_guide"
    guide_nodes = reference.model.mesh.node_sets["midplane_guide"]
    xyz = reference.model.mesh.nodes_m[guide_nodes]
    assert np.all(np.abs(xyz[:, 2]) <= 1e-6) and np.all(xyz[:, 1] < 0.0)
    chord = reference.model.settings.geometry.chord_m
    # leading and trailing edge and both spar webs carry guide nodes
    for x in (0.0, chord, reference.model.settings.geometry.front_spar_x_over_c * chord,
              reference.model.settings.geometry.rear_spar_x_over_c * chord):
        assert np.any(np.abs(xyz[:, 0] - x) < 1e-9), x
    static = reference_static(reference)
    guided = reference_modes(reference, 8, static)
    guided_classes = _classes(reference, guided)
    # the first modes are out-of-plane wing modes (skin panel modes follow), none in-plane
    assert all(c in OUT_OF_PLANE for c in guided_classes.classes[:5]), guided_classes.classes
    assert "in-plane" not in guided_classes.classes, guided_classes.classes

    tie = build_reference_model(wing_mesh.at_extension(1.0),
                                SupportSettings(chordwise_limiter="relative"))
    tie_modes = reference_modes(tie, 8, reference_static(tie))
    tie_classes = _classes(tie, tie_modes)
    inplane = [tie_modes.frequencies_hz[i] for i, c in enumerate(tie_classes.classes)
               if c == "in-plane"]
    assert inplane and 5.0 < inplane[0] < 25.0  # the yaw mode, 16.5 Hz on the defaults
    # bending and torsion barely move: the guide acts where their chordwise motion is zero;
    # in the loaded state the twist axis inside the fuselage is not exactly on Z = 0, and
    # torsion rises a little (measured on the calibrated coarse defaults: bending +0.05 %,
    # torsion +0.18 %; before the calibration +0.2 % / +1.0 %; touching state 0; docs/contact.md)
    for kind, rel in (("bending", 0.005), ("torsion", 0.015)):
        assert _first(guided_classes, guided, kind) == pytest.approx(
            _first(tie_classes, tie_modes, kind), rel=rel)


def test_a_wing_that_slides_free_is_reported_not_solved(reference):
    """Without the spanwise lock the wing slides along Y on its frictionless contact: K_0 is
    singular whatever rows are augmented, and the condensed solve says so (after trying
    denser augmentations) instead of returning a solution."""
    assert reference.supports.settings.spanwise_lock == "mean"
    without_lock = reference.supports.constraints[:-1]  # the mean-Y row is the last
    with pytest.raises(ValueError, match="singular even with every contact row augmented"):
        condense_contact(reference.k, reference.lower_skin_pressure(1.0), reference.dofmap,
                         list(reference.couplings.values()), reference.supports.prescribed,
                         without_lock, nodes_m=reference.model.mesh.nodes_m)


def test_the_augmentation_is_judged_by_its_refinement_correction(reference):
    cond = condense_contact(reference.k, reference.lower_skin_pressure(1.0), reference.dofmap,
                            list(reference.couplings.values()), reference.supports.prescribed,
                            reference.supports.constraints, nodes_m=reference.model.mesh.nodes_m)
    try:
        assert cond.stride == 8 and "stride 8" in cond.note
        assert 0 < cond.augmented.sum() < cond.augmented.size
    finally:
        cond.close()
    assert SINGULAR_DRIFT == pytest.approx(1e-3)
