"""The default job: train the default PPO policy (the papers' features with the FSR-read load
and the cup's stiffness, on the ``train`` and ``stress`` scenarios), then benchmark it against
the papers' rule-based controller and the zero policy (the user's grasp alone) on the held-out
scenarios, side by side.  ``--job gentle`` does the same for the shipped gentle policy (PPO on
top of the load-ratio rule), which grips more lightly and keeps fewer cups.

    python -m train.default_job [--job default|gentle] [--timesteps 400000] [--episodes 200] [--out runs/<job>]
    python -m train.default_job --policy pretrained-gentle [--out runs/benchmark_pretrained-gentle]   # benchmark only

All three meet the same ``--episodes`` held-out scenarios (seeds ``--seed`` + i).
Writes the evaluator's files (``episodes.csv``, ``summary.csv``, ``report.md``, figures)
under ``<out>/benchmark_heldout/``.
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from pathlib import Path

from envs.cli import USAGE_ERROR, ArgumentParser, OutputError, OutputFolder, error, make_out_dir, progress_printer, run_command, safe_name
from eval.policies import NAMED

DEFAULT_TIMESTEPS = 400_000
# Half the training environments draw from train, half from stress: a policy that has met
# hard knocks and fast pours keeps more of the held-out cups (docs/training.md).
TRAIN_SCENARIOS = "train,stress"
# The papers' four groups, the FSR-read load (a pour fills the cup before anything slips) and the
# cup's stiffness (it tells a paper cup from the rest): results/stiffness_screening.
FEATURES = "fsr_window,weight_fft,slip_dwt,grip_decline,load,stiffness"
BENCHMARK_SEED = 1_000_000  # held-out scenario seeds start here: none is a training seed


@dataclass(frozen=True)
class Job:
    """A shipped policy's recipe: what ``python -m train`` is asked for, beside the shared
    features, scenario sets and budget.  The final model is the policy (``--eval-freq 0``): the
    best of ten ``val`` episodes every 10k steps picked a model from before PPO had learnt the
    stress cups (docs/training.md, "Why PPO stayed light")."""

    name: str  # --job's value; the shipped copy is agents/pretrained/ppo_<name>
    seed: int  # the training seed
    base_policy: str = "none"  # --base-policy: what the action means
    env_kwargs: tuple[str, ...] = ()  # --env-kwargs words ([SET:]KEY=VALUE)

    def train_args(self, timesteps: int, out: Path) -> list[str]:
        """``python -m train``'s arguments for this job."""
        args = ["--algo", "ppo", "--features", FEATURES, "--scenarios", TRAIN_SCENARIOS, "--seed", str(self.seed), "--timesteps", str(timesteps), "--eval-freq", "0"]
        if self.base_policy != "none":
            args += ["--base-policy", self.base_policy]
        if self.env_kwargs:
            args += ["--env-kwargs", *self.env_kwargs]
        return args + ["--out", str(out)]


JOBS = {
    # The cups-first default.  Grip beyond the free band costs 0.5 per newton on train's cups and
    # the environment's default 0.25 on stress's, which need more margin (docs/training.md,
    # "Telling a paper cup from the rest").  Of seeds 0-3, seed 1 had the highest summed return on
    # 200 held-out and 200 stress scenarios that no report uses (--seed 2000000,
    # results/stiffness_screening).
    "default": Job("default", seed=1, env_kwargs=("excess_force_weight=0.5", "stress:excess_force_weight=0.25")),
    # The action scales the load-ratio rule's grip (agents.OnLoadRatio), on the environment's own
    # reward.  Of seeds 0-3, seed 3 met every item of issue 19 on 200 held-out and 200 stress
    # scenarios that no report uses (--seed 4000000, results/base_policy_screening/eval_fresh_*).
    # It is not the default: on 1000 stress scenarios it loses 10.6 % of the cups, the default 7.0 %.
    "gentle": Job("gentle", seed=3, base_policy="load-ratio"),
}


