"""``ProstheticGrasp-v1``: hold a cup with a single-DOF prosthetic hand while it is knocked and filled."""

from __future__ import annotations

import math

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from envs.disturbances import (
    DEFAULT_STRIKER_HIT,
    STRIKER_HIT_SIDES,
    DEFAULT_IMPULSE_DURATION_S,
    STRIKER_MAX_FORCE_N,
    Impulse,
    Pour,
    SlipOnsetTracker,
    sample_midpoint_s,
    striker_force_per_sample,
    validate_impulse,
)
from envs import layout as L
from envs.fsr import FSR402
from envs.cups import equivalent_stiffness_from_axial
from envs.hand_model import SLIP_ONSET_DISTANCE_M, HandSimulator
from envs.layout import SAMPLE_PERIOD_S
from envs.scenarios import Scenario, get_scenario_set

MIN_COMMAND_N = 0.05  # the motor is never asked to open the hand: it would drop the cup
ACTION_UNITS = ("N", "desired")
# With action_unit="desired": the action's range in multiples of the desired force, from -1
# (the least command) to 4 (five times the user's force: room for a pour that quadruples a
# light cup's mass, with a 2x margin over it).
DESIRED_ACTION_RANGE = (-1.0, 4.0)
N_MOTOR_OBS = 5  # observation entries after the FSR history


def saturating_cost(value: float, scale: float) -> float:
    """Bounded cost in [0, 1): 0 at 0, 1/2 at ``scale``, approaching 1 for large ``value``."""
    value = max(0.0, value)
    return value / (value + scale)


