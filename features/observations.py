"""Feature groups as observations: one list argument picks what the policy sees.

``FeatureObservation`` wraps ``ProstheticGrasp-v1`` (``gym.make(..., feature_groups=[...])``
does it for you).  Each policy step it feeds every new FSR sample of the period, taken from
the environment's own observation, through the streaming estimators, so features come
from the observation alone (the sensor stream, and the motor force and thumb travel for
k_e); only ``true_mass`` reads the simulator (an oracle).

Layout, in this order (groups not chosen are left out; the motor block is always there):

| group | entries | units |
|---|---|---|
| ``fsr_window`` | the FSR history, oldest first (``fsr_history_ms`` values) | N |
| (motor block) | desired force, motor force, thumb position, thumb velocity, previous action | N, N, mm, mm/s, N |
| ``weight_fft`` | has-estimate flag, mass estimate, its natural frequency, its quality; held between impulses | 1, kg, Hz, 1 |
| ``slip_dwt`` | latest d1^2, largest d1^2 of the current or last slip event, slip declared this step, in a slip event | N^2, N^2, 1, 1 |
| ``grip_decline`` | grip-force decline predicted by eq. 7 from that event's largest d1^2 (0 before any slip) | N |
| ``events`` | knock trace, time since the last knock, slip trace, time since the last declared slip (``features.events``: each knock or slip adds 1 to its trace, which decays with tau = 1 s; times capped at 1 s) | 1, s, 1, s |
| ``load`` | the wall's friction on the thumb read off the tilted FSR and the motor force, smoothed over 0.1 s, and its change since the settled grasp (``features.load``: it rises as a pour fills the cup) | N, N |
| ``stiffness`` | log10 of the cup's equivalent stiffness k_e from the settled grasp, as the mass estimate uses it (held for the episode: it tells a soft paper cup from a plastic or metal one) | log10(N/m) |
| ``true_mass`` | the cup's true mass (oracle, for upper-bound ablations) | kg |

With ``["fsr_window"]`` alone the observation equals the unwrapped environment's.  The
mass estimate needs the object's equivalent stiffness k_e.  By default the wrapper
calibrates it at each reset as the weight paper does with a squeeze: the settled grasp's
motor force over the thumb's travel (both in the observation) is the pads' axial stiffness,
which the environment's ``equivalent_stiffness_n_per_m`` turns into k_e with the hand's
pad geometry.  ``stiffness_n_per_m`` fixes k_e instead.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from features.events import EventMemory
from features.load import LoadTracker
from features.slip import SLIP_THRESHOLD_D1SQ, SlipDetector, predict_grip_decline
from features.stiffness import stiffness_from_settled_grasp
from features.streaming import StreamingMassEstimator
from features.weight import MASS_METHODS

FEATURE_GROUPS = ("fsr_window", "weight_fft", "slip_dwt", "grip_decline", "events", "load", "stiffness", "true_mass")
# What the default policy observes: the raw window with the papers' features (no oracle).
DEFAULT_FEATURE_GROUPS = ("fsr_window", "weight_fft", "slip_dwt", "grip_decline")
GROUP_SIZES = {"weight_fft": 4, "slip_dwt": 4, "grip_decline": 1, "events": 4, "load": 2, "stiffness": 1, "true_mass": 1}
N_MOTOR = 5
DEFAULT_STIFFNESS_N_PER_M = 38343.0  # plastic cup, weight paper Table I


def validate_feature_groups(groups) -> tuple[str, ...]:
    if isinstance(groups, str):
        groups = [g for g in groups.split(",") if g]
    groups = tuple(groups)
    unknown = [g for g in groups if g not in FEATURE_GROUPS]
    if unknown or not groups:
        raise ValueError(f"feature_groups must be a non-empty list of {list(FEATURE_GROUPS)}, got {list(groups)}")
    if len(set(groups)) != len(groups):
        raise ValueError(f"feature_groups lists a group twice: {list(groups)}")
    return tuple(g for g in FEATURE_GROUPS if g in groups)  # canonical order


def entry_index(feature_groups, fsr_history_ms: int, group: str) -> int:
    """Where ``group``'s first entry lies in the observation of ``feature_groups`` (the layout
    above); ``group="motor"`` is the motor block, whose first entry is the desired force."""
    groups = validate_feature_groups(feature_groups)
    window = int(fsr_history_ms) if "fsr_window" in groups else 0
    if group == "motor":
        return window
    if group not in groups:
        raise ValueError(f"group {group!r} is not observed in feature_groups={list(groups)}")
    if group == "fsr_window":
        return 0
    before = [g for g in groups if g != "fsr_window" and FEATURE_GROUPS.index(g) < FEATURE_GROUPS.index(group)]
    return window + N_MOTOR + sum(GROUP_SIZES[g] for g in before)


class FeatureObservation(gym.ObservationWrapper):
    """Replace the observation by the chosen feature groups (see the module docstring)."""

    def __init__(
        self,
        env: gym.Env,
        feature_groups=("fsr_window",),
        *,
        stiffness_n_per_m: float | None = None,
        mass_method: str = "interpolated",
        slip_threshold: float = SLIP_THRESHOLD_D1SQ,
    ) -> None:
        super().__init__(env)
        self.feature_groups = validate_feature_groups(feature_groups)
        if mass_method not in MASS_METHODS:
            raise ValueError(f"mass_method must be one of {MASS_METHODS}, got {mass_method!r}")
        if stiffness_n_per_m is not None and not (isinstance(stiffness_n_per_m, (int, float)) and math.isfinite(stiffness_n_per_m) and stiffness_n_per_m > 0):
            raise ValueError(f"stiffness_n_per_m must be > 0 N/m (or None to calibrate from the grasp), got {stiffness_n_per_m!r}")
        base = env.unwrapped
        self.history = int(base.fsr_history_ms)
        self.period = int(base.policy_period_ms)
        fs_hz = 1000.0
        self.slip = SlipDetector(threshold=slip_threshold, fs_hz=fs_hz)
        self.stiffness_n_per_m = stiffness_n_per_m
        self._mass_method = mass_method
        self.mass = StreamingMassEstimator(fs_hz, stiffness_n_per_m or DEFAULT_STIFFNESS_N_PER_M, method=mass_method)
        # The knock and slip memories exist only with their group: nothing else reads them.
        with_events = "events" in self.feature_groups
        self.knocks, self.slips = (EventMemory(fs_hz), EventMemory(fs_hz)) if with_events else (None, None)
        self.load = LoadTracker(fs_hz) if "load" in self.feature_groups else None
        size = N_MOTOR + sum(GROUP_SIZES.get(g, self.history) for g in self.feature_groups)
        self.observation_space = spaces.Box(-np.inf, np.inf, (size,), np.float32)
        self._obs = np.zeros(size, dtype=np.float32)
        # The layout, decided once (the step only fills it in).
        groups = self.feature_groups
        self._with_window = "fsr_window" in groups
        self._with_weight, self._with_slip = "weight_fft" in groups, "slip_dwt" in groups
        self._with_decline, self._with_true_mass = "grip_decline" in groups, "true_mass" in groups
        self._with_events = with_events
        self._with_stiffness = "stiffness" in groups
        self._extra_start = (self.history if self._with_window else 0) + N_MOTOR
        self._decline_for_d1sq, self._decline_n = 0.0, 0.0
        self._slip_this_step = False

    def reset(self, **kwargs):
        self.slip.reset()
        if self._with_events:
            self.knocks.reset()
            self.slips.reset()
        if self.load is not None:
            self.load.reset()
        obs, info = self.env.reset(**kwargs)
        self.mass = StreamingMassEstimator(1000.0, self._calibrated_stiffness(obs), method=self._mass_method)
        # The settled grasp the environment has been logging: warm the estimators up on it.
        self._consume(obs[: self.history], float(obs[self.history + 1]))
        return self.observation(obs), info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        n = int(info.get("samples", self.period))  # a step that ends the episode may be shorter
        self._consume(obs[self.history - n : self.history], float(obs[self.history + 1]))
        return self.observation(obs), reward, terminated, truncated, info

    def _calibrated_stiffness(self, obs: np.ndarray) -> float:
        """k_e for this episode: fixed, or from the settled grasp (force over thumb travel)."""
        if self.stiffness_n_per_m is not None:
            return float(self.stiffness_n_per_m)
        convert = getattr(self.env.unwrapped, "equivalent_stiffness_n_per_m", None)
        return stiffness_from_settled_grasp(obs[self.history + 1], obs[self.history + 2], convert, DEFAULT_STIFFNESS_N_PER_M)

    def _consume(self, samples: np.ndarray, motor_force_n: float) -> None:
        values = samples.tolist()  # Python floats: the streaming updates are scalar code
        self._slip_this_step = self.slip.update_block(values) > 0
        self.mass.update_block(values)
        if self._with_events:
            self.knocks.update_block(len(values), self.mass.onsets_in_block)
            self.slips.update_block(len(values), self.slip.declared_positions)
        if self.load is not None:
            # One period at most: a step's block is one, and at reset the settled grasp's last
            # period sets the load's starting point.
            self.load.update_block(values[-self.period :], motor_force_n)

    def observation(self, obs: np.ndarray) -> np.ndarray:
        out = self._obs
        h = self.history
        # The FSR window and the motor entries are contiguous in the raw observation.
        if self._with_window:
            out[: h + N_MOTOR] = obs[: h + N_MOTOR]
        else:
            out[:N_MOTOR] = obs[h : h + N_MOTOR]
        if self._extra_start < len(out):
            out[self._extra_start :] = self._scalar_features()  # one assignment for all of them
        return out.copy()

    def _scalar_features(self) -> list[float]:
        extra: list[float] = []
        if self._with_weight:
            est = self.mass.latest
            if est is None or not math.isfinite(est.mass_kg):
                extra += (0.0, 0.0, 0.0, 0.0)
            else:
                extra += (1.0, est.mass_kg, est.frequency_hz, est.quality)
        slip = self.slip
        if self._with_slip:
            extra += (slip.d1sq, slip.event_d1sq_max, float(self._slip_this_step), float(slip.in_event))
        if self._with_decline:
            d1max = slip.event_d1sq_max
            if d1max != self._decline_for_d1sq:  # it changes only during a slip event
                self._decline_for_d1sq = d1max
                self._decline_n = max(0.0, predict_grip_decline(d1max)) if d1max > 0 else 0.0
            extra.append(self._decline_n)
        if self._with_events:
            extra += (self.knocks.trace, self.knocks.since_s, self.slips.trace, self.slips.since_s)
        if self.load is not None:
            extra += (self.load.load_n, self.load.change_n)
        if self._with_stiffness:
            extra.append(math.log10(self.mass.stiffness_n_per_m))  # the k_e this episode's mass estimate uses
        if self._with_true_mass:
            extra.append(self.env.unwrapped.sim.cup_mass_kg)
        return extra
