"""Tables and statistics of both papers' trials: Table II, Table III's shape over its rows and
repeats, the striker's hit points, how well d1^2 max separates the slips, and the run's summary."""

from __future__ import annotations

import math

import numpy as np

from envs.cups import GRAVITY_M_S2
from envs.hand_model import HandParameters
from eval.paper.tables import read_csv
from features import MASS_METHODS, PAPER_A1, PAPER_A2, SLIP_THRESHOLD_D1SQ


def weight_table(trials: list[dict], groups) -> list[dict]:
    """Table II: per method and group, the mean estimate, its variance and errors, beside the printed ones."""
    printed = {r["group"]: r for r in read_csv("weight_results.csv")}
    table = []
    for method in MASS_METHODS:
        for group in groups:
            estimates = np.array([t[f"{method}_mass_kg"] for t in trials if t["group"] == group.group])
            mean = float(np.mean(estimates))
            p = printed[group.group]
            paper_abs = float(p["abs_error_kg"])
            table.append(
                {
                    "method": method,
                    "material": group.material,
                    "group": group.group,
                    "true_mass_kg": group.mass_kg,
                    "mean_estimate_kg": mean,
                    "variance": float(np.mean((estimates - mean) ** 2)),  # over the trials, as the paper's eq. 7
                    "abs_error_kg": abs(group.mass_kg - mean),
                    "rel_error_pct": 100 * abs(group.mass_kg - mean) / group.mass_kg,
                    "paper_mean_estimate_kg": float(p["mean_estimate_kg"]),
                    "paper_rel_error_pct": 100 * paper_abs / group.mass_kg,  # recomputed from its delta and m
                    "n_trials": len(estimates),
                }
            )
    return table


def worst_rel_error_pct(weight_table) -> dict[str, float]:
    """Each method's largest group relative error (%), unrounded."""
    return {m: max(r["rel_error_pct"] for r in weight_table if r["method"] == m) for m in MASS_METHODS}


def eq7_zero_d1sq() -> float:
    """The d1^2 at which eq. 7's decline is 0: the paper's criterion counts a slip above it."""
    return math.exp(-PAPER_A2 / PAPER_A1)


def friction_decline_bound_n(mass_kg: float, hand: HandParameters | None = None) -> float:
    """The largest FSR decline (N) that the wall friction alone can make on a straight wall.

    The thumb's FSR reads ``H cos(beta) + f sin(beta)`` (squeeze H, wall friction f on the
    thumb's side, FSR tilt beta, ``hand.fsr_tilt_deg``; default the shipped hand's).  Before a
    knock the thumb's side carries half the weight, and f cannot fall below zero unless the cup
    moves up past the pads, so a larger decline needs the squeeze itself to fall.
    """
    tilt_deg = (hand or HandParameters()).fsr_tilt_deg
    return math.sin(math.radians(tilt_deg)) * mass_kg * GRAVITY_M_S2 / 2.0


def f_critical(alpha: float, dof: int) -> float:
    """The F distribution's critical value at ``alpha`` with (1, ``dof``) degrees of freedom."""
    from scipy.stats import f

    return float(f.ppf(1.0 - alpha, 1, dof))


