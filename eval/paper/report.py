"""The report's files: the tables as CSV, the refit as ``slip_fit.json``, ``run.json`` and
``report.md``'s prose, one function per section (its closing section is ``departures``)."""

from __future__ import annotations

import csv
import platform
from pathlib import Path

from envs import ENV_ID
from envs.cli import git_commit, package_versions, write_json_atomic
from envs.cups import MATERIALS
from eval.paper.analysis import eq7_zero_d1sq, f_critical, friction_decline_bound_n, summarize, worst_rel_error_pct
from eval.paper.departures import departures
from eval.paper.protocol import PAPER_PROTOCOL, PaperProtocol
from eval.paper.wording import fmt
from features import MASS_METHODS, SLIP_THRESHOLD_D1SQ, predict_grip_decline

WEIGHT_TABLE_COLUMNS = [
    "method", "material", "group", "true_mass_kg", "mean_estimate_kg", "variance", "abs_error_kg", "rel_error_pct",
    "paper_mean_estimate_kg", "paper_rel_error_pct",
]  # fmt: skip
SLIP_TABLE_COLUMNS = [
    "material", "mass_kg", "disturbing_force_n", "d1sq_max", "delta_f_n", "detection_ms", "paper_d1sq_max",
    "paper_delta_f_n", "paper_detection_ms",
]  # fmt: skip
SLIP_TRIALS_COLUMNS = [
    "set", "kind", "material", "mass_kg", "grasp_force_n", "disturbing_force_n", "seed", "knock_s", "striker_hit",
    "slipped", "slip_onset_s", "d1sq_max", "detected", "detection_ms", "delta_f_n",
]  # fmt: skip
# The refit of eq. 6 as the slip paper prints it.
PAPER_FIT = {
    "a1": 0.3739, "a2": 1.9181, "S": 4.9523, "U": 4.7648, "Q": 0.1864, "residual_std": 0.07632, "F": 903.32,
    "F_critical_1_30": 7.56,
}  # fmt: skip
# The environment version whose physics the trials run: "v1" of envs.ENV_ID.
PHYSICS = ENV_ID.rsplit("-", 1)[-1]
VERSIONS_OF = ("prosgrasp", "mujoco", "numpy", "pywavelets", "numba", "gymnasium", "scipy", "matplotlib")


def run_info(seed: int, argv: list[str], protocol: PaperProtocol = PAPER_PROTOCOL) -> dict:
    """What made the report: its command, and the commit and packages it ran on.  A protocol other
    than the default one (or the default quick one) is recorded field by field, as ``protocol``."""
    commit = git_commit()
    packages = package_versions(VERSIONS_OF)
    # The report names what determines its content; the output folder does not.
    quick = protocol.quick
    reproduce = "python -m eval.paper" + (" --quick" if quick else "") + f" --seed {seed}"
    info = {
        "command": "python -m eval.paper " + " ".join(argv), "reproduce": reproduce, "seed": seed, "quick": quick,
        "physics": PHYSICS, "git_commit": commit, "python": platform.python_version(), "packages": packages,
    }  # fmt: skip
    changed = _changed_fields(protocol, PaperProtocol(quick=quick))
    if changed:
        info["protocol"] = changed
    return info


def _changed_fields(protocol: PaperProtocol, default: PaperProtocol) -> dict:
    return {k: v for k, v in vars(protocol).items() if v != getattr(default, k)}


def write_report(out: Path, weight_trials, weight_table, slip, info, figures, elapsed_s: float) -> dict:
    """Write every file of the report into ``out``; returns the run's summary."""
    protocol = slip["protocol"]
    write_tables(out, weight_trials, weight_table, slip)
    fit_json = fit_record(slip["fit"], protocol.f_test_alpha)
    write_json_atomic(out / "slip_fit.json", fit_json)
    summary = summarize(weight_table, slip)
    write_json_atomic(out / "run.json", {**info, "elapsed_s": round(elapsed_s, 1), "summary": summary})
    lines = [
        *header_section(info),
        *weight_section(weight_table, protocol),
        *slip_section(slip, summary),
        *repeated_section(slip, summary),
        *hits_section(slip, summary),
        *fit_section(fit_json, protocol.f_test_alpha),
        *validation_section(slip),
        *no_slip_section(slip),
        *separability_section(summary, protocol),
        *summary_section(summary, figures),
        "",
        departures(summary, slip),
        "",
    ]
    (out / "report.md").write_text("\n".join(lines))
    return summary


