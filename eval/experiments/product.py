"""``eval.experiments.calibrate`` on every combination of the values in a JSON spec, two at a time.

    python -m eval.experiments.product '{"seed": [0, 1], "contact_s.paper": [0.005, 0.0075]}' OUT.jsonl

Each key is a ``calibrate`` key; ``a.b`` sets field b of key a (``contact_s.paper`` ->
``{"contact_s": {"paper": ...}}``).  Lines come out in the order the runs finish.
"""

from __future__ import annotations

import itertools
import json
import sys
from pathlib import Path

from envs.cli import ArgumentParser, error
from eval.experiments.runner import add_run_options, run_or_list


def configs(spec: dict) -> list[dict]:
    """Every combination of the spec's values, in ``itertools.product``'s order."""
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


def main(argv: list[str] | None = None) -> int:
    parser = ArgumentParser(prog="python -m eval.experiments.product", description=__doc__.split("\n\n")[0])
    parser.add_argument("spec", help='a JSON object of lists: {"calibrate key" or "key.field": [values]}')
    parser.add_argument("out", type=Path, nargs="?", default=None, help="the .jsonl file to append to")
    add_run_options(parser)
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    try:
        spec = json.loads(args.spec)
    except json.JSONDecodeError as exc:
        return error(f"the spec is not JSON: {exc}")
    if not (isinstance(spec, dict) and all(isinstance(v, list) for v in spec.values())):
        return error("the spec must be a JSON object whose values are lists")
    if args.out is None and not args.dry_run:
        return error("OUT is required (or --dry-run)")
    cfgs = configs(spec)
    if not args.dry_run:
        print(f"{len(cfgs)} parameter sets", flush=True)
    return run_or_list(cfgs, args.out, args)


if __name__ == "__main__":
    sys.exit(main())
