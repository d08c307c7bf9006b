"""SET1, BSURF and BSURFS cards of named sets (telewing.io.nastran.set_cards; docs/bulk_data.md,
"Writing sets"): a small model's sets written and read back node for node, and the errors."""

import numpy as np
import pytest

from telewing.fem.dofs import build_dof_map
from telewing.fem.materials import ALUMINIUM
from telewing.fem.mesh import ElementBlock, Mesh
from telewing.fem.structured import box_hexes
from telewing.geometry.sets import FaceSet
from telewing.io.nastran import StructuralModel, add_set_cards, build_bdf

from .bulk_decks import write_and_read

pytestmark = pytest.mark.optional("pynastran")


@pytest.fixture()
def model():
    """Two hexes 10 mm long in x and, on their top face z = 10 mm, two quads whose normal is -Z
    (into the solid: the shells' own faces, not the solids' outward faces)."""
    nodes, hexes, grid = box_hexes(np.array([0.0, 0.01, 0.02]), np.array([0.0, 0.01]),
                                   np.array([0.0, 0.01]))
    top = grid[:, :, 1]
    quads = np.array([[top[0, 0], top[0, 1], top[1, 1], top[1, 0]],
                      [top[1, 0], top[1, 1], top[2, 1], top[2, 0]]])
    mesh = Mesh(nodes, (ElementBlock("hex8", hexes, ALUMINIUM, name="solid"),
                        ElementBlock("quad4_shell", quads, ALUMINIUM, thickness_m=1e-3,
                                     name="skin")))
    return StructuralModel(mesh, build_dof_map(mesh)), grid


def test_sets_round_trip(tmp_path, model):
    sm, grid = model
    x0 = grid[0].ravel()  # the x = 0 end face
    end = FaceSet.from_faces(sm.mesh.nodes_m, quads=[[x0[0], x0[1], x0[3], x0[2]]])
    if end.quad_normals[0, 0] > 0:  # outward is -X
        end = FaceSet.from_faces(sm.mesh.nodes_m, quads=[end.quads[0][::-1]])
    skin = FaceSet.from_faces(sm.mesh.nodes_m, quads=sm.mesh.blocks[1].connectivity)
    bulk, written = write_and_read(tmp_path / "sets.bdf", sm, 2,
                                   {"end": x0, "all": np.arange(12)}, {"end": end, "skin": skin})
    assert written.node_sets == {"end": "SET1 1001", "all": "SET1 1002"}
    assert written.face_sets == {"end": "BSURFS 1003", "skin": "BSURF 1004"}
    g = sm.node_grid_ids
    for name, faces in (("end", end), ("skin", skin)):
        got = bulk.face_sets[written.face_sets[name]]
        np.testing.assert_array_equal(bulk.grid_ids[got.quads], g[faces.quads])
        np.testing.assert_allclose(got.quad_normals, faces.quad_normals, atol=1e-14)
    np.testing.assert_allclose(bulk.face_sets["BSURFS 1003"].quad_normals, [[-1, 0, 0]],
                               atol=1e-14)
    np.testing.assert_array_equal(bulk.grid_ids[bulk.mesh.node_sets["SET1 1001"]], g[x0])


def test_set_card_errors(model):
    sm, _ = model
    skin = sm.mesh.blocks[1].connectivity
    # reversed, the skin is the solids' outward top: written as BSURFS
    bdf, _ = build_bdf(sm, 2)
    outward_top = FaceSet.from_faces(sm.mesh.nodes_m, quads=skin[:, ::-1])
    assert add_set_cards(bdf, sm, face_sets={"top": outward_top}).face_sets == \
        {"top": "BSURFS 1001"}
    # one shell face and one solid face: neither card
    mixed = FaceSet.from_faces(sm.mesh.nodes_m, quads=[skin[0], skin[1, ::-1]])
    with pytest.raises(ValueError, match="face set 'mixed': its faces are neither all faces "
                                         "of solids nor all shell elements with their own "
                                         "normal"):
        add_set_cards(bdf, sm, face_sets={"mixed": mixed}, first_id=2000)
    bdf.add_set1(1003, [1, 2])
    with pytest.raises(ValueError, match=r"set ids \[1001, 1003\] are already used"):
        add_set_cards(bdf, sm, node_sets={"a": [0], "b": [1], "c": [2]})
