"""The load-ratio rule: hand-computed actions, its errors, and on the simulator a pour it follows."""

import gymnasium as gym
import numpy as np
import pytest

import envs
from agents import LoadRatioRule
from agents.load_ratio import FEATURE_GROUPS
from eval.policies import load_policy


def observation(desired, load, change):
    """The ``["load"]`` observation: desired, motor, thumb position, velocity, previous action, L, L - L0."""
    return np.array([desired, desired, 0.1, 0.0, 0.0, load, change], dtype=np.float32)


def test_actions_by_hand():
    rule = LoadRatioRule(user_force_scale=0.85)
    action, state = rule.predict(observation(2.0, 1.5, 0.5))
    # L0 = 1.0, L / L0 = 1.5: grip 0.85 * 2 * 1.5 = 2.55 N, 0.55 N above the user's 2 N.
    assert state is None and action.shape == (1,) and action.dtype == np.float32
    assert action[0] == pytest.approx(0.55, abs=1e-6)
    batch = np.stack([
        observation(2.0, 0.8, -0.2),  # the load fell: the grip stays at s * F_d = 1.7 N
        observation(2.0, 0.2, 0.18),  # L0 = 0.02 is floored at 0.05: ratio 4, grip 6.8 N
        observation(4.0, 10.0, 9.0),  # ratio 10: 34 N asked, clipped to the 10 N bound
    ])
    actions, _ = rule.predict(batch)
    assert actions.shape == (3, 1)
    assert actions[:, 0] == pytest.approx([-0.3, 4.8, 10.0], abs=1e-5)
    assert LoadRatioRule(user_force_scale=1.0).predict(observation(2.0, 1.0, 0.0))[0][0] == 0.0  # s = 1, nothing poured: the user's force


@pytest.mark.parametrize("kwargs,name", [({"user_force_scale": 0.0}, "user_force_scale"), ({"min_start_load_n": float("nan")}, "min_start_load_n"), ({"max_added_force_n": True}, "max_added_force_n")])
def test_bad_constants_are_named(kwargs, name):
    with pytest.raises(ValueError, match=name):
        LoadRatioRule(**kwargs)


def test_the_wrong_observation_is_refused_in_one_line():
    with pytest.raises(ValueError, match=r"feature_groups=\['load'\]"):
        LoadRatioRule().predict(np.zeros(37, dtype=np.float32))
    with pytest.raises(ValueError, match="action_unit='N'"):
        LoadRatioRule.for_env(gym.make(envs.ENV_ID, action_unit="desired", feature_groups=list(FEATURE_GROUPS)))


def test_on_the_simulator_it_starts_below_the_user_and_follows_a_pour():
    policy = load_policy("load-ratio")
    assert policy.feature_groups == ["load"]
    env = gym.make(envs.ENV_ID, scenario="train", feature_groups=policy.feature_groups, impulse_rate_hz=0.0, pour_probability=1.0)
    obs, info = env.reset(seed=3)
    desired, grows = info["desired_force_n"], []
    first = policy.act(obs)[0]
    assert first == pytest.approx((0.8 - 1.0) * desired, rel=0.05)  # nothing poured yet
    done = False
    while not done:
        action = policy.act(obs)
        obs, _, terminated, truncated, info = env.step(action)
        grows.append(info["holding_force_n"])
        done = terminated or truncated
    assert not info["dropped"] and grows[-1] > 1.2 * grows[0]  # the pour added at least a fifth
    # The grip has followed it: the last command is above the first by the load's growth.
    assert action[0] > first + 0.5 * 0.8 * desired * (grows[-1] / grows[0] - 1.0)


def test_entry_index_follows_the_layout():
    from features.observations import entry_index

    groups = ["stiffness", "load", "fsr_window", "weight_fft"]  # any order: the layout is canonical
    assert entry_index(groups, 32, "fsr_window") == 0
    assert entry_index(groups, 32, "motor") == 32  # the desired force follows the window
    assert entry_index(groups, 32, "weight_fft") == 37
    assert entry_index(groups, 32, "load") == 41  # after weight_fft's 4
    assert entry_index(groups, 32, "stiffness") == 43
    assert entry_index(["load"], 32, "motor") == 0 and entry_index(["load"], 32, "load") == 5
    with pytest.raises(ValueError, match="slip_dwt"):
        entry_index(groups, 32, "slip_dwt")


def test_on_load_ratio_scales_the_users_force_by_the_load():
    from agents import OnLoadRatio

    groups = ["fsr_window", "slip_dwt", "load"]
    env = OnLoadRatio(gym.make(envs.ENV_ID, scenario="train", feature_groups=groups, impulse_rate_hz=0.0, pour_probability=1.0))
    assert env.action_space.low[0] == -10.0 and env.action_space.high[0] == 10.0
    obs, info = env.reset(seed=3)
    desired = info["desired_force_n"]
    for action, scale in ((0.0, 1.0), (-2.0, 0.8), (5.0, 1.5)):
        load, change = float(obs[41]), float(obs[42])  # 32 FSR + 5 motor + 4 slip_dwt
        grip = desired * max(1.0, load / max(load - change, 0.05))  # the rule at s = 1, by hand
        obs, _, _, _, info = env.step(np.array([action], dtype=np.float32))
        assert info["base_grip_n"] == pytest.approx(grip, rel=1e-5)
        assert info["added_force_n"] == pytest.approx(scale * grip - desired, rel=1e-4, abs=1e-5)
    with pytest.raises(ValueError, match="load group"):
        OnLoadRatio(gym.make(envs.ENV_ID, feature_groups=["fsr_window"]))


