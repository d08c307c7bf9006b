"""The element-kind registry (telewing.fem.kinds, docs/fem.md "Element kinds"): complete for every
kind the package uses, consistent with itself and with the kernels, an unknown kind a clear
error, and the format codes of the VTU, gmsh and Nastran modules read from it."""

import re
from pathlib import Path

import numpy as np
import pytest

from telewing.fem import mesh as fem_mesh
from telewing.fem.elements import block_matrices
from telewing.fem.kinds import ELEMENT_KINDS, ElementKind, element_kind
from telewing.fem.materials import STEEL
from telewing.fem.mesh import ElementBlock, Mesh

PACKAGE = Path(__file__).resolve().parents[2] / "src" / "telewing"

#: One element of each kind (gmsh node order), on the nodes of a unit cube and a wedge above it.
NODES = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                  [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1],
                  [0, 0, 2], [1, 0, 2], [0, 1, 2]], float)
ONE_OF_EACH = {"quad4_shell": [0, 1, 2, 3], "tri3_shell": [0, 1, 3],
               "hex8": [0, 1, 2, 3, 4, 5, 6, 7], "wedge6": [4, 5, 7, 8, 9, 10], "rod2": [0, 6]}
SECTIONS = {"thickness_m": 0.002, "area_m2": 1e-4}


def _block(name: str) -> ElementBlock:
    section = element_kind(name).section
    extra = {section: SECTIONS[section]} if section else {}
    return ElementBlock(name, [ONE_OF_EACH[name]], STEEL, name=name, **extra)


def test_every_kind_the_package_names_is_registered():
    """Kind names in ``ElementBlock("...")`` anywhere, and in ``kind == "..."`` in the
    packages that handle element kinds (elsewhere ``kind`` is, for example, a flutter point's)."""
    block = re.compile(r"""ElementBlock\(\s*["'](\w+)["']""")
    compare = re.compile(r"""kind\s*==\s*["'](\w+)["']""")
    used = set()
    for path in PACKAGE.rglob("*.py"):
        text = path.read_text()
        used.update(block.findall(text))
        if path.relative_to(PACKAGE).parts[0] in ("fem", "geometry", "io", "verification"):
            used.update(compare.findall(text))
    assert {"quad4_shell", "hex8", "rod2"} <= used, "the scan found too few kinds"
    assert used <= set(ELEMENT_KINDS), sorted(used - set(ELEMENT_KINDS))
    assert set(ONE_OF_EACH) == set(ELEMENT_KINDS)


def test_records_are_complete_and_consistent():
    for name, kind in ELEMENT_KINDS.items():
        assert isinstance(kind, ElementKind) and kind.name == name
        assert kind.n_dofs == kind.n_nodes * kind.dofs_per_node
        assert kind.dofs_per_node == (6 if kind.is_shell else 3)
        assert kind.section == {"shell": "thickness_m", "solid": None, "rod": "area_m2"}[
            kind.family]
        # every edge once; every corner's neighbours are its edges
        edges = {frozenset(e) for e in kind.edges}
        assert len(edges) == len(kind.edges)
        assert {i for e in kind.edges for i in e} == set(range(kind.n_nodes))
        for corner, *neighbours in kind.corners:
            assert all(frozenset((corner, n)) in edges for n in neighbours)
        if kind.family != "rod":
            assert sorted(c[0] for c in kind.corners) == list(range(kind.n_nodes))
            assert {len(c) for c in kind.corners} == {3 if kind.is_shell else 4}
    labels = [k.label for k in ELEMENT_KINDS.values()]
    assert len(set(labels)) == len(labels)
    assert list(ELEMENT_KINDS) == ["quad4_shell", "tri3_shell", "hex8", "wedge6", "rod2"]


def test_a_bad_record_is_an_error():
    good = element_kind("tri3_shell")
    fields = {f: getattr(good, f) for f in good.__dataclass_fields__}
    with pytest.raises(ValueError, match="family 'plate'"):
        ElementKind(**{**fields, "family": "plate"})
    with pytest.raises(ValueError, match="outside 0..2"):
        ElementKind(**{**fields, "edges": ((0, 3),)})
    with pytest.raises(ValueError, match="not a permutation"):
        ElementKind(**{**fields, "vtk_node_order": (0, 1, 1)})


