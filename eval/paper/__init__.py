"""Re-run both papers' experiments on the simulator and write them beside the printed tables.

    python -m eval.paper [--out results/paper] [--quick] [--seed 0]

Weight paper (Tables I and II, Figs. 5-7): nine groups a-i, each at its four Table I grasp
forces under disturbing forces of 1, 2 and 4 N, 12 trials per group, sensor noise on, a
different seed per trial; every method of ``features.estimate_mass`` on each trial.

Slip paper (Tables I-IV, Figs. 8-11 and the no-slip table): nine objects x disturbing
forces 1-4 N with d1^2 max, grip-force decline and detection time, and every row run
``PaperProtocol.table_iii_repeats`` more times for its spread; the refit of eq. 6 with
the paper's statistics and F-test; the fitted model on fresh 2 N trials (Table IV); and
no-slip trials (small knocks on a firm grasp, and pure load/unload of the grip).

Everything is read from ``envs.simulate_trial``'s FSR stream with ``features``; nothing is
post-processed.  Each trial's seed draws its sensor noise and when its knock starts (over
``PaperProtocol.knock_jitter_s``: the rig's striker is not synchronised with its acquisition
card).  The protocol's open choices are the fields of ``PaperProtocol``.  Same seed, same
report.  Writes ``report.md``, ``weight_table.csv``, ``weight_trials.csv``, ``slip_table.csv``,
``slip_trials.csv``, ``slip_fit.json``, ``run.json`` and figures.

The package: ``protocol`` runs the trials, ``analysis`` makes the tables and statistics,
``figures`` the figures, ``report`` (with ``departures`` and ``wording``) the report's files,
``tables`` reads the printed tables, and ``__main__`` is the command line.
"""

from eval.paper.analysis import (
    best_threshold, eq7_zero_d1sq, f_critical, friction_decline_bound_n, hit_summary, slip_separability,
    striker_hit_summaries, summarize, table_iii_repeated, weight_table, worst_rel_error_pct,
)  # fmt: skip
from eval.paper.protocol import (
    FS_HZ, PAPER_PROTOCOL, SLIP_OBJECTS, STRIKER_HITS, PaperProtocol, cup, knock_time_s, run_slip_protocol,
    run_weight_protocol, slip_trial,
)  # fmt: skip
from eval.paper.tables import WeightGroup, read_csv, read_weight_groups

__all__ = [
    "FS_HZ", "PAPER_PROTOCOL", "SLIP_OBJECTS", "STRIKER_HITS", "PaperProtocol", "WeightGroup", "best_threshold",
    "cup", "eq7_zero_d1sq", "f_critical", "friction_decline_bound_n", "hit_summary", "knock_time_s", "main",
    "read_csv", "read_weight_groups", "run_slip_protocol", "run_weight_protocol", "slip_separability", "slip_trial",
    "striker_hit_summaries", "summarize", "table_iii_repeated", "weight_table", "worst_rel_error_pct",
]  # fmt: skip


def main(argv: list[str] | None = None, protocol: PaperProtocol | None = None) -> int:
    """``python -m eval.paper`` (``eval.paper.__main__.main``)."""
    from eval.paper.__main__ import main as cli

    return cli(argv, protocol)
