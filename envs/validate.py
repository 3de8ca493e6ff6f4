"""Measure the simulated hand against the papers' physics and print the numbers.

    python -m envs.validate [--out results/validate]

Prints, and writes as ``validate.json``:

* the ringing frequency of every Table I object after a 2 N knock (noise-free true force,
  damped-sinusoid fit) against ``sqrt(2 k_e / m)/2pi``;
* the frequency ratio when the mass doubles;
* creep of every Table I object at each of its grasp forces over 2 s;
* slip / no slip for knocks at twice and a quarter of the static friction margin;
* the largest level-1 Haar d1^2 of the FSR under load/unload ramps, slipping knocks and
  non-slipping knocks;
* for comparison, how far the same grasp creeps with MuJoCo's own contacts (pyramidal,
  elliptic with impratio, and with noslip iterations), which is why the pads are not
  MuJoCo contacts.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import mujoco
import numpy as np

from envs.cups import GRAVITY_M_S2, MATERIALS, CupParameters
from envs.disturbances import WEIGHT_PAPER_STRIKER_HIT
from envs.scenarios import PAPER_OBJECTS
from envs.trial import simulate_trial
from features import estimate_mass, frequency_from_mass, haar_d1_energy

FS_HZ = 1000.0


def damped_sine_frequency_hz(signal: np.ndarray) -> tuple[float, float]:
    """(damped frequency Hz, damping ratio) of the whole signal, by ``features``' damped-sine fit."""
    est = estimate_mass(signal, FS_HZ, 1.0, method="fit", skip_samples=0, window_samples=len(signal))
    return est.damped_frequency_hz, est.damping_ratio


def max_d1sq(x: np.ndarray) -> float:
    return float(haar_d1_energy(x).max())


def frequencies() -> list[dict]:
    rows = []
    for material, group, mass, forces in PAPER_OBJECTS:
        k_e = CupParameters.from_material(material, mass).stiffness_n_per_m
        expected = frequency_from_mass(mass, k_e)
        record = simulate_trial(material, mass, max(forces), 2.0, duration_s=0.6, noise=False, striker_hit=WEIGHT_PAPER_STRIKER_HIT)
        f, zeta = damped_sine_frequency_hz(record.true_force_n[208:508])
        rows.append(
            {
                "group": group,
                "material": material,
                "mass_kg": mass,
                "grasp_force_n": max(forces),
                "expected_hz": round(expected, 2),
                "fitted_hz": round(f, 2),
                "error_pct": round(100 * (f / expected - 1), 3),
                "damping_ratio": round(zeta, 4),
            }
        )
    return rows


def mass_doubling() -> list[dict]:
    rows = []
    for material, mass in (("metal", 0.3), ("plastic", 0.25), ("paper", 0.15)):
        grasp = 3.0 * CupParameters.from_material(material, 2 * mass).holding_force_n()
        f = []
        for m in (mass, 2 * mass):
            record = simulate_trial(material, m, grasp, 2.0, duration_s=0.6, noise=False, striker_hit=WEIGHT_PAPER_STRIKER_HIT)
            f.append(damped_sine_frequency_hz(record.true_force_n[208:508])[0])
        rows.append({"material": material, "mass_kg": mass, "ratio": round(f[0] / f[1], 4), "sqrt2": round(math.sqrt(2), 4)})
    return rows


def creep() -> dict:
    worst = {"creep_mm": 0.0}
    for material, group, mass, forces in PAPER_OBJECTS:
        for force in forces:
            record = simulate_trial(material, mass, force, 0.0, duration_s=2.0, noise=False)
            creep_mm = abs(record.object_drop_m[-1] - record.object_drop_m[0]) * 1e3
            if creep_mm >= worst["creep_mm"]:
                worst = {"group": group, "grasp_force_n": force, "creep_mm": creep_mm}
    return {"worst_over_36_grasps": worst}


def margins() -> list[dict]:
    rows = []
    for material, mass, grasp in (("metal", 0.62, 2.0), ("plastic", 0.235, 2.0), ("paper", 0.265, 1.5)):
        cup = CupParameters.from_material(material, mass)
        margin = mass * GRAVITY_M_S2 * (grasp / cup.holding_force_n() - 1)
        for factor in (2.0, 0.25):
            record = simulate_trial(material, mass, grasp, factor * margin, duration_s=0.5)
            rows.append(
                {
                    "material": material,
                    "mass_kg": mass,
                    "grasp_force_n": grasp,
                    "margin_n": round(margin, 3),
                    "impulse_n": round(factor * margin, 3),
                    "slip_onset_s": record.slip_onset_s,
                    "max_drop_mm": round(float(record.object_drop_m.max()) * 1e3, 4),
                    "max_d1sq": round(max_d1sq(record.fsr_n), 5),
                }
            )
    return rows


def haar_energy() -> dict:
    ramp = np.concatenate([np.linspace(1.0, 5.0, 1000), np.linspace(5.0, 1.0, 1000)])
    out = {"load_unload_ramp": {}, "knocks": []}
    for material, mass in (("metal", 0.42), ("plastic", 0.235), ("paper", 0.105)):
        out["load_unload_ramp"][material] = round(max_d1sq(simulate_trial(material, mass, ramp, 0.0, duration_s=2.0, seed=3).fsr_n), 6)
    for material, group, mass, forces in PAPER_OBJECTS:
        for impulse in (1.0, 2.0, 4.0, 8.0):
            record = simulate_trial(material, mass, forces[1], impulse, duration_s=0.5, seed=1)
            out["knocks"].append(
                {
                    "group": group,
                    "grasp_force_n": forces[1],
                    "impulse_n": impulse,
                    "slipped": record.slip_onset_s is not None,
                    "max_d1sq": round(max_d1sq(record.fsr_n), 5),
                }
            )
    return out


