"""The simulated hand: MuJoCo model, DC motor, cups, striker, pour, and one 1 kHz sample step.

``HandSimulator`` owns one ``MjModel``/``MjData`` pair built from
``assets/prosthetic_hand.xml`` and advances it one sensor sample (1 ms) at a time through
:func:`envs.interface.advance_period`.  It is shared by the Gymnasium environment and by
:func:`envs.simulate_trial`, so both run the same physics.

Moving mass
-----------
The pads are massless (see :mod:`envs.interface`), so while the cup sticks the only
mass that rings on the pad compliance is the cup's own: ``m_eff = mass_kg``.  Its
vertical natural frequency is ``sqrt(2*k_e/m)/(2*pi)``, two sides of vertical
stiffness ``k_e`` each; with the silicone's Kelvin-Voigt damping ``c = k*tau`` the ringing
is slightly damped (``zeta = omega*tau/2``).

The cup and the pads
--------------------
* Each side's vertical stiffness is the paper's ``k_e``: on a wall of half-angle ``a`` the
  silicone's normal and shear stiffness satisfy ``k_n sin^2 a + k_t cos^2 a = k_e`` with
  ``k_t = SHEAR_TO_NORMAL * k_n``; the thumb's pad takes one side alone, the two fingers
  half each of the other.
* The cups, their materials and the least force that holds each are in :mod:`envs.cups`.
* A striker's hit is a half-sine of peak ``F`` and length ``T`` on the rim
  (:mod:`envs.disturbances`); a pour adds mass at its rate and pushes down with
  ``rate * speed``.
* The FSR lies on the thumb's pulp, its axis tilted up from the grasp axis by
  ``fsr_tilt_deg``, so it reads ``H cos(beta) + f sin(beta)`` of the squeeze ``H`` and the
  wall friction ``f`` (:mod:`envs.interface`).

The table
---------
A table under the hand stops a dropped cup: a MuJoCo box whose top is ``TABLE_GAP_M``
(50 mm) below the cup's bottom at the start, the model's one contact pair (cup against
table; every other geom is visual).  A trial ends "dropped" at 20 mm, long before the cup
reaches it, so a trial in which the cup is not dropped is the same as without the table.

Every parameter's value and where it comes from is in the dataclasses below; how the
calibrated ones were chosen against the papers, and what they reproduce, is in
``docs/model.md`` ("Calibration against the papers").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from envs import interface as itf
from envs import layout as L
from envs.disturbances import DEFAULT_STRIKER_HIT, STRIKER_HIT_SIDES
from envs.layout import FRAME_SKIP, PHYSICS_TIMESTEP_S, SAMPLE_PERIOD_S
from envs.cups import (
    CUP_RGBA,
    CUP_TAPER_DEG,
    GRAVITY_M_S2,
    ROUGHNESS_LENGTH_M,
    ROUGHNESS_STEP_M,
    SHEAR_TO_NORMAL,
    CupParameters,
    _check_range,
    roughness_profiles,
)

ASSET_PATH = Path(__file__).with_name("assets") / "prosthetic_hand.xml"

CUP_RADIUS_M = 0.035  # cup radius at the pads' height (the cup's centre of mass)
CUP_HEIGHT_M = 0.100  # cup height; the pads sit at mid-height
FINGER_Z_OFFSET_M = 0.012  # index above, middle finger below the thumb, +-12 mm, opposite it
KELVIN_VOIGT_TAU_S = 1e-4  # silicone damping time constant: c = k * tau
FSR_TILT_DEG = 15.0  # the FSR's axis (flat on the pulp), tilted up from the grasp axis

HANDOVER_S = 0.05  # the experimenter lets go of the cup over this time ...
SETTLE_S = 0.10  # ... and the grasp settles for this long before t = 0

SLIP_ONSET_DISTANCE_M = 20e-6  # sliding past the pads beyond this is a slip (ground truth)
DROP_DISTANCE_M = 0.02  # the cup has fallen this far through the grasp: dropped
# The table under the hand: its top this far below the cup's bottom at the start.  50 mm puts
# it 10 mm below the hand's lowest part (the middle finger's tip, 40 mm below the cup's
# bottom), so the hand holds the cup above it, and well beyond DROP_DISTANCE_M, so a trial
# ends "dropped" before the cup lands: a cup that is not dropped never touches the table, and
# the only MuJoCo contact (cup against table, assets/prosthetic_hand.xml) changes nothing
# of its trial.  A dropped cup comes to rest on it, at most about this far below its start,
# instead of falling on (1.4 m in 1 s without it).
TABLE_GAP_M = 0.050

@dataclass(frozen=True)
class MotorParameters:
    """DC motor of the 2657 series (24 V coreless class) driving the thumb through a gear.

    The datasheet is not part of ``shared/``; these are representative values for that
    class, chosen so the time constants match the brief: electrical ``L/R`` = 0.4 ms,
    mechanical ``J*R/k_m**2`` about 6 ms reflected at the pad.
    """

    resistance_ohm: float = 5.0  # armature resistance
    inductance_h: float = 2.0e-3  # armature inductance
    torque_constant_nm_per_a: float = 0.035  # k_m (equals the back-EMF constant in SI)
    rotor_inertia_kg_m2: float = 1.5e-6  # rotor inertia
    gear_ratio: float = 80.0  # motor turns per thumb turn
    thumb_lever_m: float = 0.06  # thumb joint axis to pad
    torque_limit_nm: float = 0.030  # motor torque limit (thermal)
    max_voltage_v: float = 24.0  # supply

    @property
    def electrical_time_constant_s(self) -> float:
        return self.inductance_h / self.resistance_ohm

    @property
    def reflected_mass_kg(self) -> float:
        """Rotor inertia seen at the pad, as a mass on the thumb slide."""
        return self.rotor_inertia_kg_m2 * self.gear_ratio**2 / self.thumb_lever_m**2

    @property
    def back_emf_damping_n_s_per_m(self) -> float:
        """Voltage-driven motor: back-EMF acts as a viscous damper on the thumb."""
        k = self.torque_constant_nm_per_a * self.gear_ratio / self.thumb_lever_m
        return k * k / self.resistance_ohm

    @property
    def mechanical_time_constant_s(self) -> float:
        return self.reflected_mass_kg / self.back_emf_damping_n_s_per_m

    @property
    def force_per_volt_n(self) -> float:
        """Stall force at the pad per volt of armature voltage."""
        return self.torque_constant_nm_per_a * self.gear_ratio / (self.resistance_ohm * self.thumb_lever_m)

    @property
    def force_limit_n(self) -> float:
        return self.torque_limit_nm * self.gear_ratio / self.thumb_lever_m

@dataclass(frozen=True)
class HandParameters:
    """The hand's own physical parameters that are not the motor's (see the module docstring).

    The FSR lies flat on the thumb's pulp; a single-DOF thumb closes on an arc about its joint,
    so the pulp meets the cup inclined, and the sensor carries part of the wall force's vertical
    component.  The papers do not give the hand's geometry, so ``fsr_tilt_deg`` is not sourced:
    it is v0's value, kept, and ``docs/model.md`` ("Where the parameters come from") measures
    what other tilts do.
    """

    fsr_tilt_deg: float = FSR_TILT_DEG  # the FSR's axis (flat on the pulp), tilted up from the grasp axis (deg)
    kelvin_voigt_tau_s: float = KELVIN_VOIGT_TAU_S  # silicone damping time constant, c = k*tau (s)
    thumb_damping_scale: float = 1.0  # factor on the thumb's back-EMF damping (1: the motor's own)

    def validate(self) -> None:
        _check_range("fsr_tilt_deg", self.fsr_tilt_deg, 0.0, 45.0, "deg")
        _check_range("kelvin_voigt_tau_s", self.kelvin_voigt_tau_s, 0.0, 1e-2, "s")
        _check_range("thumb_damping_scale", self.thumb_damping_scale, 0.0, 100.0, "")


class HandSimulator:
    """One hand and one cup in MuJoCo, stepped one 1 kHz sample at a time.

    Call :meth:`configure` with a cup, :meth:`grasp` with a grasp force, then
    :meth:`step` with the commanded grasp force and the striker's force (or
    :meth:`run_period` for a policy period with its sensor).  After each step the
    attributes ``true_force_n`` (the load along the thumb FSR's tilted axis),
    ``grip_force_n`` (the thumb's squeeze along the grasp axis: the grip), ``normal_force_n``
    (thumb pad normal force on the wall), ``slide_velocity_m_s`` (cup's vertical sliding
    velocity past the pads, negative downwards), ``slid_m`` (distance slid this sample)
    and ``drop_m`` (how far the cup has moved down since the grasp settled) hold the
    ground truth.

    Every sample goes through :func:`envs.interface.advance_period`, compiled or (with
    ``compiled_sample=False``) its reference in the interpreter; its arrays are named in
    :mod:`envs.layout`.
    """

    def __init__(self, motor: MotorParameters | None = None, hand: HandParameters | None = None, *, compiled_sample: bool = True) -> None:
        """compiled_sample: run the physics step compiled (MuJoCo's C ``mj_step`` called
        from numba); False runs its reference through the Python bindings, with identical
        results."""
        self.motor = motor or MotorParameters()
        self.hand = hand or HandParameters()
        self.hand.validate()
        self.model = mujoco.MjModel.from_xml_path(str(ASSET_PATH))
        self.data = mujoco.MjData(self.model)
        m, d = self.model, self.data
        m.opt.timestep = PHYSICS_TIMESTEP_S
        self.frame_skip = FRAME_SKIP
        self._cup_geom = m.geom("cup").id
        table = m.geom("table").id
        m.geom_pos[table, 2] = -(CUP_HEIGHT_M / 2 + TABLE_GAP_M) - m.geom_size[table, 2]  # its top TABLE_GAP_M below the cup's bottom
        self._striker_mocap = m.body_mocapid[m.body("striker").id]
        cup_joint, thumb_joint = m.joint("cup_free"), m.joint("thumb_flexion")
        self.index = np.zeros(L.N_IDX, dtype=np.int64)
        self.index[L.IDX_CUP_QPOS] = cup_joint.qposadr[0]
        self.index[L.IDX_CUP_DOF] = cup_joint.dofadr[0]
        self.index[L.IDX_THUMB_QPOS] = thumb_joint.qposadr[0]
        self.index[L.IDX_THUMB_DOF] = thumb_joint.dofadr[0]
        self.index[L.IDX_CUP_BODY] = m.body("cup").id
        self.index[L.IDX_MOTOR] = m.actuator("motor").id
        self.index[L.IDX_SUBSTEPS] = FRAME_SKIP
        # The compiled path needs the structs' addresses, which the bindings expose as _address.
        self.index[L.IDX_MODEL_PTR], self.index[L.IDX_DATA_PTR] = getattr(m, "_address", 0), getattr(d, "_address", 0)
        self._cup_qpos, self._thumb_qpos = int(self.index[L.IDX_CUP_QPOS]), int(self.index[L.IDX_THUMB_QPOS])
        self._thumb_dof, self._cup_body = int(self.index[L.IDX_THUMB_DOF]), int(self.index[L.IDX_CUP_BODY])
        self._motor_actuator = int(self.index[L.IDX_MOTOR])
        m.dof_armature[self._thumb_dof] = self.motor.reflected_mass_kg
        m.dof_damping[self._thumb_dof] = self.motor.back_emf_damping_n_s_per_m * self.hand.thumb_damping_scale
        m.actuator_dynprm[self._motor_actuator, 0] = self.motor.electrical_time_constant_s
        m.actuator_gainprm[self._motor_actuator, 0] = self.motor.force_per_volt_n
        m.actuator_forcerange[self._motor_actuator] = (-self.motor.force_limit_n, self.motor.force_limit_n)
        m.actuator_ctrlrange[self._motor_actuator] = (-self.motor.max_voltage_v, self.motor.max_voltage_v)
        mujoco.mj_forward(m, d)

        self.pads = np.zeros((3, L.N_PAD_PARAMS))  # thumb, index finger, middle finger
        self.pad_state = np.zeros((3, L.N_PAD_STATE))
        self.pad_out = np.zeros((3, L.N_PAD_OUT))
        self.pads[0, L.PAD_ON_THUMB] = 1.0
        self.sim_state = np.zeros(L.N_SIM)
        s = self.sim_state
        s[L.SIM_CUP_RADIUS_M], s[L.SIM_CUP_HALF_HEIGHT_M], s[L.SIM_CUP_HEIGHT_M] = CUP_RADIUS_M, CUP_HEIGHT_M / 2, CUP_HEIGHT_M
        s[L.SIM_CUP_TAN_TAPER] = math.tan(math.radians(CUP_TAPER_DEG))
        s[L.SIM_DT_S], s[L.SIM_SAMPLE_PERIOD_S] = PHYSICS_TIMESTEP_S, SAMPLE_PERIOD_S
        s[L.SIM_DROP_DISTANCE_M], s[L.SIM_CRUSH_LIMIT_N] = DROP_DISTANCE_M, math.inf
        s[L.SIM_ROUGHNESS_STEP_M] = ROUGHNESS_STEP_M
        self.set_striker_hit(DEFAULT_STRIKER_HIT)
        # Views into MuJoCo's buffers, made once: each attribute access on MjData/MjModel
        # builds a new numpy view (about half a microsecond), and a step reads several.
        self._qpos, self._qvel, self._actuator_force = d.qpos, d.qvel, d.actuator_force
        self._body_mass = m.body_mass
        self._mj = (d.qpos, d.qvel, d.ctrl, d.xfrc_applied[self._cup_body], d.qfrc_applied, m.body_mass, m.body_inertia, np.zeros(m.nq))
        self._roughness = np.zeros((3, int(round(ROUGHNESS_LENGTH_M / ROUGHNESS_STEP_M))))  # drawn per trial by grasp()
        self._contact = (self.pads, self.pad_state, self.pad_out, np.zeros(L.N_ACC), self._roughness)
        self.period_out = np.zeros(L.N_OUTP)  # the last period's totals and last-sample values
        self._period = np.zeros(L.N_PER, dtype=np.int64)
        self._step_schedule = np.zeros((1, L.N_SCHED))  # step()'s one sample of inputs
        self._no_sensor = (np.zeros(L.N_FSR_PARAMS), np.zeros(L.N_FSR_STATE), np.zeros(1), np.zeros(2), np.zeros(1, dtype=np.int64), np.zeros(L.N_ONSET_STATE), np.zeros(1))
        self._onsets_out = np.zeros(4096)  # onsets confirmed within one run_period call
        self._force_per_volt_n = self.motor.force_per_volt_n
        self._max_voltage_v = self.motor.max_voltage_v
        self._reference = itf.reference_functions(m, d)
        self.compiled_sample = compiled_sample
        self.cup: CupParameters | None = None
        self._striker_down = False
        self._read_back()

    @property
    def compiled_sample(self) -> bool:
        """Whether the physics step runs compiled; set False to run its reference."""
        return self._compiled

    @compiled_sample.setter
    def compiled_sample(self, compiled: bool) -> None:
        compiled = bool(compiled) and itf.HAVE_COMPILED_SAMPLE and hasattr(self.data, "_address")
        self._compiled = compiled
        self._advance = itf.advance_period if compiled else self._reference["advance_period"]
        # After its first call, the compiled step is called past numba's dispatch (run_period).
        self._dispatch_pending = compiled

    # -- set-up -------------------------------------------------------------------------

    def configure(self, cup: CupParameters) -> None:
        """Put ``cup`` in the hand's model: mass, inertia, taper, pad stiffness, friction."""
        cup.validate()
        self.cup = cup
        self.sim_state[L.SIM_CUP_TAN_TAPER] = math.tan(math.radians(cup.taper_deg))
        self.sim_state[L.SIM_CUP_MASS_KG] = cup.mass_kg
        self.sim_state[L.SIM_CRUSH_LIMIT_N] = cup.crush_force_n
        self._set_cup_mass(cup.mass_kg)
        self.model.geom_rgba[self._cup_geom] = CUP_RGBA.get(cup.material, CUP_RGBA["plastic"])
        a = math.radians(cup.taper_deg)
        # Each side's vertical stiffness must be k_e: k_n sin^2 a + k_t cos^2 a = k_e.
        k_t_side = cup.stiffness_n_per_m / (math.cos(a) ** 2 + math.sin(a) ** 2 / SHEAR_TO_NORMAL)
        k_n_side = k_t_side / SHEAR_TO_NORMAL
        tau = self.hand.kelvin_voigt_tau_s
        for i, share in enumerate((1.0, 0.5, 0.5)):  # thumb alone against two fingers
            p = self.pads[i]
            p[L.PAD_K_NORMAL] = share * k_n_side
            p[L.PAD_K_TANGENT] = share * k_t_side
            p[L.PAD_C_NORMAL] = share * k_n_side * tau
            p[L.PAD_C_TANGENT] = share * k_t_side * tau
            mu0 = cup.mu0
            p[L.PAD_MU0], p[L.PAD_RS_A], p[L.PAD_RS_B] = mu0, cup.rs_a_ratio * mu0, cup.rs_b_ratio * mu0
            p[L.PAD_RS_DC_M], p[L.PAD_RS_V0_M_S] = cup.rs_dc_m, cup.rs_v0_m_s
            tilt = math.radians(self.hand.fsr_tilt_deg) if i == 0 else 0.0  # only the thumb carries an FSR
            p[L.PAD_SENSOR_COS] = math.cos(tilt)
            p[L.PAD_SENSOR_SIN] = math.sin(tilt)

    def _set_cup_mass(self, mass_kg: float) -> None:
        """The cup's mass and inertia, through the physics step's own routine."""
        self._reference["set_cup_mass"](self._mj, self.index, self.sim_state, mass_kg)

    def grasp(self, grasp_force_n: float, rng: np.random.Generator | None = None) -> None:
        """Start a trial: the cup is placed in the hand, which closes at ``grasp_force_n``.

        The pads are pre-loaded to the grasp force, the cup's weight is handed over
        smoothly, and the grasp settles; then the clock is set to zero.

        rng: draws the wall's roughness under each pad for this trial
            (``envs.cups.roughness_profiles``); None gives a smooth wall.
        """
        if self.cup is None:
            raise RuntimeError("configure() a cup before grasp()")
        m, d, s = self.model, self.data, self.sim_state
        mujoco.mj_resetData(m, d)
        self._set_cup_mass(self.cup.mass_kg)
        s[L.SIM_ADDED_MASS_KG] = 0.0
        self.pad_state[:] = 0.0
        self._roughness[:] = roughness_profiles(rng, self._roughness.shape[0], self.cup)
        # Pad points at the cup's surface, thumb at q = 0.
        tan_a = s[L.SIM_CUP_TAN_TAPER]
        cos_a = 1.0 / math.sqrt(1.0 + tan_a * tan_a)
        # Fingers opposite the thumb, one above and one below its height, so that each side's
        # shear-normal coupling mirrors the other's and a vertical knock stays vertical.
        anchors = (
            (-CUP_RADIUS_M, 0.0),
            (CUP_RADIUS_M + FINGER_Z_OFFSET_M * tan_a, FINGER_Z_OFFSET_M),
            (CUP_RADIUS_M - FINGER_Z_OFFSET_M * tan_a, -FINGER_Z_OFFSET_M),
        )
        for i, (x, z) in enumerate(anchors):
            self.pads[i, L.PAD_ANCHOR_X : L.PAD_ANCHOR_Z + 1] = (x, 0.0, z)
        # Pre-load: the thumb and the fingers each penetrate by half the closing travel
        # (equal stiffness per side), which puts the thumb's axial force at the grasp force.
        depth_m = grasp_force_n / (self.pads[0, L.PAD_K_NORMAL] * cos_a * cos_a)
        d.qpos[self._thumb_qpos] = 2.0 * depth_m
        d.qpos[self._cup_qpos] = depth_m
        d.qpos[self._cup_qpos + 3 : self._cup_qpos + 7] = (1.0, 0.0, 0.0, 0.0)
        d.act[self._motor_actuator] = grasp_force_n / self.motor.force_per_volt_n
        self.period_out[:] = 0.0
        s[L.SIM_Z_REFERENCE] = s[L.SIM_SLID_TOTAL] = s[L.SIM_DROP_M] = 0.0
        s[L.SIM_TIME_S] = -(HANDOVER_S + SETTLE_S)
        n_handover = int(round(HANDOVER_S / SAMPLE_PERIOD_S))
        n_settle = int(round(SETTLE_S / SAMPLE_PERIOD_S))
        weight_n = self.cup.mass_kg * GRAVITY_M_S2
        for k in range(n_handover + n_settle):
            frac = min(1.0, (k + 1) / n_handover)
            support = 0.5 * (1 + math.cos(math.pi * frac)) * weight_n
            self.step(grasp_force_n, 0.0, support_n=support)
        s[L.SIM_TIME_S] = 0.0
        s[L.SIM_Z_REFERENCE] = d.qpos[self._cup_qpos + 2]
        s[L.SIM_SLID_TOTAL] = s[L.SIM_DROP_M] = 0.0
        self._read_back()

    # -- stepping -----------------------------------------------------------------------

    def step(
        self,
        grasp_command_n: float,
        striker_force_n: float,
        *,
        support_n: float = 0.0,
        pour_rate_kg_s: float = 0.0,
        pour_speed_m_s: float = 0.0,
    ) -> None:
        """Advance one sensor sample, without reading the sensor.

        grasp_command_n: grasp force the low-level controller asks the motor for (N); it
            sets the armature voltage through the stall relation, clipped to the supply.
        striker_force_n: striker's downward force on the cup's rim (N), held for the sample.
        support_n: upward force of the experimenter's hand during the hand-over (N).
        pour_rate_kg_s, pour_speed_m_s: liquid poured in: the cup gains mass and the
            stream's momentum ``rate*speed`` pushes down.
        """
        row = self._step_schedule[0]
        row[L.SCHED_STRIKER_N], row[L.SCHED_POUR_KG_S], row[L.SCHED_SUPPORT_N] = striker_force_n, pour_rate_kg_s, support_n
        self.sim_state[L.SIM_POUR_SPEED_M_S] = pour_speed_m_s
        self.sim_state[L.SIM_VOLTAGE_V] = self._voltage(grasp_command_n)
        self.period_out[:] = 0.0
        self._period[:] = (0, 1, 0)  # PER_FIRST_SAMPLE, PER_N_SAMPLES, PER_READ_SENSOR
        self._advance(self.index, self._mj, self._contact, self.sim_state, self._step_schedule, self._no_sensor, self._period, self.period_out)
        self._read_back()
        self._striker_down = striker_force_n > 0

    def _voltage(self, command_n: float) -> float:
        """Armature voltage for a commanded grasp force: the stall relation, clipped to the supply."""
        vmax = self._max_voltage_v
        return min(vmax, max(-vmax, command_n / self._force_per_volt_n))

    def run_period(self, command_n: float, schedule: np.ndarray, pour_speed_m_s: float, first_sample: int, n_samples: int, fsr, history, history_pos, onsets) -> int:
        """Samples of a policy period with the sensor read (``interface.advance_period``),
        from row ``first_sample`` of ``schedule`` until ``period_out`` counts ``n_samples``
        or the call stops; returns its stop reason (``PERIOD_NEED_NOISE``: draw the FSR's
        next noise block and call again).  ``onsets`` (a ``SlipOnsetTracker``) gains the
        onsets it confirmed."""
        self.sim_state[L.SIM_POUR_SPEED_M_S] = pour_speed_m_s
        self.sim_state[L.SIM_VOLTAGE_V] = self._voltage(command_n)
        self._period[:] = (first_sample, n_samples, 1)
        sensor = (fsr.vector, fsr.state, fsr.noise_block, history, history_pos, onsets.state, self._onsets_out)
        out = self.period_out
        reason = self._advance(self.index, self._mj, self._contact, self.sim_state, schedule, sensor, self._period, out)
        if self._dispatch_pending:  # every later call passes these very arrays' types
            self._advance, self._dispatch_pending = itf.entry_point(itf.advance_period), False
        n_onsets = int(out[L.OUTP_N_ONSETS])
        if n_onsets:
            onsets.onsets_s.extend(self._onsets_out[:n_onsets].tolist())
            out[L.OUTP_N_ONSETS] = 0.0
        self._striker_down = out[L.OUTP_STRIKER] > 0
        self._read_back()
        return reason

    def set_striker_hit(self, where: str) -> None:
        """Where the striker comes down on the cup's top: ``envs.disturbances.STRIKER_HIT_SIDES``'s
        keys, on the axis or on the rim (the cup's radius from it, on the thumb's or the fingers' side)."""
        if where not in STRIKER_HIT_SIDES:
            raise ValueError(f"striker_hit must be one of {sorted(STRIKER_HIT_SIDES)}, got {where!r}")
        self.striker_hit = where
        self.sim_state[L.SIM_HIT_X_M] = STRIKER_HIT_SIDES[where] * CUP_RADIUS_M
        self.sim_state[L.SIM_HIT_Z_M] = CUP_HEIGHT_M / 2

    def sync_visuals(self) -> None:
        """Put the striker where a picture should show it (rendering only)."""
        top = float(self.data.qpos[self._cup_qpos + 2]) + CUP_HEIGHT_M / 2
        self.data.mocap_pos[self._striker_mocap, 2] = top + 0.03 + (0.0 if self._striker_down else 0.01)

    # -- the state, by name ---------------------------------------------------------------

    def _read_back(self) -> None:
        """The ground truth as plain floats, read off the step's arrays once after every call:
        a float attribute is cheaper to read than an array item, and the environment reads
        several per step.  ``time_s``: the clock (s), 0 when the grasp has settled;
        ``true_force_n``: the last sample's load along the thumb FSR's tilted axis (N);
        ``grip_force_n``: the thumb's squeeze along the grasp axis (N); ``normal_force_n``: the
        thumb pad's normal force (N); ``slide_velocity_m_s``: the cup's vertical sliding velocity
        past the thumb pad (m/s, < 0 down); ``slid_m``: the distance slid in the last sample (m);
        ``slid_total_m`` and ``drop_m``: slid and fallen since the grasp settled (m);
        ``max_pad_normal_force_n``: the largest pad normal force in the last sample (N);
        ``added_mass_kg``: the liquid poured in (kg)."""
        out, sim = self.period_out.tolist(), self.sim_state.tolist()
        self.time_s, self.slid_total_m, self.drop_m = sim[L.SIM_TIME_S], sim[L.SIM_SLID_TOTAL], sim[L.SIM_DROP_M]
        self.added_mass_kg = sim[L.SIM_ADDED_MASS_KG]
        self.true_force_n, self.grip_force_n = out[L.OUTP_TRUE_FORCE], out[L.OUTP_GRIP_FORCE]
        self.normal_force_n, self.slide_velocity_m_s = out[L.OUTP_NORMAL_FORCE], out[L.OUTP_SLIDE_VZ]
        self.slid_m, self.max_pad_normal_force_n = out[L.OUTP_SLID], out[L.OUTP_MAX_NORMAL]

    @property
    def motor_force_n(self) -> float:
        return float(self._actuator_force[self._motor_actuator])

    @property
    def thumb_position_m(self) -> float:
        return float(self._qpos[self._thumb_qpos])

    @property
    def thumb_velocity_m_s(self) -> float:
        return float(self._qvel[self._thumb_dof])

    @property
    def cup_mass_kg(self) -> float:
        return float(self._body_mass[self._cup_body])

    @property
    def dropped(self) -> bool:
        """The cup has fallen 20 mm through the grasp.  A cup that rattles off the pads for
        a moment (a hard knock on a light grasp) is not dropped; one that loses them for
        good falls that far within about 65 ms."""
        return self.drop_m > DROP_DISTANCE_M
