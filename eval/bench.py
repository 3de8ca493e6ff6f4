"""Speed of the simulation against bare MuJoCo, measured in one process and one run.

    python -m eval.bench [--quick] [--out runs/bench]

Prints a table and writes ``bench.json``.  Every environment figure is paired with the
bare physics of the same model, stepped from the same states in the same run, so the
ratios hold on a noisy machine:

* bare physics: a Python loop of ``mujoco.mj_step`` over the env's substeps per control
  step, and ``mujoco.rollout`` over the same steps, from each state the env stepped;
* ``env.step`` with the default observation and with every feature group on (CPU time,
  interleaved with the bare loops in the same rounds);
* the physics in parts, per control step of a held cup: the Python ``mj_step`` loop, the
  same ``mj_step`` calls from compiled code, the pad kernel alone, and both compiled
  together (what ``env.step`` runs), so the kernel's cost is visible;
* the feature layer alone: the streaming Haar detector per sample, and the FFT/fit
  estimators per event;
* gymnasium's ``InvertedPendulum-v5`` against its own bare ``mj_step`` loop;
* ``heldout`` episodes with every feature group (knocks, slips, pours, resets) against the
  bare loop from the states they visit: the cost as evaluated, not just a held cup;
* vector envs (SB3 ``DummyVecEnv`` and ``SubprocVecEnv``), env steps per second per core;
* the rule-based controller's episodes per second, serially and split over processes;
* SB3 PPO and SAC training throughput, and the peak resident memory of a PPO run.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from envs.cli import ArgumentParser

DEFAULT_STEPS = 2000
# The env-versus-bare sections hold one cup without knocks or pours, so the env and the
# bare loop step the same, steady state.
HELD = {"episode_duration_s": 600.0, "impulse_rate_hz": 0.0, "pour_probability": 0.0}


def _timeit(fn, repeats: int) -> float:
    """Best of three runs of ``repeats`` calls, seconds per call (the best is the least disturbed)."""
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        for _ in range(repeats):
            fn()
        best = min(best, (time.perf_counter() - start) / repeats)
    return best


def visited_states(env, action, steps: int, seed: int) -> np.ndarray:
    """MuJoCo's state (``mjSTATE_INTEGRATION``: physics and inputs) before each of ``steps``
    env steps from ``reset(seed=seed)``, resetting on termination as the timed pass does,
    so that the bare loop steps the very states the env stepped."""
    import mujoco

    base = env.unwrapped
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    states = np.empty((steps, mujoco.mj_stateSize(base.model, spec)))
    env.reset(seed=seed)
    for k in range(steps):
        mujoco.mj_getState(base.model, base.data, states[k], spec)
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return states


def bare_loops(model, states: np.ndarray, substeps: int) -> dict:
    """Control-step cost of the bare physics from each of ``states`` (CPU seconds): a
    Python loop of ``substeps`` ``mj_step`` calls after setting each state (the setting
    timed alone and taken off), and ``mujoco.rollout`` of ``substeps`` steps from all of
    them in one call."""
    import mujoco
    from mujoco import rollout

    scratch = mujoco.MjData(model)
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    set_state, step = mujoco.mj_setState, mujoco.mj_step
    start = time.process_time()
    for state in states:
        set_state(model, scratch, state, spec)
    setting_s = time.process_time() - start
    start = time.process_time()
    for state in states:
        set_state(model, scratch, state, spec)
        for _ in range(substeps):
            step(model, scratch)
    loop_s = (time.process_time() - start - setting_s) / len(states)
    # rollout takes the physics state, the inputs (controls and applied forces, held over
    # the substeps as the loop holds them) and the solver's warm start separately.
    physics_spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    input_spec = mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_QFRC_APPLIED | mujoco.mjtState.mjSTATE_XFRC_APPLIED
    initial = np.empty((len(states), mujoco.mj_stateSize(model, physics_spec)))
    inputs = np.empty((len(states), 1, mujoco.mj_stateSize(model, input_spec)))
    warmstart = np.empty((len(states), model.nv))
    for k, state in enumerate(states):
        set_state(model, scratch, state, spec)
        mujoco.mj_getState(model, scratch, initial[k], physics_spec)
        mujoco.mj_getState(model, scratch, inputs[k, 0], input_spec)
        warmstart[k] = scratch.qacc_warmstart
    start = time.process_time()
    rollout.rollout(model, scratch, initial, inputs, control_spec=input_spec, nstep=substeps, initial_warmstart=warmstart)
    rollout_s = (time.process_time() - start) / len(states)
    return {"mj_step_loop_s": loop_s, "rollout_s": rollout_s}


def envs_vs_bare(named_envs: dict, steps: dict, rounds: int = 5) -> dict:
    """``env.step`` time and the bare loop's on the same model, substeps and states, for
    every env in ``named_envs``.

    Each round records the states an env visits from a seeded reset, times the env over
    the same steps from the same reset (``env.step`` only: the resets at episode ends are
    timed apart and taken off), then the bare loop from each recorded state: an
    env that resets (``InvertedPendulum-v5`` falls past 0.2 rad within a second) is
    compared with the physics of the states it actually steps, not with a pendulum that
    the bare loop lets fall onto its joint limit.  ``rounds`` rounds, the fastest of each
    kept; times are the process's CPU time, so a busy machine (another job on the other
    core) slows the env and its bare loop alike instead of whichever ran at the wrong
    moment.
    """
    results = {name: {"step": [], "loop": [], "rollout": []} for name in named_envs}
    actions = {}
    for name, env in named_envs.items():
        actions[name] = np.zeros(env.action_space.shape, dtype=np.float32)
        env.reset(seed=0)
        for _ in range(10):  # warm up (numba, caches)
            env.step(actions[name])
    for round_index in range(rounds):
        for name, env in named_envs.items():
            n, action, base = steps[name], actions[name], env.unwrapped
            states = visited_states(env, action, n, seed=round_index)
            env.reset(seed=round_index)
            resetting_s = 0.0  # the resets an episode end needs are timed apart and taken off
            start = time.process_time()
            for _ in range(n):
                _, _, terminated, truncated, _ = env.step(action)
                if terminated or truncated:
                    reset_start = time.process_time()
                    env.reset()
                    resetting_s += time.process_time() - reset_start
            results[name]["step"].append((time.process_time() - start - resetting_s) / n)
            bare = bare_loops(base.model, states, base.frame_skip)
            results[name]["loop"].append(bare["mj_step_loop_s"])
            results[name]["rollout"].append(bare["rollout_s"])
    out = {}
    for name, env in named_envs.items():
        base = env.unwrapped
        r = results[name]
        out[name] = {
            "frame_skip": base.frame_skip,
            "timestep_s": base.model.opt.timestep,
            "env_step_s": min(r["step"]),
            "mj_step_loop_s": min(r["loop"]),
            "rollout_s": min(r["rollout"]),
            "ratio_env_to_bare_loop": min(r["loop"]) / min(r["step"]),
        }
    return out


def physics_parts(steps: int, rounds: int = 5) -> dict:
    """Per control step of a held cup (CPU seconds): the bare Python ``mj_step`` loop, the
    same ``mj_step`` calls from numba, the pad kernel alone, and kernel plus ``mj_step``
    compiled together as ``env.step`` runs them; and one call of the env's physics step that
    runs no sample, through numba's dispatcher and through its entry point; interleaved in
    the same rounds."""
    import mujoco
    import numba

    from envs import interface as itf
    from envs.cups import CupParameters
    from envs.hand_model import HandSimulator

    import gymnasium as gym

    import envs

    n = gym.make(envs.ENV_ID).unwrapped.frame_skip  # substeps per control step, as the env sections
    sim = HandSimulator()
    if not sim.compiled_sample:
        return {"available": False}
    sim.configure(CupParameters.from_material("metal", 0.42))
    sim.grasp(2.0)
    m, d = sim.model, sim.data
    qpos, qvel, _, xfrc_cup, qfrc = sim._mj[:5]
    pads, pad_state, pad_out, acc, roughness = sim._contact
    args = (qpos, qvel, sim.index, pads, sim.sim_state, pad_state, pad_out, xfrc_cup, qfrc, acc, roughness)
    mj_step_c = itf._mj_step
    kernel = itf.interface_forces

    @numba.njit(cache=False)
    def mj_steps_compiled(model_ptr, data_ptr, count):  # pragma: no cover - jitted
        for _ in range(count):
            mj_step_c(model_ptr, data_ptr)

    @numba.njit(cache=False)
    def kernel_only(count, qpos, qvel, index, pads, sim_state, state, out, xfrc_cup, qfrc, acc, roughness):  # pragma: no cover - jitted
        for _ in range(count):
            kernel(qpos, qvel, index, pads, sim_state, state, out, xfrc_cup, qfrc, acc, roughness)

    @numba.njit(cache=False)
    def kernel_and_mj_step(model_ptr, data_ptr, count, qpos, qvel, index, pads, sim_state, state, out, xfrc_cup, qfrc, acc, roughness):  # pragma: no cover - jitted
        for _ in range(count):
            kernel(qpos, qvel, index, pads, sim_state, state, out, xfrc_cup, qfrc, acc, roughness)
            mj_step_c(model_ptr, data_ptr)

    def python_loop():
        for _ in range(n):
            mujoco.mj_step(m, d)

    # One call of the env's physics step with no sample to run: the cost of calling it,
    # through numba's dispatcher and through the entry point the simulator uses.
    schedule, sensor, period, out = sim._step_schedule, sim._no_sensor, np.zeros_like(sim._period), np.zeros_like(sim.period_out)
    step_args = (sim.index, sim._mj, sim._contact, sim.sim_state, schedule, sensor, period, out)
    itf.advance_period(*step_args)  # compile (or load the cache) before taking the entry point
    entry = itf.entry_point(itf.advance_period)

    parts = {
        "step_call_dispatcher_s": lambda: itf.advance_period(*step_args),
        "step_call_entry_point_s": lambda: entry(*step_args),
        "python_mj_step_loop_s": python_loop,
        "compiled_mj_step_loop_s": lambda: mj_steps_compiled(m._address, d._address, n),
        "pad_kernel_s": lambda: kernel_only(n, *args),
        "compiled_kernel_and_mj_step_s": lambda: kernel_and_mj_step(m._address, d._address, n, *args),
    }
    for fn in parts.values():
        fn()  # compile
    state = (d.qpos.copy(), d.qvel.copy(), d.act.copy())
    totals = dict.fromkeys(parts, 0.0)
    per_round = max(1, steps // rounds)
    for _ in range(rounds):
        for name, fn in parts.items():
            d.qpos[:], d.qvel[:], d.act[:] = state
            start = time.process_time()
            for _ in range(per_round):
                fn()
            totals[name] += time.process_time() - start
    result = {name: total / (per_round * rounds) for name, total in totals.items()}
    result["substeps"] = n
    result["compiled_physics_to_bare"] = result["python_mj_step_loop_s"] / result["compiled_kernel_and_mj_step_s"]
    return result


def feature_layer(steps: int) -> dict:
    from envs import simulate_trial
    from features import SlipDetector, estimate_mass

    record = simulate_trial("plastic", 0.235, 2.0, 4.0, duration_s=1.0, seed=0)
    detector = SlipDetector()
    samples = record.fsr_n

    def stream():
        for x in samples:
            detector.update(x)

    per_sample = _timeit(stream, max(1, steps // 500)) / len(samples)
    window = samples[200:]
    out = {"slip_detector_per_sample_s": per_sample, "feature_wrapper_per_step_s": _feature_wrapper_step_s(steps)}
    for method in ("paper", "interpolated", "fit"):
        out[f"estimate_mass_{method}_s"] = _timeit(lambda m=method: estimate_mass(window, 1000.0, 38343.0, method=m), 20)
    return out


def vector_envs(steps: int, n_envs: int) -> dict:
    import gymnasium as gym
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    import envs

    out = {}
    for name, cls in (("dummy", DummyVecEnv), ("subproc", SubprocVecEnv)):
        vec = cls([lambda i=i: gym.make(envs.ENV_ID) for i in range(n_envs)])
        vec.seed(0)
        vec.reset()
        actions = np.zeros((n_envs, 1), dtype=np.float32)
        for _ in range(5):
            vec.step(actions)
        start = time.perf_counter()
        for _ in range(steps // n_envs):
            vec.step(actions)
        elapsed = time.perf_counter() - start
        vec.close()
        total = (steps // n_envs) * n_envs
        out[f"{name}_{n_envs}_env_steps_per_s"] = total / elapsed
        out[f"{name}_{n_envs}_env_steps_per_s_per_core"] = total / elapsed / min(n_envs, os.cpu_count() or 1)
    return out


def _feature_wrapper_step_s(steps: int) -> float:
    """CPU time of the feature layer's own work per env step with every group on: the
    streaming estimators over the step's samples and the observation, on a held cup."""
    import gymnasium as gym

    import envs
    from features import FEATURE_GROUPS, FeatureObservation

    env = gym.make(envs.ENV_ID, feature_groups=list(FEATURE_GROUPS), **HELD)
    env.reset(seed=0)
    for _ in range(20):
        env.step(np.zeros(1, dtype=np.float32))
    wrapper = env
    while not isinstance(wrapper, FeatureObservation):
        wrapper = wrapper.env
    raw = env.unwrapped._get_obs()
    h, n = wrapper.history, wrapper.period
    samples = raw[h - n : h]

    def one():
        wrapper._consume(samples, float(raw[h + 1]))
        wrapper.observation(raw)

    best = float("inf")
    for _ in range(5):
        start = time.process_time()
        for _ in range(steps * 5):
            one()
        best = min(best, (time.process_time() - start) / (steps * 5))
    env.close()
    return best


