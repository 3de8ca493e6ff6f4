"""Inputs checked before anything runs: hyperparameter ranges that SB3 would only trip over
mid-run are refused in one line before the first step and before a run folder exists."""

import subprocess
import sys

import pytest
import yaml

from train.algos import ALGOS
from train.config import HYPERPARAM_RANGES, ConfigError, TrainConfig, load_hyperparams


def train(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "train", "--no-progress", *map(str, args)], capture_output=True, text=True, timeout=timeout)


def test_gamma_out_of_range_is_refused_in_one_line_before_a_run_folder_exists(tmp_path):
    # It used to pass the pre-check, fail after 1,024 steps and leave the folder behind.
    out = tmp_path / "X"
    result = train("--hyperparams", "gamma=2.0", "--out", out)
    assert result.returncode == 2, result.stderr
    assert result.stderr == "error: hyperparams gamma must be a number in [0, 1], got 2.0\n"
    assert not out.exists()


def config(algo, n_envs=1, **hyperparams):
    base = load_hyperparams(algo)
    hyper = {k: v for k, v in {**base, **hyperparams}.items() if k not in ("n_envs", "normalize", "n_timesteps")}
    return TrainConfig(algo=algo, n_envs=n_envs, hyperparams=hyper)


@pytest.mark.parametrize(
    "algo,changes,message",
    [
        ("ppo", {"gamma": -0.1}, "hyperparams gamma must be a number in [0, 1], got -0.1"),
        ("ppo", {"gamma": "high"}, "hyperparams gamma must be a number in [0, 1], got 'high'"),
        ("ppo", {"gae_lambda": 1.5}, "hyperparams gae_lambda must be a number in [0, 1], got 1.5"),
        ("ppo", {"learning_rate": 0}, "hyperparams learning_rate must be a number > 0, got 0"),
        ("ppo", {"learning_rate": float("nan")}, "hyperparams learning_rate must be a number > 0, got nan"),
        ("ppo", {"clip_range": -0.2}, "hyperparams clip_range must be a number > 0, got -0.2"),
        ("ppo", {"clip_range_vf": 0.0}, "hyperparams clip_range_vf must be a number > 0 or null, got 0.0"),
        ("ppo", {"n_steps": 0}, "hyperparams n_steps must be an integer >= 1, got 0"),
        ("ppo", {"n_steps": 64.5}, "hyperparams n_steps must be an integer >= 1, got 64.5"),
        ("ppo", {"n_steps": 1}, "hyperparams n_steps x n_envs must be > 1"),
        ("ppo", {"batch_size": 1}, "hyperparams batch_size must be an integer >= 2 (the advantages are normalised over each batch), got 1"),
        ("recurrent_ppo", {"batch_size": 1}, "hyperparams batch_size must be an integer >= 2"),
        ("ppo", {"n_epochs": 0}, "hyperparams n_epochs must be an integer >= 1, got 0"),
        ("ppo", {"ent_coef": -0.01}, "hyperparams ent_coef must be a number >= 0, got -0.01"),
        ("ppo", {"ent_coef": "auto"}, "hyperparams ent_coef must be a number >= 0, got 'auto'"),  # only the entropy-tuned ones
        ("ppo", {"vf_coef": -1}, "hyperparams vf_coef must be a number >= 0, got -1"),
        ("ppo", {"max_grad_norm": 0}, "hyperparams max_grad_norm must be a number > 0, got 0"),
        ("ppo", {"target_kl": 0}, "hyperparams target_kl must be a number > 0 or null, got 0"),
        ("ppo", {"normalize_advantage": "yes"}, "hyperparams normalize_advantage must be true or false, got 'yes'"),
        ("sac", {"tau": 0}, "hyperparams tau must be a number in (0, 1], got 0"),
        ("sac", {"tau": 1.5}, "hyperparams tau must be a number in (0, 1], got 1.5"),
        ("sac", {"buffer_size": 0}, "hyperparams buffer_size must be an integer >= 1, got 0"),
        ("sac", {"learning_starts": -1}, "hyperparams learning_starts must be an integer >= 0, got -1"),
        ("sac", {"train_freq": 0}, "hyperparams train_freq must be an integer >= 1, got 0"),
        ("sac", {"gradient_steps": 0}, "hyperparams gradient_steps must be an integer >= 1 or -1, got 0"),
        ("sac", {"batch_size": 0}, "hyperparams batch_size must be an integer >= 1, got 0"),
        ("sac", {"ent_coef": "auto_0"}, "hyperparams ent_coef must be a number >= 0, auto or auto_<initial value > 0>, got 'auto_0'"),
        ("sac", {"ent_coef": "often"}, "hyperparams ent_coef must be a number >= 0, auto or auto_<initial value > 0>"),
        ("sac", {"target_update_interval": 0}, "hyperparams target_update_interval must be an integer >= 1, got 0"),
        ("td3", {"policy_delay": 0}, "hyperparams policy_delay must be an integer >= 1, got 0"),
        ("td3", {"target_policy_noise": -0.2}, "hyperparams target_policy_noise must be a number >= 0, got -0.2"),
        ("td3", {"target_noise_clip": -1}, "hyperparams target_noise_clip must be a number >= 0, got -1"),
        ("td3", {"noise_std": -0.1}, "hyperparams noise_std must be a number >= 0 (with noise_type: normal), got -0.1"),
        ("td3", {"noise_type": "ornstein-uhlenbeck"}, "hyperparams noise_type must be normal (with noise_std), got 'ornstein-uhlenbeck'"),
        ("td3", {"action_noise": {"type": "normal", "sigma": 0.1}}, "hyperparams give action noise twice"),
        ("crossq", {"policy_delay": 0}, "hyperparams policy_delay must be an integer >= 1, got 0"),
        ("crossq", {"batch_size": 1}, "hyperparams batch_size must be an integer >= 2 (CrossQ renormalises each batch), got 1"),
        ("tqc", {"top_quantiles_to_drop_per_net": 25}, "hyperparams top_quantiles_to_drop_per_net must be an integer in [0, 24]"),
        ("tqc", {"top_quantiles_to_drop_per_net": -1}, "hyperparams top_quantiles_to_drop_per_net must be an integer >= 0, got -1"),
    ],
)
def test_each_range_is_refused_naming_the_key_and_what_is_allowed(algo, changes, message):
    with pytest.raises(ConfigError) as refused:
        config(algo, **changes).validate()
    assert message in str(refused.value) and "\n" not in str(refused.value)


