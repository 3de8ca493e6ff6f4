"""Both papers' protocols (eval.paper) with the physical parameters overridden; one JSON line out.

    python -m eval.experiments.calibrate '{"taper": 4.0, "tilt": 18.0}' [OUT.jsonl]

The configuration's keys, each optional:

- seed: ``python -m eval.paper --seed``; absent, 0.
- taper (deg): the cup wall's half-angle at the pads, one for every cup or ``{material: deg}``;
  absent, each material's own.
- tilt (deg): the FSR's axis (``HandParameters.fsr_tilt_deg``).
- kv (s): the silicone's Kelvin-Voigt time constant (``HandParameters.kelvin_voigt_tau_s``).
- damping: a factor on the thumb's back-EMF damping (``HandParameters.thumb_damping_scale``).
- materials: ``{material: {CupParameters field: value}}`` (the rate-and-state ``rs_*`` and the
  ``roughness_*`` fields among them, each within its literature range); its ``taper_deg`` gives
  way to ``taper``.
- contact_s (s): the striker's contact time, one for every cup or ``{material: s}``; a
  ``striker_contact_s`` in ``materials`` wins; absent, each material's own.
- grasp_factor: the slip protocol's grasp over the least holding force (``PaperProtocol.slip_grasp_factor``).
- knock_s (s): when the striker's hit starts in each recording (``PaperProtocol.impulse_time_s``).
- knock_jitter_s (s): the width of each trial's draw of its knock time (``PaperProtocol.knock_jitter_s``).
- hit: where the slip protocol's striker comes down (``PaperProtocol.slip_striker_hit``: "axis",
  "rim_thumb" or "rim_fingers"); the protocol's own striker-hit trials keep theirs.
- quick: true runs ``eval.paper --quick``'s subset of the protocols (for tests); absent, false.
- lever: a name for the set (``eval.experiments.levers``); it changes nothing.

The overrides are parameter objects (``PaperProtocol``, ``HandParameters`` and per-material
``cup_overrides``) handed to ``eval.paper``'s protocol functions; nothing reads or changes the
signals.  The line holds the configuration as given (``cfg``) and the criteria's numbers, among
them each Table III row's median d1^2 max over its trials (``rep_median_d1sq``), so two lines
can be compared row by row.  ``results/paper_seeds/`` holds the default physics on seeds 0-7.
"""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

from envs.cli import ArgumentParser, error
from envs.disturbances import STRIKER_HIT_SIDES
from envs.cups import MATERIALS
from envs.hand_model import HandParameters
from eval.paper import PaperProtocol, cup, run_slip_protocol, run_weight_protocol, summarize
from eval.paper import worst_rel_error_pct

KEYS = (
    "seed", "taper", "tilt", "kv", "damping", "materials", "contact_s", "grasp_factor", "knock_s",
    "knock_jitter_s", "hit", "quick", "lever",
)  # fmt: skip
HAND_KEYS = {
    "tilt": "fsr_tilt_deg", "kv": "kelvin_voigt_tau_s", "damping": "thumb_damping_scale",
}  # fmt: skip
PROTOCOL_KEYS = {
    "grasp_factor": "slip_grasp_factor", "knock_s": "impulse_time_s", "knock_jitter_s": "knock_jitter_s",
    "hit": "slip_striker_hit",
}  # fmt: skip
NAMED_TRIALS = ("lowest_slip", "highest_hold")  # separability's words, left out of the line


@dataclasses.dataclass(frozen=True)
class Overrides:
    """What a configuration changes, as the parameter objects ``eval.paper``'s protocols take."""

    seed: int
    protocol: PaperProtocol
    hand: HandParameters
    cup_overrides: dict[str, dict]


def _per_material(value, material: str):
    return value[material] if isinstance(value, dict) else value


