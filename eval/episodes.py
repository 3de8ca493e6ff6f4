"""Run policies on the same scenario seeds and measure each episode.

A policy comes from ``eval.policies`` (the papers' controller, the zero policy, or a trained
model with its own feature groups and statistics).  Every policy meets the same scenarios: episode ``i`` is reset with seed ``seed + i``, which fixes the
cup, the grasp, the sensor and the whole disturbance schedule.

The metrics of one episode (``EPISODE_COLUMNS``; NaN where a metric does not apply, e.g.
a reaction time in an episode without a slip) are computed from the environment's
ground truth (``info``) and its sensor stream; nothing here feeds back into the policy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from envs.cli import worker_pool
from envs.scenarios import cup_class
from features import SLIP_THRESHOLD_D1SQ, haar_d1_energy_per_sample, slip_declarations
from features.streaming import StreamingMassEstimator
from eval.policies import LoadedPolicy, LoadOptions, load_policy
from features.stiffness import stiffness_from_settled_grasp

SAMPLE_RATE_HZ = 1000.0
REACTION_RISE_N = 0.25  # the motor force must rise this much above its level at the slip onset ...
REACTION_WINDOW_S = 0.3  # ... within this long to count as a reaction
DETECTION_WINDOW_S = 0.05  # a Haar declaration this long after an onset detects it
DETECTION_LEAD_S = 0.002  # ... or this much before it (the sensor can see the sliding run start before 20 um add up)

SCENARIO_COLUMNS = (
    "material",
    "mass_kg",
    "cup_class",
    "stiffness_n_per_m",
    "static_friction",
    "taper_deg",
    "desired_force_n",
    "disturbance",
    "n_impulses",
    "max_impulse_n",
    "pour_rate_kg_s",
)
# name: (unit, what it is, higher is better)
METRICS: dict[str, tuple[str, str, bool]] = {
    "dropped": ("", "the cup fell 20 mm through the grasp", False),
    "crushed": ("", "a pad pressed the wall beyond the material's crush force", False),
    "lost": ("", "the cup was dropped or crushed: what a user counts as a failure", False),
    "slip_distance_mm": ("mm", "distance the cup slid past the pads", False),
    "slip_events": ("", "true slip onsets (20 um of sliding after sticking)", False),
    "detection_latency_ms": ("ms", "true onset to the Haar d1^2 detector's declaration on the FSR stream, over the onsets detected", False),
    "detected_fraction": ("", "share of true slip onsets the detector declared within 50 ms", True),
    "reaction_time_ms": ("ms", f"true onset to the motor force rising {REACTION_RISE_N} N, over the onsets reacted to (human reflex: 60-90 ms)", False),
    "reacted_fraction": ("", f"share of true slip onsets followed by that rise within {int(REACTION_WINDOW_S * 1e3)} ms", True),
    "mean_grip_force_n": ("N", "grip force (the thumb's squeeze along the grasp axis) over the episode", False),
    "peak_grip_force_n": ("N", "largest grip force", False),
    "safety_margin": ("", "grip over the least force that holds the load, averaged over the episode (humans keep 1.3-1.4)", False),
    "grip_change_n": ("N", "mean |change| of the grip force from one policy step to the next (10 ms by default): how smooth the grip is", False),
    "effort_n": ("N", "mean |added force| the policy asked for", False),
    "episode_return": ("", "sum of rewards", True),
}
EPISODE_COLUMNS = ("policy", "scenario_seed", *SCENARIO_COLUMNS, *METRICS, "episode_steps")


@dataclass
class EpisodeTrace:
    """One episode's signals, for the report's figures."""

    fsr_n: np.ndarray  # sensor reading per sample (N)
    d1sq: np.ndarray  # the Haar detector's d1^2 per sample
    mass_estimate_kg: np.ndarray  # the streaming FFT estimate per sample (NaN before the first)
    step_time_s: np.ndarray  # end of each policy step (s)
    grip_force_n: np.ndarray  # true grip force at each step end (N)
    motor_force_n: np.ndarray  # motor force at each step end (N)
    holding_force_n: np.ndarray  # least force that holds the current load (N)
    slip_onsets_s: list[float]
    detections_s: list[float]
    disturbances: list[dict]
    true_mass_kg: float


def _scenario_columns(env, reset_info: dict) -> dict:
    cup = env.unwrapped.scenario.cup
    events = reset_info["disturbances"]
    impulses = [e for e in events if e["kind"] == "impulse"]
    pours = [e for e in events if e["kind"] == "pour"]
    return {
        "material": cup.material,
        "mass_kg": cup.mass_kg,
        "cup_class": cup_class(cup.material, cup.mass_kg),  # "paper heavy": above train's masses
        "stiffness_n_per_m": cup.stiffness_n_per_m,
        "static_friction": cup.static_friction,
        "taper_deg": cup.taper_deg,
        "desired_force_n": reset_info["desired_force_n"],
        # "pour": liquid is poured in (knocks may come too); "impulse": knocks only.
        "disturbance": "pour" if pours else ("impulse" if impulses else "none"),
        "n_impulses": len(impulses),
        "max_impulse_n": max((e["peak_force_n"] for e in impulses), default=0.0),
        "pour_rate_kg_s": pours[0]["rate_kg_s"] if pours else 0.0,
    }


def _detection_latencies_ms(onsets_s, detections_s) -> list[float]:
    latencies = []
    for onset in onsets_s:
        hits = [t for t in detections_s if onset - DETECTION_LEAD_S <= t <= onset + DETECTION_WINDOW_S]
        if hits:
            latencies.append((hits[0] - onset) * 1e3)
    return latencies


def _reaction_times_ms(onsets_s, step_time_s, motor_force_n) -> list[float]:
    times = []
    for onset in onsets_s:
        before = np.flatnonzero(step_time_s <= onset + 1e-9)
        baseline = motor_force_n[before[-1]] if before.size else motor_force_n[0]
        after = np.flatnonzero((step_time_s > onset + 1e-9) & (step_time_s <= onset + REACTION_WINDOW_S) & (motor_force_n >= baseline + REACTION_RISE_N))
        if after.size:
            times.append((step_time_s[after[0]] - onset) * 1e3)
    return times


def _nan_mean(values) -> float:
    return float(np.mean(values)) if len(values) else math.nan


def run_episodes(policy: LoadedPolicy, scenarios: str, seeds, *, env_kwargs=None, progress=None, trace_seeds=()) -> tuple[list[dict], dict[int, EpisodeTrace]]:
    """Per-episode metrics of ``policy`` on the scenario set ``scenarios`` for ``seeds``,
    and the traces of the episodes whose seed is in ``trace_seeds``.  ``env_kwargs`` are
    the evaluation's environment options (disturbances, rewards, duration), the same for
    every policy; the policy's own observation options come from its run."""
    import gymnasium as gym

    import envs

    env = gym.make(envs.ENV_ID, scenario=scenarios, feature_groups=policy.feature_groups, **{**(env_kwargs or {}), **policy.env_kwargs})
    base = env.unwrapped
    trace_seeds = set(int(s) for s in trace_seeds)
    rows, traces = [], {}
    for index, seed in enumerate(seeds):
        seed = int(seed)
        obs, info = env.reset(seed=seed)
        scenario = _scenario_columns(env, info)
        disturbances = info["disturbances"]
        policy.reset()
        keep = seed in trace_seeds
        settled = np.array(base.fsr_history_n)  # the sensor has been logging the settled grasp
        # k_e as the feature wrapper and the controller get it: the settled squeeze (the
        # motor's force; the tilted FSR also carries part of the weight) over the thumb's travel.
        settled_motor_n = base.sim.motor_force_n
        settled_thumb_mm = base.sim.thumb_position_m * 1e3  # the angle sensor
        stream = []  # the episode's FSR samples
        step_t, grip, motor, holding, added = [], [], [], [], []
        total = 0.0
        done = False
        while not done:
            x = policy.normalize(obs) if policy.normalize else obs
            obs, reward, terminated, truncated, info = env.step(policy.act(x))
            n = int(info["samples"])
            stream += base.fsr_history_n[base.fsr_history_ms - n :].tolist()
            step_t.append(info["time_s"])
            grip.append(info["grip_force_n"])
            motor.append(info["motor_force_n"])
            holding.append(info["holding_force_n"])
            added.append(abs(info["added_force_n"]))
            total += reward
            done = terminated or truncated
        # The Haar detector over the settled grasp and the episode, in its batch form; a
        # declaration is stamped at the end of its sample, when the reading exists.
        signal = np.concatenate([settled, stream])
        declared = slip_declarations(signal, SLIP_THRESHOLD_D1SQ, SAMPLE_RATE_HZ)
        detections = [(i - settled.size + 1) / SAMPLE_RATE_HZ for i in declared.tolist() if i >= settled.size]
        step_time = np.asarray(step_t)
        grip_n, motor_n, holding_n = np.asarray(grip), np.asarray(motor), np.asarray(holding)
        onsets = list(info["slip_onsets_s"])
        row = {"policy": policy.name, "scenario_seed": seed, **scenario}
        row.update(
            dropped=bool(info["dropped"]),
            crushed=bool(info["crushed"]),
            lost=bool(info["dropped"] or info["crushed"]),
            slip_distance_mm=info["slip_distance_m"] * 1e3,
            slip_events=len(onsets),
            detection_latency_ms=_nan_mean(latencies := _detection_latencies_ms(onsets, detections)),
            detected_fraction=len(latencies) / len(onsets) if onsets else math.nan,
            reaction_time_ms=_nan_mean(reactions := _reaction_times_ms(onsets, step_time, motor_n)),
            reacted_fraction=len(reactions) / len(onsets) if onsets else math.nan,
            mean_grip_force_n=float(grip_n.mean()),
            peak_grip_force_n=float(grip_n.max()),
            safety_margin=float(np.mean(grip_n / holding_n)),
            grip_change_n=float(np.mean(np.abs(np.diff(grip_n)))) if grip_n.size > 1 else math.nan,
            effort_n=float(np.mean(added)),
            episode_return=float(total),
            episode_steps=len(step_t),
        )
        rows.append(row)
        if keep:
            k_e = stiffness_from_settled_grasp(settled_motor_n, settled_thumb_mm, base.equivalent_stiffness_n_per_m, info["stiffness_n_per_m"])
            mass = StreamingMassEstimator(SAMPLE_RATE_HZ, k_e)
            estimates = []
            for value in signal.tolist():
                latest = mass.update(value)
                estimates.append(latest.mass_kg if latest is not None else math.nan)
            traces[seed] = EpisodeTrace(
                np.asarray(stream), haar_d1_energy_per_sample(signal)[settled.size :], np.asarray(estimates[settled.size :]), step_time, grip_n, motor_n, holding_n,
                onsets, detections, disturbances, float(info["true_mass_kg"]),
            )
        if progress:
            progress(index + 1, len(seeds), policy.name)
    env.close()
    return rows, traces


def _episodes_in_worker(args) -> list[dict]:
    spec, scenarios, seeds, env_kwargs, options = args
    rows, _ = run_episodes(load_policy(spec, options), scenarios, seeds, env_kwargs=env_kwargs)
    return rows


def run_episodes_parallel(spec: str, scenarios: str, seeds, workers: int, *, env_kwargs=None, options: LoadOptions = LoadOptions(), progress=None) -> list[dict]:
    """``run_episodes`` for the policy named ``spec``, the seeds split over ``workers``
    processes.  An episode depends only on its seed, so the rows equal the serial ones;
    this is the evaluator's batch path, worth it where Python per step dominates (the
    rule-based controller streams its estimators sample by sample)."""
    seeds = [int(s) for s in seeds]
    chunks = [chunk.tolist() for chunk in np.array_split(np.array(seeds), min(workers, len(seeds))) if chunk.size]
    rows: list[dict] = []
    with worker_pool(len(chunks)) as pool:
        for chunk_rows in pool.map(_episodes_in_worker, [(spec, scenarios, chunk, env_kwargs, options) for chunk in chunks]):
            rows += chunk_rows
            if progress:
                progress(len(rows), len(seeds), spec)
    return rows