def test_the_edges_of_the_ranges_and_the_shipped_files_are_accepted():
    for algo in ALGOS:
        config(algo).validate()  # every shipped file
    for algo, changes in (
        ("ppo", {"gamma": 1, "gae_lambda": 0.0, "ent_coef": 0, "clip_range_vf": None, "target_kl": None}),
        ("ppo", {"n_steps": 1, "batch_size": 1, "normalize_advantage": False}),  # no normalisation, no lower limit of 2
        ("sac", {"tau": 1, "gradient_steps": -1, "learning_starts": 0, "batch_size": 1, "ent_coef": "auto_0.1"}),
        ("sac", {"ent_coef": "auto"}),
        ("td3", {"target_policy_noise": 0, "policy_delay": 1}),
        ("tqc", {"top_quantiles_to_drop_per_net": 0}),
        ("ppo", {"learning_rate": "abc"}),  # not a number: left to SB3, which refuses it while building the model
    ):
        config(algo, **changes).validate()
    assert config("ppo", n_envs=2, n_steps=1).validate()  # 1 x 2 envs is a rollout of 2


def test_every_key_of_the_shipped_files_that_sb3_takes_has_a_range():
    """The table covers every SB3 argument the shipped files set (and so their overrides)."""
    unchecked = {"policy", "policy_kwargs", "noise_type", "noise_std", "n_envs", "normalize", "n_timesteps"}
    for algo in ALGOS:
        missing = set(load_hyperparams(algo)) - unchecked - set(HYPERPARAM_RANGES)
        assert not missing, (algo, missing)


