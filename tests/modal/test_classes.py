"""Mode classes by kinetic energy (docs/modal.md) on shapes whose class is known exactly."""

import numpy as np
import pytest
import scipy.sparse as sp

from telewing.fem.dofs import DofMap
from telewing.modal.classes import MODE_CLASSES, classify_modes

# a 5 (chordwise) x 4 (spanwise) grid of wing nodes at Z = 0 plus 3 nodes of a local part
X, Y = np.meshgrid(np.linspace(0.0, 1.0, 5), np.linspace(0.0, 3.0, 4), indexing="ij")
WING = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
LOCAL = np.array([[0.3, -1.0, 0.0], [0.3, -1.5, 0.0], [0.3, -2.0, 0.0]])
NODES = np.vstack([WING, LOCAL])
N_WING = WING.shape[0]
INDEX = np.full((NODES.shape[0], 6), -1, dtype=np.int64)
INDEX[:, :3] = np.arange(3 * NODES.shape[0]).reshape(-1, 3)
DOFS = DofMap(INDEX, 3 * NODES.shape[0])
MASSES = np.linspace(1.0, 2.0, NODES.shape[0])  # lumped, different per node [kg]
M = sp.diags(np.repeat(MASSES, 3)).tocsr()


def _mode(u: np.ndarray) -> np.ndarray:
    """Mass-normalise nodal translations (n_nodes, 3) into a DOF vector."""
    phi = u.ravel()
    return phi / np.sqrt(phi @ (M @ phi))


def _classify(*shapes):
    phi = np.column_stack([_mode(u) for u in shapes])
    return classify_modes(phi, M, DOFS, NODES, np.arange(N_WING), np.arange(N_WING, len(NODES)))


def _field(component, values_wing, values_local=None):
    u = np.zeros((NODES.shape[0], 3))
    u[:N_WING, component] = values_wing
    if values_local is not None:
        u[N_WING:, component] = values_local
    return u


def test_shapes_of_known_class():
    y, x = WING[:, 1], WING[:, 0]
    bending = _field(2, (y / 3.0) ** 2)
    # pitch about each station's mass centre: pure section rotation
    stations = np.unique(y)
    pitch = np.zeros(N_WING)
    for s in stations:
        at = y == s
        xc = np.average(x[at], weights=MASSES[:N_WING][at])
        pitch[at] = (x[at] - xc) * (s / 3.0)
    torsion = _field(2, pitch)
    inplane = _field(0, y / 3.0)
    local = _field(2, 0.01 * np.ones(N_WING), np.ones(3))
    # a chordwise wave without its (mass-weighted) heave and pitch at every station: a
    # skin-panel shape, nothing of it is section motion
    wave = np.cos(np.pi * 4 * x)
    for s in stations:
        at = y == s
        sw = np.sqrt(MASSES[:N_WING][at])
        a = np.column_stack([np.ones(at.sum()), x[at]])
        coef = np.linalg.lstsq(a * sw[:, None], wave[at] * sw, rcond=None)[0]
        wave[at] -= a @ coef
    panel = _field(2, wave)
    c = _classify(bending, torsion, inplane, local, panel)
    assert c.classes == ("bending", "torsion", "in-plane", "actuator-local", "panel")
    assert set(c.classes) <= set(MODE_CLASSES)
    np.testing.assert_allclose(c.normal, [1, 1, 0, 1, 1], atol=1e-12)
    np.testing.assert_allclose(c.inplane, [0, 0, 1, 0, 0], atol=1e-12)
    assert c.torsion[0] == pytest.approx(0.0, abs=1e-12)
    assert c.torsion[1] == pytest.approx(1.0, abs=1e-12)
    assert c.section[0] == pytest.approx(1.0, abs=1e-12)
    assert c.section[4] == pytest.approx(0.0, abs=1e-12)
    # energy share of the local part: its nodes' mass times 1^2 over the total
    m_loc = MASSES[N_WING:].sum()
    m_wing = (MASSES[:N_WING] * 0.01**2).sum()
    assert c.local[3] == pytest.approx(m_loc / (m_loc + m_wing), rel=1e-12)
    np.testing.assert_array_equal(c.out_of_plane, [0, 1])


def test_mixed_bending_torsion_is_classed_by_its_larger_share():
    y, x = WING[:, 1], WING[:, 0]
    heave = (y / 3.0)
    pitch = (x - 0.5) * (y / 3.0)  # uniform masses per station are not needed: fractions add
    c = _classify(_field(2, heave + 0.2 * pitch), _field(2, 0.1 * heave + pitch))
    assert c.classes == ("bending", "torsion")
    assert c.torsion[0] < 0.1 and c.torsion[1] > 0.7
    rows = c.rows(np.array([10.0, 20.0]))
    assert rows[1]["class"] == "torsion" and rows[1]["frequency_hz"] == 20.0
    assert rows[0]["normal_fraction"] == pytest.approx(1.0)


def test_shape_mismatch_is_an_error():
    with pytest.raises(ValueError, match="mode shapes must have shape"):
        classify_modes(np.zeros((5, 2)), M, DOFS, NODES, np.arange(N_WING), np.arange(3))


def test_span_strips_group_rows_and_unstructured_nodes():
    from telewing.modal.classes import span_strips

    y = np.array([0.0, 0.0, 0.015, 0.021, 0.05, 0.05, 0.3])
    np.testing.assert_array_equal(span_strips(y, 0.02), [0, 0, 0, 1, 2, 2, 3])


def test_torsion_is_found_on_nodes_without_common_spanwise_rows():
    """Unstructured skins (paper preset): every node at its own span position."""
    rng = np.random.default_rng(0)
    y = WING[:, 1] + rng.uniform(-0.004, 0.004, N_WING)
    nodes = NODES.copy()
    nodes[:N_WING, 1] = y
    x = WING[:, 0]
    shapes = [_field(2, (x - 0.5) * y / 3.0), _field(2, (y / 3.0) ** 2)]
    phi = np.column_stack([_mode(u) for u in shapes])
    c = classify_modes(phi, M, DOFS, nodes, np.arange(N_WING), np.arange(N_WING, len(nodes)))
    assert c.classes == ("torsion", "bending")
    assert c.torsion[0] > 0.9 and c.torsion[1] < 0.01
