"""The [model] table of a user's structure (docs/structure.md): the example's file read into SI
settings, and every error message naming its key and what is allowed."""

import copy
import tomllib
from pathlib import Path

import numpy as np
import pytest

from telewing.config import ConfigError
from telewing.structure import load_structure_settings, model_settings_from_toml
from telewing.structure.settings import FaceSetRef

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "sliding_plate"


@pytest.fixture()
def table():
    with (EXAMPLE / "study.toml").open("rb") as fh:
        return tomllib.load(fh)["model"]


def test_the_example_file_in_si(table):
    s = load_structure_settings(EXAMPLE / "study.toml")
    assert s.bdf_path == (EXAMPLE / "plate_in_channel.bdf").resolve()
    assert s.units == "mm-t-s-N-MPa" and s.spc_id == 1 and s.mpc_id == 2
    assert s.positions_m == pytest.approx((0.0, 0.04, 0.08), abs=1e-15)
    assert s.load.load_id == 10 and s.focus == "SET1 20"
    assert [p.name for p in s.contact] == ["upper", "lower"]
    assert s.contact[0].slave == FaceSetRef(key="BSURFS 11")
    assert s.contact[1].master == FaceSetRef(key="BSURFS 14")
    assert s.moving[0].pids == (1, 2) and s.moving[0].direction == (0.0, 1.0, 0.0)
    assert (s.normal_axis, s.span_axis) == (2, 1)
    np.testing.assert_allclose(s.aero.corners_m[2], [0.2, 0.3, 0.0], atol=1e-15)
    assert (s.aero.n_chord, s.aero.n_span, s.aero.altitude_m) == (8, 12, 12000.0)
    assert s.aero.airfoil == "flat" and s.aero.moves
    # telewing's own [identification] and [flutter] settings, reused
    assert (s.identification.pso.n_particles, s.identification.pso.n_iterations,
            s.identification.pso.seed) == (8, 6, 0)
    assert s.identification.bounds.gap_m == (5e-5, 1e-3)
    assert s.identification.update == "woodbury" and s.identification.wing_side_move == \
        "offset_rods"
    assert (s.flutter.n_modes, s.flutter.speed_min_mps, s.flutter.n_speeds) == (12, 1200.0, 46)


def test_defaults_and_alternative_forms(table):
    t = {k: table[k] for k in ("bdf", "units", "contact", "moving", "positions_mm")}
    t["load"] = {"pressure_pa": -500.0, "surface": {"faces": [[1, 1], [2, 2]]}}
    t["contact"] = copy.deepcopy(t["contact"])
    t["contact"][0]["slave"] = {"faces": [[1101, 2]]}
    t["contact"][0]["tie"] = [[1.0, 0.0, 0.0]]
    t["moving"] = [{"nodes": "SET1 21", "direction": [0.0, 0.6, 0.8]}]
    t["units"] = "SI"
    t["aero"] = {"use_deck": True, "density_kgm3": 0.5, "sound_speed_mps": 300.0,
                 "airfoil": "0012"}
    s = model_settings_from_toml(t, EXAMPLE)
    assert s.units == "SI" and s.spc_id is None and s.focus is None and s.aero.use_deck
    assert s.load.surface.faces == ((1, 1), (2, 2)) and s.load.pressure_pa == -500.0
    assert s.contact[0].slave.faces == ((1101, 2),)
    assert s.contact[0].tie_directions == ((1.0, 0.0, 0.0),)
    assert s.moving[0].node_set == "SET1 21" and s.moving[0].pids == ()
    assert (s.n_modes, s.n_correlation_modes, s.base_state) == (8, 4, "loaded")
    assert (s.aero.n_span, s.aero.density_kgm3, s.aero.altitude_m) == (None, 0.5, None)
    assert s.identification.pso.n_particles == 50  # [identification]'s default
    assert s.guides == ()
    g = model_settings_from_toml({**t, "guide": [dict(_GUIDE, components="31", min_mm=-40.0)]},
                                 EXAMPLE).guides[0]
    assert (g.node_set, g.components, g.axis) == ("SET1 21", (0, 2), 1)
    assert (g.min_m, g.max_m) == (pytest.approx(-0.04, abs=1e-15), 0.0)
    g = model_settings_from_toml({**t, "guide": [_GUIDE]}, EXAMPLE).guides[0]
    assert g.min_m == -np.inf


def _set(table, path, value):
    t = copy.deepcopy(table)
    node = t
    for key in path[:-1]:
        node = node[key]
    if value is _DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return t