def test_unknown_kind_names_itself_and_the_known_kinds():
    with pytest.raises(ValueError, match="unknown element kind 'beam2'") as info:
        element_kind("beam2")
    assert all(name in str(info.value) for name in ELEMENT_KINDS)
    with pytest.raises(ValueError, match=r"block 'spar': unknown element kind 'beam2'; allowed"):
        ElementBlock("beam2", [[0, 1]], STEEL, name="spar")
    with pytest.raises(ValueError, match="unknown element kind"):
        element_kind(["hex8"])


def test_the_registry_is_the_only_kind_table():
    """No module keeps its own (nodes, DOFs per node) or shell table beside the registry."""
    assert not hasattr(fem_mesh, "ELEMENT_KINDS") and not hasattr(fem_mesh, "SHELL_KINDS")


@pytest.mark.parametrize("name", list(ELEMENT_KINDS))
def test_the_kernel_of_each_kind_has_the_registered_size(name):
    kind = element_kind(name)
    block = _block(name)
    k_e, m_e = block_matrices(block, NODES)
    assert k_e.shape == m_e.shape == (1, kind.n_dofs, kind.n_dofs)
    np.testing.assert_allclose(k_e, np.swapaxes(k_e, 1, 2), rtol=0, atol=1e-9 * np.abs(k_e).max())
    with pytest.raises(ValueError, match=rf"shape \(n_elements, {kind.n_nodes}\)"):
        ElementBlock(name, [list(range(kind.n_nodes + 1))], STEEL, thickness_m=1.0, area_m2=1.0)


def test_format_codes_agree_with_meshio():
    import meshio  # a required dependency (pyproject.toml): no skip
    from meshio._vtk_common import meshio_to_vtk_type
    from meshio.gmsh.common import _gmsh_to_meshio_type

    for kind in ELEMENT_KINDS.values():
        assert meshio_to_vtk_type[kind.meshio_type] == kind.vtk_cell_type
        assert _gmsh_to_meshio_type[kind.gmsh_type] == kind.meshio_type
        assert meshio.Mesh(NODES, [(kind.meshio_type, [ONE_OF_EACH[kind.name]])]).cells[0].dim \
            == {"shell": 2, "solid": 3, "rod": 1}[kind.family]


def test_the_vtu_writer_uses_the_registry(tmp_path):
    import meshio  # a required dependency (pyproject.toml): no skip

    from telewing.io.vtu import write_vtu

    mesh = Mesh(NODES, tuple(_block(name) for name in ELEMENT_KINDS))
    m = meshio.read(write_vtu(tmp_path / "kinds.vtu", mesh))
    kinds = list(ELEMENT_KINDS.values())
    assert [c.type for c in m.cells] == [k.meshio_type for k in kinds]
    for cell, kind in zip(m.cells, kinds, strict=True):
        order = kind.vtk_node_order or range(kind.n_nodes)
        np.testing.assert_array_equal(cell.data, [np.asarray(ONE_OF_EACH[kind.name])[list(order)]])
    np.testing.assert_array_equal(np.concatenate(m.cell_data["element_kind"]), range(len(kinds)))
    np.testing.assert_allclose(np.concatenate(m.cell_data["thickness_m"]),
                               [SECTIONS["thickness_m"] if k.is_shell else 0.0 for k in kinds])


def test_the_nastran_mesher_and_report_tables_are_the_registry():
    from telewing.commands import mesh as mesh_command
    from telewing.geometry import quality, wing_mesh
    from telewing.io.nastran.deck import NASTRAN95_KINDS
    from telewing.io.nastran.model import NASTRAN_ELEMENTS

    assert NASTRAN_ELEMENTS == {n: k.nastran_card for n, k in ELEMENT_KINDS.items()}
    assert NASTRAN95_KINDS == ("quad4_shell", "tri3_shell", "rod2")
    assert all(ELEMENT_KINDS[n].nastran95 for n in NASTRAN95_KINDS)
    assert wing_mesh._GMSH_KINDS == {k.gmsh_type: k for k in ELEMENT_KINDS.values()
                                     if k.family != "rod"}
    for module in (mesh_command, quality, wing_mesh):  # no own kind tables left
        assert not [v for v in vars(module).values()
                    if isinstance(v, dict) and {"quad4_shell", "hex8"} <= set(v)], module
    for name in ELEMENT_KINDS:
        xyz = NODES[ONE_OF_EACH[name]][None]
        assert quality.aspect_ratio(xyz, name).shape == (1,)
        assert quality.scaled_jacobian(xyz, name).shape == (1,)
    with pytest.raises(ValueError, match="unknown element kind 'beam2'; allowed"):
        quality.aspect_ratio(NODES[None, :2], "beam2")