class ProstheticGraspEnv(gym.Env):
    r"""
    ## Description

    A single-DOF, three-fingered prosthetic hand (thumb against two fingers, one DC motor)
    holds a cup (its wall tapered or straight at the pads: see ``scenario``).  The user's EMG decoder asks for a grasp force $F_d$; the policy
    adds a force on top of it to keep the cup from slipping when a striker knocks it on
    the rim or liquid is poured in, without squeezing harder than the load needs.  The
    hand's only touch sense is an FSR 402 on the thumb pad, sampled at 1 kHz.  The
    physics (pad compliance, rate-and-state friction over a rough wall, the motor) is in
    :mod:`envs.hand_model` and :mod:`envs.interface`.

    ## Action Space

    ``Box(-max_added_force_n, max_added_force_n, (1,), float32)``: the added grasp force
    (N).  The motor is asked for $\max(F_d + a, 0.05)$ N, held for the whole policy
    period.  With ``action_unit="desired"`` the action is the added force in multiples of
    $F_d$, ``Box(-1, 4, (1,), float32)``: the added force is $a F_d$ (then limited to
    ``max_added_force_n``), so a policy's grip scales with the user's, which scales with the
    cup's weight.  Actions outside the box are clipped to it.  An action is a real number or a
    1-element real array; NaN, infinity, strings, bools, complex numbers and other shapes
    raise ``ValueError``.

    ## Observation Space

    ``Box(-inf, inf, (fsr_history_ms + 5,), float32)``:

    | index | observation | unit |
    |---|---|---|
    | 0 .. H-1 | FSR readings of the last H = ``fsr_history_ms`` samples, oldest first | N |
    | H | desired grasp force $F_d$ (the EMG command) | N |
    | H+1 | motor force on the thumb | N |
    | H+2 | thumb position (the hand's angle sensor, as travel at the pad) | mm |
    | H+3 | thumb velocity | mm/s |
    | H+4 | the previous added force (the action after clipping, in N whatever ``action_unit``) | N |

    Every sample of a policy period is in the history (``fsr_history_ms`` must be at least
    ``policy_period_ms``).  Nothing here is ground truth; that is in ``info``.

    ## Rewards

    Per policy step, ``reward = sum of info["reward_<term>"]``; the terms rank what a
    prosthesis user cares about: the cup kept first, then a gentle and smooth grip.

    | term | value | bound per step |
    |---|---|---|
    | ``hold`` | ``+hold_reward`` while the cup is held | |
    | ``slip`` | ``-slip_weight * s/(s + slip_scale_mm)``, s = distance slid this step (mm) | ``slip_weight`` |
    | ``excess`` | ``-excess_force_weight * x/(x + 1)``, x = (grip - ``safety_band`` * holding force)/holding force, grip above the band (grip: the thumb's squeeze, averaged over the step) | ``excess_force_weight`` |
    | ``smooth`` | ``-smooth_weight * c/(c + smooth_scale_n)``, c = change of the added force since the last step (N) | ``smooth_weight`` |
    | ``effort`` | ``-effort_weight * (a/max_added_force_n)^2`` | ``effort_weight`` |
    | ``drop`` | ``-(hold_reward * steps left + drop_penalty)`` on the step the cup is dropped | |
    | ``crush`` | ``-(hold_reward * steps left + crush_penalty)`` on the step the cup is crushed (a step that drops it too is charged as a drop) | |

    The holding force is the least grasp force that holds the cup's current mass at its
    static friction (``CupParameters.holding_force_n``).  Grip up to ``safety_band`` times
    it is free: people keep 30-40 % above the least holding force (Johansson & Westling
    1984), and a policy should not be paid to give that margin up.

    A lost cup outweighs anything a policy could save by gripping less.  ``drop_penalty``
    and ``crush_penalty`` default to a whole episode's worth, ``episode steps * (hold_reward
    + slip_weight + excess_force_weight + smooth_weight + effort_weight)``: the most holding
    can earn plus the most the four costs can take.  A loss also forfeits the hold reward of
    the steps left, charged at once so that a discounted return sees it.  So of two episodes
    over the same steps, the one that keeps the cup scores more, whenever the other loses it
    (``tests/test_reward_ranking.py`` checks the bound by hand and on paired episodes).  The
    weights are set so that the mean return ranks policies as a user would (measured in
    ``results/eval_default``): the papers' controller, which keeps more cups, above the zero
    policy, though it grips about twice as hard.

    ## Starting State

    A cup is drawn from the ``scenario`` set with a fresh roughness of its wall under each pad
    (drawn from ``np_random``), grasped at $F_d$, handed over and settled (0.15 s, not part
    of the episode).  Impulses, which come down at ``striker_hit``, and a pour are scheduled
    at random.

    ## Episode End

    Terminates when the cup is dropped (fallen 20 mm through the grasp) or
    crushed (a pad's normal force beyond the material's crush force).  Truncates through
    ``TimeLimit`` after ``episode_duration_s``.  A ``step`` after the episode ended (lost
    cup or time up) raises ``RuntimeError``: call ``reset``.

    ## Information

    ``true_mass_kg``, ``material``, ``stiffness_n_per_m``, ``desired_force_n``,
    ``holding_force_n``, ``true_force_n`` (the load along the FSR's axis, tilted 15 deg up from
    the grasp axis: what the sensor reads before its own errors), ``grip_force_n`` (the
    thumb's squeeze along the grasp axis, which the reward and the evaluator call the
    grip), ``normal_force_n``
    (thumb pad normal force), ``motor_force_n``, ``added_force_n`` (the added force of the clipped action, N),
    ``samples`` (sensor samples simulated this step), ``slip_velocity_m_s``, ``slip_distance_m`` (total),
    ``slip_onset_s`` (first, or None), ``slip_onsets_s``, ``disturbance_events`` (started
    this step), ``dropped``, ``crushed``, ``time_s``, and the ``reward_<term>`` values.
    ``reset`` returns the scenario and the whole disturbance schedule.

    ## Arguments

    | argument | default | unit | meaning |
    |---|---|---|---|
    | ``scenario`` | ``"train"`` | | scenario set: ``paper``, ``train``, ``val``, ``heldout`` or ``stress`` (``envs.scenarios``) |
    | ``policy_period_ms`` | 10 | ms | sensor samples per policy step (1 works) |
    | ``episode_duration_s`` | 2.0 | s | episode length |
    | ``fsr_history_ms`` | 32 | ms | FSR samples in the observation |
    | ``max_added_force_n`` | 10.0 | N | action bound |
    | ``sensor_noise`` | True | | FSR noise on |
    | ``impulse_rate_hz`` | None | 1/s | mean rate of striker hits; None: the scenario set's (1.5; ``stress`` 3.0) |
    | ``impulse_force_range_n`` | None | N | range of the hits' peak forces (within 0-20); None: the set's ((0.5, 12); ``stress`` (4, 18)) |
    | ``impulse_duration_s`` | 0.005 | s | the striker's contact time on every cup; None takes each cup's ``striker_contact_s``, the calibrated one ``simulate_trial`` uses (the shipped policy was trained with 0.005) |
    | ``pour_probability`` | None | | chance that liquid is poured in during an episode; None: the set's (0.5; ``stress`` 0.8) |
    | ``pour_rate_range_kg_s`` | None | kg/s | range of pour rates; None: the set's ((0.1, 0.5); ``stress`` (0.5, 1.0)) |
    | ``pour_duration_range_s`` | None | s | range of pour durations; None: the set's ((0.2, 0.8); ``stress`` (0.15, 0.35)) |
    | ``hold_reward`` | 1.0 | | per-step reward while held |
    | ``slip_weight`` | 1.0 | | weight of the slip cost |
    | ``slip_scale_mm`` | 0.1 | mm | slip distance at which the slip cost is half its weight |
    | ``excess_force_weight`` | 0.25 | | weight of the excess-grip cost |
    | ``safety_band`` | 1.4 | | grip up to this many times the holding force costs nothing (1-3) |
    | ``smooth_weight`` | 0.5 | | weight of the cost on changing the added force |
    | ``smooth_scale_n`` | 0.5 | N | change of the added force at which the smoothness cost is half its weight |
    | ``effort_weight`` | 0.05 | | weight of the effort cost |
    | ``drop_penalty`` | None | | fixed cost of a drop, on top of the steps left; None: a whole episode's worth (see Rewards) |
    | ``crush_penalty`` | None | | fixed cost of a crush, likewise |
    | ``render_mode`` | None | | ``"rgb_array"`` renders headless (``MUJOCO_GL=egl``) |
    | ``width``, ``height`` | 480, 360 | px | render size |
    | ``action_unit`` | ``"N"`` | | ``"N"``: the action is the added force in N; ``"desired"``: in multiples of the desired force $F_d$ (see Action Space) |
    | ``striker_hit`` | ``"rim_fingers"`` | | where the striker comes down on the cup's top: ``"axis"``, ``"rim_thumb"`` or ``"rim_fingers"``; off the axis a hit turns the cup in the grasp |
    | ``feature_groups`` | None | | ``gym.make`` only: ``features.FEATURE_GROUPS`` to observe instead of the raw observation (a list or a comma-separated string), through ``features.FeatureObservation`` |
    | ``feature_options`` | None | | ``gym.make`` only, with ``feature_groups``: keyword arguments of ``features.FeatureObservation`` (``stiffness_n_per_m``, ``mass_method``, ``slip_threshold``) |

    The default disturbances are strong enough that a grasp at the user's force slides and
    sometimes drops (knocks to 12 N, pours to 0.5 kg/s), so policies can be told apart.

    Why 10 ms by default: the motor's mechanical time constant is about 6 ms, so faster
    decisions barely change the force; the human slip reflex takes 60-90 ms, so 10 ms
    leaves 6-9 decisions to beat it; and SB3 trains at 1-2 k steps/s on two cores, so an
    episode of 200 decisions keeps training runs in minutes.

    ## Version History

    * v1: rate-and-state friction (Dieterich-Ruina, aging law) with a random roughness of the
      wall drawn per episode, in place of v0's Stribeck friction over a periodic wall texture,
      whose slip signal depended on where the pads came to rest on it; the striker hits the
      rim (``striker_hit``), so a knock carries a moment; ``texture_phase`` is gone.
      ``gym.make("ProstheticGrasp-v0")`` says so.  Its reward ranks the cup first (issue 19,
      before v1 was released as prosgrasp 0.2.0): a loss costs the steps left plus a whole
      episode's worth (``drop_penalty``, ``crush_penalty`` default to None) in place of a fixed
      50; grip up to ``safety_band`` times the holding force is free and ``excess_force_weight``
      is 0.25 (was 0.5); a new ``smooth`` term charges for changing the added force; the disturbance kwargs default to
      the scenario set's (``stress`` knocks and pours harder).  From prosgrasp 0.3 it is
      registered as ``prosgrasp/ProstheticGrasp-v1`` (the bare id fails in one line naming
      it); the dynamics and rewards are unchanged.  prosgrasp 0.4 adds ``action_unit``
      (default ``"N"``, the action as before).
    * v0: initial release (knocks 0.5-12 N, pours 0.1-0.5 kg/s with probability 0.5);
      ``texture_phase`` added later, its default the placement every episode had before.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 100}

    def __init__(
        self,
        scenario: str = "train",
        policy_period_ms: int = 10,
        episode_duration_s: float = 2.0,
        fsr_history_ms: int = 32,
        max_added_force_n: float = 10.0,
        sensor_noise: bool = True,
        impulse_rate_hz: float | None = None,
        impulse_force_range_n: tuple[float, float] | None = None,
        impulse_duration_s: float | None = DEFAULT_IMPULSE_DURATION_S,
        pour_probability: float | None = None,
        pour_rate_range_kg_s: tuple[float, float] | None = None,
        pour_duration_range_s: tuple[float, float] | None = None,
        hold_reward: float = 1.0,
        slip_weight: float = 1.0,
        slip_scale_mm: float = 0.1,
        excess_force_weight: float = 0.25,
        safety_band: float = 1.4,
        smooth_weight: float = 0.5,
        smooth_scale_n: float = 0.5,
        effort_weight: float = 0.05,
        drop_penalty: float | None = None,
        crush_penalty: float | None = None,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 360,
        striker_hit: str = DEFAULT_STRIKER_HIT,
        action_unit: str = "N",
    ) -> None:
        self.scenario_set = get_scenario_set(scenario)
        # The disturbances not given are the scenario set's (see envs.scenarios).
        sset = self.scenario_set
        impulse_rate_hz = sset.impulse_rate_hz if impulse_rate_hz is None else impulse_rate_hz
        impulse_force_range_n = sset.impulse_force_range_n if impulse_force_range_n is None else impulse_force_range_n
        pour_probability = sset.pour_probability if pour_probability is None else pour_probability
        pour_rate_range_kg_s = sset.pour_rate_range_kg_s if pour_rate_range_kg_s is None else pour_rate_range_kg_s
        pour_duration_range_s = sset.pour_duration_range_s if pour_duration_range_s is None else pour_duration_range_s
        _check_int("policy_period_ms", policy_period_ms, 1, 1000)
        _check_int("fsr_history_ms", fsr_history_ms, policy_period_ms, 4096, "(at least policy_period_ms)")
        _check_number("episode_duration_s", episode_duration_s, policy_period_ms * SAMPLE_PERIOD_S, 600.0, "s")
        _check_number("max_added_force_n", max_added_force_n, 0.01, 30.0, "N")
        if not isinstance(sensor_noise, (bool, np.bool_)):  # "false" would be truthy
            raise ValueError(f"sensor_noise must be True or False, got {sensor_noise!r}")
        _check_interval("impulse_force_range_n", impulse_force_range_n, 0.0, STRIKER_MAX_FORCE_N, "N")
        # None: each episode's cup brings its own contact time, which CupParameters checks.
        validate_impulse(impulse_force_range_n[1], DEFAULT_IMPULSE_DURATION_S if impulse_duration_s is None else impulse_duration_s, "impulse_force_range_n")
        if action_unit not in ACTION_UNITS:
            raise ValueError(f"action_unit must be one of {list(ACTION_UNITS)}, got {action_unit!r}")
        if striker_hit not in STRIKER_HIT_SIDES:
            raise ValueError(f"striker_hit must be one of {sorted(STRIKER_HIT_SIDES)}, got {striker_hit!r}")
        _check_number("impulse_rate_hz", impulse_rate_hz, 0.0, 50.0, "1/s")
        _check_number("pour_probability", pour_probability, 0.0, 1.0, "")
        _check_interval("pour_rate_range_kg_s", pour_rate_range_kg_s, 0.0, 2.0, "kg/s")
        _check_interval("pour_duration_range_s", pour_duration_range_s, 0.0, 600.0, "s")
        weights = {"hold_reward": hold_reward, "slip_weight": slip_weight, "excess_force_weight": excess_force_weight}
        weights.update(smooth_weight=smooth_weight, effort_weight=effort_weight)
        weights.update({k: v for k, v in (("drop_penalty", drop_penalty), ("crush_penalty", crush_penalty)) if v is not None})
        for name, value in weights.items():
            _check_number(name, value, 0.0, 1e6, "")
        _check_number("slip_scale_mm", slip_scale_mm, 1e-6, 1e3, "mm")
        _check_number("safety_band", safety_band, 1.0, 3.0, "(times the holding force)")
        _check_number("smooth_scale_n", smooth_scale_n, 1e-6, 1e3, "N")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        _check_int("width", width, 16, 4096)
        _check_int("height", height, 16, 4096)

        self.policy_period_ms = int(policy_period_ms)
        self.dt = self.policy_period_ms * SAMPLE_PERIOD_S
        self.episode_duration_s = float(episode_duration_s)
        self.fsr_history_ms = int(fsr_history_ms)
        self.max_added_force_n = float(max_added_force_n)
        self.sensor_noise = bool(sensor_noise)
        self.impulse_rate_hz = float(impulse_rate_hz)
        self.impulse_force_range_n = tuple(float(v) for v in impulse_force_range_n)
        self.impulse_duration_s = None if impulse_duration_s is None else float(impulse_duration_s)
        self.striker_hit = striker_hit
        self.pour_probability = float(pour_probability)
        self.pour_rate_range_kg_s = tuple(float(v) for v in pour_rate_range_kg_s)
        self.pour_duration_range_s = tuple(float(v) for v in pour_duration_range_s)
        self.hold_reward = float(hold_reward)
        self.slip_weight = float(slip_weight)
        self.slip_scale_mm = float(slip_scale_mm)
        self.excess_force_weight = float(excess_force_weight)
        self.safety_band = float(safety_band)
        self.smooth_weight = float(smooth_weight)
        self.smooth_scale_n = float(smooth_scale_n)
        self.effort_weight = float(effort_weight)
        self.episode_steps = int(round(self.episode_duration_s / self.dt))
        # A whole episode: the most holding can earn and the most the costs can take (each
        # per-step cost is below its weight).
        an_episode = self.episode_steps * (self.hold_reward + self.slip_weight + self.excess_force_weight + self.smooth_weight + self.effort_weight)
        self.drop_penalty = an_episode if drop_penalty is None else float(drop_penalty)
        self.crush_penalty = an_episode if crush_penalty is None else float(crush_penalty)
        self.render_mode = render_mode
        self.width, self.height = int(width), int(height)
        self.metadata = {**self.metadata, "render_fps": int(round(1000 / self.policy_period_ms))}

        self.sim = HandSimulator()
        self.model = self.sim.model
        self.data = self.sim.data
        self.frame_skip = self.sim.frame_skip * self.policy_period_ms  # physics steps per env step
        self.fsr = FSR402(noise=self.sensor_noise)
        self._onsets = SlipOnsetTracker(SLIP_ONSET_DISTANCE_M)
        self.action_unit = action_unit
        if action_unit == "N":
            self.action_space = spaces.Box(-self.max_added_force_n, self.max_added_force_n, (1,), np.float32)
        else:
            self.action_space = spaces.Box(*DESIRED_ACTION_RANGE, (1,), np.float32)
        n_obs = self.fsr_history_ms + N_MOTOR_OBS
        self.observation_space = spaces.Box(-np.inf, np.inf, (n_obs,), np.float32)
        # FSR history as a doubled ring buffer: each sample is written twice so the window
        # is always one contiguous slice.
        self._history = np.zeros(2 * self.fsr_history_ms)
        self._history_pos = np.zeros(1, dtype=np.int64)  # the ring buffer's write position
        self._obs = np.zeros(n_obs, dtype=np.float32)
        self._renderer: mujoco.Renderer | None = None
        self.scenario: Scenario | None = None
        self._impulses: list[Impulse] = []
        self._pour: Pour | None = None
        self._last_action_n = 0.0
        self._holding_for_mass_kg = math.nan  # holding force cache (see step)
        self._holding_n = 0.0
        self._dropped = self._crushed = False
        self._steps_done = self.episode_steps  # no episode until reset()

    # -- gymnasium API ------------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        rng = self.np_random
        self.scenario = self.scenario_set.sample(rng)
        self._schedule_disturbances(rng)
        self.sim.configure(self.scenario.cup)
        self.sim.set_striker_hit(self.striker_hit)
        self.sim.grasp(self.scenario.desired_force_n, rng)
        self.fsr.reset(rng, self.scenario.fsr)
        self._onsets.reset()
        self._last_action_n = 0.0
        self._steps_done = 0
        self._holding_for_mass_kg = math.nan
        self._dropped = self._crushed = False
        self._history_pos[0] = 0
        # The grasp is static by now; the sensor has been logging it for a while (the
        # window is written twice: see _history).
        readings = [self.fsr.read(self.sim.true_force_n) for _ in range(self.fsr_history_ms)]
        self._history[: self.fsr_history_ms] = readings
        self._history[self.fsr_history_ms :] = readings
        info = self._scenario_info(self.sim.cup_mass_kg)
        info["disturbances"] = [imp.as_event() for imp in self._impulses] + ([self._pour.as_event()] if self._pour else [])
        return self._get_obs(), info

    def step(self, action):
        if self._dropped or self._crushed or self._steps_done >= self.episode_steps:
            raise RuntimeError("step() after the episode ended (the cup was lost or the episode's time is up): call reset() first")
        added_n = self._validated_action(action)
        command_n = max(MIN_COMMAND_N, self.scenario.desired_force_n + added_n)
        sim = self.sim
        first = self._sample_index
        out = sim.period_out
        out[:] = 0.0
        # The whole period in one call; Python only draws the sensor's noise.
        args = (command_n, self._schedule, self._pour_speed_m_s, first, self.policy_period_ms, self.fsr, self._history, self._history_pos, self._onsets)
        while sim.run_period(*args) == L.PERIOD_NEED_NOISE:
            self.fsr.refill_noise()
        totals = out.tolist()  # Python floats from here on: cheaper scalar arithmetic
        samples = int(totals[L.OUTP_SAMPLES])
        self._sample_index = first + samples
        self._dropped = totals[L.OUTP_DROPPED] != 0.0
        self._crushed = totals[L.OUTP_CRUSHED] != 0.0
        events: list[dict] = []
        schedule, end = self._event_schedule, min(first + samples, len(self._schedule))  # an event past the schedule never happens
        while self._next_event < len(schedule) and schedule[self._next_event][0] < end:
            events.append(schedule[self._next_event][1])
            self._next_event += 1
        change_n = added_n - self._last_action_n
        self._last_action_n = added_n
        self._steps_done += 1
        mass_kg = sim.cup_mass_kg
        if mass_kg != self._holding_for_mass_kg:  # it changes only while liquid is poured in
            self._holding_for_mass_kg = mass_kg
            self._holding_n = self.scenario.cup.holding_force_n(mass_kg)
        holding_n = self._holding_n
        steps_left = self.episode_steps - self._steps_done  # >= 0: a step past the end raised above
        reward, reward_info = self._get_rew(totals[L.OUTP_SLID_SUM], totals[L.OUTP_GRIP_SUM] / samples, holding_n, added_n, change_n, steps_left)
        terminated = self._dropped or self._crushed
        info = {
            **self._scenario_info(mass_kg),
            **reward_info,
            "holding_force_n": holding_n,
            "true_force_n": sim.true_force_n,
            "grip_force_n": sim.grip_force_n,
            "normal_force_n": sim.normal_force_n,
            "motor_force_n": sim.motor_force_n,
            "added_force_n": added_n,
            "samples": samples,
            "slip_velocity_m_s": sim.slide_velocity_m_s,
            "slip_distance_m": sim.slid_total_m,
            "slip_onset_s": self._onsets.first_onset_s,
            "slip_onsets_s": list(self._onsets.onsets_s),
            "disturbance_events": events,
            "dropped": self._dropped,
            "crushed": self._crushed,
            "time_s": sim.time_s,
        }
        return self._get_obs(), reward, terminated, False, info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.model, self.height, self.width)
        self.sim.sync_visuals()
        mujoco.mj_forward(self.model, self.data)
        self._renderer.update_scene(self.data, camera="side")
        return self._renderer.render()

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    @property
    def fsr_history_n(self) -> np.ndarray:
        """The last ``fsr_history_ms`` FSR readings (N), oldest first, as in the observation;
        a read-only view, valid until the next step."""
        h, i = self.fsr_history_ms, int(self._history_pos[0])
        view = self._history[i : i + h]
        view.flags.writeable = False
        return view

    @staticmethod
    def equivalent_stiffness_n_per_m(axial_stiffness_n_per_m: float) -> float:
        """The hand's squeeze calibration: k_e from the pads' axial stiffness (the motor's
        force along the grasp axis over thumb travel), with the hand's pad geometry and a
        straight wall (the hand cannot see the cup's taper).  The motor's force has no tilt (unlike the FSR's axis)."""
        return equivalent_stiffness_from_axial(axial_stiffness_n_per_m)

    # -- pieces -------------------------------------------------------------------------

    def _get_obs(self) -> np.ndarray:
        h = self.fsr_history_ms
        i = int(self._history_pos[0])
        obs = self._obs
        obs[:h] = self._history[i : i + h]
        sim = self.sim
        obs[h:] = (self.scenario.desired_force_n, sim.motor_force_n, sim.thumb_position_m * 1e3, sim.thumb_velocity_m_s * 1e3, self._last_action_n)
        return obs.copy()

    def _get_rew(self, slid_m: float, grip_n: float, holding_n: float, added_n: float, change_n: float, steps_left: int) -> tuple[float, dict]:
        held = not (self._dropped or self._crushed)
        band_n = self.safety_band * holding_n
        excess_ratio = max(0.0, grip_n - band_n) / holding_n if holding_n > 0 else 0.0
        hold = self.hold_reward if held else 0.0
        slip = -self.slip_weight * saturating_cost(slid_m * 1e3, self.slip_scale_mm)
        excess = -self.excess_force_weight * saturating_cost(excess_ratio, 1.0)
        smooth = -self.smooth_weight * saturating_cost(abs(change_n), self.smooth_scale_n)
        effort = -self.effort_weight * (added_n / self.max_added_force_n) ** 2
        forfeit = self.hold_reward * steps_left  # the hold reward a loss gives up
        drop = -(forfeit + self.drop_penalty) if self._dropped else 0.0
        crush = -(forfeit + self.crush_penalty) if self._crushed and not self._dropped else 0.0
        terms = {"reward_hold": hold, "reward_slip": slip, "reward_excess": excess, "reward_smooth": smooth, "reward_effort": effort, "reward_drop": drop, "reward_crush": crush}
        return float(hold + slip + excess + smooth + effort + drop + crush), terms

    def _validated_action(self, action) -> float:
        if type(action) is np.ndarray and action.shape == (1,) and action.dtype.kind == "f":  # what SB3 and the evaluator pass
            value = float(action[0])
        else:
            value = _real_scalar(action)
        if not math.isfinite(value):
            raise ValueError(f"action must be a finite added grasp force in N, got {value!r}")
        if self.action_unit == "desired":  # a multiple of the user's force, then the motor's limit
            low, high = DESIRED_ACTION_RANGE
            value = min(high, max(low, value)) * self.scenario.desired_force_n
        return min(self.max_added_force_n, max(-self.max_added_force_n, value))

    def _schedule_disturbances(self, rng: np.random.Generator) -> None:
        duration = self.episode_duration_s
        n_impulses = int(rng.poisson(self.impulse_rate_hz * duration))
        times = np.sort(rng.uniform(0.05, max(0.05, duration - 0.05), n_impulses))
        peaks = rng.uniform(*self.impulse_force_range_n, n_impulses)
        contact_s = self.scenario.cup.striker_contact_s if self.impulse_duration_s is None else self.impulse_duration_s
        self._impulses = [Impulse(float(t), float(p), contact_s) for t, p in zip(times, peaks)]
        self._pour = None
        if rng.uniform() < self.pour_probability:
            self._pour = Pour(
                start_s=float(rng.uniform(0.05, max(0.05, duration / 2))),
                duration_s=float(rng.uniform(*self.pour_duration_range_s)),
                rate_kg_s=float(rng.uniform(*self.pour_rate_range_kg_s)),
            )
        # The schedule as per-sample arrays, so a step (and the compiled sample loop) only
        # indexes them.
        n = int(round(duration / SAMPLE_PERIOD_S))
        self._schedule = np.zeros((n, L.N_SCHED))
        self._schedule[:, L.SCHED_STRIKER_N] = striker_force_per_sample(self._impulses, n, SAMPLE_PERIOD_S)
        if self._pour is not None:
            first = max(0, int(math.floor(self._pour.start_s / SAMPLE_PERIOD_S)))
            last = min(n, int(math.ceil((self._pour.start_s + self._pour.duration_s) / SAMPLE_PERIOD_S)) + 1)
            for k in range(first, last):
                self._schedule[k, L.SCHED_POUR_KG_S] = self._pour.rate_at(sample_midpoint_s(k, SAMPLE_PERIOD_S))
        self._pour_speed_m_s = self._pour.speed_m_s if self._pour else 0.0
        # Each event with the sample it starts in, in order; a step reports those its samples
        # reached (a cursor, so the step does not search).
        self._event_schedule: list[tuple[int, dict]] = []
        for event in [imp.as_event() for imp in self._impulses] + ([self._pour.as_event()] if self._pour else []):
            start = event["time_s"] if event["kind"] == "impulse" else event["start_s"]
            self._event_schedule.append((int(math.floor(start / SAMPLE_PERIOD_S)), event))
        self._event_schedule.sort(key=lambda item: item[0])
        self._next_event = 0
        self._sample_index = 0

    def _scenario_info(self, mass_kg: float) -> dict:
        cup = self.scenario.cup
        return {
            "material": cup.material,
            "true_mass_kg": mass_kg,
            "stiffness_n_per_m": cup.stiffness_n_per_m,
            "desired_force_n": self.scenario.desired_force_n,
        }


def _real_scalar(action) -> float:
    """The added force of an action given as a real number or a 1-element real array
    (shape (1,)); anything else (a string, a bool, a complex number, a nested list) is refused."""
    what = "action must be a real number or a 1-element real array (added grasp force in N)"
    if isinstance(action, (bool, np.bool_, str, bytes, dict)):
        raise ValueError(f"{what}, got {action!r}")
    if isinstance(action, (int, float, np.integer, np.floating)):
        return float(action)
    try:
        a = np.asarray(action)
    except Exception:
        raise ValueError(f"{what}, got {type(action).__name__}") from None
    if a.shape != (1,):
        raise ValueError(f"action must have shape (1,) (added grasp force in N), got shape {a.shape}")
    if a.dtype.kind not in "iuf":
        raise ValueError(f"{what}, got {action!r}")
    return float(a[0])


def _check_number(name: str, value, low: float, high: float, unit: str) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or not low <= value <= high:
        raise ValueError(f"{name} must be a number in [{low}, {high}] {unit}, got {value!r}")


def _check_int(name: str, value, low: int, high: int, note: str = "") -> None:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not low <= value <= high:
        raise ValueError(f"{name} must be an integer in [{low}, {high}] {note}, got {value!r}".replace("  ", " "))


def _check_interval(name: str, value, low: float, high: float, unit: str) -> None:
    ok = isinstance(value, (tuple, list)) and len(value) == 2
    ok = ok and all(isinstance(v, (int, float)) and math.isfinite(v) for v in value)
    if not ok or not low <= value[0] <= value[1] <= high:
        raise ValueError(f"{name} must be (low, high) with {low} <= low <= high <= {high} {unit}, got {value!r}")
