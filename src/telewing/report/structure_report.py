"""The Markdown report of a user's structure run (``report.md``; docs/structure.md, "telewing
run").

Built from the run's summary record alone (:func:`telewing.io.structure_files.structure_record`)
and the list of files written, like the study's report (docs/study.md): the deck and its size,
the positions, the contact reference (closed contact points per interface, every mode with its
class), the identified rods with the fitness, every criterion and the bound warnings, the
correlation at the first position (static error, paired frequencies and MAC, the verdict
against the accuracy bounds), one table of rods, frequencies and flutter point per position,
the modes of every position, the rods at every position against the contact reference solved
there (with the bounds missed) and the flutter point of that reference's own modes beside the
rod model's, the warnings and the files.
"""

from __future__ import annotations

from pathlib import Path

from ..io.files import write_atomic
from ..io.study_files import NO_FLUTTER

#: What each file of a structure run holds (file name or pattern -> description).
FILE_DESCRIPTIONS = (
    ("summary.json", "every figure of this report (engineering units); written last"),
    ("flutter.csv", "the flutter point of every position"),
    ("frequencies.csv", "every mode of the contact reference and of the rod model per position"),
    ("correlation.json", "the correlation at the first position: compared modes, pairs, MAC"),
    ("mac.csv", "the MAC matrix of the compared modes"),
    ("convergence.csv", "best and mean fitness per swarm iteration"),
    ("static_error.csv", "the static error per focus node"),
    ("pso_convergence.png", "the swarm's convergence"),
    ("mac.png", "the MAC matrix"),
    ("static_error.png", "the static error map"),
    ("flutter_vs_position.png", "flutter speed and frequency against position"),
    ("vg_", "V-g diagram"),
    ("vf_", "V-f diagram"),
    ("vtu/reference_", "ParaView: contact reference (static fields, contact state, modes)"),
    ("vtu/equivalent_", "ParaView: rod model (mesh with the rods, static field, modes)"),
    ("nastran/equivalent_", "Nastran deck of the rod model (MSC / NX: SOL 145 with the flutter "
                            "set-up, SOL 103 without [model.aero]; mm, t, s, N, MPa)"),
    ("report.md", "this report"),
    ("manifest.json", "the files of this run"),
)


def file_description(name: str) -> str:
    """What a file of the run folder holds ("" when unknown)."""
    for pattern, text in FILE_DESCRIPTIONS:
        if name == pattern or (pattern.endswith("_") and name.startswith(pattern)):
            return text
    return ""


def _fmt(x, spec: str = ".4g") -> str:
    return "-" if x is None else format(x, spec)


def _head(record: dict) -> list[str]:
    m = record["model"]
    positions = ", ".join(f"{p:g}" for p in record["positions_mm"])
    reused = [k for k, v in record["stages"]["reused"].items() if v]
    resumed = record["stages"].get("resumed_swarm_at_iteration")
    lines = ["# telewing report: a user's structure", "",
             f"telewing {record['telewing_version']}; deck `{record['deck']}` (SHA-256 "
             f"{record['deck_sha256'][:16]}...), units {record['units']}; {m['n_nodes']} nodes, "
             f"{m['n_elements']} elements, {m['n_dofs']} DOFs; {m['n_moving_nodes']} moving "
             f"nodes, {m['n_focus_nodes']} focus nodes.", "",
             f"Positions: {positions} mm (the first is the reference position: contact "
             f"reference, identification, correlation). Wall time {record['seconds']:.1f} s"
             + (f"; reused from the run folder's cache: {', '.join(reused)}" if reused else "")
             + (f"; the swarm resumed at iteration {resumed}" if resumed else "") + ".", "",
             "| block | element kind | elements |", "|---|---|---|"]
    lines += [f"| {b['name']} | {b['kind']} | {b['n_elements']} |" for b in m["blocks"]]
    return lines


def _modes_rows(rows: list[dict]) -> list[str]:
    return [f"| {r['mode']} | {r['frequency_hz']:.3f} | {r['class']} |" for r in rows]


