"""A user's structure at its morph positions (telewing.structure.model, docs/structure.md) on
the sliding-plate example: the moving part translated, the contact overlap, the deck's supports
and load, the errors of sets the deck does not have."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from telewing.structure import build_structure, load_structure_settings
from telewing.structure.flutter import aero_panels, planform_corners, spline_points
from telewing.structure.settings import FaceSetRef, MovingPart

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "sliding_plate"


@pytest.fixture(scope="module")
def parts():
    from telewing.io.nastran import read_bulk_data

    settings = load_structure_settings(EXAMPLE / "study.toml")
    bulk = read_bulk_data(settings.bdf_path, settings.units)
    return bulk, settings, build_structure(bulk, settings)


def test_positions_translate_the_moving_part_and_shrink_the_overlap(parts):
    bulk, _, s = parts
    assert s.moving_nodes.size == 286 + 242  # the plate and the slider's top and bottom nodes
    for p, overlap_m in ((0.0, 0.2), (0.04, 0.16), (0.08, 0.12)):
        state = s.at_position(p)
        d = state.mesh.nodes_m - bulk.mesh.nodes_m
        np.testing.assert_allclose(d[s.moving_nodes], [[0.0, p, 0.0]] * s.moving_nodes.size,
                                   atol=1e-15)
        assert np.all(d[s.fixed_nodes] == 0.0)
        for c in state.couplings.values():  # chord 200 mm times the overlap along Y
            assert c.area_m2 == pytest.approx(0.2 * overlap_m, rel=1e-12)
        # the load (1 kPa on the exposed plate, 200 x 300 mm) moves with the plate
        assert state.f[state.dofmap.index[:, 2]].sum() == pytest.approx(60.0, rel=1e-12)
        prescribed, = state.prescribed
        assert prescribed.dofs.size == 2 * 18 * 3 + 11  # clamp: 2 jaws x 9 x 2 nodes; guide
        assert state.constraints[0].n_rows == 1  # the actuator's MPC


def test_planform_and_spline_points_move_with_the_plate(parts):
    _, _, s = parts
    corners = planform_corners(s, 0.08)
    np.testing.assert_allclose(corners[:, 1], [0.08, 0.08, 0.38, 0.38], atol=1e-15)
    panels = aero_panels(s, 0.08)
    assert panels.n_panels == 8 * 12
    assert panels.areas_m2.sum() == pytest.approx(0.2 * 0.3, rel=1e-12)
    state = s.at_position(0.08)
    nodes = spline_points(state)
    assert nodes.size == 11 * 16  # the exposed plate's 16 node rows
    assert state.mesh.nodes_m[nodes, 1].min() == pytest.approx(0.08)


def test_errors_name_the_set_or_part(parts):
    bulk, settings, _ = parts
    bad_face = replace(settings, contact=(replace(settings.contact[0],
                                                  slave=FaceSetRef(key="BSURFS 99")),))
    with pytest.raises(ValueError, match=r"no face set 'BSURFS 99'; it has BSURFS 11, "
                                         r"BSURFS 12, BSURFS 13, BSURFS 14"):
        build_structure(bulk, bad_face)
    plate_only = replace(settings, moving=(MovingPart(None, (1,), (0.0, 1.0, 0.0)),))
    with pytest.raises(ValueError, match=r"element\(s\) of 'CHEXA PID 2' join moving and fixed"):
        build_structure(bulk, plate_only)
    with pytest.raises(ValueError, match=r"no elements with PID \[7\]"):
        build_structure(bulk, replace(settings, moving=(MovingPart(None, (7,), (0, 1, 0)),)))
    with pytest.raises(ValueError, match="no node set 'SET1 5'"):
        build_structure(bulk, replace(settings, focus="SET1 5"))
    wrong_side = replace(settings, contact=(replace(settings.contact[0],
                                                    moving_side="master"),))
    with pytest.raises(ValueError, match="the master side must belong to the moving part"):
        build_structure(bulk, wrong_side)
    # sweep and taper are allowed (tests/structure/test_planform.py); dihedral is not
    tilted = replace(settings.aero, corners_m=np.array(
        [[0, 0, 0], [0.2, 0, 0], [0.2, 0.3, 0.05], [0, 0.3, 0.05]], float))
    s = build_structure(bulk, replace(settings, aero=tilted))
    with pytest.raises(ValueError, match=r"corners_mm: .*one plane z = const \(dihedral"):
        planform_corners(s, 0.0)
