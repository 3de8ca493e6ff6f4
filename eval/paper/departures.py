"""The report's closing section, "Where the simulation departs from the rig": one function per
point, each worded from this run's numbers (``departures`` joins them)."""

from __future__ import annotations

import math

from eval.paper.analysis import eq7_zero_d1sq, non_decreasing
from eval.paper.wording import fmt, fmt_range, taper_deg
from features import SLIP_THRESHOLD_D1SQ


def departures(summary: dict, slip: dict) -> str:
    """The report's closing section, in words; its numbers come from this run."""
    lines = [
        "## Where the simulation departs from the rig",
        "",
        "The physics is `ProstheticGrasp-v1`'s: rate-and-state friction over a random wall roughness, and the "
        "striker's",
        "moment where it hits the rim; every parameter, its source and its range are in `docs/model.md`. What it does",
        "not reproduce:",
        "",
        decline_point(summary, slip),
        by_force_point(summary),
        d1sq_point(summary),
    ]
    points = (
        repeated_point(summary, slip),
        hit_point(summary, slip),
        separability_point(summary),
        missed_point(slip),
        no_slip_point(summary, slip),
        early_point(slip),
    )
    lines += [p for p in points if p is not None]
    lines += fsr_points(slip["hand"])
    return "\n".join(lines)


def _tilt(hand) -> tuple[float, float, float]:
    """The FSR's tilt (deg, ``HandParameters.fsr_tilt_deg``), its sine and its cosine."""
    tilt = hand.fsr_tilt_deg
    return tilt, math.sin(math.radians(tilt)), math.cos(math.radians(tilt))


def decline_point(summary: dict, slip: dict) -> str:
    """Whether ΔF grows with the knock, and why a straight wall caps it."""
    trend = summary["table_iii_trend"]
    over = summary["decline_over_friction_bound"]
    shape = summary["table_iii_shape"]
    tilt, sin_tilt, cos_tilt = _tilt(slip["hand"])
    tapers = {t["material"]: taper_deg(t) for t in slip["trials"]}
    tapered = ", ".join(f"{m} {a:g}°" for m, a in sorted(tapers.items()))
    grows = [k for k, v in shape.items() if v["decline_grows"]]
    flat = [k for k, v in shape.items() if not v["decline_grows"]]
    simulated = ", ".join(f"{m} {fmt_range(r)}" for m, r in over["simulated_by_material"].items()) or "none"
    paper_by_material = ", ".join(f"{m} {n}" for m, n in over["paper_rows_above_by_material"].items())
    return (
        f"- **ΔF grows with the disturbing force for {len(grows)} of the {len(shape)} objects** "
        f"({', '.join(grows) or 'none'}; "
        f"rank correlation with F_d {fmt(trend['simulated']['delta_f_n'], 2)} over all slips here, "
        f"{fmt(trend['paper']['delta_f_n'], 2)} in Table III)"
        + (f"; not for {', '.join(flat)}. " if flat else ". ")
        + f"The FSR reads {cos_tilt:.2f} of the squeeze plus sin {tilt:g}° = {sin_tilt:.2f} of the wall friction on "
        f"the thumb's side. "
        "On a straight wall a slip leaves the squeeze unchanged, and the friction, half the weight before the knock, "
        "cannot fall below "
        f"zero unless the cup moves up past the pads, so a slip takes off at most {sin_tilt:.2f} x half the weight "
        f"(the table's "
        "friction-only bound). A knock on the rim also turns the cup in the grasp, so the pads' normal forces change "
        f"with the knock's moment, and the cups' walls taper ({tapered}): "
        f"a cup wedges in "
        "as it slides, the motor yields and the squeeze swings, by more for a harder knock, and the more the wall "
        "tapers. The simulated "
        f"declines are {simulated} of the bound; the paper's are {fmt_range(over['paper'])}, "
        f"{over['paper_rows_above']} of its "
        f"{over['paper_rows']} above it (by material: {paper_by_material}). Over every slip of every row, the median "
        f"ΔF per newton of knock is {fmt(summary['decline_over_disturbing_force_median'], 3)} (the paper's rows: "
        "about 0.3)."
    )


def by_force_point(summary: dict) -> str:
    """The mean ΔF and the median d1² max at each knock, over the objects."""
    shape = summary["table_iii_shape"]
    by_force = summary["table_iii_by_disturbing_force"]
    keys = ("simulated_mean_delta_f_n", "simulated_median_d1sq_max")
    grows = all(non_decreasing([v[key] for v in by_force.values()]) for key in keys)

    def series(key: str, digits: int) -> str:
        return " → ".join(fmt(v[key], digits) for v in by_force.values())

    return (
        f"- **Over the {len(shape)} objects, the mean ΔF and the median d1² max {'grow' if grows else 'do not grow'} "
        f"with every "
        f"step of the disturbing force**: at {', '.join(by_force)}, the mean ΔF is "
        f"{series('simulated_mean_delta_f_n', 2)} N "
        f"(paper {series('paper_mean_delta_f_n', 2)}) and the median d1² max {series('simulated_median_d1sq_max', 3)} "
        f"(paper {series('paper_median_d1sq_max', 3)})."
    )