def _write_csv(path: Path, columns: list[str], rows, extrasaction: str = "ignore") -> None:
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, columns, extrasaction=extrasaction)
        writer.writeheader()
        writer.writerows(rows)


def write_tables(out: Path, weight_trials, weight_table, slip) -> None:
    """``weight_table.csv``, ``weight_trials.csv``, ``slip_table.csv`` and ``slip_trials.csv`` (every slip
    trial, by set)."""
    _write_csv(out / "weight_table.csv", WEIGHT_TABLE_COLUMNS, weight_table)
    _write_csv(out / "weight_trials.csv", list(weight_trials[0]), weight_trials, extrasaction="raise")
    _write_csv(out / "slip_table.csv", SLIP_TABLE_COLUMNS, slip["trials"])
    sets = (
        ("table_iii", slip["trials"]), ("table_iii_repeat", slip["repeats"]),
        ("table_iii_hit", slip["striker_hits"]), ("table_iv", slip["validation"]),
        ("no_slip", slip["no_slip"]), ("no_slip_repeat", slip["no_slip_repeats"]),
    )  # fmt: skip
    rows = ({"set": name, "kind": row.get("kind", "knock"), **row} for name, rows in sets for row in rows)
    _write_csv(out / "slip_trials.csv", SLIP_TRIALS_COLUMNS, rows)


def fit_record(fit, alpha: float) -> dict | None:
    """The refit of eq. 6 and its F-test, beside the paper's (``slip_fit.json``); None without a fit."""
    if fit is None:
        return None
    critical = f_critical(alpha, fit.n - 2)
    return {
        "a1": fit.a1,
        "a2": fit.a2,
        "n": fit.n,
        "S": fit.total_ss,
        "U": fit.regression_ss,
        "Q": fit.residual_ss,
        "residual_std": fit.residual_std,
        "F": fit.f_statistic,
        "alpha": alpha,
        "F_critical": critical,
        "significant": fit.f_statistic > critical,
        "paper": dict(PAPER_FIT),
    }


def header_section(info: dict) -> list[str]:
    versions = ", ".join(f"{k} {v}" for k, v in info["packages"].items() if v)
    cups = ", ".join(f"{m.name} {m.taper_deg:g}° and {m.striker_contact_s * 1e3:g} ms" for m in MATERIALS.values())
    return [
        "# The papers' experiments in simulation",
        "",
        f"`{info['reproduce']}` — seed {info['seed']}{' (quick subset)' if info['quick'] else ''}, commit "
        f"`{info['git_commit']}`, "
        f"Python {info['python']}, {versions}.",
        "",
        "Every number below is read from the simulated FSR stream (`envs.simulate_trial`, noise on, one seed per "
        "trial) "
        "with `features`; the papers' printed numbers are beside them. The cups are the materials of "
        "`envs.cups.MATERIALS` (wall taper at the pads, and the striker's contact time on the rim): "
        + cups
        + f". The weight paper's knocks come down on the cup's axis, as its force analysis has them; the slip "
        f"paper's on the rim, on the {protocol_hit_side()} side (`PaperProtocol`).",
        "",
    ]