def test_a_sweep_with_an_out_of_range_override_is_refused_before_its_folder_exists(tmp_path):
    path = tmp_path / "sweep.yml"
    path.write_text(yaml.safe_dump({"name": "bad", "algos": ["ppo"], "timesteps": {"ppo": 64}, "hyperparams": {"ppo": {"gamma": 2.0}}}))
    out = tmp_path / "out"
    result = subprocess.run([sys.executable, "-m", "train.sweep", str(path), "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert result.returncode == 2 and "hyperparams gamma must be a number in [0, 1], got 2.0" in result.stderr, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and not out.exists()


# -- the table under the hand -------------------------------------------------------------


def run_trial_on(sim, material, mass_kg, grasp_n, knock_n=0.0, samples=1000):
    """simulate_trial's physics on ``sim``: grasp, one knock at 200 ms, ``samples`` samples;
    the per-sample ground truth as an array."""
    import numpy as np

    from envs.cups import CupParameters

    sim.configure(CupParameters.from_material(material, mass_kg))
    sim.grasp(grasp_n, np.random.default_rng(0))
    rows = []
    for k in range(samples):
        sim.step(grasp_n, knock_n if 200 <= k < 205 else 0.0)
        rows.append((sim.true_force_n, sim.grip_force_n, sim.slid_m, sim.drop_m, sim.thumb_position_m, sim.slide_velocity_m_s))
    return np.array(rows)


def without_table():
    from envs.hand_model import HandSimulator

    sim = HandSimulator()
    sim.model.geom_conaffinity[sim.model.geom("table").id] = 0  # the table no longer collides
    return sim


def test_the_table_touches_nothing_but_the_cup():
    from envs.hand_model import CUP_HEIGHT_M, TABLE_GAP_M, HandSimulator

    m = HandSimulator().model
    names = [m.geom(i).name for i in range(m.ngeom)]
    pairs = {
        frozenset((names[i], names[j]))
        for i in range(m.ngeom) for j in range(i + 1, m.ngeom)
        if (m.geom_contype[i] & m.geom_conaffinity[j]) or (m.geom_contype[j] & m.geom_conaffinity[i])
    }  # fmt: skip
    assert pairs == {frozenset(("cup", "table"))}
    table = m.geom("table").id
    assert m.geom_pos[table, 2] + m.geom_size[table, 2] == pytest.approx(-(CUP_HEIGHT_M / 2 + TABLE_GAP_M))


def test_a_dropped_cup_comes_to_rest_on_the_table():
    from envs.hand_model import CUP_HEIGHT_M, TABLE_GAP_M
    from envs.trial import shared_simulator, simulate_trial

    # A heavy metal cup on the lightest grasp slides out of the hand and falls.
    record = simulate_trial("metal", 0.6, 0.05, 0.0, duration_s=1.0, noise=False)
    assert record.dropped
    sim = shared_simulator()
    bottom = float(sim.data.qpos[sim.model.joint("cup_free").qposadr[0] + 2]) - CUP_HEIGHT_M / 2
    table_top = -(CUP_HEIGHT_M / 2 + TABLE_GAP_M)
    assert table_top - 0.5e-3 <= bottom <= table_top + 0.5e-3  # on the table, not through it
    assert record.object_drop_m[-1] <= TABLE_GAP_M + 0.5e-3  # no farther below its start than the table
    assert abs(record.object_drop_m[-1] - record.object_drop_m[-300]) < 1e-4  # and at rest there
    # Without the table the same trial falls on, more than a metre in the second.
    assert run_trial_on(without_table(), "metal", 0.6, 0.05)[-1, 3] > 1.0


@pytest.mark.parametrize("material,mass,grasp,knock", [("plastic", 0.235, 0.8, 12.0), ("metal", 0.42, 1.0, 8.0)])
def test_a_trial_that_keeps_its_cup_is_the_same_with_and_without_the_table(material, mass, grasp, knock):
    import numpy as np

    from envs.hand_model import DROP_DISTANCE_M, HandSimulator

    with_it = run_trial_on(HandSimulator(), material, mass, grasp, knock)
    assert with_it[:, 2].max() > 0 and with_it[:, 3].max() < DROP_DISTANCE_M  # it slid, and was not dropped
    np.testing.assert_array_equal(with_it, run_trial_on(without_table(), material, mass, grasp, knock))


@pytest.mark.parametrize(
    "value,message",
    [
        ("maybe", "hyperparams normalize must be true, false or a mapping of norm_obs, norm_reward, clip_obs, clip_reward, got 'maybe'"),
        ({"norm_rewards": True}, "hyperparams normalize must be true, false or a mapping of"),
        ({}, "hyperparams normalize must be true, false or a mapping of"),
        ({"norm_reward": "yes"}, "hyperparams normalize.norm_reward must be true or false, got 'yes'"),
        ({"clip_reward": 0}, "hyperparams normalize.clip_reward must be a number > 0, got 0"),
        ({"clip_obs": True}, "hyperparams normalize.clip_obs must be a number > 0, got True"),
        ({"norm_obs": False, "norm_reward": True}, "hyperparams normalize.norm_obs must be true in a mapping (normalize: false turns VecNormalize off)"),
    ],
)
def test_a_bad_normalize_setting_is_refused_in_one_line(value, message):
    with pytest.raises(ConfigError, match="^" + message.replace("(", r"\(").replace(")", r"\)")):
        TrainConfig(normalize=value).validate()


def test_normalize_true_normalises_observations_and_a_mapping_also_rewards_with_the_algorithms_gamma():
    from train.config import vecnormalize_kwargs

    assert vecnormalize_kwargs(True, 0.98) == {"norm_obs": True, "norm_reward": False}
    mapping = {"norm_obs": True, "norm_reward": True, "clip_reward": 1000}
    TrainConfig(normalize=mapping).validate()
    assert vecnormalize_kwargs(mapping, 0.98) == {"norm_obs": True, "norm_reward": True, "clip_reward": 1000.0, "gamma": 0.98}
    # Keys left out take VecNormalize's defaults, as in rl_zoo3: rewards normalised too.
    assert vecnormalize_kwargs({"clip_obs": 5}, 0.9) == {"norm_obs": True, "norm_reward": True, "clip_obs": 5.0, "gamma": 0.9}


@pytest.mark.parametrize(
    "words,message",
    [
        (["excess_force_weight=oops"], "error: env_kwargs: excess_force_weight must be a number in [0.0, 1000000.0] , got 'oops'\n"),
        (["scenario=stress"], "error: --env-kwargs sets the environment's options; scenario is --scenarios\n"),
        (["excess_force_weight"], "error: --env-kwargs takes KEY=VALUE, got 'excess_force_weight'"),
    ],
)
def test_bad_env_kwargs_are_refused_in_one_line_before_a_run_folder_exists(tmp_path, words, message):
    out = tmp_path / "X"
    result = train("--env-kwargs", *words, "--out", out)
    assert result.returncode == 2 and result.stderr.startswith(message) and len(result.stderr.splitlines()) == 1, result.stderr
    assert not out.exists()


def test_env_kwargs_reach_the_training_environments_and_config_yml(tmp_path):
    out = tmp_path / "run"
    result = train("--timesteps", 64, "--eval-freq", 0, "--hyperparams", "n_steps=32", "batch_size=16", "--env-kwargs", "excess_force_weight=0.5", "--out", out)
    assert result.returncode == 0, result.stderr
    saved = yaml.safe_load((out / "config.yml").read_text())
    assert saved["env_kwargs"] == {"excess_force_weight": 0.5}
    import numpy as np

    stats = np.load(out / "vecnormalize.npz", allow_pickle=False)  # ppo.yml normalises rewards by PPO's gamma
    assert bool(stats["norm_reward"]) and float(stats["gamma"]) == 0.98 and float(stats["clip_reward"]) == 1000.0
    assert float(stats["ret_rms_count"]) > 1  # the return statistics were updated
    from train.run import load_run_config, make_vec_env

    vec = make_vec_env(load_run_config(out), "train", 1, 0)
    assert vec.envs[0].unwrapped.excess_force_weight == 0.5