def d1sq_point(summary: dict) -> str:
    """How loosely d1² follows the knock, and where a slip's d1² max falls."""
    trend = summary["table_iii_trend"]
    shape = summary["table_iii_shape"]
    d1_grows = [k for k, v in shape.items() if v["d1sq_grows"]]
    return (
        "- **d1² grows with the disturbing force only loosely** (rank correlation "
        f"{fmt(trend['simulated']['d1sq_max'], 2)} here, "
        f"{fmt(trend['paper']['d1sq_max'], 2)} in the paper; growing for {len(d1_grows)} of the {len(shape)} objects). "
        f"Of the {summary['slip_trials_that_slipped']} slips, {summary['d1sq_max_while_sliding']} reach their d1² max "
        f"in a pair of "
        "samples during which the cup slides past the thumb's pad, and the rest in one during which it is stuck, in "
        "the ring "
        "between or after its slides (while it slides, the wall's roughness makes the friction fluctuate)."
    )


def repeated_point(summary: dict, slip: dict) -> str | None:
    """A row is one trial: what its repeats declare and how their medians grow."""
    repeated = summary["table_iii_repeated"]
    if not repeated["trials"]:
        return None
    not_d1 = [k for k, v in repeated["by_object"].items() if not v["d1sq_grows"]]
    not_df = [k for k, v in repeated["by_object"].items() if not v["decline_grows"]]
    undeclared = repeated["rows_with_undeclared_slips"]
    return (
        "- **A row of the table is one trial, and a trial depends on where the knock falls against the samples.** Each "
        "row run "
        f"{repeated['trials_per_row']} times (knock times drawn over {slip['protocol'].knock_jitter_s * 1e3:g} ms, and "
        f"the noise): "
        f"{repeated['slips_detected']} of {repeated['slipped']} slips are declared"
        + (" (" + "; ".join(f"{k}: {v}" for k, v in undeclared.items()) + ")" if undeclared else "")
        + ". The medians over each row's trials grow with every step of the disturbing force for "
        f"{repeated['objects_whose_median_d1sq_grows']} of the {repeated['objects']} objects in d1² max"
        + (f" (not {', '.join(not_d1)})" if not_d1 else "")
        + f" and for {repeated['objects_whose_median_decline_grows']} in ΔF"
        + (f" (not {', '.join(not_df)})" if not_df else "")
        + ". The level-1 Haar transform is decimated: it sees only the change within each pair of samples, and a "
        "slip's sharpest "
        "change in the reading, where the cup breaks loose, lasts about a sample, so whether it falls within a pair or "
        "across two "
        "sets much of a trial's d1² max."
    )


def _slip_counts(v: dict) -> str:
    by_force = v["slipped_by_disturbing_force"]
    counts = " / ".join(str(n) for n in by_force.values())
    return f"{v['slipped']} of {v['rows']} rows slip ({counts} at " + " / ".join(by_force) + ")"


def hit_point(summary: dict, slip: dict) -> str | None:
    """What the striker's hit point does to the table."""
    hits = summary["striker_hits"]
    if not hits:
        return None
    each = "; ".join(f"on the {name.replace('_', ' ')}, {_slip_counts(v)}, {v['slips_detected']} declared" for name, v in hits.items())
    return (
        "- **Where the striker comes down changes the table.** The papers say only that it hits the top of the cup; "
        f"the rows above hit the rim on the {slip['protocol'].slip_striker_hit.removeprefix('rim_')}' side. Each row's "
        f"trial rerun: {each}. On the axis a knock pushes the cup down the wall and the squeeze barely changes; on the "
        "rim its moment turns the cup, which changes the pads' normal forces and loads one side's friction more."
    )


