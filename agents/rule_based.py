"""The papers' rule-based grip controller, as a policy with SB3's ``predict`` signature.

What it does, per policy step, from the observation only (the FSR samples; the motor force
and the thumb's travel for k_e):

1. **Slip reflex (slip paper).** Every new sample goes through a streaming level-1 Haar
   detector (``features.SlipDetector``, threshold 0.01).  When a slip is declared, the
   controller adds the grip-force decline that eq. 7 predicts from the event's largest d1^2,
   ``dF = a1*ln(d1sq_max) + a2``, and raises it while the event's d1^2 keeps growing.  The
   papers leave open what happens after the slip; here the added force is kept for the
   rest of the episode (a reflex that tightens and does not let go), and successive slips
   add up, up to ``max_added_force_n``.  A negative dF (eq. 7 below d1^2 = 0.006) adds
   nothing.
2. **Reference force (weight paper).** After each knock, a streaming FFT weight estimate
   (``features.StreamingMassEstimator``) gives m; an estimate outside ``mass_range_kg``
   is ignored and the previous one kept.  The weight paper proposes the grip that
   holds ``m*g`` by friction at two contacts, ``F_hold = m*g/(2*mu)``; the controller asks
   for ``safety_margin * F_hold`` and adds whatever that exceeds the user's desired force.
   The paper gives no friction coefficient or margin: ``friction_coefficient = 1.0`` and
   ``safety_margin = 1.35`` (people keep 30-40 % above the least holding force) are the
   defaults.  The estimate needs the object's k_e, which the weight paper measures with
   the FSR and the finger's angle sensor by a squeeze.  The controller does the same from
   the observation: the settled grasp's motor force (the squeeze along the grasp axis)
   over the thumb's travel (measured from where the pads meet the cup) is the axial
   stiffness of the two pads in series, turned into k_e with the hand's pad geometry
   (``ProstheticGraspEnv.equivalent_stiffness_n_per_m``, which assumes a straight wall: on a
   6 deg cup its k_e, and so the mass estimate, comes out about 1.6 % low).  The FSR itself
   is not used for this: its axis is tilted up under the cup, so its settled reading also
   carries part of the weight (``envs.hand_model.FSR_TILT_DEG``), which is not
   proportional to the travel.  ``stiffness_n_per_m`` fixes k_e instead.  Before the first knock there
   is no estimate and no reference term.

The action is ``reference term + slip term``, in newtons, clipped to
``[0, max_added_force_n]``: the controller never grips less than the user asks.

It reads the raw ``ProstheticGrasp-v1`` observation (or ``feature_groups=["fsr_window"]``,
the same layout): the FSR history first (``fsr_history_ms`` values, oldest first), then
the desired force, the motor force and the thumb's travel (mm).  Each call consumes the newest ``policy_period_ms`` samples; at an
episode's first call (``episode_start`` true, or after ``reset()``) it consumes the whole
history, the settled grasp.
"""

from __future__ import annotations

import math

import numpy as np

from envs.cups import GRAVITY_M_S2
from envs.prosthetic_grasp_v1 import ProstheticGraspEnv
from features import SLIP_THRESHOLD_D1SQ, SlipDetector, StreamingMassEstimator, predict_grip_decline
from features.observations import DEFAULT_STIFFNESS_N_PER_M  # the plastic cup's: when the grasp gives nothing to calibrate on
from features.slip import PAPER_A1, PAPER_A2
from features.stiffness import stiffness_from_settled_grasp

FS_HZ = 1000.0
DEFAULT_FRICTION = 1.0
DEFAULT_SAFETY_MARGIN = 1.35


class _Channel:
    """One environment's detectors and latched slip compensation."""

    def __init__(self, controller: "RuleBasedController") -> None:
        self.controller = controller
        self.slip = SlipDetector(threshold=controller.slip_threshold, fs_hz=FS_HZ)
        self.mass: StreamingMassEstimator | None = None
        self.reset()

    def reset(self) -> None:
        self.slip.reset()
        self.mass = None  # built at the episode's first step, once k_e is known
        self.fresh = True
        self.settled_n = 0.0  # slip compensation of finished events
        self.event_n = 0.0  # of the event in progress
        self.event_d1sq_max = -1.0  # the event's largest d1^2 that event_n was computed from