def _reference(record: dict) -> list[str]:
    ref = record["reference"]
    lines = ["", f"## Contact reference (position {ref['position_mm']:g} mm)", "",
             f"- Static solution under the load: largest displacement "
             f"{ref['max_displacement_mm']:.4g} mm; active set "
             f"{'converged' if ref['static_converged'] else '**not converged**'}.",
             f"- Modes linearised about the **{ref['base_state']}** contact state "
             f"(docs/contact.md, \"Modes\"); classes as in docs/modal.md.", "",
             "| interface | contact points | closed | closed fraction |", "|---|---|---|---|"]
    lines += [f"| {i['name']} | {i['n_contact_points']} | {i['n_closed']} | "
              f"{_fmt(i['closed_fraction'], '.3f')} |" for i in ref["interfaces"]]
    lines += ["", "| mode | frequency [Hz] | class |", "|---|---|---|"]
    return lines + _modes_rows(ref["mode_classes"])


def _identification(record: dict) -> list[str]:
    ident = record["identification"]
    sw, box = ident["swarm"], ident["bounds"]
    crit = record["correlation_record"]["summary"]
    criteria = ", ".join(f"{k[len('fitness_'):]} {v:.9f}" for k, v in crit.items()
                         if k.startswith("fitness_") and v is not None) or "not recorded"
    notes = record["notes"] or ["no parameter lies on a bound of the search box"]
    e, h, a = box["youngs_modulus_mpa"], box["gap_mm"], box["length_coefficient"]
    return ["", "## Identified rods", "",
            f"- E = {ident['youngs_modulus_mpa']:.6g} MPa, h = {ident['gap_mm']:.4g} mm, "
            f"alpha = {ident['length_coefficient']:.4g} (rod area {ident['rod_area_mm2']:g} "
            f"mm^2; offset rods, docs/equivalence.md).",
            f"- Fitness F = {ident['fitness']:.9f} ({ident['fitness_criterion']}) after "
            f"{ident['n_evaluations']} evaluations: swarm of {sw['n_particles']} x "
            f"{sw['n_iterations']}, seed {sw['seed']}, {sw.get('walls', 'absorbing')} walls, w = "
            f"{sw['inertia_w']:g}, c1 = "
            f"{sw['c1']:g}, c2 = {sw['c2']:g}; box E {e[0]:g}-{e[1]:g} MPa (log10), h "
            f"{h[0]:g}-{h[1]:g} mm, alpha {a[0]:g}-{a[1]:g}.",
            f"- Every criterion at the identified set: {criteria}.",
            *(f"- Bounds: {n}." for n in notes)]


def _correlation(record: dict) -> list[str]:
    c = record["correlation_record"]
    s = c["summary"]
    missed = record["bounds_missed"]
    verdict = "all hold" if not missed else "**missed**: " + "; ".join(missed)
    lines = ["", f"## Correlation (position {record['reference']['position_mm']:g} mm)", "",
             f"- Verdict against the accuracy bounds (static error 3 %, frequency errors 1 %, "
             f"paired MAC 0.99, off-pair MAC 0.1): {verdict}.",
             f"- Static error: {_fmt(s['max_static_error_percent'], '.3g')} % "
             f"({c['static_error_definition']}; reference maximum "
             f"{c['reference_max_displacement_mm']:.4g} mm).",
             f"- Compared ({c['mode_selection']}): reference modes "
             f"{', '.join(map(str, c['reference_modes']))}; rod-model modes "
             f"{', '.join(map(str, c['equivalent_modes']))}. Paired MAC >= "
             f"{_fmt(s['min_paired_mac'])}, off-pair <= {_fmt(s['max_off_pair_mac'])}; largest "
             f"frequency error {_fmt(s['max_abs_frequency_error_percent'], '.3g')} %.", "",
             "| mode (ref / rod) | class (ref / rod) | reference [Hz] | rod model [Hz] | "
             "error [%] | MAC |", "|---|---|---|---|---|---|"]
    for p in c["pairs"]:
        lines.append(f"| {p['reference_mode']} / {p['equivalent_mode']} | "
                     f"{p['reference_class'] or '-'} / {p['equivalent_class'] or '-'} | "
                     f"{p['reference_hz']:.3f} | {p['equivalent_hz']:.3f} | "
                     f"{p['error_percent']:+.3f} | {p['mac']:.4f} |")
    return lines


