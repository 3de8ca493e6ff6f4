"""Evaluate grip-force policies side by side on the same scenarios.

    python -m eval --policy runs/A --policy rule-based --scenarios heldout --episodes 200 --seed 0 --out results/NAME

A policy is a run folder of ``python -m train`` (its best model, with its own feature
groups and VecNormalize statistics), a model ``.zip`` inside one, an rl_zoo3 run folder, any
SB3 model ``.zip`` (``--features`` where its observation's shape does not tell them),
``pretrained`` (the shipped default policy), ``pretrained-gentle`` (the shipped gentle one),
``rule-based`` (the papers' controller), ``load-ratio`` (the load-following rule) or
``zero`` (adds no force).  No model file runs code when loaded; a pickled ``vecnormalize.pkl``
(rl_zoo3's) is read only with ``--trust-pickle``.  Writes episodes.csv/.parquet, summary.csv,
paired.csv, groups.csv, summary.json, report.md and figures under --out, which is locked
while the command runs.  Running the same command again reuses the policies already
evaluated there.
"""

from __future__ import annotations

import sys
from pathlib import Path

from envs.cli import USAGE_ERROR, ArgumentParser, OutputError, OutputFolder, env_kwargs_from_words, error, progress_printer, run_command
from envs.scenarios import SCENARIO_SETS
from eval.policies import NAMED

MAX_SEED = 2**62  # scenario seeds are stored as 64-bit integers (episodes.parquet)


def build_parser() -> ArgumentParser:
    p = ArgumentParser(prog="python -m eval", description=__doc__.split("\n\n")[0], epilog="Exit status: 0 all policies evaluated and every file written, 1 some policy failed or a figure or file could not be written (the others are written), 2 bad options, 130 stopped by Ctrl-C or SIGTERM (the finished policies are kept).")
    p.add_argument("--policy", action="append", required=True, help=f"{NAMED}; repeat for several")
    p.add_argument("--scenarios", default="heldout", help=f"scenario set: {', '.join(sorted(SCENARIO_SETS))}")
    p.add_argument("--episodes", type=int, default=200, help="episodes per policy (scenario seeds seed .. seed+episodes-1)")
    p.add_argument("--seed", type=int, default=0, help="first scenario seed; also seeds the bootstrap")
    p.add_argument("--out", type=Path, required=True, help="output folder; one that holds an evaluation of other scenarios, episodes or seeds is refused")
    p.add_argument("--features", default=None, help="comma-separated feature groups of a model without a prosgrasp config.yml (a plain SB3 zip) whose observation's shape fits several")
    p.add_argument("--trust-pickle", action="store_true", help="read a pickled vecnormalize.pkl (rl_zoo3 writes one): a pickle runs code, so only for files from a trusted source")
    p.add_argument("--env-kwargs", nargs="*", default=[], metavar="KEY=VALUE", help="environment options for every policy (YAML values), e.g. episode_duration_s=1.0")
    p.add_argument("--baseline", default="rule-based", help="the policy the paired differences are taken against")
    p.add_argument("--video", type=int, default=0, metavar="N", help="write videos of the first N episodes of every policy")
    p.add_argument("--trace-episodes", type=int, default=None, help="matched episodes drawn in traces.png, 1-6 (default: 3, or --episodes if fewer)")
    p.add_argument("--workers", type=int, default=1, help="processes per policy (episodes split by seed; the same numbers as 1)")
    p.add_argument("--no-figures", action="store_true", help="tables only")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    args = build_parser().parse_args(argv)
    if args.scenarios not in SCENARIO_SETS:
        return error(f"--scenarios must be one of {', '.join(sorted(SCENARIO_SETS))}, got {args.scenarios!r}")
    if args.episodes < 1:
        return error(f"--episodes must be >= 1, got {args.episodes}")
    if not 0 <= args.seed <= MAX_SEED:
        return error(f"--seed must be in [0, {MAX_SEED}], got {args.seed}")
    if args.video < 0 or args.video > args.episodes:
        return error(f"--video must be between 0 and --episodes ({args.episodes}), got {args.video}")
    if args.trace_episodes is None:
        args.trace_episodes = min(3, args.episodes)
    if args.trace_episodes < 1 or args.trace_episodes > min(6, args.episodes):
        return error(f"--trace-episodes must be between 1 and {min(6, args.episodes)}, got {args.trace_episodes}")
    if args.workers < 1:
        return error(f"--workers must be >= 1, got {args.workers}")
    if len(set(args.policy)) != len(args.policy):
        return error("--policy lists the same policy twice")
    if args.baseline not in args.policy:
        print(f"note: --baseline {args.baseline} is not among the policies; no paired differences")
    try:
        env_kwargs = parse_env_kwargs(args.env_kwargs)
        options = load_options(args.features, args.trust_pickle)
    except ValueError as exc:
        return error(str(exc))
    identity = {"scenarios": args.scenarios, "episodes": args.episodes, "first_seed": args.seed, "env_kwargs": env_kwargs}
    folder = OutputFolder.claim(args.out, "python -m eval", identity, defaults={"env_kwargs": {}})
    if folder is None:
        return USAGE_ERROR
    with folder:
        return _evaluate(args, argv, env_kwargs, options)


