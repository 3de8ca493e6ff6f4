"""The Ray backend of ``python -m train.sweep``: its own file, so that pytest-xdist runs its
minutes of Ray start-up beside the local sweep tests rather than after them."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from test_sweep import read_trials, run, small_config


def test_ray_backend_runs_a_two_trial_sweep(tmp_path):
    pytest.importorskip("ray.tune", reason="Ray is an optional extra: pip install 'prosgrasp[ray]'")
    config = small_config(tmp_path, feature_sets={"fsr_window": ["fsr_window"]})
    out = tmp_path / "ray_sweep"
    result = run(config, "--quick", "--backend", "ray", "--workers", 2, "--out", out, "--no-progress")
    assert result.returncode == 0, result.stderr[-2000:]
    assert "ray: local instance, nodes 127.0.0.1\n" in result.stdout, result.stdout[-2000:]  # it listens on loopback only
    trials = read_trials(out)
    assert len(trials) == 2 and all(t["status"] == "done" for t in trials.values())
    assert (out / "ray_results").exists() and (out / "report.md").exists()
    shutil.rmtree(out / "ray_results", ignore_errors=True)


LISTENING = r'''
import json, os, socket
from pathlib import Path


def descendants(pid):
    children = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        children.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    out, todo = [], [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            out.append(child)
            todo.append(child)
    return out


def listening(pids):
    """(address, port) of every TCP socket these processes listen on."""
    inodes = set()
    for pid in pids:
        for fd in Path(f"/proc/{pid}/fd").glob("*"):
            try:
                target = os.readlink(fd)
            except OSError:
                continue
            if target.startswith("socket:["):
                inodes.add(target[8:-1])
    found = []
    for table, family in (("/proc/net/tcp", socket.AF_INET), ("/proc/net/tcp6", socket.AF_INET6)):
        for line in Path(table).read_text().splitlines()[1:]:
            parts = line.split()
            if parts[3] == "0A" and parts[9] in inodes:
                address, port = parts[1].split(":")
                raw = bytes.fromhex(address)
                raw = b"".join(raw[i:i + 4][::-1] for i in range(0, len(raw), 4))
                found.append((socket.inet_ntop(family, raw), int(port, 16)))
    return sorted(found)


from train.sweep import init_ray

nodes = init_ray(1, None)
import ray

gcs = ray.get_runtime_context().gcs_address
sockets = listening([os.getpid(), *descendants(os.getpid())])
ray.shutdown()
print(json.dumps({"nodes": nodes, "gcs": gcs, "listening": sockets}))
'''


def test_the_local_ray_instance_listens_on_loopback_only(tmp_path):
    pytest.importorskip("ray.tune", reason="Ray is an optional extra: pip install 'prosgrasp[ray]'")
    if not Path("/proc/net/tcp").exists():
        pytest.skip("reads the listening sockets from Linux's /proc")
    script = tmp_path / "listening.py"
    script.write_text(LISTENING)
    env = {k: v for k, v in __import__("os").environ.items() if k not in ("RAY_ADDRESS", "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER")}
    result = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300, env=env)
    assert result.returncode == 0, result.stderr[-2000:]
    seen = json.loads(result.stdout.strip().splitlines()[-1])
    assert seen["nodes"] == ["127.0.0.1"] and seen["gcs"].startswith("127.0.0.1:")
    assert seen["listening"], seen  # Ray's servers were found ...
    assert {address for address, _ in seen["listening"]} <= {"127.0.0.1", "::ffff:127.0.0.1"}, seen  # ... on loopback only
