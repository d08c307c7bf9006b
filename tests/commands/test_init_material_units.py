"""``telewing init``: the material tables are commented in the file's units (E in MPa, issue 15)
and the text parses back to the defaults."""

import tomllib

from telewing.commands.init import TITLES, config_text
from telewing.config import Config, config_from_dict, file_fields
from telewing.geometry.settings import GeometrySettings

MATERIALS = ("skin_material", "spar_material", "rib_material", "actuator_material")


def _comment_of(text: str, key: str) -> list[str]:
    """The comment lines right above ``key = ...``."""
    lines = text.splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith(f"{key} = "))
    out = []
    for line in reversed(lines[:i]):
        if not line.startswith("#"):
            break
        out.insert(0, line)
    return out


def test_materials_are_commented_in_mpa_and_parse_back_to_the_defaults():
    text = config_text()
    defaults = Config().geometry
    for key in MATERIALS:
        description, allowed = _comment_of(text, key)
        assert description.endswith("[MPa, -, kg/m^3]"), description
        assert "[Pa" not in description
        assert "youngs_modulus_mpa > 0" in allowed
        value = tomllib.loads(f"v = {text.split(f'{key} = ')[1].splitlines()[0]}")["v"]
        e_mpa = getattr(defaults, key).youngs_modulus_pa / 1e6
        assert value["youngs_modulus_mpa"] == e_mpa  # 71000 MPa, not 7.1e10
    assert config_from_dict(tomllib.loads(text)) == Config()
    units = {ff.name: ff.unit for ff in file_fields(GeometrySettings)}
    assert {units[k] for k in MATERIALS} == {"MPa, -, kg/m^3"}


def test_table_comments_point_to_the_docs():
    for name, title in TITLES.items():
        assert "SPEC" not in title, name
    assert "docs/geometry.md" in TITLES["geometry"]


def test_every_setting_states_what_is_allowed():
    """Each ``# default: ...; allowed: ...`` line names a range, choices or a rule, never
    ``any`` (``[study] correlate_states`` said ``allowed: any`` for a boolean)."""
    lines = [line for line in config_text().splitlines() if line.startswith("# default:")]
    assert len(lines) > 80
    vague = [line for line in lines if line.endswith("allowed: any")]
    assert not vague, vague