def summarize(weight_table, slip) -> dict:
    """The run's numbers, as ``run.json``'s summary and the report's Summary give them."""
    worst = worst_rel_error_pct(weight_table)
    slipped = [t for t in slip["trials"] if t["slipped"]]
    detection = [t["detection_ms"] for t in slipped if t["detection_ms"] is not None]
    printed = read_csv("slip_experiments.csv")
    return {
        "weight_worst_rel_error_pct": {m: round(v, 3) for m, v in worst.items()},
        "slip_trials": len(slip["trials"]),
        "slip_trials_that_slipped": len(slipped),
        "slips_detected": sum(1 for t in slipped if t["detected"]),
        "d1sq_max_while_sliding": sum(1 for t in slipped if t["d1sq_max_while_sliding"]),
        "median_detection_ms": float(np.median(detection)) if detection else None,
        "no_slip_trials": len(slip["no_slip"]),
        "no_slip_trials_that_slipped": sum(1 for r in slip["no_slip"] if r["slipped"]),
        "no_slip_trials_crossing_threshold": sum(1 for r in slip["no_slip"] if r["d1sq_max"] > SLIP_THRESHOLD_D1SQ),
        "no_slip_trials_with_eq7_above_zero": sum(1 for r in slip["no_slip"] if r["d1sq_max"] > eq7_zero_d1sq()),
        "table_iii_shape": table_iii_shape(slip),
        "table_iii_repeated": table_iii_repeated(slip),
        "striker_hits": striker_hit_summaries(slip),
        "slip_separability": slip_separability(slip),
        "held_knocks": held_knocks(slip),
        # Over every Table III trial that slipped (each row's own and its repeats): the decline per newton of knock.
        "decline_over_disturbing_force_median": median_or_none(
            t["delta_f_n"] / t["disturbing_force_n"] for t in slip["trials"] + slip["repeats"] if t["delta_f_n"] is not None
        ),
        # Declines over the largest the friction alone can make on a straight wall (above 1: the squeeze fell).
        "decline_over_friction_bound": decline_over_friction_bound(slipped, printed, slip["hand"]),
        # Rank correlation with the disturbing force over the slipped trials, simulated and printed.
        "table_iii_trend": table_iii_trend(slipped, printed),
        # The table's shape over the objects run: at each disturbing force, the mean decline and the median d1^2 max,
        # simulated and printed for the same objects.
        "table_iii_by_disturbing_force": table_iii_by_disturbing_force(slip),
    }


def table_iii_shape(slip: dict) -> dict:
    """Per object, whether its Table III rows' d1^2 max and decline grow with the disturbing force."""
    shape = {}
    for material, mass in sorted({(t["material"], t["mass_kg"]) for t in slip["trials"]}):
        rows = [t for t in slip["trials"] if t["material"] == material and t["mass_kg"] == mass]
        rows = sorted(rows, key=lambda t: t["disturbing_force_n"])
        # A row that held is no slip's d1^2: it grows with no step.
        d1 = [t["d1sq_max"] if t["slipped"] else None for t in rows]
        df = [t["delta_f_n"] for t in rows]
        shape[f"{material} {mass}"] = {"d1sq_grows": non_decreasing(d1), "decline_grows": non_decreasing(df)}
    return shape


def decline_over_friction_bound(slipped: list[dict], printed: list[dict], hand: HandParameters | None = None) -> dict:
    """The Table III declines, simulated and printed, against ``friction_decline_bound_n`` (for ``hand``)."""
    # (decline, mass) pairs for the friction-only bound, simulated and printed, by material.
    declined = [t for t in slipped if t["delta_f_n"] is not None]
    simulated = [(t["delta_f_n"], t["mass_kg"]) for t in declined]
    simulated_by_material = {
        m: [(t["delta_f_n"], t["mass_kg"]) for t in declined if t["material"] == m]
        for m in sorted({t["material"] for t in declined})
    }
    printed_by_material = {
        m: [(float(r["grip_force_decline_N"]), float(r["mass_kg"])) for r in printed if r["material"] == m]
        for m in sorted({r["material"] for r in printed})
    }
    paper = [(float(r["grip_force_decline_N"]), float(r["mass_kg"])) for r in printed]
    return {
        "simulated": _ratio_range(simulated, hand),
        "simulated_by_material": {m: _ratio_range(rows, hand) for m, rows in simulated_by_material.items()},
        "simulated_rows": len(simulated),
        "simulated_rows_above": _rows_above(simulated, hand),
        "simulated_rows_above_by_material": {
            m: _rows_above_of(rows, hand) for m, rows in simulated_by_material.items()
        },
        "paper": _ratio_range(paper, hand),
        "paper_rows": len(paper),
        "paper_rows_above": _rows_above(paper, hand),
        "paper_rows_above_by_material": {m: _rows_above_of(rows, hand) for m, rows in printed_by_material.items()},
    }


