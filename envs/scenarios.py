"""Named scenario sets: which cups, grasp forces and sensors an episode draws from.

* ``paper`` - the nine objects of the weight paper's Table I, with its grasp forces and the
  nominal materials and sensor.
* ``train`` - domain randomisation over material, mass, stiffness, friction, taper and
  sensor, for training.
* ``val`` - ``train``'s ranges, for the periodic evaluation during training.
* ``heldout`` - masses and stiffness scales outside ``train``'s ranges, for evaluation
  on objects the policy has not seen.
* ``stress`` - beyond the papers: ``train``'s masses on slippery (friction 0.55-0.85 of the
  material's) and soft (stiffness 0.5-0.7 of it) cups, knocked twice as often and up to
  18 N, and filled fast (0.5-1.0 kg/s for 0.15-0.35 s, with probability 0.8).  Where the
  papers' controller should fail: its Haar detector needs a steep force drop, which a slow
  slide under a pour does not give, and its fixed friction guess (mu = 1.0) under-grips a
  cup slipperier than that.  A stress condition, not a measured one: the friction scale
  stands for a wet or greasy wall, the stiffness scale for a thinner cup.

The disturbances (``impulse_rate_hz``, ``impulse_force_range_n``, ``pour_probability``,
``pour_rate_range_kg_s``, ``pour_duration_range_s``) belong to the set; the environment's
kwargs of those names override them.

Every draw uses the generator it is given (the environment's ``np_random``).
"""

from __future__ import annotations

import csv
import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from envs.fsr import FSRParameters
from envs.cups import MATERIALS, CupParameters

Interval = tuple[float, float]


@dataclass(frozen=True)
class Scenario:
    """One episode's object, grasp and sensor."""

    cup: CupParameters
    desired_force_n: float  # the grasp force the EMG decoder asks for (N)
    fsr: FSRParameters


# Weight paper, Table I: (material, group, mass kg, grasp forces N).
PAPER_OBJECTS: tuple[tuple[str, str, float, tuple[float, ...]], ...] = (
    ("metal", "a", 0.420, (1.0, 2.0, 4.0, 6.0)),
    ("metal", "b", 0.620, (2.0, 4.0, 6.0, 8.0)),
    ("metal", "c", 0.820, (4.0, 6.0, 8.0, 10.0)),
    ("plastic", "d", 0.235, (1.0, 2.0, 3.0, 4.0)),
    ("plastic", "e", 0.435, (2.0, 3.0, 4.0, 5.0)),
    ("plastic", "f", 0.635, (3.0, 4.0, 5.0, 6.0)),
    ("paper", "g", 0.105, (0.5, 1.0, 1.5, 2.0)),
    ("paper", "h", 0.265, (1.0, 1.5, 2.0, 2.5)),
    ("paper", "i", 0.315, (1.5, 2.0, 2.5, 3.0)),
)


def read_paper_objects(path: str | Path) -> tuple[tuple[str, str, float, tuple[float, ...]], ...]:
    """Parse ``weight_experiments.csv`` (the papers' Table I) into the ``PAPER_OBJECTS`` layout."""
    rows = []
    with Path(path).open(newline="") as fh:
        for row in csv.DictReader(fh):
            forces = tuple(float(v) for v in row["grasp_forces_N"].split(";"))
            rows.append((row["material"], row["group"], float(row["mass_kg"]), forces))
    return tuple(rows)


@dataclass(frozen=True)
class ScenarioSet:
    """Ranges to draw scenarios from; a union of intervals wherever a tuple of intervals is given."""

    name: str
    mass_kg: dict[str, tuple[Interval, ...]]  # per material
    stiffness_scale: tuple[Interval, ...] = ((1.0, 1.0),)  # multiplies the material's k_e
    friction_scale: Interval = (1.0, 1.0)  # multiplies mu_s and mu_k
    taper_deg: Interval = (0.0, 0.0)
    force_margin: Interval = (1.3, 2.0)  # desired force over the least holding force
    noise_n: Interval = (0.005, 0.005)
    gain_error: Interval = (0.0, 0.0)
    hysteresis_n: Interval = (0.0, 0.0)
    drift_n_per_s: Interval = (0.0, 0.0)
    paper_objects: bool = False  # draw Table I objects and grasp forces instead of ranges
    impulse_rate_hz: float = 1.5  # mean rate of striker hits (1/s)
    impulse_force_range_n: Interval = (0.5, 12.0)  # the hits' peak forces (N)
    pour_probability: float = 0.5  # chance of a pour in an episode
    pour_rate_range_kg_s: Interval = (0.1, 0.5)  # pour rates (kg/s)
    pour_duration_range_s: Interval = (0.2, 0.8)  # pour durations (s)

    def sample(self, rng: np.random.Generator) -> Scenario:
        fsr = FSRParameters(
            noise_n=_uniform(rng, self.noise_n),
            gain_error=_uniform(rng, self.gain_error),
            hysteresis_n=_uniform(rng, self.hysteresis_n),
            drift_n_per_s=_uniform(rng, self.drift_n_per_s),
        )
        if self.paper_objects:
            material, _, mass, forces = PAPER_OBJECTS[int(rng.integers(len(PAPER_OBJECTS)))]
            cup = CupParameters.from_material(material, mass)
            return Scenario(cup, float(forces[int(rng.integers(len(forces)))]), fsr)
        materials = sorted(self.mass_kg)
        material = materials[int(rng.integers(len(materials)))]
        base = MATERIALS[material]
        friction = _uniform(rng, self.friction_scale)
        cup = CupParameters.from_material(
            material,
            _uniform_union(rng, self.mass_kg[material]),
            stiffness_n_per_m=base.stiffness_n_per_m * _uniform_union(rng, self.stiffness_scale),
            static_friction=base.static_friction * friction,
            taper_deg=_uniform(rng, self.taper_deg),
        )
        desired = cup.holding_force_n() * _uniform(rng, self.force_margin)
        return Scenario(cup, float(desired), fsr)

    def replace(self, **changes) -> "ScenarioSet":
        return dataclasses.replace(self, **changes)