def weight_section(weight_table, protocol: PaperProtocol) -> list[str]:
    lines = [
        "## Weight estimation (weight paper, Table II)",
        "",
        "Each group: its four Table I grasp forces x disturbing forces "
        f"{', '.join(f'{d:g}' for d in protocol.weight_disturbances_n)} N. "
        "m̄ is the mean estimate, σ² its variance over the trials (the paper's eq. 7), δ = |m − m̄|/m. "
        "The paper's δ is recomputed from its Δ and m.",
        "",
        "| method | group | material | m (kg) | m̄ (kg) | σ² | δ (%) | paper m̄ | paper δ (%) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in weight_table:
        lines.append(
            f"| {r['method']} | {r['group']} | {r['material']} | {r['true_mass_kg']:.3f} | {r['mean_estimate_kg']:.4f} "
            f"| "
            f"{r['variance']:.2e} | {r['rel_error_pct']:.2f} | {r['paper_mean_estimate_kg']:.3f} | "
            f"{r['paper_rel_error_pct']:.2f} |"
        )
    worst = worst_rel_error_pct(weight_table)
    lines += ["", "Worst group per method: " + ", ".join(f"{m} {worst[m]:.2f} %" for m in MASS_METHODS) + ".", ""]
    lines += [f"![](weight_{m}.png)" for m in ("metal", "plastic", "paper")]
    return lines


def slip_section(slip: dict, summary: dict) -> list[str]:
    protocol = slip["protocol"]
    bound = summary["decline_over_friction_bound"]
    lines = [
        "",
        "## Slip detection (slip paper, Table III)",
        "",
        f"Grasp force: {protocol.slip_grasp_factor} x the least force that holds the cup (the paper used a "
        f"pre-measured human grasp). "
        f"ΔF = FSR mean over {protocol.pre_knock_s * 1e3:.0f} ms before the knock minus its lowest value within "
        f"{protocol.decline_window_s * 1e3:.0f} ms after the true slip onset. "
        "Detection time = when `SlipDetector` declares the slip minus the true onset. "
        "The friction-only bound is the largest decline the wall friction can make by itself "
        f"(`friction_decline_bound_n`: sin {slip['hand'].fsr_tilt_deg:g}° x half the weight); "
        f"{bound['paper_rows_above']} of the paper's {bound['paper_rows']} declines exceed it, "
        f"and {bound['simulated_rows_above']} of the {bound['simulated_rows']} simulated ones: "
        "only a squeeze that falls can make more.",
        "",
        "| material | mass (kg) | F_d (N) | slipped | d1² max | paper | ΔF (N) | paper | friction-only bound (N) | "
        "detection (ms) "
        "| paper |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in slip["trials"]:
        lines.append(
            f"| {r['material']} | {r['mass_kg']:.3f} | {r['disturbing_force_n']:g} | {fmt(r['slipped'])} | "
            f"{r['d1sq_max']:.4f} | "
            f"{r['paper_d1sq_max']:.4f} | {fmt(r['delta_f_n'])} | {r['paper_delta_f_n']:.4f} | "
            f"{friction_decline_bound_n(r['mass_kg'], slip['hand']):.4f} | {fmt(r['detection_ms'], 0)} | "
            f"{r['paper_detection_ms']:.0f} |"
        )
    return lines


def repeated_section(slip: dict, summary: dict) -> list[str]:
    repeated = summary["table_iii_repeated"]
    forces = sorted({t["disturbing_force_n"] for t in slip["trials"]})
    printed_rows = {(r["material"], r["mass_kg"], r["disturbing_force_n"]): r for r in slip["trials"]}
    lines = [
        "",
        "### Every row, repeated",
        "",
        "The striker is not synchronised with the acquisition card, so each trial's knock starts at a time drawn from "
        "its seed over "
        f"{slip['protocol'].knock_jitter_s * 1e3:g} ms (`knock_s` in `slip_trials.csv`). Each row above is one such "
        f"trial, "
        f"as in the paper; here every row is run {repeated['trials_per_row'] - 1} more times with other seeds. "
        f"Over the {repeated['trials']} trials, {repeated['slipped']} slip and {repeated['slips_detected']} of those "
        f"are declared. "
        f"Per object, the median over those of each row's {repeated['trials_per_row']} trials that slip, at "
        + " / ".join(f"{d:g}" for d in forces)
        + " N:",
        "",
        "| material | mass (kg) | d1² max, median | grows | paper d1² max | ΔF (N), median | grows | paper ΔF (N) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for key, v in repeated["by_object"].items():
        material, mass = key.split()
        paper_rows = [printed_rows[(material, float(mass), d)] for d in forces]
        paper_d1 = " / ".join(f"{r['paper_d1sq_max']:.4f}" for r in paper_rows)
        paper_df = " / ".join(f"{r['paper_delta_f_n']:.2f}" for r in paper_rows)
        lines.append(
            f"| {material} | {float(mass):.3f} | {' / '.join(fmt(x) for x in v['median_d1sq_max'])} | "
            f"{fmt(v['d1sq_grows'])} | "
            f"{paper_d1} | {' / '.join(fmt(x, 2) for x in v['median_delta_f_n'])} | {fmt(v['decline_grows'])} | "
            f"{paper_df} |"
        )
    return lines


def protocol_hit_side(protocol: PaperProtocol = PAPER_PROTOCOL) -> str:
    """The slip protocol's rim side in words."""
    return {"rim_fingers": "fingers'", "rim_thumb": "thumb's"}.get(protocol.slip_striker_hit, protocol.slip_striker_hit)


def hits_section(slip: dict, summary: dict) -> list[str]:
    forces = sorted({t["disturbing_force_n"] for t in slip["trials"]})
    lines = [
        "",
        "### Where the striker comes down",
        "",
        "The papers say only that the striker hits the top of the cup. Off the axis, a hit's moment turns the cup in "
        "the grasp, so the pads' normal and friction forces change with the knock. Here each row's own trial (same "
        "seed, knock time, roughness and noise) is run with the striker on the axis and on the rim on either side. "
        "Slips per disturbing force " + " / ".join(f"{d:g}" for d in forces) + " N, the median d1² max of those "
        "slips, and the rank correlations with the disturbing force (the paper's: d1² max 0.93, ΔF 0.94):",
        "",
        "| striker | rows that slip | declared | dropped | slips by F_d | median d1² max of the slips by F_d | "
        "ρ(d1² max) | ρ(ΔF) | median ΔF/F_d |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, v in summary["striker_hits"].items():
        medians = v["median_d1sq_max_of_slips_by_disturbing_force"].values()
        rho = v["rank_correlation_with_disturbing_force"]
        lines.append(
            f"| {name} | {v['slipped']} of {v['rows']} | {v['slips_detected']} | {v['dropped']} | "
            f"{' / '.join(str(n) for n in v['slipped_by_disturbing_force'].values())} | "
            f"{' / '.join(fmt(x) for x in medians)} | {fmt(rho['d1sq_max'], 2)} | {fmt(rho['delta_f_n'], 2)} | "
            f"{fmt(v['decline_over_disturbing_force_median'], 3)} |"
        )
    return lines


def fit_section(fit_json: dict | None, alpha: float) -> list[str]:
    lines = ["", "## The decline model refitted (eq. 6, F-test)", ""]
    if fit_json:
        f = fit_json
        lines.append(
            f"Simulation: ΔF = {f['a1']:.4f} ln(d1²max) + {f['a2']:.4f} on {f['n']} slips; S = {f['S']:.4f}, U = "
            f"{f['U']:.4f}, "
            f"Q = {f['Q']:.4f}, σ = {f['residual_std']:.4f}, F = {f['F']:.1f} against F_{alpha}(1, {f['n'] - 2}) = "
            f"{f['F_critical']:.2f} ({'significant' if f['significant'] else 'not significant'} at α = {alpha}). "
            "Paper: a1 = 0.3739, a2 = 1.9181, S = 4.9523, U = 4.7648, Q = 0.1864, σ = 0.07632, F = 903.32."
        )
    else:
        lines.append("Too few slips with a decline to fit.")
    return [*lines, "", "![](fig11_decline.png)"]


def validation_section(slip: dict) -> list[str]:
    lines = [
        "",
        f"## The model on fresh {slip['protocol'].validation_disturbance_n:g} N trials (Table IV)",
        "",
        "| material | mass (kg) | slipped | d1² | ΔF measured | ΔF from the simulation's fit | ΔF from eq. 7 | paper "
        "d1² | paper ΔF |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in slip["validation"]:
        lines.append(
            f"| {r['material']} | {r['mass_kg']:.3f} | {fmt(r['slipped'])} | {r['d1sq_max']:.4f} | "
            f"{fmt(r['delta_f_n'])} | "
            f"{fmt(r.get('predicted_delta_f_n'))} | {fmt(r.get('paper_model_delta_f_n'))} | {fmt(r.get('paper_d1sq'))} "
            f"| "
            f"{fmt(r.get('paper_measured_delta_f_n'))} |"
        )
    return lines


def no_slip_section(slip: dict) -> list[str]:
    protocol = slip["protocol"]
    low, high = protocol.load_unload_factors
    lines = [
        "",
        "## No-slip trials",
        "",
        f"Knocks of {', '.join(f'{d:g}' for d in protocol.no_slip_disturbances_n)} N on a grasp of "
        f"{protocol.no_slip_grasp_factor} x the holding force, and the grasp ramped "
        f"between {low} and {high} x the holding force and back over {2 * protocol.load_unload_s:g} s.",
        "",
        "The paper's criterion is also the sign of eq. 7's ΔFt (above 0: slip), which is 0 at d1² = exp(-a2/a1) = "
        f"{eq7_zero_d1sq():.5f}.",
        "",
        "| material | mass (kg) | trial | slipped | d1² max | crosses 0.01 | ΔFt from eq. 7 (N) | above 0 |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in slip["no_slip"]:
        eq7 = float(predict_grip_decline(r["d1sq_max"])) if r["d1sq_max"] > 0 else None
        lines.append(
            f"| {r['material']} | {r['mass_kg']:.3f} | {r['kind']} | {fmt(r['slipped'])} | {r['d1sq_max']:.5f} | "
            f"{fmt(r['d1sq_max'] > SLIP_THRESHOLD_D1SQ)} | {fmt(eq7)} | {fmt(r['d1sq_max'] > eq7_zero_d1sq())} |"
        )
    return lines


def separability_section(summary: dict, protocol: PaperProtocol) -> list[str]:
    s = summary["slip_separability"]
    if "separable" not in s:
        return []
    if s["separable"]:
        verdict = "every slip is above every hold, so some threshold separates them."
    else:
        verdict = (
            f"they overlap, so no threshold separates them; the best, {s['best_threshold']:.4f}, still misclassifies "
            f"{s['best_threshold_errors']} of the {s['slips'] + s['holds']} trials."
        )
    return [
        "",
        "### Slips against the trials that hold",
        "",
        f"Every Table III trial that slips ({s['slips']}, each row's trial and its repeats) against every no-slip "
        f"trial that holds "
        f"({s['holds']}, each one's trial and {protocol.repeats_run} repeats with other seeds). "
        f"At the paper's threshold, {s['slips_at_or_below_threshold']} of the {s['slips']} slips are at or below it "
        f"and "
        f"{s['holds_above_threshold']} of the {s['holds']} trials that hold cross it. "
        f"The lowest slip is {s['lowest_slip_d1sq_max']:.4f} ({s['lowest_slip']}), the highest hold "
        f"{s['highest_hold_d1sq_max']:.4f} ({s['highest_hold']}): " + verdict,
        "",
        "![](d1sq_classes.png)",
    ]


def summary_section(summary: dict, figures: list[str]) -> list[str]:
    lines = ["", "## Summary", ""]
    lines += [f"- {k}: {v}" for k, v in summary.items()]
    return lines + ["", "## Figures", ""] + [f"![]({name})" for name in figures if name.startswith("slip_")]