def _positions(record: dict) -> list[str]:
    n_f = min(min(len(p["frequencies_hz"]) for p in record["positions"]), 4)
    fs = " | ".join(f"f{k + 1} [Hz]" for k in range(n_f))
    has_aero = record["flutter_settings"] is not None
    lines = ["", "## Every position", "",
             "The rod model with the identified rods at every position (docs/structure.md, "
             "\"The chain\")" + ("; its flutter point (empty: no flutter below V_max)."
                                 if has_aero else "; no flutter: the model has no "
                                                  "[model.aero]."), "",
             f"| position [mm] | rods | {fs} |"
             + (" V_f [m/s] | Mach | f_f [Hz] | coupled modes | piston theory |"
                if has_aero else ""),
             "|---|---|" + "---|" * n_f + ("---|" * 5 if has_aero else "")]
    for p in record["positions"]:
        cells = " | ".join(f"{f:.3f}" for f in p["frequencies_hz"][:n_f])
        row = f"| {p['position_mm']:g} | {p['n_rods']} | {cells} |"
        if has_aero:
            if p["status"] == NO_FLUTTER:
                row += f" {NO_FLUTTER} | - | - | - |"
            else:
                row += (f" {_fmt(p['flutter_speed_mps'], '.1f')} | "
                        f"{_fmt(p['flutter_mach'], '.3f')} | "
                        f"{_fmt(p['flutter_frequency_hz'], '.3f')} | "
                        f"{' '.join(map(str, p['coupled_modes']))} |")
            row += f" {'in range' if p['valid'] else '**outside**'} |"
        lines.append(row)
    lines += ["", "Rods per interface:", "",
              "| position [mm] | interface | rods | moving-side nodes without a rod | mean length "
              "[mm] | inclination mean / max [deg] |", "|---|---|---|---|---|---|"]
    for p in record["positions"]:
        for name, r in p["rods"].items():
            lines.append(f"| {p['position_mm']:g} | {name} | {r['n_rods']} | "
                         f"{r['n_wing_nodes_without_rod']} | {_fmt(r['length_mean_mm'], '.3f')} | "
                         f"{_fmt(r['inclination_mean_deg'], '.1f')} / "
                         f"{_fmt(r['inclination_max_deg'], '.1f')} |")
    cols = record["positions"]
    n = max(len(p["mode_classes"]) for p in cols)
    lines += ["", "Modes of the rod model (frequency [Hz] and class):", "",
              "| mode | " + " | ".join(f"{p['position_mm']:g} mm" for p in cols) + " |",
              "|---|" + "---|" * len(cols)]
    for k in range(n):
        cells = [f"{p['mode_classes'][k]['frequency_hz']:.3f} {p['mode_classes'][k]['class']}"
                 if k < len(p["mode_classes"]) else "-" for p in cols]
        lines.append(f"| {k + 1} | " + " | ".join(cells) + " |")
    return lines


def _checks(record: dict) -> list[str]:
    """Every position's rod model against the contact reference solved there, with the
    accuracy bounds missed; [] when the run did not check (``correlate_positions`` off)."""
    rows = [p for p in record["positions"] if p.get("check")]
    if len(rows) < 2:
        return []
    lines = ["", "## The rods at every position, against that position's contact reference", "",
             "The rods identified at the first position, correlated at each position with the "
             "contact reference solved there (docs/structure.md, \"The rods at every "
             "position\"; bounds: static 3 %, frequencies 1 %, paired MAC 0.99, off-pair 0.1).",
             "", "| position [mm] | rods | contact closed | static error [%] | frequency errors "
             "[%] | paired MAC min | off-pair MAC max | bounds |",
             "|---|---|---|---|---|---|---|---|"]
    for p in rows:
        c = p["check"]
        errors = " / ".join(f"{e:+.2f}" for e in c["paired_frequency_error_percent"])
        closed = " / ".join(f"{100 * f:.1f} %" for f in c["closed_fraction"])
        verdict = ("all hold" if not c["bounds_missed"]
                   else "**missed**: " + "; ".join(c["bounds_missed"]))
        here = " (identified)" if c["identified_here"] else ""
        lines.append(f"| {p['position_mm']:g}{here} | {c['n_rods']} | {closed} | "
                     f"{c['static_error_percent']:.2f} | {errors} | {min(c['paired_mac']):.4f} "
                     f"| {c['max_off_pair_mac']:.4f} | {verdict} |")
    return lines