_DELETE = object()
#: A valid [[model.guide]] of the example (its moving plate's nodes, X held where Y < 0).
_GUIDE = {"nodes": "SET1 21", "components": "1", "axis": "y", "max_mm": 0.0}

ERRORS = [
    (("units",), "cm", "[model] units = 'cm' is not one of 'mm-t-s-N-MPa', 'm-kg-s-N-Pa', "
                       "'mm-kg-ms-kN-GPa', 'in-lbf-s', 'SI'"),
    (("colour",), "red", "[model]: unknown key 'colour'; allowed keys: bdf, units"),
    (("bdf",), _DELETE, "[model]: missing key 'bdf'"),
    (("bdf",), "nowhere.bdf", "[model] bdf = 'nowhere.bdf': no such file"),
    (("bdf",), 3, "[model] bdf must be a string, got integer 3"),
    (("ignore",), "EIGRL", "[model] ignore must be an array of card names"),
    (("spc",), 1.5, "[model] spc must be an integer, got float 1.5"),
    (("positions_mm",), [], "[model] positions_mm must be a non-empty array"),
    (("positions_mm",), [0.0, 2e6], "[model] positions_mm = 2e+06 mm is outside the allowed "
                                    "range [-1e+06, 1e+06] mm"),
    (("positions_mm",), [0.0, 0.0], "[model] positions_mm has repeated values"),
    (("positions_mm",), [0.0, "a"], "[model] positions_mm must be a number, got string 'a'"),
    (("n_modes",), 0, "[model] n_modes = 0 is outside the allowed range [1, 200]"),
    (("n_correlation_modes",), 13, "[model] n_correlation_modes = 13 must not exceed n_modes"),
    (("base_state",), "open", "[model] base_state = 'open' is not one of 'loaded', "
                              "'touching'"),
    (("normal_axis",), "w", "[model] normal_axis = 'w' is not one of 'x', 'y', 'z'"),
    (("span_axis",), "z", "[model] normal_axis and span_axis must differ"),
    (("correlate_positions",), "yes", "[model] correlate_positions must be a boolean (true or "
                                      "false), got string"),
    (("focus",), 20, "[model] focus must be a string, got integer 20"),
    (("load",), "10", "[model] load must be a load set id (integer) or a table"),
    (("load",), {"pressure_pa": 1.0}, "[model] load: missing key 'surface'"),
    (("load",), {"pressure_pa": 0.0, "surface": "BSURF 1"},
     "[model] load.pressure_pa must be non-zero"),
    (("load",), {"pressure_pa": 2e9, "surface": "BSURF 1"},
     "[model] load.pressure_pa = 2e+09 Pa is outside the allowed range [-1e+09, 1e+09] Pa"),
    (("load",), {"pressure_pa": 1.0, "surface": "SET1 3"},
     "[model] load.surface = 'SET1 3' is not a face set key: allowed 'BSURF <id>', "
     "'BSURFS <id>' or { faces = [[eid, face], ...] }"),
    (("load",), {"pressure_pa": 1.0, "surface": {"faces": [[1, 0]]}},
     "[model] load.surface.faces must be a non-empty array of [element id, face number] pairs "
     "of positive integers"),
    (("load",), {"pressure_pa": 1.0, "surface": {"face": [[1, 1]]}},
     "[model] load.surface: unknown key 'face'; allowed keys: faces"),
    (("contact",), [], "[model] contact must be a non-empty array of tables"),
    (("contact", 0, "slave"), _DELETE, "[model] contact[0]: missing key 'slave'"),
    (("contact", 0, "friction"), 0.1, "[model] contact[0]: unknown key 'friction'; allowed "
                                      "keys: name, slave, master, moving_side, tie"),
    (("contact", 0, "moving_side"), "both", "[model] contact[0].moving_side = 'both' is not "
                                            "one of 'slave', 'master'"),
    (("contact", 0, "master"), 12, "[model] contact[0].master must be a face set key"),
    (("contact", 0, "tie"), [[1.0, 1.0, 0.0]], "[model] contact[0].tie[0] = [1.0, 1.0, 0.0] "
                                               "must be a unit vector (length 1.41421"),
    (("contact", 1, "name"), "upper", "[model] contact: contact pair names must differ"),
    (("moving",), {}, "[model] moving must be a non-empty array of tables"),
    (("moving", 0, "nodes"), "SET1 21", "[model] moving[0]: give exactly one of 'nodes' (a "
                                        "node set) or 'pids'"),
    (("moving", 0, "direction"), _DELETE, "[model] moving[0]: missing key 'direction'"),
    (("moving", 0, "direction"), [0.0, 2.0, 0.0], "[model] moving[0].direction = [0.0, 2.0, "
                                                  "0.0] must be a unit vector"),
    (("moving", 0, "direction"), [0.0, 1.0], "[model] moving[0].direction must be an array "
                                             "of 3 numbers"),
    (("moving", 0, "pids"), [], "[model] moving[0].pids must be a non-empty array"),
    (("guide",), {"nodes": "SET1 21"}, "[model] guide must be a non-empty array of tables"),
    (("guide",), [dict(_GUIDE, components="17")], "[model] guide[0].components = '17': "
                                                  "Nastran component digits 1-6"),
    (("guide",), [dict(_GUIDE, components="11")], "each at most once"),
    (("guide",), [dict(_GUIDE, axis="r")], "[model] guide[0].axis = 'r' is not one of 'x', "
                                           "'y', 'z'"),
    (("guide",), [{k: v for k, v in _GUIDE.items() if k != "max_mm"}],
     "[model] guide[0]: give min_mm, max_mm or both"),
    (("guide",), [dict(_GUIDE, min_mm=5.0)], "[model] guide[0]: min_mm = 5 must be below "
                                             "max_mm = 0"),
    (("guide",), [{k: v for k, v in _GUIDE.items() if k != "nodes"}],
     "[model] guide[0]: missing key 'nodes'"),
    (("guide",), [dict(_GUIDE, region=1)], "[model] guide[0]: unknown key 'region'"),
    (("aero", "use_deck"), True, "[model.aero]: give exactly one of corners_mm (four points) "
                                 "or use_deck = true"),
    (("aero", "corners_mm"), [[0, 0, 0]], "[model.aero] corners_mm must be an array of 4 "
                                          "points"),
    (("aero", "n_span"), _DELETE, "[model.aero]: missing key 'n_span'"),
    (("aero", "n_chord"), 0, "[model.aero] n_chord = 0 is outside the allowed range "
                             "[1, 1000]"),
    (("aero", "altitude_m"), _DELETE, "[model.aero]: the air state is altitude_m or "
                                      "density_kgm3 and sound_speed_mps, one of the two; got "
                                      "neither"),
    (("aero", "altitude_m"), 90000.0, "[model.aero] altitude_m = 90000 m is outside the "
                                      "allowed range [0, 86000] m"),
    (("aero", "airfoil"), "00120", "[model.aero] airfoil = '00120' is not 'flat' or a NACA "
                                   "4-digit code"),
    (("aero", "moves"), 1, "[model.aero] moves must be a boolean"),
    (("aero", "wing"), 1, "[model.aero]: unknown key 'wing'"),
    (("identification", "n_particles"), 0, "[model.identification] n_particles = 0 is "
                                           "outside the allowed range [1, 10000]"),
    (("identification", "gap_max_mm"), 0.01, "[model.identification] gap_min_mm = 0.05 mm "
                                             "must be smaller than gap_max_mm = 0.01 mm"),
    (("identification", "wing_side_move"), "surface_nodes",
     "[model.identification] wing_side_move: not used here (a user's structure is identified "
     "by the swarm with offset rods)"),
    (("identification", "swarm"), 3, "[model.identification]: unknown key 'swarm'"),
    (("flutter", "n_span_panels"), 4, "[model.flutter] n_span_panels: not used here (the "
                                      "panels of a user's structure are [model.aero] n_span "
                                      "and n_chord)"),
    (("flutter", "method"), "k", "[model.flutter] method = 'k'; allowed: pk or p"),
]


@pytest.mark.parametrize(("path", "value", "message"), ERRORS,
                         ids=[".".join(map(str, e[0]))
                              + ("=<deleted>" if e[1] is _DELETE else f"={e[1]!r}"[:30])
                              for e in ERRORS])
def test_errors_name_the_key_and_what_is_allowed(table, path, value, message):
    with pytest.raises(ConfigError) as err:
        model_settings_from_toml(_set(table, path, value), EXAMPLE)
    assert message in str(err.value), str(err.value)


def test_air_state_given_twice(table):
    t = _set(table, ("aero", "density_kgm3"), 1.0)
    with pytest.raises(ConfigError, match=r"got \['altitude_m', 'density_kgm3'\]"):
        model_settings_from_toml(t, EXAMPLE)
