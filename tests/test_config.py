"""Study configuration: file units, round trip, and every bad-input case of issue 7."""

import math
import tomllib

import pytest

from telewing.commands.init import config_text
from telewing.config import Config, ConfigError, config_from_dict, load_config, to_file_dict


def test_defaults_round_trip_through_file_units():
    assert config_from_dict(to_file_dict(Config())) == Config()
    assert config_from_dict({}) == Config()


def test_init_text_is_the_default_configuration_and_documents_every_key():
    text = config_text()
    assert config_from_dict(tomllib.loads(text)) == Config()
    for table in to_file_dict(Config()).values():
        for key in table:
            assert f"{key} = " in text
    assert "shell_element_size_mm" in text and "allowed:" in text


def test_engineering_units_are_converted_to_si():
    c = config_from_dict({
        "geometry": {"chord_mm": 800, "skin_thickness_mm": 1.5,
                     "skin_material": {"youngs_modulus_mpa": 70000}},
        "identification": {"youngs_modulus_min_mpa": 100, "gap_max_mm": 0.5,
                           "rod_area_mm2": 2.0},
        "study": {"reference_altitude_km": 19.5, "aoa_sweep_deg": [0, 3],
                  "altitude_sweep_km": [18], "extensions_mm": [1000, 1600]},
        "mesh": {"preset": "coarse", "span_element_size_mm": 50},
    })
    assert c.geometry.chord_m == pytest.approx(0.8)
    assert c.geometry.skin_thickness_m == pytest.approx(1.5e-3)
    assert c.geometry.skin_material.youngs_modulus_pa == pytest.approx(70e9)
    assert c.geometry.skin_material.density_kgm3 == 2800.0
    assert c.identification.youngs_modulus_min_pa == pytest.approx(1e8)
    assert c.identification.gap_max_m == pytest.approx(5e-4)
    assert c.identification.rod_area_m2 == pytest.approx(2e-6)
    assert c.study.reference_altitude_m == pytest.approx(19500.0)
    assert c.study.aoa_sweep_rad == pytest.approx((0.0, math.radians(3)))
    assert c.study.extensions_m == pytest.approx((1.0, 1.6))
    assert c.mesh.mesh_settings().span_element_size_m == pytest.approx(0.05)
    assert config_from_dict(to_file_dict(c)) == c


def test_fitness_criterion_is_a_setting_with_the_measured_default():
    assert Config().identification.fitness == "relative_error"
    assert config_from_dict({"identification": {"fitness": "cosine"}}).identification.fitness \
        == "cosine"


def test_swarm_walls_are_a_setting_that_reaches_the_swarm():
    from telewing.study.settings import swarm_settings

    assert swarm_settings(Config()).pso.walls == "absorbing"
    c = config_from_dict({"identification": {"walls": "reflecting"}})
    assert swarm_settings(c).pso.walls == "reflecting"


def test_conditions_are_distinct_and_include_both_sweeps():
    c = Config()
    cond = c.study.conditions()
    assert len(cond) == 1 + 5 + 4  # reference shared by both sweeps
    assert cond[0] == (20000.0, 0.0)