def _contact_flutter(record: dict) -> list[str]:
    """The rod model's flutter point beside that of the contact reference's own modes, per
    position; [] when the run has none."""
    rows = [p for p in record["positions"] if p.get("reference_flutter")]
    if not rows:
        return []

    def speed(v, r):
        return f"{v:.1f}" if v is not None else f"none below {r['max_speed_mps']:.0f}"

    lines = ["", "## Flutter on the contact reference's own modes", "",
             "The same flutter analysis on the modes of the contact reference solved at each "
             "position (docs/structure.md, \"The rods at every position\"): what the "
             "equivalence costs in the flutter speed.", "",
             "| position [mm] | V_f rods [m/s] | V_f contact reference [m/s] | rods / reference "
             "| coupled modes (reference) |", "|---|---|---|---|---|"]
    for p in rows:
        r = p["reference_flutter"]
        diff = "-" if r["difference_percent"] is None else f"{r['difference_percent']:+.2f} %"
        lines.append(f"| {p['position_mm']:g} | {speed(r['rod_model_flutter_speed_mps'], r)} "
                     f"| {speed(r['flutter_speed_mps'], r)} | {diff} | "
                     f"{' '.join(map(str, r['coupled_modes'])) or '-'} |")
    return lines


def _flutter(record: dict) -> list[str]:
    f = record["flutter_settings"]
    if f is None:
        return []
    rows = record["flutter"]
    state = "-"
    if rows:
        air = rows[0]
        state = (f"density {air['density_kgm3']:.5g} kg/m^3, speed of sound "
                 f"{air['sound_speed_mps']:.5g} m/s")
        state = (f"altitude {air['altitude_m']:g} m (U.S. Standard Atmosphere 1976: {state})"
                 if air["altitude_m"] is not None else f"{state} (given)")
    return ["", "## Flutter", "",
            f"- Method {f['method']}, the first {f['n_modes']} modes, {f['n_speeds']} speeds "
            f"from {f['speed_min_mps']:g} to {f['speed_max_mps']:g} m/s; {f['n_span']} x "
            f"{f['n_chord']} piston-theory panels ({f['airfoil']}), the planform "
            f"{'moving with the part' if f['moves'] else 'fixed'}.",
            f"- Air: {state}.",
            "- Every crossing of g = 0 from below is in summary.json (`flutter[].crossings`); "
            "humps whose peak g stays at or below `hump_peak_g` are listed there, not taken as "
            "the flutter point (docs/aero_flutter.md)."]


def structure_report_markdown(record: dict, files: list[str]) -> str:
    """The report (see the module notes).

    Parameters
    ----------
    record : dict
        :func:`telewing.io.structure_files.structure_record`.
    files : list of str
        The files of the run folder (relative paths), figures embedded by name.
    """
    lines = _head(record) + _reference(record) + _identification(record)
    lines += _correlation(record) + _positions(record) + _checks(record)
    lines += _contact_flutter(record) + _flutter(record)
    if record["warnings"]:
        lines += ["", "## Warnings", ""] + [f"- {w}" for w in record["warnings"]]
    names = sorted(set(files) | {"report.md", "summary.json", "manifest.json"})
    lines += ["", "## Files", "", "| file | content |", "|---|---|"]
    lines += [f"| `{n}` | {file_description(n)} |" for n in names]
    figures = [n for n in files if n.endswith(".png")]
    if figures:
        lines += ["", "## Figures"]
        for n in figures:
            lines += ["", f"![{file_description(n)}: {Path(n).stem}]({n})"]
    return "\n".join(lines) + "\n"


def write_structure_report(path, record: dict, files: list[str]) -> Path:
    """Write ``report.md`` (:func:`structure_report_markdown`) atomically."""
    return write_atomic(path, structure_report_markdown(record, files))
