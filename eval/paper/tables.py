"""The papers' printed tables, as ``eval/paper_tables/`` holds them (CSV)."""

from __future__ import annotations

import csv
from dataclasses import dataclass

from eval import PAPER_TABLES


@dataclass(frozen=True)
class WeightGroup:
    """One of the weight paper's groups a-i (Table I)."""

    material: str
    group: str
    stiffness_n_per_m: float  # k_e, the cup's equivalent stiffness
    mass_kg: float
    grasp_forces_n: tuple[float, ...]  # the group's four grasp forces


def read_csv(name: str) -> list[dict]:
    """One printed table's rows, as strings."""
    with (PAPER_TABLES / name).open(newline="") as fh:
        return list(csv.DictReader(fh))


def read_weight_groups() -> list[WeightGroup]:
    """The weight paper's Table I."""
    return [
        WeightGroup(
            r["material"],
            r["group"],
            float(r["stiffness_ke_N_per_m"]),
            float(r["mass_kg"]),
            tuple(float(v) for v in r["grasp_forces_N"].split(";")),
        )
        for r in read_csv("weight_experiments.csv")
    ]