def table_iii_trend(slipped: list[dict], printed: list[dict]) -> dict:
    """Spearman's rank correlation of d1^2 max and of the decline with the disturbing force."""
    declined = [t for t in slipped if t["delta_f_n"] is not None]
    paper_force = [float(r["disturbing_force_N"]) for r in printed]
    return {
        "simulated": {
            "d1sq_max": _spearman([t["disturbing_force_n"] for t in slipped], [t["d1sq_max"] for t in slipped]),
            "delta_f_n": _spearman([t["disturbing_force_n"] for t in declined], [t["delta_f_n"] for t in declined]),
        },
        "paper": {
            "d1sq_max": _spearman(paper_force, [float(r["d1sq_max"]) for r in printed]),
            "delta_f_n": _spearman(paper_force, [float(r["grip_force_decline_N"]) for r in printed]),
        },
    }


def table_iii_by_disturbing_force(slip: dict) -> dict:
    """At each disturbing force, the mean decline and the median d1^2 max, simulated and printed."""
    slipped = [t for t in slip["trials"] if t["slipped"]]
    by_force = {}
    for d in sorted({t["disturbing_force_n"] for t in slip["trials"]}):
        at = [t for t in slip["trials"] if t["disturbing_force_n"] == d]
        slips = [t for t in slipped if t["disturbing_force_n"] == d]
        by_force[f"{d:g} N"] = {
            "simulated_mean_delta_f_n": mean_or_none(t["delta_f_n"] for t in slips),
            "paper_mean_delta_f_n": mean_or_none(t["paper_delta_f_n"] for t in at),
            "simulated_median_d1sq_max": median_or_none(t["d1sq_max"] for t in slips),
            "paper_median_d1sq_max": median_or_none(t["paper_d1sq_max"] for t in at),
        }
    return by_force


def table_iii_repeated(slip: dict) -> dict:
    """Table III over every trial of each row (its own and the repeats): how many slips are
    declared, and per object the median d1^2 max and the median decline over the row's trials
    that slipped, at each disturbing force, and whether they grow."""
    rows = slip["trials"] + slip["repeats"]
    slipped = [t for t in rows if t["slipped"]]
    grouped = {}  # (material, mass) -> disturbing force -> the row's trials, in the table's order
    for t in rows:
        grouped.setdefault((t["material"], t["mass_kg"]), {}).setdefault(t["disturbing_force_n"], []).append(t)
    undeclared = {}
    by_object = {}
    for (material, mass), by_force in grouped.items():
        at = [by_force[d] for d in sorted(by_force)]
        for trials in at:
            row_slips = [t for t in trials if t["slipped"]]
            declared = sum(1 for t in row_slips if t["detected"])
            if declared < len(row_slips):
                row = f"{material} {mass} kg at {trials[0]['disturbing_force_n']:g} N"
                undeclared[row] = f"{declared} of {len(row_slips)} declared"
        d1 = [median_or_none(t["d1sq_max"] for t in trials if t["slipped"]) for trials in at]
        df = [median_or_none(t["delta_f_n"] for t in trials if t["delta_f_n"] is not None) for trials in at]
        by_object[f"{material} {mass}"] = {
            "median_d1sq_max": d1,
            "median_delta_f_n": df,
            "d1sq_grows": non_decreasing(d1),
            "decline_grows": non_decreasing(df),
        }
    return {
        "trials_per_row": len(rows) // len(slip["trials"]) if slip["trials"] else 0,
        "trials": len(rows),
        "slipped": len(slipped),
        "slips_detected": sum(1 for t in slipped if t["detected"]),
        # Of each knock's slips over every row (its own trial and the repeats), how many are declared.
        "slips_detected_by_disturbing_force": {
            f"{d:g} N": f"{sum(1 for t in slipped if t['disturbing_force_n'] == d and t['detected'])} of "
            f"{sum(1 for t in slipped if t['disturbing_force_n'] == d)}"
            for d in sorted({t["disturbing_force_n"] for t in rows})
        },
        "objects": len(by_object),
        "objects_whose_median_d1sq_grows": sum(1 for v in by_object.values() if v["d1sq_grows"]),
        "objects_whose_median_decline_grows": sum(1 for v in by_object.values() if v["decline_grows"]),
        "rows_with_undeclared_slips": undeclared,
        "by_object": by_object,
    }


