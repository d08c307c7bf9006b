"""A user's own sliding structure through telewing's chain (docs/structure.md): settings from a
TOML ``[model]`` table (:mod:`.settings`), the structure at any morph position
(:mod:`.model`), the contact reference, rod identification and correlation (:mod:`.chain`)
and the flutter of each position (:mod:`.flutter`)."""

from .chain import (
    ChainResult,
    EquivalentSolution,
    ReferenceSolution,
    contact_reference,
    correlate_structure,
    equivalent_solution,
    identify_structure,
    rod_interfaces,
    run_chain,
)
from .flutter import StructureFlutter, flutter_basis, structure_flutter
from .model import StructureState, UserStructure, build_structure, read_structure
from .settings import StructureSettings, load_structure_settings, model_settings_from_toml

__all__ = [
    "ChainResult",
    "EquivalentSolution",
    "ReferenceSolution",
    "StructureFlutter",
    "StructureSettings",
    "StructureState",
    "UserStructure",
    "build_structure",
    "contact_reference",
    "correlate_structure",
    "equivalent_solution",
    "flutter_basis",
    "identify_structure",
    "load_structure_settings",
    "model_settings_from_toml",
    "read_structure",
    "rod_interfaces",
    "run_chain",
    "structure_flutter",
]