MUJOCO_CONTACT_XML = """
<mujoco>
  <option timestep="0.0002" cone="{cone}" impratio="{impratio}" noslip_iterations="{noslip}"/>
  <worldbody>
    <body name="left" pos="-0.04 0 0"><joint name="left" type="slide" axis="1 0 0"/>
      <geom type="box" size="0.005 0.01 0.01" mass="0.05" friction="{mu} 0.005 0.0001"/></body>
    <body name="right" pos="0.04 0 0"><joint name="right" type="slide" axis="1 0 0"/>
      <geom type="box" size="0.005 0.01 0.01" mass="0.05" friction="{mu} 0.005 0.0001"/></body>
    <body name="cup"><freejoint/><geom type="box" size="0.035 0.035 0.05" mass="{mass}" friction="{mu} 0.005 0.0001"/></body>
  </worldbody>
  <actuator><motor joint="left" gear="1"/><motor joint="right" gear="-1"/></actuator>
</mujoco>
"""


def mujoco_contact_creep() -> list[dict]:
    """The metal cup of group a held with MuJoCo's own friction at 1.2x the force that holds it."""
    mass, mu = 0.42, MATERIALS["metal"].static_friction
    squeeze_n = 1.2 * mass * GRAVITY_M_S2 / (2 * mu)
    rows = []
    for cone, impratio, noslip in (("pyramidal", 1, 0), ("elliptic", 10, 0), ("elliptic", 10, 10)):
        model = mujoco.MjModel.from_xml_string(MUJOCO_CONTACT_XML.format(cone=cone, impratio=impratio, noslip=noslip, mu=mu, mass=mass))
        data = mujoco.MjData(model)
        data.qpos[0], data.qpos[1] = 0.0, 0.0
        data.ctrl[:] = squeeze_n
        cup_z = model.jnt_qposadr[model.joint(2).id] + 2
        for _ in range(2500):  # settle 0.5 s
            mujoco.mj_step(model, data)
        z0 = float(data.qpos[cup_z])
        for _ in range(10000):  # then 2 s
            mujoco.mj_step(model, data)
        rows.append({"cone": cone, "impratio": impratio, "noslip_iterations": noslip, "creep_mm_over_2s": round((z0 - float(data.qpos[cup_z])) * 1e3, 4)})
    return rows


def print_report(report: dict) -> None:
    print("ringing after a 2 N knock (noise-free true force, damped-sine fit):")
    print(f"  {'group':<5} {'material':<8} {'mass kg':>7} {'grasp N':>7} {'expected Hz':>11} {'fitted Hz':>9} {'error %':>8} {'zeta':>6}")
    for r in report["ringing_frequency"]:
        print(
            f"  {r['group']:<5} {r['material']:<8} {r['mass_kg']:>7} {r['grasp_force_n']:>7} {r['expected_hz']:>11} "
            f"{r['fitted_hz']:>9} {r['error_pct']:>8} {r['damping_ratio']:>6}"
        )
    print("mass doubling, f(m)/f(2m):", ", ".join(f"{r['material']} {r['ratio']}" for r in report["mass_doubling"]), "(sqrt 2 = 1.4142)")
    worst = report["creep"]["worst_over_36_grasps"]
    print(f"worst creep over 2 s at Table I grasp forces: {worst['creep_mm']:.6f} mm (group {worst['group']}, {worst['grasp_force_n']} N)")
    print("knocks against the static friction margin:")
    for r in report["friction_margin"]:
        print(f"  {r['material']:<8} {r['mass_kg']} kg at {r['grasp_force_n']} N, margin {r['margin_n']} N: knock {r['impulse_n']} N -> slip onset {r['slip_onset_s']}, max d1^2 {r['max_d1sq']}")
    h = report["haar_d1sq"]
    print("max d1^2 of the FSR under 4 N/s load/unload ramps:", h["load_unload_ramp"])
    slipped = [k["max_d1sq"] for k in h["knocks"] if k["slipped"]]
    held = [k["max_d1sq"] for k in h["knocks"] if not k["slipped"]]
    print(f"knocks 1-8 N on Table I objects: {len(slipped)} slipped (d1^2 {min(slipped):.4f}-{max(slipped):.4f}), {len(held)} held (d1^2 {min(held):.4f}-{max(held):.4f}); held above 0.01: {sum(v > 0.01 for v in held)}, slipped below 0.01: {sum(v < 0.01 for v in slipped)}")
    print("the same grasp with MuJoCo's own contacts (creep over 2 s):")
    for r in report["mujoco_contact_creep"]:
        print(f"  cone {r['cone']:<9} impratio {r['impratio']:>2} noslip {r['noslip_iterations']:>2}: {r['creep_mm_over_2s']} mm")


def main(argv: list[str] | None = None) -> int:
    from envs.cli import USAGE_ERROR, ArgumentParser, make_out_dir

    parser = ArgumentParser(prog="python -m envs.validate", description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=None, help="folder for validate.json (default: print only)")
    args = parser.parse_args(argv)
    if args.out is not None and not make_out_dir(args.out):  # before the minutes of checks, not after
        return USAGE_ERROR
    report = {
        "ringing_frequency": frequencies(),
        "mass_doubling": mass_doubling(),
        "creep": creep(),
        "friction_margin": margins(),
        "haar_d1sq": haar_energy(),
        "mujoco_contact_creep": mujoco_contact_creep(),
    }
    print_report(report)
    if args.out is not None:
        (args.out / "validate.json").write_text(json.dumps(report, indent=1, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
