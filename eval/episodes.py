"""Run policies on the same scenario seeds and measure each episode.

A policy is ``"rule-based"`` (``agents.RuleBasedController``), ``"zero"`` (adds nothing),
or a trained model: a run folder of ``python -m train`` or a model ``.zip`` inside one.
A trained model is run with its own feature groups (from the run's ``config.yml``) and its
own VecNormalize statistics (``best_vecnormalize.pkl`` beside ``best_model.zip``,
``vecnormalize.pkl`` beside ``final_model.zip``).  Every policy meets the same scenarios:
episode ``i`` is reset with seed ``seed + i``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

EPISODE_COLUMNS = (
    "policy",
    "scenario_seed",
    "material",
    "mass_kg",
    "dropped",
    "crushed",
    "slip_distance_mm",
    "mean_grip_force_n",
    "peak_grip_force_n",
    "episode_return",
)


class PolicyError(ValueError):
    """A policy that cannot be loaded, said in one line."""


@dataclass
class LoadedPolicy:
    name: str
    act: object  # (observation) -> action
    reset: object  # () -> None, at each episode start
    feature_groups: list[str] | None
    normalize: object | None  # (observation) -> normalised observation


def load_policy(spec: str, env_factory) -> LoadedPolicy:
    """Resolve a policy name or path (see the module docstring)."""
    if spec == "zero":
        return LoadedPolicy("zero", lambda obs: np.zeros(1, dtype=np.float32), lambda: None, None, None)
    if spec == "rule-based":
        from agents import RuleBasedController

        controller = RuleBasedController.for_env(env_factory(None))
        return LoadedPolicy("rule-based", lambda obs: controller.predict(obs)[0], controller.reset, None, None)
    return _load_trained(Path(spec))


def _load_trained(path: Path) -> LoadedPolicy:
    import pickle

    import yaml
    from stable_baselines3 import PPO, SAC, TD3

    if path.is_dir():
        model_path = path / "best_model.zip" if (path / "best_model.zip").exists() else path / "final_model.zip"
    else:
        model_path = path
    if not model_path.exists():
        raise PolicyError(f"{model_path}: no such model file")
    # The run folder holds config.yml: beside the model, or above a checkpoint or best/.
    run_dir = next((p for p in (model_path.parent, *model_path.parents[:3]) if (p / "config.yml").exists()), model_path.parent)
    try:
        config = yaml.safe_load((run_dir / "config.yml").read_text())
    except (OSError, yaml.YAMLError):
        raise PolicyError(f"{run_dir}/config.yml is missing or unreadable: cannot tell the policy's feature groups") from None
    algo = {"ppo": PPO, "sac": SAC, "td3": TD3}.get(config.get("algo"))
    if algo is None:
        raise PolicyError(f"{run_dir}/config.yml names an unknown algo {config.get('algo')!r}")
    try:
        model = algo.load(model_path, device="cpu")
    except Exception as exc:  # a corrupt zip raises many kinds
        raise PolicyError(f"{model_path} is not a loadable {config['algo']} model ({type(exc).__name__})") from None
    stats = model_path.parent / ("best_vecnormalize.pkl" if model_path.name == "best_model.zip" else "vecnormalize.pkl")
    normalize = None
    if config.get("normalize", True):
        try:
            with stats.open("rb") as fh:
                vec_normalize = pickle.load(fh)
        except (OSError, pickle.UnpicklingError, EOFError):
            raise PolicyError(f"{stats} is missing or corrupt: the policy's observation statistics") from None
        obs_rms, clip, eps = vec_normalize.obs_rms, vec_normalize.clip_obs, vec_normalize.epsilon

        def normalize(obs, rms=obs_rms, clip=clip, eps=eps):
            return np.clip((obs - rms.mean) / np.sqrt(rms.var + eps), -clip, clip).astype(np.float32)

    def act(obs):
        return model.predict(obs, deterministic=True)[0]

    return LoadedPolicy(str(path), act, lambda: None, list(config.get("features", ["fsr_window"])), normalize)


def run_episodes(policy: LoadedPolicy, env_kwargs: dict, seeds, progress=None) -> list[dict]:
    """Per-episode metrics of ``policy`` on the scenarios of ``seeds``."""
    import gymnasium as gym

    import envs

    env = gym.make(envs.ENV_ID, feature_groups=policy.feature_groups, **env_kwargs)
    rows = []
    for index, seed in enumerate(seeds):
        obs, info = env.reset(seed=int(seed))
        policy.reset()
        grip = []
        total = 0.0
        done = False
        while not done:
            x = policy.normalize(obs) if policy.normalize else obs
            obs, reward, terminated, truncated, info = env.step(policy.act(x))
            grip.append(info["true_force_n"])
            total += reward
            done = terminated or truncated
        rows.append(
            {
                "policy": policy.name,
                "scenario_seed": int(seed),
                "material": info["material"],
                "mass_kg": info["true_mass_kg"],
                "dropped": bool(info["dropped"]),
                "crushed": bool(info["crushed"]),
                "slip_distance_mm": info["slip_distance_m"] * 1e3,
                "mean_grip_force_n": float(np.mean(grip)),
                "peak_grip_force_n": float(np.max(grip)),
                "episode_return": total,
            }
        )
        if progress:
            progress(index + 1, len(seeds), policy.name)
    env.close()
    return rows


def summarize(rows: list[dict]) -> dict:
    def mean(key):
        return float(np.mean([r[key] for r in rows]))

    n = len(rows)
    drops = sum(r["dropped"] for r in rows)
    return {
        "episodes": n,
        "drop_rate": drops / n,
        "drop_rate_ci95": _wilson(drops, n),
        "crush_rate": sum(r["crushed"] for r in rows) / n,
        "slip_distance_mm": mean("slip_distance_mm"),
        "mean_grip_force_n": mean("mean_grip_force_n"),
        "peak_grip_force_n": mean("peak_grip_force_n"),
        "episode_return": mean("episode_return"),
    }


def _wilson(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval of a rate."""
    if n == 0:
        return (math.nan, math.nan)
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def format_table(summaries: dict[str, dict]) -> str:
    header = f"{'policy':<28} {'drop rate':>10} {'95% CI':>15} {'crush':>6} {'slip mm':>8} {'mean grip N':>11} {'peak grip N':>11} {'return':>8}"
    lines = [header, "-" * len(header)]
    for name, s in summaries.items():
        low, high = s["drop_rate_ci95"]
        lines.append(
            f"{name[-28:]:<28} {s['drop_rate']:>10.3f} {f'[{low:.3f}, {high:.3f}]':>15} {s['crush_rate']:>6.3f} {s['slip_distance_mm']:>8.3f} "
            f"{s['mean_grip_force_n']:>11.3f} {s['peak_grip_force_n']:>11.3f} {s['episode_return']:>8.1f}"
        )
    return "\n".join(lines)
