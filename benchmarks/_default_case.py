"""Shared set-up of the probes: the default case at a mesh preset and its contact reference.

Not a benchmark itself (no ``main``); the probes next to it import it (a script's own folder is
on ``sys.path``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from telewing.config import Config
from telewing.contact.reference import ReferenceModel, build_reference_model, reference_static
from telewing.contact.solve import ContactSolution
from telewing.geometry.model import WingModel
from telewing.study.settings import ReferenceSettings
from telewing.study.stages import mesh_stage


@dataclass(frozen=True)
class DefaultCase:
    """The default study configuration at a preset, its wing at the reference extension, the
    assembled contact reference and its static solution (1 Pa on the lower skin)."""

    config: Config
    reference_settings: ReferenceSettings
    model: WingModel
    reference: ReferenceModel
    static: ContactSolution


def default_case(preset: str) -> DefaultCase:
    """Mesh the default wing at ``preset``, assemble its contact reference at the reference
    extension and solve the static case."""
    config = Config()
    config = replace(config, mesh=replace(config.mesh, preset=preset))
    rs = ReferenceSettings.of(config)
    model = mesh_stage(config.wing_settings()).at_extension(rs.extension_m)
    ref = build_reference_model(model, rs.supports)
    return DefaultCase(config, rs, model, ref, reference_static(ref, rs.pressure_pa))