#: (table, entries, words the message must contain) of every bad input of issue 7.
BAD = {
    "negative thickness": ({"geometry": {"skin_thickness_mm": -1}},
                           ["skin_thickness_mm", "(0, inf) mm"]),
    "zero thickness": ({"geometry": {"rib_thickness_mm": 0}}, ["rib_thickness_mm"]),
    "extension outside": ({"study": {"extensions_mm": [1000, 2100]}},
                          ["extensions_mm", "2100", "[1000, 2000] mm"]),
    "impossible geometry": ({"geometry": {"extension_max_mm": 3000,
                                          "span_mm": 3000}},
                            ["no contact overlap", "extension_max_mm", "extension 3000 mm"]),
    "actuator longer than the span": ({"geometry": {"actuator_length_mm": 3500}},
                                      ["[geometry] actuator_length_mm = 3500 mm",
                                       "span_mm = 3000 mm"]),
    "actuator taller than the airfoil": ({"geometry": {"middle_part_z_max_mm": 80}},
                                         ["middle_part_z_max_mm = 80 mm",
                                          "middle_part_z_max_mm < 56.5302 mm"]),
    "element larger than the chord": ({"mesh": {"shell_element_size_mm": 1500}},
                                      ["[mesh] shell_element_size_mm = 1500 mm",
                                       "chord_mm = 1000 mm"]),
    "alpha below 1": ({"identification": {"length_coefficient_min": 0.5}},
                      ["length_coefficient_min", "[1, inf)"]),
    "alpha reversed": ({"identification": {"length_coefficient_min": 6,
                                           "length_coefficient_max": 3}},
                       ["length_coefficient_min", "reversed"]),
    "h not positive": ({"identification": {"gap_min_mm": 0}}, ["gap_min_mm", "(0, inf) mm"]),
    "h reversed": ({"identification": {"gap_min_mm": 0.5, "gap_max_mm": 0.1}},
                   ["gap_min_mm", "reversed"]),
    "population < 1": ({"identification": {"n_particles": 0}}, ["n_particles", "[1, 10000]"]),
    "iterations < 1": ({"identification": {"n_iterations": 0}}, ["n_iterations"]),
    "unknown walls": ({"identification": {"walls": "periodic"}},
                      ["walls", "absorbing", "reflecting"]),
    "altitude outside atmosphere": ({"study": {"altitude_sweep_km": [18, 90]}},
                                    ["altitude_sweep_km", "90", "[0, 86] km"]),
    "reference altitude outside": ({"study": {"reference_altitude_km": -1}},
                                   ["reference_altitude_km", "[0, 86] km"]),
    "empty speed range": ({"flutter": {"speed_min_mps": 3000, "speed_max_mps": 2000}},
                          ["speed_min_mps", "empty speed range"]),
    "too few speeds": ({"flutter": {"n_speeds": 1}}, ["n_speeds", "[2, 100000]"]),
    "unknown key": ({"flutter": {"n_mode": 10}}, ["n_mode", "unknown key"]),
    "unknown table": ({"fluter": {}}, ["fluter", "unknown table"]),
    "wrong type number": ({"geometry": {"chord_mm": "1000"}}, ["chord_mm", "number"]),
    "wrong type integer": ({"identification": {"n_particles": 5.5}},
                           ["n_particles", "integer"]),
    "wrong type bool": ({"output": {"vtu": 1}}, ["vtu", "boolean"]),
    "wrong choice": ({"mesh": {"preset": "fine"}}, ["preset", "coarse or medium or paper"]),
    "no extensions": ({"study": {"extensions_mm": []}}, ["extensions_mm"]),
    "unknown fitness": ({"identification": {"fitness": "mse"}},
                        ["[identification] fitness", "cosine or cosine_magnitude or "
                         "relative_error"]),
    "flutter modes above computed": ({"flutter": {"n_modes": 20}}, ["n_modes"]),
    # piston theory needs M |aoa| <= 1 at Mach >= 4 (issue 15): |aoa| <= 1/4 rad = 14.3239 deg
    "aoa sweep beyond piston theory": ({"study": {"aoa_sweep_deg": [0, 89]}},
                                       ["[study] aoa_sweep_deg", "89 deg",
                                        "[-14.3239, 14.3239] deg", "M |aoa| <= 1"]),
    "aoa sweep just beyond the limit": ({"study": {"aoa_sweep_deg": [-14.33]}},
                                        ["aoa_sweep_deg", "-14.33 deg",
                                         "[-14.3239, 14.3239] deg"]),
    "reference aoa beyond piston theory": ({"study": {"reference_aoa_deg": 20}},
                                           ["[study] reference_aoa_deg = 20 deg",
                                            "[-14.3239, 14.3239] deg"]),
    "hump threshold negative": ({"flutter": {"hump_peak_g": -0.01}},
                                ["[flutter] hump_peak_g", "[0, 1]"]),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_is_an_error_naming_the_field(case):
    data, words = BAD[case]
    with pytest.raises(ConfigError) as info:
        config_from_dict(data)
    for w in words:
        assert w in str(info.value), str(info.value)
    assert " m;" not in str(info.value) and " m)" not in str(info.value)  # no SI leaks


def test_a_file_that_is_not_toml(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[study\nextensions_mm = [1000\n")
    with pytest.raises(ConfigError, match="not a valid TOML"):
        load_config(path)
    with pytest.raises(ConfigError, match="cannot read"):
        load_config(tmp_path / "missing.toml")


def test_aoa_limit_is_piston_theory_similarity_at_its_lowest_mach():
    """|aoa| <= max_similarity / min_mach = 1 / 4 rad: beyond it M |delta| >= M |aoa| > 1 on
    both faces of every panel at every Mach of piston theory's range (docs/aero_flutter.md)."""
    from telewing.aero.piston import PistonTheory
    from telewing.config import AOA_LIMIT_RAD

    theory = PistonTheory()
    assert AOA_LIMIT_RAD == theory.max_similarity / theory.min_mach == 0.25
    c = config_from_dict({"study": {"aoa_sweep_deg": [-14.3239, 0, 14.3239],
                                    "reference_aoa_deg": 14}})
    assert c.study.reference_aoa_rad == pytest.approx(math.radians(14))
    assert max(abs(a) for a in c.study.aoa_sweep_rad) <= AOA_LIMIT_RAD
    assert c.flutter.hump_peak_g == 0.01
    assert config_from_dict({"flutter": {"hump_peak_g": 0}}).flutter.hump_peak_g == 0.0