def striker_hit_summaries(slip: dict) -> dict:
    """Table III's own trials (one per row, each with its seed) rerun with the striker at each of
    the protocol's ``striker_hits``: how many slip, are declared and drop, the rank correlations
    with the disturbing force, and the median d1^2 max of the slips at each disturbing force."""
    groups = {}
    for t in slip["striker_hits"]:
        groups.setdefault(t["kind"].removeprefix("hit "), []).append(t)
    return {name: hit_summary(rows) for name, rows in groups.items()}


def hit_summary(rows: list[dict]) -> dict:
    """One striker hit's Table III trials, as ``striker_hit_summaries`` gives them."""
    forces = sorted({t["disturbing_force_n"] for t in rows})
    slipped = [t for t in rows if t["slipped"]]
    declined = [t for t in slipped if t["delta_f_n"] is not None]
    return {
        "rows": len(rows),
        "slipped": len(slipped),
        "dropped": sum(1 for t in rows if t["record"].dropped),
        "slips_detected": sum(1 for t in slipped if t["detected"]),
        "slipped_by_disturbing_force": {
            f"{d:g} N": sum(1 for t in slipped if t["disturbing_force_n"] == d) for d in forces
        },
        "median_d1sq_max_of_slips_by_disturbing_force": {
            f"{d:g} N": median_or_none(t["d1sq_max"] for t in slipped if t["disturbing_force_n"] == d) for d in forces
        },
        "rank_correlation_with_disturbing_force": {
            "d1sq_max": _spearman([t["disturbing_force_n"] for t in slipped], [t["d1sq_max"] for t in slipped]),
            "delta_f_n": _spearman([t["disturbing_force_n"] for t in declined], [t["delta_f_n"] for t in declined]),
        },
        "decline_over_disturbing_force_median": median_or_none(t["delta_f_n"] / t["disturbing_force_n"] for t in declined),
    }


def held_knocks(slip: dict) -> dict:
    """The no-slip trials (each one's own and its repeats): how many hold, how many of those cross
    the threshold, their largest d1^2 max, and the largest under pure load/unload."""
    rows = slip["no_slip"] + slip["no_slip_repeats"]
    held = [t for t in rows if not t["slipped"]]
    ramps = [t for t in rows if t["kind"] == "load/unload"]
    return {
        "trials": len(rows),
        "held": len(held),
        "held_crossing_threshold": sum(1 for t in held if t["d1sq_max"] > SLIP_THRESHOLD_D1SQ),
        "largest_held_d1sq_max": round(max(t["d1sq_max"] for t in held), 5) if held else None,
        "largest_load_unload_d1sq_max": round(max(t["d1sq_max"] for t in ramps), 5) if ramps else None,
    }


def best_threshold(slip_d1sq, hold_d1sq) -> dict:
    """The d1^2 threshold that misclassifies the fewest trials, a slip being declared when its
    d1^2 max exceeds it: a slip at or below it, or a trial that holds above it, is an error.
    The candidates are 0 and every value given; of tied ones, the lowest."""
    slips, holds = np.sort(np.asarray(slip_d1sq, dtype=float)), np.sort(np.asarray(hold_d1sq, dtype=float))
    candidates = np.unique(np.concatenate([[0.0], slips, holds]))
    slips_missed = np.searchsorted(slips, candidates, side="right")
    errors = slips_missed + (len(holds) - np.searchsorted(holds, candidates, side="right"))
    best = int(np.argmin(errors))
    return {"threshold": float(candidates[best]), "errors": int(errors[best])}


