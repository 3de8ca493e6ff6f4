"""Scripted trials, independent of RL: grasp a cup, knock it, record the 1 kHz streams.

``simulate_trial`` is what the paper experiments and users' scripts call.  The names of
the record's fields are a stable interface: other tools depend on them.
"""

from __future__ import annotations

import csv
import functools
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from envs.disturbances import DEFAULT_STRIKER_HIT, Impulse, SlipOnsetTracker, striker_force_per_sample, validate_impulse
from envs.fsr import FSR402, FSRParameters
from envs.cups import CupParameters, equivalent_stiffness_from_axial
from envs.hand_model import SLIP_ONSET_DISTANCE_M, HandParameters, HandSimulator
from envs.layout import SAMPLE_PERIOD_S

MAX_DURATION_S = 60.0
GRASP_FORCE_RANGE_N = (0.05, 30.0)


@dataclass
class TrialRecord:
    """One trial's 1 kHz streams (index k is the sample ending at ``time_s[k]``) and outcome."""

    time_s: np.ndarray  # sample times (s), first sample at 1 ms
    fsr_n: np.ndarray  # FSR reading as the rig logs it (N)
    true_force_n: np.ndarray  # true load along the thumb FSR's (tilted) axis (N)
    slip_velocity_m_s: np.ndarray  # cup's vertical sliding velocity past the thumb pad (m/s), < 0 down
    object_drop_m: np.ndarray  # how far the cup has moved down since the grasp settled (m)
    commanded_force_n: np.ndarray  # grasp force asked of the motor (N)
    thumb_position_m: np.ndarray  # thumb travel at the pad, the hand's angle sensor (m)
    impulse_time_s: float | None  # start of the striker's contact, None without an impulse
    slip_onset_s: float | None  # first ground-truth slip onset, None if the cup never slipped
    slip_onsets_s: list[float]  # every slip onset
    dropped: bool
    crushed: bool
    params: dict = field(default_factory=dict)  # everything the trial was run with

    @property
    def fs_hz(self) -> float:
        return 1.0 / SAMPLE_PERIOD_S

    def to_csv(self, path: str | Path) -> Path:
        """Write the streams as CSV (``time_s, fsr_n, true_force_n, ...``), readable by ``features``."""
        path = Path(path)
        columns = ("time_s", "fsr_n", "true_force_n", "slip_velocity_m_s", "object_drop_m", "commanded_force_n", "thumb_position_m")
        with path.open("w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(columns)
            for row in zip(*(getattr(self, c) for c in columns)):
                writer.writerow(f"{v:.9g}" for v in row)
        return path


def shared_simulator(hand: HandParameters | None = None) -> HandSimulator:
    """One simulator per process and set of hand parameters: building the model costs time."""
    return _simulator(hand or HandParameters())


@functools.cache
def _simulator(hand: HandParameters) -> HandSimulator:
    return HandSimulator(hand=hand)


def simulate_trial(
    material: str,
    mass_kg: float,
    grasp_force_n: float | np.ndarray,
    impulse_n: float,
    *,
    duration_s: float = 1.0,
    seed: int = 0,
    noise: bool = True,
    impulse_time_s: float = 0.2,
    impulse_duration_s: float | None = None,
    fsr: FSRParameters | None = None,
    cup_overrides: dict | None = None,
    striker_hit: str = DEFAULT_STRIKER_HIT,
    hand: HandParameters | None = None,
) -> TrialRecord:
    """Grasp a cup at ``grasp_force_n``, strike it once with ``impulse_n``, record ``duration_s``.

    material: "metal", "plastic" or "paper" (stiffness k_e and friction from ``MATERIALS``).
    mass_kg: the cup's mass (kg).
    grasp_force_n: grasp force asked of the hand (N); a scalar, or one value per sample
        (length ``round(duration_s*1000)``) for loading/unloading profiles.  The grasp
        settles at the first value before t = 0.
    impulse_n: the striker's peak force (N, 0-20); 0 for no strike.
    duration_s: recorded time after the grasp has settled (s).
    seed: seeds the trial: the wall's roughness under the pads, then the sensor noise.
    noise: False gives a noise-free (but still quantised) FSR.
    impulse_time_s: when the strike starts (s).
    impulse_duration_s: the striker's contact time (s); default the cup material's
        ``striker_contact_s`` (a stiff rim gives a short hit: metal 2.75 ms, plastic 5.5 ms,
        paper 7.5 ms).
    fsr: sensor parameters; default ``FSRParameters()``.
    cup_overrides: fields of ``CupParameters`` to change (e.g. ``{"taper_deg": 4.0}``).
    striker_hit: where the striker comes down on the cup's top: ``"axis"``, ``"rim_thumb"`` or
        ``"rim_fingers"`` (``envs.disturbances.STRIKER_HIT_SIDES``); off the axis the hit turns the cup.
    hand: the hand's physical parameters (``HandParameters``); default the shipped ones.
    """
    if not (math.isfinite(duration_s) and SAMPLE_PERIOD_S * 16 <= duration_s <= MAX_DURATION_S):
        raise ValueError(f"duration_s must be in [0.016, {MAX_DURATION_S}] s, got {duration_s!r}")
    n = int(round(duration_s / SAMPLE_PERIOD_S))
    command = _grasp_profile(grasp_force_n, n)
    cup = CupParameters.from_material(material, mass_kg, **(cup_overrides or {}))
    if impulse_duration_s is None:
        impulse_duration_s = cup.striker_contact_s
    validate_impulse(impulse_n, impulse_duration_s)
    if impulse_n > 0 and not (0.0 <= impulse_time_s < duration_s):
        raise ValueError(f"impulse_time_s must be in [0, duration_s={duration_s}) s, got {impulse_time_s!r}")
    rng = np.random.default_rng(seed)  # the wall's roughness, then the sensor's noise
    sensor = FSR402(fsr, noise=noise)
    sensor.reset(rng)
    impulse = Impulse(impulse_time_s, impulse_n, impulse_duration_s) if impulse_n > 0 else None

    sim = shared_simulator(hand)
    sim.configure(cup)
    sim.set_striker_hit(striker_hit)
    sim.grasp(float(command[0]), rng)
    onsets = SlipOnsetTracker(SLIP_ONSET_DISTANCE_M)
    time_s = np.arange(1, n + 1) * SAMPLE_PERIOD_S
    fsr_n = np.empty(n)
    true_force_n = np.empty(n)
    slip_velocity = np.empty(n)
    drop = np.empty(n)
    thumb = np.empty(n)
    crushed = dropped = False
    striker_n = striker_force_per_sample([impulse] if impulse is not None else [], n, SAMPLE_PERIOD_S)
    for k in range(n):
        t0 = k * SAMPLE_PERIOD_S
        sim.step(float(command[k]), float(striker_n[k]))
        true_force_n[k] = sim.true_force_n
        fsr_n[k] = sensor.read(sim.true_force_n)
        slip_velocity[k] = sim.slide_velocity_m_s
        drop[k] = sim.drop_m
        thumb[k] = sim.thumb_position_m
        onsets.update(sim.slid_m, t0)
        # Python bools: a numpy bool would reach the demo's summary.json as the string "False".
        crushed = crushed or bool(sim.max_pad_normal_force_n > cup.crush_force_n)
        dropped = dropped or bool(sim.dropped)
    params = {
        "material": material, "mass_kg": mass_kg,
        "grasp_force_n": float(command[0]) if np.ndim(grasp_force_n) == 0 else "profile",
        "impulse_n": impulse_n, "impulse_duration_s": impulse_duration_s, "duration_s": duration_s,
        "seed": seed, "noise": noise, "striker_hit": striker_hit,
        "cup": asdict(cup), "fsr": asdict(sensor.params), "holding_force_n": cup.holding_force_n(),
    }
    return TrialRecord(
        time_s=time_s,
        fsr_n=fsr_n,
        true_force_n=true_force_n,
        slip_velocity_m_s=slip_velocity,
        object_drop_m=drop,
        commanded_force_n=np.array(command),
        thumb_position_m=thumb,
        impulse_time_s=impulse_time_s if impulse is not None else None,
        slip_onset_s=onsets.first_onset_s,
        slip_onsets_s=list(onsets.onsets_s),
        dropped=dropped,
        crushed=crushed,
        params=params,
    )


def _grasp_profile(grasp_force_n: float | np.ndarray, n: int) -> np.ndarray:
    """The grasp force asked of the hand on each of ``n`` samples, checked."""
    scalar = np.ndim(grasp_force_n) == 0
    command = np.broadcast_to(np.asarray(grasp_force_n, dtype=float), (n,)) if scalar else np.asarray(grasp_force_n, dtype=float)
    if command.shape != (n,):
        raise ValueError(f"grasp_force_n must be a scalar or have {n} samples (duration_s*1000), got shape {command.shape}")
    low, high = GRASP_FORCE_RANGE_N
    if not (np.all(np.isfinite(command)) and command.min() >= low and command.max() <= high):
        raise ValueError(f"grasp_force_n must be in [{low}, {high}] N, got values in [{command.min()}, {command.max()}]")
    return command


@dataclass(frozen=True)
class SqueezeCalibration:
    """A squeeze test and the equivalent stiffness it implies."""

    axial_stiffness_n_per_m: float  # the squeeze along the grasp axis over the thumb's travel (the FSR's slope over cos(tilt))
    stiffness_n_per_m: float  # the equivalent (vertical, per side) stiffness k_e it implies
    r_squared: float
    record: TrialRecord


def squeeze_calibration(
    material: str,
    mass_kg: float,
    *,
    force_range_n: tuple[float, float] = (1.0, 5.0),
    duration_s: float = 1.0,
    seed: int = 0,
    noise: bool = True,
    cup_overrides: dict | None = None,
    hand: HandParameters | None = None,
) -> SqueezeCalibration:
    """Calibrate k_e of an object by squeezing it, as the weight paper does with the FSR and
    the finger's angle sensor: ramp the grasp force over ``force_range_n``, fit force against
    thumb travel (``features.estimate_stiffness``), and convert the axial stiffness of the
    two sides in series to the equivalent vertical stiffness per side with the hand's pad
    geometry (``cups.equivalent_stiffness_from_axial``).
    """
    from features.stiffness import estimate_stiffness


    low, high = force_range_n
    if not GRASP_FORCE_RANGE_N[0] <= low < high <= GRASP_FORCE_RANGE_N[1]:
        raise ValueError(f"force_range_n must be (low, high) within {GRASP_FORCE_RANGE_N} N with low < high, got {force_range_n!r}")
    n = int(round(duration_s / SAMPLE_PERIOD_S))
    record = simulate_trial(material, mass_kg, np.linspace(low, high, n), 0.0, duration_s=duration_s, seed=seed, noise=noise, cup_overrides=cup_overrides, hand=hand)
    # The first tenth lags the ramp while the thumb gets moving; fit the rest.
    fit = estimate_stiffness(record.fsr_n[n // 10 :], record.thumb_position_m[n // 10 :])
    # The FSR's axis is tilted up from the grasp axis, so it carries cos(tilt) of the squeeze
    # (the friction share it also carries is the weight's, which a squeeze does not change).
    axial = fit.stiffness_n_per_m / math.cos(math.radians((hand or HandParameters()).fsr_tilt_deg))
    taper = record.params["cup"]["taper_deg"]
    return SqueezeCalibration(axial, equivalent_stiffness_from_axial(axial, taper), fit.r_squared, record)