class RuleBasedController:
    """The papers' analytic controller (see the module docstring for every choice).

    fsr_history_ms, policy_period_ms: the environment's observation layout and period.
    slip_threshold: d1^2 that declares a slip (N^2).
    a1, a2: eq. 7's coefficients.
    stiffness_n_per_m: k_e for the weight estimate (N/m); None calibrates it per episode
        from the grasp (motor force over thumb travel), as the weight paper's squeeze test.
    mass_method: ``features.MASS_METHODS`` entry; ``paper`` is the published FFT peak.
    friction_coefficient, safety_margin: of the reference force ``margin*m*g/(2*mu)``.
    max_added_force_n: the environment's action bound (N).
    mass_range_kg: estimates outside it are ignored (the hand's rated load; an FFT peak at
        the first bin, a few hertz, would otherwise read as kilograms).
    """

    def __init__(
        self,
        *,
        fsr_history_ms: int = 32,
        policy_period_ms: int = 10,
        slip_threshold: float = SLIP_THRESHOLD_D1SQ,
        a1: float = PAPER_A1,
        a2: float = PAPER_A2,
        stiffness_n_per_m: float | None = None,
        mass_method: str = "paper",
        friction_coefficient: float = DEFAULT_FRICTION,
        safety_margin: float = DEFAULT_SAFETY_MARGIN,
        max_added_force_n: float = 10.0,
        mass_range_kg: tuple[float, float] = (0.02, 2.0),
    ) -> None:
        if not (isinstance(policy_period_ms, int) and isinstance(fsr_history_ms, int) and 1 <= policy_period_ms <= fsr_history_ms):
            raise ValueError(f"need integers 1 <= policy_period_ms <= fsr_history_ms, got {policy_period_ms} and {fsr_history_ms}")
        checked = [("friction_coefficient", friction_coefficient), ("safety_margin", safety_margin), ("max_added_force_n", max_added_force_n)]
        if stiffness_n_per_m is not None:
            checked.append(("stiffness_n_per_m", stiffness_n_per_m))
        for name, value in checked:
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be > 0, got {value!r}")
        self.fsr_history_ms = fsr_history_ms
        self.policy_period_ms = policy_period_ms
        self.slip_threshold = slip_threshold
        self.a1, self.a2 = a1, a2
        self.stiffness_n_per_m = stiffness_n_per_m
        self.mass_method = mass_method
        self.friction_coefficient = friction_coefficient
        self.safety_margin = safety_margin
        self.max_added_force_n = max_added_force_n
        if not (len(mass_range_kg) == 2 and 0 < mass_range_kg[0] < mass_range_kg[1]):
            raise ValueError(f"mass_range_kg must be (low, high) with 0 < low < high, got {mass_range_kg!r}")
        self.mass_range_kg = tuple(mass_range_kg)
        self._channels: list[_Channel] = []

    @classmethod
    def for_env(cls, env, **kwargs) -> "RuleBasedController":
        """A controller matched to ``env``'s observation layout, period and action bound."""
        base = env.unwrapped
        if getattr(base, "action_unit", "N") != "N":
            raise ValueError(f"the rule-based controller commands newtons: make its environment with action_unit='N', got {base.action_unit!r}")
        return cls(fsr_history_ms=base.fsr_history_ms, policy_period_ms=base.policy_period_ms, max_added_force_n=base.max_added_force_n, **kwargs)

    def reset(self) -> None:
        """Forget every episode in progress (call at ``env.reset()`` when not passing ``episode_start``)."""
        for channel in self._channels:
            channel.reset()

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        """SB3's signature: returns ``(actions, state)``; ``state`` is unused and returned as None."""
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        batch = obs[None, :] if single else obs
        if batch.shape[1] < self.fsr_history_ms + 1:
            raise ValueError(f"observation has {batch.shape[1]} entries; this controller reads {self.fsr_history_ms} FSR samples and the desired force")
        while len(self._channels) < len(batch):
            self._channels.append(_Channel(self))
        starts = np.zeros(len(batch), dtype=bool) if episode_start is None else np.asarray(episode_start, dtype=bool).reshape(-1)
        actions = np.empty((len(batch), 1), dtype=np.float32)
        for i, row in enumerate(batch):
            channel = self._channels[i]
            if starts[i]:
                channel.reset()
            actions[i, 0] = self._act(channel, row)
        return (actions[0] if single else actions), None

    def _act(self, channel: _Channel, row: np.ndarray) -> float:
        h, p = self.fsr_history_ms, self.policy_period_ms
        if channel.fresh:
            channel.mass = StreamingMassEstimator(FS_HZ, self._stiffness(row), method=self.mass_method)
        samples = row[:h] if channel.fresh else row[h - p : h]
        channel.fresh = False
        values = samples.tolist()  # Python floats: the streaming updates are scalar code
        slip = channel.slip
        for value in values:  # the slip bookkeeping follows every sample; the mass estimate needs only the block
            if slip.update(value):
                channel.settled_n += channel.event_n
                channel.event_n = 0.0
                channel.event_d1sq_max = -1.0  # a new event: its decline is computed afresh
            if slip.in_event and slip.event_d1sq_max != channel.event_d1sq_max:  # the decline grows only with the event's largest d1^2
                channel.event_d1sq_max = slip.event_d1sq_max
                decline = float(predict_grip_decline(slip.event_d1sq_max, self.a1, self.a2))
                channel.event_n = max(channel.event_n, decline, 0.0)
        channel.mass.update_block(values)
        slip_n = channel.settled_n + channel.event_n
        reference_n = 0.0
        estimate = channel.mass.latest
        low, high = self.mass_range_kg
        if estimate is not None and low <= estimate.mass_kg <= high:
            hold_n = estimate.mass_kg * GRAVITY_M_S2 / (2.0 * self.friction_coefficient)
            reference_n = max(0.0, self.safety_margin * hold_n - float(row[h]))
        return min(self.max_added_force_n, reference_n + slip_n)

    def _stiffness(self, row: np.ndarray) -> float:
        """k_e: fixed, or from the settled grasp's force over the thumb's travel."""
        if self.stiffness_n_per_m is not None:
            return self.stiffness_n_per_m
        h = self.fsr_history_ms
        return stiffness_from_settled_grasp(row[h + 1], row[h + 2], ProstheticGraspEnv.equivalent_stiffness_n_per_m, DEFAULT_STIFFNESS_N_PER_M)
