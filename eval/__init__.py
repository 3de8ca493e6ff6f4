"""Evaluator, paper reproduction and benchmarks (issues 4, 6, 7).

``eval/paper_tables/`` holds the papers' tables as CSV, copied from ``shared/papers/tables``
(see ``SOURCE.md`` there), so the package carries the data it is compared with.
"""

from pathlib import Path

PAPER_TABLES = Path(__file__).with_name("paper_tables")