def benchmark(policy_spec: str, episodes: int, seed: int, out: Path):
    """The policy and the rule-based controller on the same held-out scenarios, through the
    evaluator (``eval.evaluate``): tables, figures and report under ``<out>/benchmark_heldout/``
    (None, after a one-line error, where that folder is in use or holds another run)."""
    from eval.evaluate import evaluate
    from eval.report import short_name

    folder = out / "benchmark_heldout"
    policies = [policy_spec, "rule-based", "zero"]
    # The policies too: a second policy's benchmark never replaces the first's in one folder.
    claimed = OutputFolder.claim(folder, "python -m eval", {"scenarios": "heldout", "episodes": episodes, "first_seed": seed, "policies": policies})
    if claimed is None:
        return None
    with claimed:
        result = evaluate(
            policies, scenarios="heldout", episodes=episodes, seed=seed, out=folder,
            progress=progress_printer("episodes"), command=f"python -m eval {' '.join(f'--policy {p}' for p in policies)} --scenarios heldout --episodes {episodes} --seed {seed} --out {folder}",
        )
    # What a user counts first (cups lost), then how gently and smoothly they were held.
    print(f"{'policy':<24} {'lost':>6} {'95% CI':>15} {'mean grip N':>11} {'grip/holding':>12} {'grip change N':>13} {'return':>8}")
    for name, s in result.summaries.items():
        ci = f"[{s['lost_wilson_low']:.3f}, {s['lost_wilson_high']:.3f}]"
        print(
            f"{short_name(name)[-24:]:<24} {s['lost']:>6.3f} {ci:>15} {s['mean_grip_force_n']:>11.3f} {s['safety_margin_median']:>12.2f} "
            f"{s['grip_change_n']:>13.3f} {s['episode_return']:>8.1f}"
        )
    print(f"wrote {folder / 'report.md'}")
    return result


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = ArgumentParser(prog="python -m train.default_job", description=__doc__.split("\n\n")[0])
    parser.add_argument("--job", choices=sorted(JOBS), default=None, help="which shipped policy to train: default (cups first) or gentle (PPO on the load-ratio rule) (default: default)")
    parser.add_argument("--timesteps", type=int, default=DEFAULT_TIMESTEPS, help="training budget of the PPO policy (environment steps)")
    parser.add_argument("--episodes", type=int, default=200, help="held-out episodes per policy")
    parser.add_argument("--seed", type=int, default=BENCHMARK_SEED, help="first held-out scenario seed")
    parser.add_argument("--out", type=Path, default=None, help="run folder (training and benchmark) (default: runs/<job>, or with --policy runs/benchmark_<its name>)")
    parser.add_argument("--policy", default=None, help=f"benchmark this policy instead of training one: {NAMED}")
    args = parser.parse_args(argv)
    if args.job is not None and args.policy is not None:
        return error("--job picks what to train, and --policy skips training: drop one of them")
    job = JOBS[args.job or "default"]
    if args.out is None:  # a benchmark of its own never lands in a training run's folder
        args.out = Path("runs") / (job.name if args.policy is None else f"benchmark_{safe_name(Path(args.policy.rstrip('/')).stem, 'policy')}")
    if args.timesteps < 1 or args.episodes < 1 or args.seed < 0:
        return error("--timesteps and --episodes must be >= 1 and --seed >= 0")
    policy = args.policy
    if policy is not None:
        from eval.policies import PolicyError, load_policy

        if args.timesteps != DEFAULT_TIMESTEPS:
            return error("--timesteps is the training budget, and --policy skips training: drop one of them")
        try:  # before the benchmark's minutes, not after
            load_policy(policy)
        except PolicyError as exc:
            return error(f"--policy {exc}")
    if policy is None:
        import dataclasses

        from train.__main__ import build_parser as train_parser
        from train.__main__ import config_from_args
        from train.__main__ import main as train_main
        from train.config import ConfigError, TrainConfig
        from train.run import load_run_config

        run = args.out
        fresh_args = job.train_args(args.timesteps, run)
        try:
            found = load_run_config(run)
        except ConfigError:  # no run there yet, or one that train's --resume will refuse in one line
            found = None
        if found is not None:
            # A run left by another version or command is not this job's policy: say so, keep it.
            wanted = config_from_args(train_parser().parse_args(fresh_args))
            differs = [f.name for f in dataclasses.fields(TrainConfig) if getattr(found, f.name) != getattr(wanted, f.name)]
            if differs == ["timesteps"]:
                return error(f"--out {run} holds a run of {found.timesteps} steps; pass --timesteps {found.timesteps} to continue or benchmark it, or another --out")
            if differs:
                return error(f"--out {run} holds a run that is not the {job.name} job's (its config.yml differs in {', '.join(differs)}); pass another --out")
        if (run / "run.json").exists() and json.loads((run / "run.json").read_text()).get("status") == "done":
            print(f"{run} is already trained; benchmarking it")
        else:
            train_args = ["--resume", str(run)] if (run / "config.yml").exists() else fresh_args
            status = train_main(train_args)
            if status != 0:
                return status
        policy = str(run)
    elif not make_out_dir(args.out):
        return USAGE_ERROR
    try:
        result = benchmark(policy, args.episodes, args.seed, args.out)
    except KeyboardInterrupt:
        print(f"\ninterrupted: the same command benchmarks {policy} again", file=sys.stderr)
        return 130
    except OutputError as exc:
        error(str(exc))
        return 1
    if result is None:  # its folder was refused, in one line
        return USAGE_ERROR
    return USAGE_ERROR if result.failures else (1 if result.output_errors else 0)


if __name__ == "__main__":
    run_command(main)