def separability_point(summary: dict) -> str | None:
    """Where d1² max alone cannot tell every slip from every hold."""
    s = summary["slip_separability"]
    if s.get("separable") is not False:
        return None
    return (
        "- **d1² max alone does not tell every slip from every trial that holds.** Over the Table III trials and their "
        "repeats "
        f"and the no-slip trials and theirs, the lowest slip is {s['lowest_slip_d1sq_max']:.4f} ({s['lowest_slip']}) "
        f"and the "
        f"highest hold {s['highest_hold_d1sq_max']:.4f} ({s['highest_hold']}); the best threshold, "
        f"{s['best_threshold']:.4f}, "
        f"misclassifies {s['best_threshold_errors']} of {s['slips'] + s['holds']}, and the paper's 0.01 misclassifies "
        f"{s['slips_at_or_below_threshold'] + s['holds_above_threshold']}. The slips that stay lowest are slow slides "
        "under light knocks, which the Haar transform's pairs of samples barely see (the undeclared slips below)."
    )


def missed_point(slip: dict) -> str | None:
    """The Table III slips that are not declared."""
    missed = [t for t in slip["trials"] if t["slipped"] and not t["detected"]]
    if not missed:
        return None
    each = "; ".join(
        f"{t['material']} {t['mass_kg']:.3f} kg at {t['disturbing_force_n']:g} N slides at up to "
        f"{abs(t['record'].slip_velocity_m_s).max() * 1e3:.1f} mm/s, d1² {t['d1sq_max']:.4f}"
        for t in missed
    )
    return f"- **{len(missed)} {'slip is' if len(missed) == 1 else 'slips are'} not declared.** {each}."


def no_slip_point(summary: dict, slip: dict) -> str | None:
    """The no-slip knocks' ring, against the threshold and against eq. 7's zero."""
    if not slip["no_slip"]:
        return None
    held = summary["held_knocks"]
    top = max(slip["no_slip"], key=lambda r: r["d1sq_max"])
    n = len(slip["no_slip"])
    crossing = [r for r in slip["no_slip"] if r["d1sq_max"] > SLIP_THRESHOLD_D1SQ]
    if crossing:
        verb = "crosses" if len(crossing) == 1 else "cross"
        verdict = f"{len(crossing)} of the {n} no-slip trials {verb} the threshold"
    else:
        verdict = "no no-slip trial crosses the threshold, but it is close"
    above_zero = [r for r in slip["no_slip"] if r["d1sq_max"] > eq7_zero_d1sq()]
    if above_zero:
        each = "; ".join(f"{r['material']} {r['mass_kg']:.3f} kg, {r['kind']}, {r['d1sq_max']:.4f}" for r in above_zero)
        by_eq7 = (
            f" By the sign of eq. 7's ΔFt, the paper's own criterion, {len(above_zero)} of the {n} no-slip trials "
            f"would count as "
            f"slips (d1² above {eq7_zero_d1sq():.4f}: {each})."
        )
    else:
        by_eq7 = (
            " By the sign of eq. 7's ΔFt, the paper's own criterion, none would count as a slip "
            f"(d1² at most {eq7_zero_d1sq():.4f})."
        )
    return (
        f"- **Knocks that do not slip the cup ring.** {verdict[0].upper() + verdict[1:]}: the largest d1² is "
        f"{top['d1sq_max']:.4f} "
        f"({top['material']} {top['mass_kg']:.3f} kg, {top['kind']}). The cup's ring reaches the tilted FSR, "
        "and the level-1 Haar transform passes part of it, the more the higher the ring's frequency. Over all "
        f"{held['trials']} no-slip trials with their repeats, {held['held']} hold and {held['held_crossing_threshold']} "
        f"of those cross the threshold (largest d1² max {fmt(held['largest_held_d1sq_max'], 4)}; under load/unload "
        f"{fmt(held['largest_load_unload_d1sq_max'], 4)})." + by_eq7
    )


def early_point(slip: dict) -> str | None:
    """The slips declared before their true onset."""
    early = [t for t in slip["trials"] if t["detection_ms"] is not None and t["detection_ms"] < 0]
    if not early:
        return None
    return (
        f"- **{len(early)} {'slip is' if len(early) == 1 else 'slips are'} declared before the true onset** "
        f"(by up to {-min(t['detection_ms'] for t in early):.0f} ms): "
        "the threshold is crossed while the cup wedges in, before it has slid the 20 µm that define the onset."
    )


def fsr_points(hand) -> list[str]:
    """What the FSR's reading holds, and what detection time counts from."""
    tilt, sin_tilt, cos_tilt = _tilt(hand)
    return [
        f"- **The FSR's reading includes part of the weight.** Its axis is tilted {tilt:g}° up under the cup, so at "
        f"rest it reads "
        f"{cos_tilt:.2f} of the squeeze plus {sin_tilt:.2f} of the thumb side's share of the weight (on a tapered wall "
        f"the normal load "
        "adds its own share). The papers' grasp forces are applied here as the squeeze.",
        "- **Detection time** is counted from the true onset of sliding (20 µm past the pads); the paper counts from "
        "its own judgement "
        "of the onset.",
    ]
