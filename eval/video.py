"""Videos of chosen episodes: the rendered hand (``rgb_array``, headless with
``MUJOCO_GL=egl``) beside the grip-force trace so far, played at half speed."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from eval.policies import LoadedPolicy

PLAYBACK_SLOWDOWN = 2  # half speed: a 10 ms policy step becomes one frame at 50 fps
TRACE_WIDTH_PX = 480


def record_episode(policy: LoadedPolicy, scenarios: str, seed: int, path: Path, *, env_kwargs=None, width: int = 480, height: int = 360) -> Path:
    """Run one episode of ``policy`` on scenario ``seed`` and write it as an MP4."""
    import gymnasium as gym
    import imageio.v2 as imageio
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import envs

    env = gym.make(envs.ENV_ID, scenario=scenarios, feature_groups=policy.feature_groups, render_mode="rgb_array", width=width, height=height, **{**(env_kwargs or {}), **policy.env_kwargs})
    obs, info = env.reset(seed=int(seed))
    policy.reset()
    duration = env.unwrapped.episode_duration_s
    fps = max(1, int(round(1000 / env.unwrapped.policy_period_ms / PLAYBACK_SLOWDOWN)))

    dpi = 100
    fig, ax = plt.subplots(figsize=(TRACE_WIDTH_PX / dpi, height / dpi), dpi=dpi)
    (grip_line,) = ax.plot([], [], color="C0", lw=1.5, label="grip force")
    (hold_line,) = ax.plot([], [], color="k", lw=1.0, ls=":", label="holding force")
    for event in info["disturbances"]:
        if event["kind"] == "impulse":
            ax.axvline(event["time_s"], color="0.6", lw=0.6, ls="--")
        else:
            ax.axvspan(event["start_s"], event["start_s"] + event["duration_s"], color="tab:blue", alpha=0.1)
    ax.set_xlim(0, duration)
    ax.set_ylim(0, max(2.0, 2.5 * info["desired_force_n"]))
    ax.set_xlabel("time (s)")
    ax.set_ylabel("force (N)")
    ax.set_title(f"{info['material']} cup, {info['true_mass_kg']:.3f} kg", fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    times, grip, hold = [], [], []
    path.parent.mkdir(parents=True, exist_ok=True)
    with imageio.get_writer(path, fps=fps, macro_block_size=8) as writer:
        done = False
        while not done:
            x = policy.normalize(obs) if policy.normalize else obs
            obs, _, terminated, truncated, info = env.step(policy.act(x))
            done = terminated or truncated
            times.append(info["time_s"])
            grip.append(info["grip_force_n"])
            hold.append(info["holding_force_n"])
            grip_line.set_data(times, grip)
            hold_line.set_data(times, hold)
            if info["dropped"]:
                ax.set_title("dropped", color="tab:red", fontsize=9)
            fig.canvas.draw()
            trace = np.asarray(fig.canvas.buffer_rgba())[..., :3]
            frame = env.render()
            writer.append_data(np.concatenate([frame, trace[: frame.shape[0], :, :]], axis=1))
    plt.close(fig)
    env.close()
    return path