def slip_separability(slip: dict) -> dict:
    """How well d1^2 max alone tells the Table III trials that slip (each row's own trial and
    its repeats) from the no-slip trials that hold (each one's own and its repeats)."""
    slips = [t for t in slip["trials"] + slip["repeats"] if t["slipped"]]
    holds = [t for t in slip["no_slip"] + slip["no_slip_repeats"] if not t["slipped"]]
    if not slips or not holds:
        return {"slips": len(slips), "holds": len(holds)}
    lowest = min(slips, key=lambda t: t["d1sq_max"])
    highest = max(holds, key=lambda t: t["d1sq_max"])
    best = best_threshold([t["d1sq_max"] for t in slips], [t["d1sq_max"] for t in holds])
    return {
        "slips": len(slips),
        "holds": len(holds),
        "slips_at_or_below_threshold": sum(1 for t in slips if t["d1sq_max"] <= SLIP_THRESHOLD_D1SQ),
        "holds_above_threshold": sum(1 for t in holds if t["d1sq_max"] > SLIP_THRESHOLD_D1SQ),
        "lowest_slip_d1sq_max": lowest["d1sq_max"],
        "lowest_slip": f"{lowest['material']} {lowest['mass_kg']:.3f} kg, knock {lowest['disturbing_force_n']:g} N",
        "highest_hold_d1sq_max": highest["d1sq_max"],
        "highest_hold": f"{highest['material']} {highest['mass_kg']:.3f} kg, {highest['kind']}",
        "separable": lowest["d1sq_max"] > highest["d1sq_max"],
        "best_threshold": best["threshold"],
        "best_threshold_errors": best["errors"],
    }


def non_decreasing(series) -> bool:
    """Every value at least the one before, and none missing (None)."""
    return None not in series and all(b >= a for a, b in zip(series, series[1:]))


def mean_or_none(values) -> float | None:
    """The mean of the values that are not None, to 4 decimals (None if there are none)."""
    values = [v for v in values if v is not None]
    return round(float(np.mean(values)), 4) if values else None


def median_or_none(values) -> float | None:
    """The median of the values that are not None, to 4 decimals (None if there are none)."""
    values = [v for v in values if v is not None]
    return round(float(np.median(values)), 4) if values else None


def _rows_above(declines_and_masses, hand: HandParameters | None) -> int:
    """How many (decline_n, mass_kg) pairs exceed friction_decline_bound_n."""
    return sum(1 for d, m in declines_and_masses if d > friction_decline_bound_n(m, hand))


def _rows_above_of(declines_and_masses, hand: HandParameters | None) -> str:
    """"N of M": how many of the (decline_n, mass_kg) pairs exceed friction_decline_bound_n."""
    return f"{_rows_above(declines_and_masses, hand)} of {len(declines_and_masses)}"


def _ratio_range(declines_and_masses, hand: HandParameters | None) -> list[float] | None:
    """[min, max] of decline / friction_decline_bound_n over (decline_n, mass_kg) pairs."""
    ratios = [d / friction_decline_bound_n(m, hand) for d, m in declines_and_masses]
    return [round(min(ratios), 3), round(max(ratios), 3)] if ratios else None


def _spearman(x, y) -> float | None:
    """Spearman's rank correlation (None for fewer than three pairs, or where it is undefined)."""
    if len(x) < 3:
        return None
    from scipy.stats import spearmanr

    rho = float(spearmanr(x, y).statistic)
    return None if math.isnan(rho) else round(rho, 3)  # nan: one of them is constant
