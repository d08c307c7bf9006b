"""Stage cache: keys follow the settings, files are atomic, damaged files count as missing."""

from dataclasses import dataclass, replace
from types import MappingProxyType

import numpy as np
import pytest

from telewing.config import Config
from telewing.study.cache import (
    StageStore,
    dumps,
    is_complete,
    loads,
    settings_key,
    write_atomic,
)
from telewing.study.runner import point_key, stage_keys, state_key


def test_keys_change_exactly_with_the_settings_a_stage_depends_on():
    base = Config()
    k0 = stage_keys(base)
    flutter = replace(base, flutter=replace(base.flutter, n_speeds=30))
    assert stage_keys(flutter) == k0  # mesh, reference, identification unchanged
    s0 = state_key(base, k0["identification"], 1.5)
    assert state_key(flutter, k0["identification"], 1.5) == s0
    assert point_key(flutter, s0, 20e3, 0.0) != point_key(base, s0, 20e3, 0.0)
    swarm = replace(base, identification=replace(base.identification, seed=1))
    k1 = stage_keys(swarm)
    assert k1["reference"] == k0["reference"] and k1["identification"] != k0["identification"]
    thick = replace(base, geometry=replace(base.geometry, skin_thickness_m=0.0025))
    assert stage_keys(thick)["mesh"] != k0["mesh"]
    assert settings_key(np.arange(3.0)) != settings_key(np.arange(3.0) + 1e-12)


def test_store_round_trip_with_mapping_proxies_and_damaged_files(tmp_path):
    store = StageStore.create(tmp_path)
    value = {"sets": MappingProxyType({"a": np.arange(4)})}
    store.save("stage", "k", value)
    back = store.load("stage", "k")
    assert isinstance(back["sets"], MappingProxyType)
    assert np.array_equal(back["sets"]["a"], np.arange(4))
    assert loads(dumps(value))["sets"]["a"].sum() == 6
    store.path("stage", "bad").write_bytes(b"\x80\x05truncated")
    assert store.load("stage", "bad") is None
    assert store.load("stage", "missing") is None
    calls = []
    v, hit = store.get_or_compute("stage", "new", lambda: calls.append(1) or 7)
    assert (v, hit, calls) == (7, False, [1])
    assert store.get_or_compute("stage", "new", lambda: 8) == (7, True)


def test_atomic_write_leaves_the_old_file_on_failure(tmp_path):
    path = tmp_path / "f.txt"
    write_atomic(path, "old")


    with pytest.raises(TypeError):
        write_atomic(path, object())  # not bytes: fails before replacing
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["f.txt"]


@dataclass(frozen=True)
class Inner:
    a: int
    b: int


@dataclass(frozen=True)
class Outer:
    inner: Inner
    c: int


def test_a_result_pickled_before_a_field_was_added_counts_as_missing(tmp_path):
    """A pickle restores the instance's fields as stored: a result cached by an older version
    of its class (e.g. a StateResult from before ``classes``, nested in an identification
    result) must be recomputed, not returned to fail later."""
    store = StageStore.create(tmp_path)
    good = Outer(Inner(1, 2), 3)
    assert is_complete(good)
    store.save("stage", "good", good)
    assert store.load("stage", "good") == good
    stale = Outer(Inner(1, 2), 3)
    object.__delattr__(stale.inner, "b")  # as if Inner had no field b when it was pickled
    assert not is_complete(stale)
    store.save("stage", "stale", stale)
    assert store.path("stage", "stale").is_file()
    assert store.load("stage", "stale") is None
    assert store.get_or_compute("stage", "stale", lambda: good) == (good, False)
    assert store.load("stage", "stale") == good
    assert is_complete({"not": "a dataclass"}) and is_complete(None)
