"""The trials of both papers: the weight protocol, the slip protocol and its striker-hit trials.

Everything is read from ``envs.simulate_trial``'s FSR stream with ``features``; nothing is
post-processed.  Each trial's seed draws its sensor noise and when its knock starts (over
``PaperProtocol.knock_jitter_s``: the rig's striker is not synchronised with its acquisition
card).  The protocol's open choices are the fields of ``PaperProtocol``.  The physics can be
changed for a run by parameter objects, never by changing a module's attributes: ``hand``
(``envs.hand_model.HandParameters``: the FSR's tilt, the silicone's damping, the thumb's damping)
and ``cup_overrides`` (per material, fields of ``envs.cups.CupParameters``;
a material's ``striker_contact_s`` is how long the striker's hit on its rim lasts).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from envs.cups import CupParameters
from envs.disturbances import DEFAULT_STRIKER_HIT, STRIKER_HIT_SIDES, WEIGHT_PAPER_STRIKER_HIT, first_sample_reached
from envs.hand_model import HandParameters
from envs.layout import SAMPLE_PERIOD_S
from envs.trial import simulate_trial
from eval.paper.analysis import weight_table
from eval.paper.tables import read_csv, read_weight_groups
from features import MASS_METHODS, SLIP_THRESHOLD_D1SQ, SlipDetector, estimate_mass, haar_d1_energy
from features import fit_grip_decline, predict_grip_decline

FS_HZ = 1.0 / SAMPLE_PERIOD_S

SLIP_OBJECTS = (  # slip paper, Table I: (material, mass_kg)
    ("metal", 0.220),
    ("metal", 0.420),
    ("metal", 0.620),
    ("plastic", 0.235),
    ("plastic", 0.435),
    ("plastic", 0.635),
    ("paper", 0.105),
    ("paper", 0.265),
    ("paper", 0.315),
)
# Where the striker comes down on the cup (envs.disturbances.STRIKER_HIT_SIDES).
STRIKER_HITS = tuple(STRIKER_HIT_SIDES)

# The seed scheme: each trial's seed is the run's seed x 100 000 plus an offset per kind of trial;
# every Table III row and no-slip trial has this many seeds set aside for its repeats.
REPEAT_SEED_STRIDE = 8
LOAD_UNLOAD_SLOT = 9  # a no-slip object's load/unload trial's slot among its seeds (its knocks take 0, 1, ...)
_KNOCK_STREAM = 1  # the knock time's stream of a trial's seed


@dataclass(frozen=True)
class PaperProtocol:
    """Both papers' protocols: the choices they leave open, and how much of them is run.

    The defaults are ``python -m eval.paper``'s; ``quick_subset()`` is its ``--quick``.  Each
    trial's knock starts ``impulse_time_s`` into its recording plus a time drawn from its seed
    over ``knock_jitter_s``: the rig's striker is not synchronised with its acquisition card, so
    where a hit falls against the 1 kHz samples, and against the Haar transform's pairs of them,
    is left to chance (two samples span both pairings and every offset within a sample).  The
    slip paper grasps with "the grasping force of human hand, pre-measured": a light, human
    grasp, here ``slip_grasp_factor`` over the least force that holds the cup statically.
    Where the striker comes down: the weight paper's force analysis (its Fig. 3 and eq. 1) puts
    the disturbing force on the cup's axis, so its trials hit there (``weight_striker_hit``);
    the slip paper says only that the striker hits the top of the cup, whose top is its rim, so
    its trials hit the rim (``slip_striker_hit``, the environment's default side), and each
    Table III row's own trial (its seed, so its knock time, roughness and noise) is also run
    with the striker at each of ``striker_hits``.
    """

    impulse_time_s: float = 0.2  # the striker's hit starts this long into each recording (s) ...
    knock_jitter_s: float = 0.002  # ... plus a time drawn from the trial's seed, uniform over this long (s)
    weight_trial_s: float = 0.6  # a weight trial's length (s): the 8 + 256-sample window after the knock fits
    weight_disturbances_n: tuple[float, ...] = (1.0, 2.0, 4.0)  # weight paper: each grasp force under these knocks (N)
    slip_objects: tuple[tuple[str, float], ...] = SLIP_OBJECTS  # slip paper, Table I: (material, mass_kg)
    slip_disturbances_n: tuple[float, ...] = (1.0, 2.0, 3.0, 4.0)  # slip paper, Table II's knocks (N)
    slip_grasp_factor: float = 1.12  # the slip grasp over the least force that holds the cup statically
    slip_trial_s: float = 0.5  # a slip trial's length (s)
    table_iii_repeats: int = 8  # each Table III row and no-slip trial is run again with this many more seeds
    weight_striker_hit: str = WEIGHT_PAPER_STRIKER_HIT  # the weight paper's knocks: on the cup's axis (its Fig. 3)
    slip_striker_hit: str = DEFAULT_STRIKER_HIT  # the slip paper's knocks: on the rim
    striker_hits: tuple[str, ...] = STRIKER_HITS  # Table III rows rerun with the striker at each of these
    decline_window_s: float = 0.1  # dF: pre-knock level minus the lowest reading this long after the slip onset (s)
    pre_knock_s: float = 0.05  # the pre-knock level is the mean over this long before the knock (s)
    validation_disturbance_n: float = 2.0  # Table IV: the fresh tests' knock (N)
    no_slip_grasp_factor: float = 2.5  # no-slip knocks: a firm grasp, this over the holding force ...
    no_slip_disturbances_n: tuple[float, ...] = (0.5, 1.0)  # ... knocked this hard (N)
    load_unload_factors: tuple[float, float] = (1.5, 2.5)  # no-slip ramp between these multiples of the holding force
    load_unload_s: float = 0.5  # ... over this long (s), up then down
    f_test_alpha: float = 0.01  # the F-test's level for the refit of eq. 6
    quick: bool = False  # a small subset of every protocol (for tests): see the *_run members

    def __post_init__(self) -> None:
        if not 0 <= self.table_iii_repeats <= REPEAT_SEED_STRIDE:
            raise ValueError(f"table_iii_repeats must be in [0, {REPEAT_SEED_STRIDE}], got {self.table_iii_repeats}")
        if len(self.no_slip_disturbances_n) > LOAD_UNLOAD_SLOT:
            raise ValueError(f"at most {LOAD_UNLOAD_SLOT} no-slip knocks, got {len(self.no_slip_disturbances_n)}")
        if not self.knock_jitter_s >= 0.0:
            raise ValueError(f"knock_jitter_s must be >= 0 s, got {self.knock_jitter_s}")

    @classmethod
    def quick_subset(cls, **fields) -> PaperProtocol:
        """``--quick``: each weight group at its largest grasp force under 2 N, every fourth slip
        object at the first and last of every third knock, two repeats."""
        return cls(quick=True, **fields)

    def weight_grasp_forces_n(self, grasp_forces_n: tuple[float, ...]) -> tuple[float, ...]:
        """Which of a group's Table I grasp forces are run."""
        return grasp_forces_n[-1:] if self.quick else grasp_forces_n

    @property
    def weight_disturbances_run_n(self) -> tuple[float, ...]:
        return (2.0,) if self.quick else self.weight_disturbances_n

    @property
    def slip_objects_run(self) -> tuple[tuple[str, float], ...]:
        return self.slip_objects[::4] if self.quick else self.slip_objects

    @property
    def slip_disturbances_run_n(self) -> tuple[float, ...]:
        return self.slip_disturbances_n[::3] if self.quick else self.slip_disturbances_n

    @property
    def repeats_run(self) -> int:
        return min(2, self.table_iii_repeats) if self.quick else self.table_iii_repeats


PAPER_PROTOCOL = PaperProtocol()


def knock_time_s(trial_seed: int, protocol: PaperProtocol = PAPER_PROTOCOL) -> float:
    """When a trial's striker hit starts (s): ``impulse_time_s`` plus a draw over ``knock_jitter_s``.

    Its own stream of the trial's seed, so the sensor noise that ``simulate_trial`` draws
    from the same seed is unchanged.
    """
    draw = np.random.default_rng([trial_seed, _KNOCK_STREAM]).uniform(0.0, protocol.knock_jitter_s)
    return protocol.impulse_time_s + float(draw)


def cup(material: str, mass_kg: float, cup_overrides: dict[str, dict] | None = None) -> CupParameters:
    """The cup a trial grasps: the material's, with ``cup_overrides[material]``'s fields changed."""
    return CupParameters.from_material(material, mass_kg, **(cup_overrides or {}).get(material, {}))


def _simulate(material, mass_kg, grasp_force_n, disturbance_n, *, hand, cup_overrides, **kwargs):
    overrides = (cup_overrides or {}).get(material)
    return simulate_trial(material, mass_kg, grasp_force_n, disturbance_n, hand=hand, cup_overrides=overrides, **kwargs)


def _counter(progress, total: int, label: str):
    """``tick()``: one more of ``total`` steps done, told to ``progress``."""
    done = [0]

    def tick() -> None:
        done[0] += 1
        progress(done[0], total, label)

    return tick


# -- the weight paper -------------------------------------------------------------------


def run_weight_protocol(
    seed: int,
    progress,
    *,
    protocol: PaperProtocol = PAPER_PROTOCOL,
    hand: HandParameters | None = None,
    cup_overrides: dict[str, dict] | None = None,
) -> tuple[list[dict], list[dict]]:
    """The weight paper's trials (every method of ``features.estimate_mass`` on each) and its Table II."""
    groups = read_weight_groups()
    plan = [
        (g, f, d)
        for g in groups
        for f in protocol.weight_grasp_forces_n(g.grasp_forces_n)
        for d in protocol.weight_disturbances_run_n
    ]
    trials = []
    for index, (group, force, disturbance) in enumerate(plan):
        trial_seed = seed * 100_000 + index
        record = _simulate(
            group.material, group.mass_kg, force, disturbance, duration_s=protocol.weight_trial_s, seed=trial_seed,
            impulse_time_s=knock_time_s(trial_seed, protocol), striker_hit=protocol.weight_striker_hit,
            hand=hand, cup_overrides=cup_overrides,
        )  # fmt: skip
        start = first_sample_reached(record.impulse_time_s, SAMPLE_PERIOD_S)
        row = {
            "material": group.material,
            "group": group.group,
            "true_mass_kg": group.mass_kg,
            "grasp_force_n": force,
            "disturbing_force_n": disturbance,
            "seed": trial_seed,
            "knock_s": record.impulse_time_s,
            "striker_hit": record.params["striker_hit"],
            "slipped": record.slip_onset_s is not None,
        }
        for method in MASS_METHODS:
            est = estimate_mass(record.fsr_n[start:], FS_HZ, group.stiffness_n_per_m, method=method)
            row[f"{method}_mass_kg"] = est.mass_kg
            row[f"{method}_quality"] = est.quality
        trials.append(row)
        progress(index + 1, len(plan), "weight")
    return trials, weight_table(trials, groups)


# -- the slip paper ---------------------------------------------------------------------


def slip_trial(
    material: str,
    mass_kg: float,
    grasp_force_n,
    disturbance_n: float,
    seed: int,
    duration_s: float | None = None,
    striker_hit: str | None = None,
    *,
    protocol: PaperProtocol = PAPER_PROTOCOL,
    hand: HandParameters | None = None,
    cup_overrides: dict[str, dict] | None = None,
) -> dict:
    """One trial read as the slip paper reads it: d1^2 max, grip decline, detection time.

    ``duration_s`` defaults to the protocol's ``slip_trial_s``, ``striker_hit`` to its ``slip_striker_hit``."""
    record = _simulate(
        material, mass_kg, grasp_force_n, disturbance_n,
        duration_s=protocol.slip_trial_s if duration_s is None else duration_s, seed=seed,
        impulse_time_s=knock_time_s(seed, protocol), striker_hit=striker_hit or protocol.slip_striker_hit, hand=hand,
        cup_overrides=cup_overrides,
    )  # fmt: skip
    fsr = record.fsr_n
    detector = SlipDetector(threshold=SLIP_THRESHOLD_D1SQ, fs_hz=FS_HZ, start_time_s=record.time_s[0])
    declared_at = None
    for x in fsr:
        if detector.update(x) and declared_at is None:
            declared_at = detector.onset_time_s
    d1sq = haar_d1_energy(fsr)
    peak_pair = record.slip_velocity_m_s[2 * int(np.argmax(d1sq)) :][:2]
    if record.impulse_time_s is not None:
        knock = first_sample_reached(record.impulse_time_s, SAMPLE_PERIOD_S)
        pre = float(fsr[max(0, knock - int(protocol.pre_knock_s * FS_HZ)) : knock].mean())
    else:
        pre = float(fsr[:50].mean())
    onset = record.slip_onset_s
    decline = None
    if onset is not None:
        first = int(round(onset * FS_HZ))
        decline = pre - float(fsr[first : first + int(protocol.decline_window_s * FS_HZ)].min())
    return {
        "material": material,
        "mass_kg": mass_kg,
        "disturbing_force_n": disturbance_n,
        "seed": seed,
        "knock_s": record.impulse_time_s,
        "striker_hit": record.params["striker_hit"],
        "slipped": onset is not None,
        "slip_onset_s": onset,
        "d1sq_max": float(d1sq.max()),
        "d1sq_max_while_sliding": bool(np.any(peak_pair != 0.0)),  # the cup slides past the pad in the d1^2 max pair
        "detected": declared_at is not None,
        "detection_ms": (declared_at - onset) * 1e3 if (declared_at is not None and onset is not None) else None,
        "delta_f_n": decline,
        "record": record,
    }


def run_slip_protocol(
    seed: int,
    progress,
    *,
    protocol: PaperProtocol = PAPER_PROTOCOL,
    hand: HandParameters | None = None,
    cup_overrides: dict[str, dict] | None = None,
) -> dict:
    """The slip paper's trials: Table III (each row, its repeats and its trial at each striker hit),
    the refit of eq. 6, Table IV's fresh trials and the no-slip trials.
    The result also holds the protocol and the hand it ran with (``protocol``, ``hand``)."""
    hand = hand or HandParameters()
    objects = protocol.slip_objects_run
    plan = [(m, mass, d) for m, mass in objects for d in protocol.slip_disturbances_run_n]
    n_no_slip = len(objects) * (len(protocol.no_slip_disturbances_n) + 1) * (1 + protocol.repeats_run)
    n_steps = len(plan) * (1 + protocol.repeats_run + len(protocol.striker_hits)) + len(objects) + n_no_slip
    run = _SlipRun(seed, protocol, hand, cup_overrides, _counter(progress, n_steps, "slip"))
    trials, repeats, hits = run.table_iii(plan)
    fit_rows = [t for t in trials if t["slipped"] and t["delta_f_n"] is not None]
    fit = None
    if len(fit_rows) >= 3:
        fit = fit_grip_decline([t["d1sq_max"] for t in fit_rows], [t["delta_f_n"] for t in fit_rows])
    validation = run.table_iv(objects, fit)
    no_slip, no_slip_repeats = run.no_slip(objects)
    return {
        "trials": trials, "repeats": repeats, "striker_hits": hits,
        "fit": fit, "validation": validation, "no_slip": no_slip, "no_slip_repeats": no_slip_repeats,
        "protocol": protocol, "hand": hand,
    }  # fmt: skip


@dataclass(frozen=True)
class _SlipRun:
    """One run of the slip protocol: its seed, protocol and physics, and its progress."""

    seed: int
    protocol: PaperProtocol
    hand: HandParameters
    cup_overrides: dict[str, dict] | None
    tick: object

    def trial(self, material, mass, grasp, disturbance, trial_seed, **kwargs) -> dict:
        return slip_trial(
            material, mass, grasp, disturbance, trial_seed, protocol=self.protocol,
            hand=self.hand, cup_overrides=self.cup_overrides, **kwargs,
        )  # fmt: skip

    def holding_force_n(self, material: str, mass: float) -> float:
        return cup(material, mass, self.cup_overrides).holding_force_n()

    def table_iii(self, plan) -> tuple[list[dict], list[dict], list[dict]]:
        """Each row's trial beside the printed one, its repeats, and its trial at each striker hit."""
        printed = {
            (r["material"], float(r["mass_kg"]), float(r["disturbing_force_N"])): r
            for r in read_csv("slip_experiments.csv")
        }
        base = self.seed * 100_000
        trials, repeats, hits = [], [], []
        for index, (material, mass, disturbance) in enumerate(plan):
            grasp = self.protocol.slip_grasp_factor * self.holding_force_n(material, mass)
            row_seed = base + 10_000 + index
            table_row = self.trial(material, mass, grasp, disturbance, row_seed)
            table_row["grasp_force_n"] = grasp
            p = printed[(material, mass, disturbance)]
            table_row.update(
                paper_d1sq_max=float(p["d1sq_max"]), paper_delta_f_n=float(p["grip_force_decline_N"]),
                paper_detection_ms=float(p["detection_time_ms"]),
            )  # fmt: skip
            trials.append(table_row)
            self.tick()
            for k in range(self.protocol.repeats_run):
                row = self.trial(material, mass, grasp, disturbance, base + 40_000 + index * REPEAT_SEED_STRIDE + k)
                row.update(grasp_force_n=grasp, kind=f"repeat {k + 1}")
                repeats.append(row)
                self.tick()
            for hit in self.protocol.striker_hits:
                if hit == table_row["striker_hit"]:  # the row's own seed hit as the table was: that trial again
                    row = {k: v for k, v in table_row.items() if not k.startswith("paper_")}
                else:
                    row = self.trial(material, mass, grasp, disturbance, row_seed, striker_hit=hit)
                row.update(grasp_force_n=grasp, kind=f"hit {hit}")
                hits.append(row)
                self.tick()
        return trials, repeats, hits

    def table_iv(self, objects, fit) -> list[dict]:
        """Fresh trials at the validation knock, with the refit's and eq. 7's predictions."""
        printed = {(r["material"], float(r["mass_kg"])): r for r in read_csv("slip_model_validation.csv")}
        validation = []
        for index, (material, mass) in enumerate(objects):
            grasp = self.protocol.slip_grasp_factor * self.holding_force_n(material, mass)
            knock = self.protocol.validation_disturbance_n
            row = self.trial(material, mass, grasp, knock, self.seed * 100_000 + 20_000 + index)
            row["grasp_force_n"] = grasp
            if row["slipped"] and fit is not None:
                row["predicted_delta_f_n"] = float(fit.predict(row["d1sq_max"]))
                row["paper_model_delta_f_n"] = float(predict_grip_decline(row["d1sq_max"]))
            p = printed.get((material, mass))
            if p:
                row["paper_d1sq"] = float(p["d1sq_max"])
                # The printed table's headings are swapped.
                row["paper_measured_delta_f_n"] = float(p["grip_force_decline_col_calculated_N"])
            validation.append(row)
            self.tick()
        return validation

    def no_slip(self, objects) -> tuple[list[dict], list[dict]]:
        """Knocks on a firm grasp, and the grasp loaded and unloaded, each repeated as the Table III rows are."""
        protocol = self.protocol
        base = self.seed * 100_000
        no_slip, no_slip_repeats = [], []
        for index, (material, mass) in enumerate(objects):
            holding = self.holding_force_n(material, mass)
            n = int(round(2 * protocol.load_unload_s * FS_HZ))
            low, high = (f * holding for f in protocol.load_unload_factors)
            ramp = np.concatenate([np.linspace(low, high, n // 2), np.linspace(high, low, n - n // 2)])
            kinds = [
                (f"knock {d:g} N", protocol.no_slip_grasp_factor * holding, d, protocol.slip_trial_s, k)
                for k, d in enumerate(protocol.no_slip_disturbances_n)
            ]
            kinds.append(("load/unload", ramp, 0.0, n / FS_HZ, LOAD_UNLOAD_SLOT))
            for kind, grasp, disturbance, duration_s, slot in kinds:
                # Each no-slip trial is repeated as the Table III rows are, each repeat with its own seed.
                first = 10 * index + slot
                repeat_seeds = [base + 50_000 + first * REPEAT_SEED_STRIDE + r for r in range(protocol.repeats_run)]
                for r, trial_seed in enumerate([base + 30_000 + first, *repeat_seeds]):
                    row = self.trial(material, mass, grasp, disturbance, trial_seed, duration_s=duration_s)
                    row["kind"] = kind
                    (no_slip if r == 0 else no_slip_repeats).append(row)
                    self.tick()
        return no_slip, no_slip_repeats
