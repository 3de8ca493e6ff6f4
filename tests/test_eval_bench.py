"""``python -m eval.bench --quick`` run for real: every measurement is there and is a number."""

import json
import subprocess
import sys


def test_bench_quick_writes_every_measurement(tmp_path):
    result = subprocess.run([sys.executable, "-m", "eval.bench", "--quick", "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    report = json.loads((tmp_path / "bench.json").read_text())
    for section in ("prosthetic_grasp_default", "prosthetic_grasp_all_features", "inverted_pendulum_v5"):
        r = report[section]
        assert r["env_step_s"] > 0 and r["mj_step_loop_s"] > 0 and r["rollout_s"] > 0
        assert r["frame_skip"] == (50 if section.startswith("prosthetic") else 2)
    assert set(report["ratios"]) == {"env_default_to_bare", "env_all_features_to_bare", "inverted_pendulum_v5_to_bare", "env_heldout_mix_all_features_to_bare", "compiled_physics_to_bare", "feature_layer_share_of_step", "feature_layer_share_by_difference"}
    parts = report["physics_parts"]
    assert parts["substeps"] == 50
    assert all(parts[k] > 0 for k in ("python_mj_step_loop_s", "compiled_mj_step_loop_s", "pad_kernel_s", "compiled_kernel_and_mj_step_s"))
    assert all(report["training"][k] > 0 for k in ("ppo_train_steps_per_s", "sac_train_steps_per_s", "ppo_peak_rss_mb"))
    assert report["vector_envs"]["dummy_2_env_steps_per_s"] > 0
    assert report["evaluation"]["rule_based_episodes_per_s_serial"] > 0 and report["evaluation"]["batch_speedup"] > 0
    assert "ratio env_default_to_bare" in result.stdout