def overrides(cfg: dict) -> Overrides:
    """The parameter objects of a configuration (see the module's docstring); ValueError for a bad one."""
    if not isinstance(cfg, dict):
        raise ValueError(f"the configuration must be a JSON object, got {json.dumps(cfg)}")
    unknown = sorted(set(cfg) - set(KEYS))
    if unknown:
        raise ValueError(f"unknown configuration keys {unknown}; known: {', '.join(KEYS)}")
    protocol_fields = {field: cfg[key] for key, field in PROTOCOL_KEYS.items() if key in cfg}
    if "hit" in cfg and cfg["hit"] not in STRIKER_HIT_SIDES:
        raise ValueError(f"hit must be one of {sorted(STRIKER_HIT_SIDES)}, got {cfg['hit']!r}")
    make = PaperProtocol.quick_subset if cfg.get("quick", False) else PaperProtocol
    hand = HandParameters(**{field: cfg[key] for key, field in HAND_KEYS.items() if key in cfg})
    hand.validate()
    materials = cfg.get("materials", {})
    unknown_materials = sorted(set(materials) - set(MATERIALS))
    if unknown_materials:
        raise ValueError(f"unknown materials {unknown_materials}; known: {', '.join(MATERIALS)}")
    cup_overrides = {}
    for material in MATERIALS:
        fields = dict(materials.get(material, {}))
        if "contact_s" in cfg:
            fields.setdefault("striker_contact_s", _per_material(cfg["contact_s"], material))
        if "taper" in cfg:
            fields["taper_deg"] = _per_material(cfg["taper"], material)
        cup_overrides[material] = fields
        cup(material, 0.2, cup_overrides)  # a field CupParameters lacks, or a value out of its range, fails here
    seed = cfg.get("seed", 0)
    if not (isinstance(seed, int) and seed >= 0):
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    return Overrides(seed, make(**protocol_fields), hand, cup_overrides)


def calibrate(cfg: dict) -> dict:
    """Both papers' protocols under ``cfg``'s overrides: the line ``main`` prints."""
    o = overrides(cfg)

    def quiet(*_):
        return None

    physics = {"protocol": o.protocol, "hand": o.hand, "cup_overrides": o.cup_overrides}
    _, table = run_weight_protocol(o.seed, quiet, **physics)
    slip = run_slip_protocol(o.seed, quiet, **physics)
    summary = summarize(table, slip)
    shape = summary["table_iii_shape"].values()
    repeated = summary["table_iii_repeated"]
    return {
        "cfg": cfg,
        "weight": worst_rel_error_pct(table),
        "detected": summary["slips_detected"],
        "slipped": summary["slip_trials_that_slipped"],
        "median": summary["median_detection_ms"],
        "ns_cross": summary["no_slip_trials_crossing_threshold"],
        "ns_eq7": summary["no_slip_trials_with_eq7_above_zero"],
        "ns_slipped": summary["no_slip_trials_that_slipped"],
        "rho": summary["table_iii_trend"]["simulated"],
        "dropped": sum(int(t["record"].dropped) for t in slip["trials"]),
        "d1g": sum(v["d1sq_grows"] for v in shape),
        "dFg": sum(v["decline_grows"] for v in shape),
        # Over every trial of each row (Table III's own and its repeats), and the no-slip trials' largest d1^2.
        "rep_slipped": repeated["slipped"],
        "rep_detected": repeated["slips_detected"],
        "rep_detected_by_f": repeated["slips_detected_by_disturbing_force"],
        "rep_d1g": repeated["objects_whose_median_d1sq_grows"],
        "rep_dFg": repeated["objects_whose_median_decline_grows"],
        "rep_undeclared": repeated["rows_with_undeclared_slips"],
        "ns_max_d1sq": max(t["d1sq_max"] for t in slip["no_slip"]),
        "separability": {k: v for k, v in summary["slip_separability"].items() if k not in NAMED_TRIALS},
        "hits": {name: v["slipped"] for name, v in summary["striker_hits"].items()},
        "held_knocks": summary["held_knocks"],
        "decline_per_n": summary["decline_over_disturbing_force_median"],
        "rep_median_d1sq": _row_medians(slip),
    }


def _row_medians(slip: dict) -> dict:
    """Each Table III row's median d1^2 max over its trials (its own and the repeats)."""
    rows = {}
    for t in slip["trials"] + slip["repeats"]:
        rows.setdefault(f"{t['material']} {t['mass_kg']:g} kg {t['disturbing_force_n']:g} N", []).append(t["d1sq_max"])
    return {row: float(np.median(values)) for row, values in rows.items()}


def main(argv: list[str] | None = None) -> int:
    parser = ArgumentParser(prog="python -m eval.experiments.calibrate", description=__doc__.split("\n\n")[0])
    parser.add_argument("cfg", help="the configuration, a JSON object (see the module's docstring for its keys)")
    parser.add_argument("out", nargs="?", type=Path, default=None, help="a .jsonl file to append the line to")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    try:
        cfg = json.loads(args.cfg)
        overrides(cfg)  # a bad configuration fails here, in one line, before any trial runs
    except json.JSONDecodeError as exc:
        return error(f"the configuration is not JSON: {exc}")
    except (ValueError, TypeError, KeyError) as exc:
        return error(f"bad configuration: {exc}")
    line = json.dumps(calibrate(cfg))
    print(line)
    if args.out is not None:
        with args.out.open("a") as fh:
            fh.write(line + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
