"""calibrate.py on every combination of the values in a JSON spec, two at a time, appended to OUT.

    python results/calibration_search/product.py '{"seed": [0, 1], "contact_s.paper": [0.005, 0.0075], "taper.metal": [0.75]}' OUT.jsonl

Each key is a calibrate.py key; ``a.b`` sets field b of key a (``contact_s.paper`` ->
``{"contact_s": {"paper": ...}}``).  Lines come out in the order the runs finish.
"""
import itertools
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from search import run_configs  # noqa: E402


def configs(spec: dict) -> list[dict]:
    out = []
    for combo in itertools.product(*spec.values()):
        cfg: dict = {}
        for key, value in zip(spec, combo):
            top, _, field = key.partition(".")
            if field:
                cfg.setdefault(top, {})[field] = value
            else:
                cfg[top] = value
        out.append(cfg)
    return out


if __name__ == "__main__":
    cfgs = configs(json.loads(sys.argv[1]))
    print(f"{len(cfgs)} parameter sets", flush=True)
    run_configs(cfgs, Path(sys.argv[2]))