def test_a_run_on_the_rule_is_evaluated_with_the_action_it_trained_with(tmp_path):
    from train.__main__ import main as train_main

    run = tmp_path / "run"
    args = ["--algo", "ppo", "--base-policy", "load-ratio", "--features", "fsr_window,load", "--timesteps", "256", "--eval-freq", "0", "--no-progress", "--out", str(run)]
    assert train_main(args) == 0
    policy = load_policy(str(run))
    assert policy.normalize is None  # it normalises its own input: the rule reads the raw one
    from agents import OnLoadRatio

    env = OnLoadRatio(gym.make(envs.ENV_ID, scenario="heldout", feature_groups=["fsr_window", "load"]))
    obs, _ = env.reset(seed=11)
    from stable_baselines3 import PPO

    model = PPO.load(run / "final_model.zip", device="cpu")
    stats = np.load(run / "vecnormalize.npz")
    normed = np.clip((obs - stats["obs_rms_mean"]) / np.sqrt(stats["obs_rms_var"] + stats["epsilon"]), -stats["clip_obs"], stats["clip_obs"])
    raw_action = model.predict(normed.astype(np.float32), deterministic=True)[0]
    _, _, _, _, info = env.step(raw_action)
    assert policy.act(obs)[0] == pytest.approx(info["added_force_n"], abs=1e-5)


def test_a_base_policy_needs_the_load_group_and_newtons(capsys):
    from train.__main__ import main as train_main

    assert train_main(["--base-policy", "load-ratio", "--features", "fsr_window", "--out", "unused"]) == 2
    assert "add load to --features" in capsys.readouterr().err
    assert train_main(["--base-policy", "load-ratio", "--features", "fsr_window,load", "--env-kwargs", "action_unit=desired", "--out", "unused"]) == 2
    assert "action_unit" in capsys.readouterr().err


def test_the_soft_wall_scale_multiplies_the_grip_on_paper_walls_only():
    from agents.load_ratio import SOFT_WALL_STIFFNESS_N_PER_M

    rule = LoadRatioRule(user_force_scale=0.8, soft_wall_scale=2.0)
    # F_d = 2 N, L = 1.5 N, L0 = 1 N: the rule asks 0.8 * 2 * 1.5 = 2.4 N, twice that on a soft wall.
    assert rule.grip_n(2.0, 1.5, 0.5, np.log10(9738.0)) == pytest.approx(4.8)
    assert rule.grip_n(2.0, 1.5, 0.5, np.log10(38343.0)) == pytest.approx(2.4)
    edge = np.log10(SOFT_WALL_STIFFNESS_N_PER_M)
    assert rule.grip_n(2.0, 1.5, 0.5, edge) == pytest.approx(2.4)  # not softer than the threshold
    with pytest.raises(ValueError, match="log10_stiffness"):
        rule.grip_n(2.0, 1.5, 0.5)
    with pytest.raises(ValueError, match="soft_wall_scale must be a number > 0"):
        LoadRatioRule(soft_wall_scale=0.0)
    # Every paper cup of every set lies below the threshold and every other cup above it.
    from envs.cups import MATERIALS

    assert MATERIALS["paper"].stiffness_n_per_m * 1.3 < SOFT_WALL_STIFFNESS_N_PER_M < MATERIALS["plastic"].stiffness_n_per_m * 0.5


def test_the_soft_walls_base_policy_reads_the_stiffness_feature():
    from agents.load_ratio import BASE_POLICY_RULES, with_base_policy
    from features.observations import entry_index
    from train.config import BASE_POLICIES, BASE_POLICY_GROUPS

    assert set(BASE_POLICIES) == {"none", *BASE_POLICY_RULES} == {"none", *BASE_POLICY_GROUPS}
    # What train's config asks for is what the rule reads: the stiffness only with a soft-wall scale.
    for name, rule in BASE_POLICY_RULES.items():
        assert ("stiffness" in BASE_POLICY_GROUPS[name]) == (rule.get("soft_wall_scale", 1.0) != 1.0), name
    groups = ["fsr_window", "load", "stiffness"]
    at = entry_index(groups, 32, "load")
    for material, factor in (("paper", 2.0), ("plastic", 1.0)):
        env = with_base_policy(gym.make(envs.ENV_ID, scenario="train", feature_groups=groups, impulse_rate_hz=0.0, pour_probability=1.0), "load-ratio-soft-walls")
        for seed in range(50):
            obs, info = env.reset(seed=seed)
            if info["material"] == material:
                break
        assert info["material"] == material
        load, change = float(obs[at]), float(obs[at + 1])
        grip = 0.8 * info["desired_force_n"] * max(1.0, load / max(load - change, 0.05)) * factor  # by hand
        _, _, _, _, info = env.step(np.zeros(1, dtype=np.float32))
        assert info["base_grip_n"] == pytest.approx(grip, rel=1e-5), material
    with pytest.raises(ValueError, match="stiffness group"):
        with_base_policy(gym.make(envs.ENV_ID, feature_groups=["fsr_window", "load"]), "load-ratio-soft-walls")


def test_training_on_the_soft_walls_rule_needs_the_stiffness_group(capsys):
    from train.__main__ import main as train_main

    assert train_main(["--base-policy", "load-ratio-soft-walls", "--features", "fsr_window,load", "--out", "unused"]) == 2
    assert "reads the stiffness group: add stiffness to --features" in capsys.readouterr().err