def parse_env_kwargs(items: list[str]) -> dict:
    """``--env-kwargs KEY=VALUE ...`` as a dict of YAML values, checked by making the
    environment once (a ValueError in one line otherwise)."""
    # Each policy observes and acts as it was trained: its run's config.yml, or --features.
    kwargs = env_kwargs_from_words(items, {"feature_groups": "--features or each policy's own", "scenario": "--scenarios", "action_unit": "each policy's own (its run's config.yml)"})
    if kwargs:
        import gymnasium as gym

        import envs

        try:
            gym.make(envs.ENV_ID, **kwargs).close()
        except (TypeError, ValueError) as exc:
            raise ValueError(f"--env-kwargs: {str(exc).splitlines()[0]}") from None
    return kwargs


def load_options(features: str | None, trust_pickle: bool):
    from eval.policies import LoadOptions
    from features.observations import validate_feature_groups

    return LoadOptions(validate_feature_groups(features) if features is not None else None, trust_pickle)


def _evaluate(args, argv, env_kwargs, options) -> int:
    from eval.evaluate import evaluate
    from eval.report import short_name

    try:
        result = evaluate(
            args.policy,
            scenarios=args.scenarios,
            episodes=args.episodes,
            seed=args.seed,
            out=args.out,
            baseline=args.baseline,
            video=args.video,
            trace_episodes=args.trace_episodes,
            figures=not args.no_figures,
            workers=args.workers,
            env_kwargs=env_kwargs,
            load_options=options,
            progress=None if args.no_progress else progress_printer("episodes"),
            command="python -m eval " + " ".join(argv),
        )
    except KeyboardInterrupt:
        print(f"\ninterrupted: the policies finished so far are kept in {args.out}/policies; the same command reuses them", file=sys.stderr)
        return 130
    except OutputError as exc:
        error(str(exc))
        return 1
    for name, s in result.summaries.items():
        low, high = s["lost_wilson_low"], s["lost_wilson_high"]
        print(  # what a user counts first: cups lost; then how gently and smoothly they were held
            f"{short_name(name)[-24:]:<24} lost {s['lost']:.3f} [{low:.3f}, {high:.3f}]  grip {s['mean_grip_force_n']:.2f} N  "
            f"grip/holding {s['safety_margin_median']:.2f} (median)  change {s['grip_change_n']:.3f} N  return {s['episode_return']:.1f}"
        )
    print(f"wrote {args.out}/report.md")
    for name, why in result.output_errors.items():
        error(f"{name} was not written: {why}")
    return 1 if result.failures or result.output_errors else 0


if __name__ == "__main__":
    run_command(main)
