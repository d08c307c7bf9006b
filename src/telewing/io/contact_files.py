"""Files of the contact stage: VTU point fields, the JSON summary and the CSV tables — of the
built-in wing and of a user's structure alike (``telewing contact``, docs/contact.md and
docs/structure.md).

Written atomically (temporary file in the destination folder, then :func:`os.replace`).

- ``contact_static.vtu``: the mesh with ``displacement_m`` (n_nodes, 3) and, per contact slave
  node, ``contact_pressure_pa`` (positive in compression), ``contact_gap_m`` (positive open),
  ``contact_status`` (1 closed, 0 open, -1 not a contact slave node) and ``contact_interface``
  (index of the interface in the model's order, -1 none: 0 upper, 1 lower on the wing).
- ``contact_modes.vtu``: the mesh with ``mode_01`` ... (n_nodes, 3), translations of the
  mass-normalised mode shapes [m / sqrt(kg)].
- ``contact_summary.json``: see :func:`contact_record`.
- ``contact_frequencies.csv``: columns :data:`FREQUENCY_COLUMNS`: mode (from 1), frequency,
  the base state the modes are linearised about, the mode's class and its kinetic-energy
  fractions (:mod:`telewing.modal.classes`, docs/modal.md).
- ``contact_interfaces.csv``: columns :data:`INTERFACE_COLUMNS`.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ..contact.mortar import MortarCoupling
from ..contact.reference import BASE_STATES
from ..contact.solve import ContactSolution
from ..fem.dofs import DofMap
from ..fem.mesh import Mesh
from ..fem.modal import ModalSolution
from ..modal.classes import ModeClasses
from .files import write_atomic
from .vtu import write_vtu

FREQUENCY_COLUMNS = ("mode", "frequency_hz", "base_state", "class", "normal_fraction",
                     "inplane_fraction", "rotation_fraction", "local_fraction",
                     "torsion_fraction", "section_fraction")
INTERFACE_COLUMNS = ("interface", "n_slave_nodes", "n_closed", "closed_fraction",
                     "max_pressure_pa", "max_gap_mm", "contact_area_mm2")


def contact_point_fields(
    n_nodes: int, dofmap: DofMap, couplings: Mapping[str, MortarCoupling],
    solution: ContactSolution,
) -> dict[str, np.ndarray]:
    """Point data of the static solution for :func:`telewing.io.vtu.write_vtu`."""
    pressure = np.zeros(n_nodes)
    gap = np.zeros(n_nodes)
    status = np.full(n_nodes, -1, dtype=np.int8)
    which = np.full(n_nodes, -1, dtype=np.int8)
    for i, (c, st) in enumerate(zip(couplings.values(), solution.interfaces, strict=True)):
        pressure[c.slave_nodes] = st.pressure_pa
        gap[c.slave_nodes] = st.gap_m
        status[c.slave_nodes] = st.closed.astype(np.int8)
        which[c.slave_nodes] = i
    return {"displacement_m": dofmap.nodal_field(solution.u)[:, :3],
            "contact_pressure_pa": pressure, "contact_gap_m": gap,
            "contact_status": status, "contact_interface": which}


def mode_point_fields(dofmap: DofMap, modes: ModalSolution) -> dict[str, np.ndarray]:
    """Point data ``mode_01`` ... (translations, n_nodes x 3) of a modal solution."""
    phi = dofmap.nodal_field(modes.phi)[:, :3, :]
    return {f"mode_{j + 1:02d}": phi[:, :, j] for j in range(modes.n_modes)}


def interface_rows(couplings: Mapping[str, MortarCoupling],
                   solution: ContactSolution) -> list[dict]:
    """One summary row per interface (keys :data:`INTERFACE_COLUMNS`), engineering units."""
    rows = []
    for (name, c), st in zip(couplings.items(), solution.interfaces, strict=True):
        rows.append({
            "interface": name,
            "n_slave_nodes": int(st.closed.size),
            "n_closed": int(st.closed.sum()),
            "closed_fraction": float(st.closed.mean()),
            "max_pressure_pa": float(st.pressure_pa.max(initial=0.0)),
            "max_gap_mm": 1e3 * float(st.gap_m.max(initial=0.0)),
            "contact_area_mm2": 1e6 * float(c.area_m2),
        })
    return rows


def contact_record(
    dofmap: DofMap, couplings: Mapping[str, MortarCoupling], solution: ContactSolution,
    modes: ModalSolution, classes: ModeClasses | None = None, **metadata,
) -> dict:
    """The JSON summary of a contact run.

    Keys: the ``metadata`` given (preset, extension, supports, ``base_state``, timings, ...),
    then ``static`` (converged, iterations, history of (closed, changed) per iteration, solver
    backend and method, largest nodal displacement [mm], interfaces), ``modes`` (base state
    and its meaning, frequencies [Hz], number of rigid-body modes, converged, solver backend)
    and, with ``classes``, ``mode_classes``: one record per mode
    (:meth:`telewing.modal.classes.ModeClasses.rows`: mode, frequency, class, fractions).
    """
    base = metadata.get("base_state")
    u_nodes = dofmap.nodal_field(solution.u)[:, :3]
    u_max = float(np.max(np.linalg.norm(u_nodes, axis=1), initial=0.0))
    return {
        **metadata,
        "static": {
            "converged": bool(solution.converged),
            "iterations": len(solution.history),
            "history": [{"iteration": i + 1, "n_closed": a, "n_changed": b}
                        for i, (a, b) in enumerate(solution.history)],
            "solver_backend": solution.backend,
            "method": solution.method,
            "solver_notes": list(solution.notes),
            "max_displacement_mm": 1e3 * u_max,
            "max_pressure_pa": max((r["max_pressure_pa"] for r in
                                    interface_rows(couplings, solution)), default=0.0),
            "interfaces": interface_rows(couplings, solution),
        },
        "modes": {
            "base_state": base,
            "base_state_definition": BASE_STATES.get(base),
            "n_modes": modes.n_modes,
            "frequencies_hz": [float(x) for x in modes.frequencies_hz],
            "n_rigid_body_modes": int(modes.n_rigid_body_modes),
            "converged": bool(modes.converged),
            "solver_backend": modes.backend,
        },
        **({} if classes is None else
           {"mode_classes": classes.rows(np.asarray(modes.frequencies_hz))}),
    }


def _csv_text(columns, rows) -> str:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: (f"{v:.10g}" if isinstance(v, float) else v)
                         for k, v in row.items()})
    return buf.getvalue()


def write_contact_json(path, record: dict) -> Path:
    """Write the summary record as indented JSON."""
    return write_atomic(path, json.dumps(record, indent=2) + "\n")


def write_frequencies_csv(path, modes: ModalSolution, classes: ModeClasses,
                          base_state: str) -> Path:
    """Write one row per mode (columns :data:`FREQUENCY_COLUMNS`, modes numbered from 1)."""
    rows = [{"base_state": base_state, **row}
            for row in classes.rows(np.asarray(modes.frequencies_hz))]
    return write_atomic(path, _csv_text(FREQUENCY_COLUMNS, rows))


def write_interfaces_csv(path, couplings: Mapping[str, MortarCoupling],
                         solution: ContactSolution) -> Path:
    """Write one row per interface (columns :data:`INTERFACE_COLUMNS`)."""
    return write_atomic(path, _csv_text(INTERFACE_COLUMNS, interface_rows(couplings, solution)))


def write_contact_files(out_dir, mesh: Mesh, dofmap: DofMap,
                        couplings: Mapping[str, MortarCoupling], solution: ContactSolution,
                        modes: ModalSolution, classes: ModeClasses,
                        base_state: str) -> list[Path]:
    """Write ``contact_static.vtu``, ``contact_modes.vtu``, ``contact_frequencies.csv`` and
    ``contact_interfaces.csv`` into ``out_dir`` (the JSON summary is written by the caller,
    with its timings: :func:`write_contact_json`).

    Parameters
    ----------
    out_dir : str or Path
        An existing folder.
    mesh : Mesh
        The model's mesh at its morph state [m].
    dofmap : DofMap
    couplings : mapping of str to MortarCoupling
        In the order of ``solution.interfaces``.
    solution : ContactSolution
        The static solution; ``u`` shape (n_dofs,) [m, rad].
    modes : ModalSolution
    classes : ModeClasses
    base_state : {"loaded", "touching"}

    Returns
    -------
    list of Path
        The four files, in the order above.
    """
    out_dir = Path(out_dir)
    return [
        write_vtu(out_dir / "contact_static.vtu", mesh,
                  contact_point_fields(mesh.n_nodes, dofmap, couplings, solution)),
        write_vtu(out_dir / "contact_modes.vtu", mesh, mode_point_fields(dofmap, modes)),
        write_frequencies_csv(out_dir / "contact_frequencies.csv", modes, classes, base_state),
        write_interfaces_csv(out_dir / "contact_interfaces.csv", couplings, solution),
    ]
