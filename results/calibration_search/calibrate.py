"""Both papers' protocols (eval.paper, seed 0) with the physical parameters overridden; one JSON line out.

    python results/calibration_search/calibrate.py '{"taper": 4.0, "tilt": 18.0}' [OUT.jsonl]

Keys: seed (eval.paper --seed), taper (deg, the cup wall's half-angle at the pads; or {material: deg}), tilt (deg, the FSR's axis),
kv (s, silicone Kelvin-Voigt time constant), vs (m/s, Stribeck velocity), damping (factor
on the thumb's back-EMF damping), materials ({name: {CupMaterial field: value}}), contact_s (s, the
striker's contact time; or {material: s}; absent: 5 ms for every cup), grasp_factor (the slip
protocol's grasp over the least holding force, eval.paper.SLIP_GRASP_FACTOR), knock_s (s, when the
striker's hit starts in each recording, eval.paper.IMPULSE_TIME_S; 0.2 s unless given), knock_jitter_s
(s, eval.paper.KNOCK_JITTER_S, the width of each trial's draw of its knock time; absent: 0, a
fixed knock, as every line before the draw was added ran), texture_phase (where every trial's pads are
placed on the wall's texture: eval.paper's --placement, a fraction of its wavelength or "drawn"; absent:
0, as every line before the placement was added ran; eval.paper's own placement trials keep theirs).  The
overrides are applied to the module constants before any trial runs; nothing reads or
changes the signals.  A research script for issue 4's calibration, not part of the package.
"""
import dataclasses
import json
import sys

import envs.hand_model as hm
import envs.trial as tr
import eval.paper as ep

cfg = json.loads(sys.argv[1])
hm.FSR_TILT_DEG = cfg.get("tilt", hm.FSR_TILT_DEG)
hm.STRIBECK_VELOCITY_M_S = cfg.get("vs", hm.STRIBECK_VELOCITY_M_S)
hm.KELVIN_VOIGT_TAU_S = cfg.get("kv", hm.KELVIN_VOIGT_TAU_S)
ep.SLIP_GRASP_FACTOR = cfg.get("grasp_factor", ep.SLIP_GRASP_FACTOR)
ep.IMPULSE_TIME_S = cfg.get("knock_s", ep.IMPULSE_TIME_S)
ep.KNOCK_JITTER_S = cfg.get("knock_jitter_s", 0.0)
if "taper" in cfg:
    from_material = hm.CupParameters.from_material.__func__

    def with_taper(cls, material, mass_kg, **overrides):
        taper = cfg["taper"]
        overrides.setdefault("taper_deg", taper[material] if isinstance(taper, dict) else taper)
        return from_material(cls, material, mass_kg, **overrides)

    hm.CupParameters.from_material = classmethod(with_taper)
simulate_trial = ep.simulate_trial


def with_contact(material, *args, **kwargs):
    # Absent (here and in materials), 5 ms for every cup, as before the contact times were
    # calibrated, so older lines rerun as they were.
    contact = cfg.get("contact_s", 0.005)
    contact = contact[material] if isinstance(contact, dict) else contact
    kwargs.setdefault("impulse_duration_s", cfg.get("materials", {}).get(material, {}).get("striker_contact_s", contact))
    return simulate_trial(material, *args, **kwargs)


ep.simulate_trial = with_contact
for name, fields in cfg.get("materials", {}).items():
    hm.MATERIALS[name] = dataclasses.replace(hm.MATERIALS[name], **fields)
sim = tr.shared_simulator()
sim.model.dof_damping[sim._thumb_dof] *= cfg.get("damping", 1.0)

quiet = lambda *a: None  # noqa: E731
placement = ep.parse_placement(str(cfg.get("texture_phase", 0.0)))
_, table = ep.run_weight_protocol(cfg.get("seed", 0), False, quiet, placement)
slip = ep.run_slip_protocol(cfg.get("seed", 0), False, quiet, placement)
summary = ep.summarize(table, slip)
shape = summary["table_iii_shape"].values()
result = {
    "cfg": cfg,
    "weight": ep.worst_rel_error_pct(table),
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
}
repeated = summary["table_iii_repeated"]
result.update(  # over every trial of each row (Table III's own and its repeats), and the no-slip trials' largest d1^2
    rep_slipped=repeated["slipped"],
    rep_detected=repeated["slips_detected"],
    rep_d1g=repeated["objects_whose_median_d1sq_grows"],
    rep_dFg=repeated["objects_whose_median_decline_grows"],
    rep_undeclared=repeated["rows_with_undeclared_slips"],
    ns_max_d1sq=max(t["d1sq_max"] for t in slip["no_slip"]),
    separability={k: v for k, v in summary["slip_separability"].items() if k not in ("lowest_slip", "highest_hold")},
    placements={name: v["slipped"] for name, v in summary["texture_placements"].items()},
)
line = json.dumps(result)
print(line)
if len(sys.argv) > 2:
    with open(sys.argv[2], "a") as fh:
        fh.write(line + "\n")