def evaluation(episodes: int, workers: int) -> dict:
    """The rule-based controller's held-out episodes per second, serially and through the
    evaluator's batch path (``run_episodes_parallel``: seeds split over processes)."""
    from eval.episodes import run_episodes, run_episodes_parallel
    from eval.policies import load_policy

    seeds = list(range(1_000_000, 1_000_000 + episodes))
    start = time.perf_counter()
    run_episodes(load_policy("rule-based"), "heldout", seeds)
    serial = episodes / (time.perf_counter() - start)
    start = time.perf_counter()
    run_episodes_parallel("rule-based", "heldout", seeds, workers)
    parallel = episodes / (time.perf_counter() - start)
    return {"rule_based_episodes_per_s_serial": serial, f"rule_based_episodes_per_s_{workers}_workers": parallel, "batch_speedup": parallel / serial}


TRAIN_SNIPPET = """
import json, resource, sys, time
import torch
torch.set_num_threads(1)
import gymnasium as gym
import envs
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.logger import Logger
algo, steps = sys.argv[1], int(sys.argv[2])
env = gym.make(envs.ENV_ID)
model = (PPO(\"MlpPolicy\", env, n_steps=512, batch_size=64, seed=0, device=\"cpu\") if algo == \"ppo\"
         else SAC(\"MlpPolicy\", env, learning_starts=100, seed=0, device=\"cpu\"))
# A logger with no outputs: SB3's default would leave an empty SB3-<date> folder in /tmp per run.
model.set_logger(Logger(None, []))
start = time.perf_counter()
model.learn(total_timesteps=steps)
elapsed = time.perf_counter() - start
print(json.dumps({\"steps_per_s\": steps / elapsed, \"peak_rss_mb\": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def training(ppo_steps: int, sac_steps: int) -> dict:
    out = {}
    for algo, steps in (("ppo", ppo_steps), ("sac", sac_steps)):
        result = subprocess.run([sys.executable, "-c", TRAIN_SNIPPET, algo, str(steps)], capture_output=True, text=True, timeout=1800)
        if result.returncode != 0:
            out[f"{algo}_error"] = result.stderr.strip().splitlines()[-1] if result.stderr.strip() else f"exit {result.returncode}"
            continue
        data = json.loads(result.stdout.strip().splitlines()[-1])
        out[f"{algo}_train_steps_per_s"] = data["steps_per_s"]
        out[f"{algo}_peak_rss_mb"] = data["peak_rss_mb"]
    return out


def main(argv: list[str] | None = None) -> int:
    parser = ArgumentParser(prog="python -m eval.bench", description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="small budgets (for tests); ratios are noisier")
    parser.add_argument("--out", type=Path, default=Path("runs/bench"), help="folder for bench.json (the committed one is results/bench)")
    args = parser.parse_args(argv)
    steps = 100 if args.quick else DEFAULT_STEPS
    import gymnasium as gym

    import envs
    from envs.cli import USAGE_ERROR, make_out_dir, write_json_atomic
    from features import FEATURE_GROUPS

    if not make_out_dir(args.out):
        return USAGE_ERROR
    report: dict = {"quick": args.quick, "cpu_count": os.cpu_count()}
    def env_sections() -> dict:
        named = {
            "prosthetic_grasp_default": gym.make(envs.ENV_ID, **HELD),
            "prosthetic_grasp_all_features": gym.make(envs.ENV_ID, feature_groups=list(FEATURE_GROUPS), **HELD),
            "inverted_pendulum_v5": gym.make("InvertedPendulum-v5"),
            # Held-out episodes as evaluated: knocks, slips, pours (mj_setConst per sample) and resets.
            "prosthetic_grasp_heldout_mix": gym.make(envs.ENV_ID, scenario="heldout", feature_groups=list(FEATURE_GROUPS)),
        }
        return envs_vs_bare(named, {"prosthetic_grasp_default": steps, "prosthetic_grasp_all_features": steps, "inverted_pendulum_v5": steps * 5, "prosthetic_grasp_heldout_mix": steps})

    sections = [
        ("env_vs_bare", env_sections),
        ("physics_parts", lambda: physics_parts(steps)),
        ("feature_layer", lambda: feature_layer(steps)),
        ("vector_envs", lambda: vector_envs(steps, 2)),
        ("evaluation", lambda: evaluation(8 if args.quick else 200, 2)),  # 200: the default job's benchmark size
        ("training", lambda: training(256 if args.quick else 4096, 50 if args.quick else 400)),
    ]
    for name, run in sections:
        started = time.perf_counter()
        print(f"measuring {name} ...", file=sys.stderr, flush=True, end="")
        result = run()
        if name == "env_vs_bare":  # one section per env, measured together
            report.update(result)
        else:
            report[name] = result
        print(f" {time.perf_counter() - started:.1f} s", file=sys.stderr, flush=True)
    default, all_features, pendulum = report["prosthetic_grasp_default"], report["prosthetic_grasp_all_features"], report["inverted_pendulum_v5"]
    report["ratios"] = {
        "env_default_to_bare": default["ratio_env_to_bare_loop"],
        "env_all_features_to_bare": all_features["ratio_env_to_bare_loop"],
        "inverted_pendulum_v5_to_bare": pendulum["ratio_env_to_bare_loop"],
        "env_heldout_mix_all_features_to_bare": report["prosthetic_grasp_heldout_mix"]["ratio_env_to_bare_loop"],
        "compiled_physics_to_bare": report["physics_parts"].get("compiled_physics_to_bare", float("nan")),
        # Measured directly (the wrapper's own work per step over the all-features step), and as
        # the difference of the two env timings, which is noisier.
        "feature_layer_share_of_step": report["feature_layer"]["feature_wrapper_per_step_s"] / all_features["env_step_s"],
        "feature_layer_share_by_difference": 1.0 - default["env_step_s"] / all_features["env_step_s"],
    }
    write_json_atomic(args.out / "bench.json", report)
    print(f"{'measurement':<52} {'value':>12}")
    for section in ("prosthetic_grasp_default", "prosthetic_grasp_all_features", "inverted_pendulum_v5", "prosthetic_grasp_heldout_mix"):
        r = report[section]
        print(f"{section + ': env.step (ms)':<52} {r['env_step_s'] * 1e3:>12.4f}")
        label = f"{section}: bare mj_step x{r['frame_skip']} (ms)"
        print(f"{label:<52} {r['mj_step_loop_s'] * 1e3:>12.4f}")
        print(f"{section + ': rollout (ms)':<52} {r['rollout_s'] * 1e3:>12.4f}")
    for key, value in report["physics_parts"].items():
        if key.endswith("_s"):
            print(f"{'physics: ' + key[:-2] + ' (us)':<52} {value * 1e6:>12.2f}")
    for key, value in report["feature_layer"].items():
        print(f"{key + ' (us)':<52} {value * 1e6:>12.2f}")
    for key, value in {**report["vector_envs"], **report["evaluation"], **report["training"]}.items():
        print(f"{key:<52} {value:>12.1f}" if isinstance(value, float) else f"{key:<52} {value!s:>12}")
    for key, value in report["ratios"].items():
        print(f"{'ratio ' + key:<52} {value:>12.3f}")
    print(f"wrote {args.out / 'bench.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