def _uniform(rng: np.random.Generator, interval: Interval) -> float:
    low, high = interval
    return float(low) if low == high else float(rng.uniform(low, high))


def _uniform_union(rng: np.random.Generator, intervals: tuple[Interval, ...]) -> float:
    widths = np.array([high - low for low, high in intervals], dtype=float)
    if widths.sum() == 0:
        return float(intervals[int(rng.integers(len(intervals)))][0])
    k = int(rng.choice(len(intervals), p=widths / widths.sum()))
    return _uniform(rng, intervals[k])


# What train and heldout both randomise beyond mass and stiffness.
_RANDOMISED_FRICTION_TAPER_SENSOR = dict(
    friction_scale=(0.85, 1.15),
    taper_deg=(0.0, 3.0),
    noise_n=(0.003, 0.008),
    gain_error=(-0.05, 0.05),
    hysteresis_n=(0.0, 0.02),
    drift_n_per_s=(-0.01, 0.01),
)

SCENARIO_SETS: dict[str, ScenarioSet] = {
    "paper": ScenarioSet(name="paper", mass_kg={}, paper_objects=True),
    "train": ScenarioSet(
        name="train",
        mass_kg={"metal": ((0.20, 0.85),), "plastic": ((0.15, 0.65),), "paper": ((0.08, 0.32),)},
        stiffness_scale=((0.85, 1.15),),
        **_RANDOMISED_FRICTION_TAPER_SENSOR,
    ),
    "heldout": ScenarioSet(
        name="heldout",
        mass_kg={
            "metal": ((0.12, 0.18), (0.90, 1.00)),
            "plastic": ((0.10, 0.14), (0.70, 0.80)),
            "paper": ((0.05, 0.07), (0.35, 0.40)),
        },
        stiffness_scale=((0.70, 0.82), (1.18, 1.30)),
        **_RANDOMISED_FRICTION_TAPER_SENSOR,
    ),
}


# Validation draws from train's ranges; evaluations use their own seeds.
SCENARIO_SETS["val"] = SCENARIO_SETS["train"].replace(name="val")
SCENARIO_SETS["stress"] = SCENARIO_SETS["train"].replace(
    name="stress",
    friction_scale=(0.55, 0.85),
    stiffness_scale=((0.5, 0.7),),
    impulse_rate_hz=3.0,
    impulse_force_range_n=(4.0, 18.0),
    pour_probability=0.8,
    pour_rate_range_kg_s=(0.5, 1.0),
    pour_duration_range_s=(0.15, 0.35),
)


def train_mass_range_kg(material: str) -> Interval:
    """The lightest and heaviest mass ``train`` draws for the material (kg)."""
    ranges = SCENARIO_SETS["train"].mass_kg[material]
    return min(low for low, _ in ranges), max(high for _, high in ranges)


def cup_class(material: str, mass_kg: float) -> str:
    """The material and where the mass lies against ``train``'s range for it: ``"paper light"``
    (below it), ``"paper train"`` (inside) or ``"paper heavy"`` (above).  A held-out cup is
    always light or heavy; what it asks of a policy differs between the two (a knock loads the
    pads by the striker's force, not by the cup's weight)."""
    low, high = train_mass_range_kg(material)
    if mass_kg < low:
        return f"{material} light"
    return f"{material} heavy" if mass_kg > high else f"{material} train"


def get_scenario_set(name: str) -> ScenarioSet:
    if name not in SCENARIO_SETS:
        raise ValueError(f"scenario must be one of {sorted(SCENARIO_SETS)}, got {name!r}")
    return SCENARIO_SETS[name]
