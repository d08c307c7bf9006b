"""``telewing init [FILE]``: write a fully commented study configuration (TOML).

Every setting of every stage appears with its description, unit, default and allowed range
(from the settings' declarations, :mod:`telewing.config`); the values written are the built-in
defaults, so the file as written runs the default case. The mesh overrides are written
commented out (their values are the ``coarse`` preset's): uncommenting one replaces the
preset's value.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

from ..config import SECTIONS, Config, file_fields, file_range, to_file_dict
from ..geometry.settings import MeshSettings
from ..io.files import write_atomic

PROG = "telewing init"


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "init", help="write a fully commented study configuration (TOML)",
        description="Write a study configuration with every setting, its unit, default and "
                    "allowed range, for `telewing run CONFIG.toml`.")
    p.add_argument("file", nargs="?", default="telewing.toml", metavar="FILE",
                   help="file to write (default telewing.toml; '-' prints it)")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p.set_defaults(func=run)


def toml_value(value) -> str:
    """A TOML literal of a configuration value (file units)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + " }"
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, float):
        return repr(value)
    return str(value)


#: Header comment of each table.
TITLES = {
    "mesh": "Mesh density: a preset (coarse, medium, paper) and optional overrides.",
    "geometry": "The telescopic wing: dimensions, thicknesses, materials (docs/geometry.md).",
    "supports": "Forms of the wing's supports (docs/contact.md, Supports).",
    "reference": "The frictionless hard-contact reference model (docs/contact.md).",
    "identification": "Particle swarm identification of (E, h, alpha) (docs/equivalence.md); "
                      "E searched as log10 E.",
    "modes": "Modal solutions and correlation (docs/modal.md, docs/equivalence.md).",
    "flutter": "Panels, piston theory and the flutter solver (docs/aero_flutter.md).",
    "study": "Morph states and flight conditions (docs/study.md).",
    "output": "Files written besides summary.json and flutter.csv.",
}


def _entry(ff, value, commented: bool = False) -> list[str]:
    unit = "" if ff.unit == "-" else f" [{ff.unit}]"
    lines = [f"# {ff.meta['description']}{unit}",
             f"# default: {toml_value(value)}; allowed: {file_range(ff)}"]
    if dataclasses.is_dataclass(ff.default):
        lines[1] = (f"# default: {toml_value(value)}; allowed: youngs_modulus_mpa > 0, "
                    "-1 < poisson_ratio < 0.5, density_kgm3 >= 0")
    lines[1] = lines[1].replace("True or False", "true or false")
    lines.append(f"{'# ' if commented else ''}{ff.key} = {toml_value(value)}")
    return lines


def config_text(config: Config | None = None) -> str:
    """The commented TOML text of a configuration (default: the built-in defaults)."""
    config = Config() if config is None else config
    values = to_file_dict(config)
    out = ["# telewing study configuration: `telewing run THIS_FILE --out DIR`.",
           "# Engineering units (every key names its unit); unknown keys are errors.", ""]
    for name, cls in SECTIONS.items():
        out += [f"# {TITLES[name]}", f"[{name}]"]
        for ff in file_fields(cls):
            out += _entry(ff, values[name][ff.key])
            out.append("")
        if name == "mesh":
            out.append("# Element-size overrides of the preset (values shown: coarse preset).")
            mesh = config.mesh.mesh_settings()
            for ff in file_fields(MeshSettings):
                value = getattr(mesh, ff.name)
                shown = value / ff.factor if isinstance(value, float) else value
                shown = float(f"{shown:.12g}") if isinstance(shown, float) else shown
                out += _entry(ff, shown, commented=ff.name not in config.mesh.overrides)
                out.append("")
    return "\n".join(out).rstrip() + "\n"


def run(args) -> int:
    text = config_text()
    if args.file == "-":
        sys.stdout.write(text)
        return 0
    path = Path(args.file)
    if path.exists() and not args.force:
        print(f"{PROG}: error: {path} exists (use --force to overwrite)", file=sys.stderr)
        return 2
    try:
        write_atomic(path, text)
    except OSError as exc:
        print(f"{PROG}: error: cannot write {path}: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {path}")
    return 0

