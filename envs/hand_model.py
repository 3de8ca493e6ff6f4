"""The simulated hand: MuJoCo model, DC motor, cups, striker, pour, and one 1 kHz sample step.

``HandSimulator`` owns one ``MjModel``/``MjData`` pair built from
``assets/prosthetic_hand.xml`` and advances it one sensor sample (1 ms) at a time.  It is
shared by the Gymnasium environment and by :func:`envs.simulate_trial`, so both run the
same physics.

Moving mass
-----------
The pads are massless (see :mod:`envs.interface`), so while the cup sticks the only
mass that rings on the pad compliance is the cup's own: ``m_eff = mass_kg``.  Its
vertical natural frequency is ``sqrt(2*k_e/m)/(2*pi)``, two sides of vertical
stiffness ``k_e`` each; with the silicone's Kelvin-Voigt damping the ringing is
slightly damped (``zeta = omega*tau_kv/2``, about 0.03 at 100 Hz).

Calibration against the papers (``python -m eval.paper``)
----------------------------------------------------------
The physical parameters below were tuned, by re-running both papers' protocols on the
simulator and never by touching the signals the estimators read, so that:

* every cup's wall tapers outwards going up (``taper_deg`` per material: 6 deg for plastic,
  4 deg for paper, as disposable cups do, and 0.75 deg for the metal tumbler).  When a
  tapered cup slips it wedges into the hand, the motor yields and the squeeze swings, by
  more for a harder knock, so the slip paper's decline grows with the disturbing force
  (``python -m eval.paper``, seed 0: the median decline over each row's 9 trials grows with
  every step of the knock on 6 of 9 objects).
  The same coupling carries the ring into the squeeze.  A steeper metal wall with shorter
  metal hits (1-1.5 deg, 2.5 ms) leaves the 1 N knock on a metal cup without a slip; and
  some tapers break the weight paper's plain FFT (paper 2, 5 or 6 deg, plastic 3 deg).
  ``results/calibration_search/`` holds the searches;
* the striker's hit lasts longer on a softer rim (``striker_contact_s``: 2.75 ms on metal,
  5.5 ms on plastic, 7.5 ms on paper; ``simulate_trial``'s default).  The papers' disturbing
  force is the hit's peak F; a half-sine hit of length T carries ``2FT/pi`` of momentum and
  puts ``(2FT/pi)|cos(pi f T)/(1 - (2fT)^2)|`` into a ring at f, so at the same peak a
  softer rim takes more momentum, and a slow cup rings harder.  The three values are fitted
  to the slip paper and only keep the order of the rims' stiffness: scaling one contact time
  by ``k_e**-0.5`` (2.3 / 3.8 / 7.5 ms) leaves a 1 N knock on the 0.635 kg plastic cup
  without a slip, as does any plastic hit of 4.5 ms or less.

  These values were chosen with every knock starting on the same sample (200 ms), and they
  fit that alignment: with each trial's knock time drawn over 2 ms, as ``eval.paper`` now
  does (the rig's striker is not synchronised with its acquisition card), seed 0 declares
  35 of the 36 slips with one no-slip knock crossing 0.01, and over 9 trials per row the
  1 N knocks on the 0.265 and 0.315 kg paper cups are declared in 1 and 4 of 9.  Longer
  metal hits (8 ms) with a 4 deg plastic wall keep every no-slip knock under the threshold
  on seeds 0-3, but declare 34-36 slips and the decline grows on 3-4 objects; not shipped
  (``results/calibration_search/knock.jsonl``, ``knock_phases.txt``);
* the FSR's axis is tilted up 15 deg (``FSR_TILT_DEG``), so the sensor carries the wall
  friction (``sin 15 = 0.26`` of it).  The ring then reaches the sensor on a straight wall too;
  the settled reading is ``0.97`` of the squeeze plus ``0.26`` of the thumb side's share
  of the weight;
* the friction holds every Table I object at its lowest grasp force even while sliding
  (with ``mu_k``, on average over the texture, the grasp carries 21-148 % more than the
  weight on the metal cups and 32-67 % more on the disposable ones, the wedge included), so
  a slip stops and the cup rings:
  ``mu_s / mu_k`` = 2.6 / 2.4 (metal), 1.5 / 1.38 (plastic), 1.6 / 1.47 (paper), with
  ``v_s = 1 mm/s``;
* the wall's texture (``texture_wavelength_m``, ``friction_ripple`` per material: 40 um and
  0.8 for metal and plastic, 30 um and 0.9 for the rougher paper) modulates a sliding
  pad's friction, and so the reading, at ``v/wavelength`` (0.25-1.7 kHz at the slips'
  10-50 mm/s; the FSR's 1 ms average keeps the lower part), which is what the level-1
  Haar energy sees.

  Every grasp places the pads at the same point of the texture (``grasp``'s
  ``texture_phase`` = 0: the mean friction, with a dip ahead), and the calibration above
  was chosen there.  It holds for that placement only: the texture's swing that makes a
  slip vibrate also holds a pad that rests below an asperity, and at the slip protocol's
  grasp (1.12 x the holding force) a pad placed anywhere from 0.05 to 0.45 of a wavelength
  slides during the hand-over to 0.48-0.68, so phase 0 is the edge of a dip.  Rerun placed at 0.5 (the
  same friction at rest, an asperity ahead), 12 of Table III's 36 knocks slip and none of
  the 1 N ones; placed by a draw from each trial's seed, 14 (``python -m eval.paper``,
  "Where the pads rest on the wall's texture"; smaller swings with the placement drawn:
  ``results/calibration_search/levers.txt``).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from envs import interface as itf
from envs.disturbances import DEFAULT_IMPULSE_DURATION_S

ASSET_PATH = Path(__file__).with_name("assets") / "prosthetic_hand.xml"

SAMPLE_PERIOD_S = 1e-3  # FSR sampling period of both rigs (NI PXIe-6363 at 1 ms)
PHYSICS_TIMESTEP_S = 2e-4  # MuJoCo timestep; 5 substeps per sample
FRAME_SKIP = int(round(SAMPLE_PERIOD_S / PHYSICS_TIMESTEP_S))
GRAVITY_M_S2 = 9.81

CUP_RADIUS_M = 0.035  # cup radius at the pads' height (the cup's centre of mass)
CUP_HEIGHT_M = 0.100  # cup height; the pads sit at mid-height
CUP_TAPER_DEG = 0.0  # wall half-angle at the pads, unless a material says otherwise
FINGER_Z_OFFSET_M = 0.012  # index above, middle finger below the thumb, +-12 mm, opposite it
SHEAR_TO_NORMAL = 0.5  # silicone layer: shear stiffness over normal stiffness
KELVIN_VOIGT_TAU_S = 1e-4  # silicone damping time constant: c = k * tau
STRIBECK_VELOCITY_M_S = 1e-3  # sliding speed at which friction falls to kinetic
TEXTURE_WAVELENGTH_M = 4e-5  # the wall texture's asperity spacing, unless a material says otherwise
FSR_TILT_DEG = 15.0  # the FSR's axis (flat on the pulp), tilted up from the grasp axis

HANDOVER_S = 0.05  # the experimenter lets go of the cup over this time ...
SETTLE_S = 0.10  # ... and the grasp settles for this long before t = 0

SLIP_ONSET_DISTANCE_M = 20e-6  # sliding past the pads beyond this is a slip (ground truth)
DROP_DISTANCE_M = 0.02  # the cup has fallen this far through the grasp: dropped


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
class CupMaterial:
    """A cup material: the paper's equivalent stiffness, the silicone-on-material friction,
    and the wall's texture and taper.

    Friction coefficients are chosen so every Table I object is held at the lowest grasp
    force the weight paper used for it (metal a: 0.42 kg at 1 N), kinetic friction
    included, so that a slip stops.  They are high for silicone because the papers' grasp
    force is the thumb's squeeze only.  The texture and the taper are calibrated against the
    slip paper (see the module's calibration notes).
    """

    name: str
    stiffness_n_per_m: float  # k_e, equivalent vertical stiffness per contact side (Table I)
    static_friction: float  # mu_s
    kinetic_friction: float  # mu_k
    crush_force_n: float  # normal pad force at which the wall buckles (inf: never)
    texture_wavelength_m: float = TEXTURE_WAVELENGTH_M  # spacing of the wall's asperities along the sliding path (m)
    friction_ripple: float = 0.0  # relative swing of the friction limit over the texture (+- around nominal)
    taper_deg: float = CUP_TAPER_DEG  # the wall's half-angle at the pads (deg), outwards going up
    striker_contact_s: float = DEFAULT_IMPULSE_DURATION_S  # how long the striker's hit on the rim lasts (s): the softer the rim, the longer


MATERIALS: dict[str, CupMaterial] = {
    "metal": CupMaterial("metal", 107117.0, 2.6, 2.4, math.inf, friction_ripple=0.8, taper_deg=0.75, striker_contact_s=0.00275),
    "plastic": CupMaterial("plastic", 38343.0, 1.5, 1.38, 25.0, friction_ripple=0.8, taper_deg=6.0, striker_contact_s=0.0055),
    "paper": CupMaterial(
        "paper", 9738.0, 1.6, 1.47, 8.0, texture_wavelength_m=3e-5, friction_ripple=0.9, taper_deg=4.0, striker_contact_s=0.0075
    ),
}

CUP_RGBA = {"metal": (0.62, 0.63, 0.66, 1.0), "plastic": (0.25, 0.55, 0.85, 0.85), "paper": (0.93, 0.91, 0.84, 1.0)}

MASS_RANGE_KG = (0.02, 2.0)  # masses the model accepts
TAPER_RANGE_DEG = (0.0, 20.0)


@dataclass(frozen=True)
class CupParameters:
    """Everything that defines one cup in the simulator."""

    material: str
    mass_kg: float
    stiffness_n_per_m: float
    static_friction: float
    kinetic_friction: float
    crush_force_n: float
    taper_deg: float = CUP_TAPER_DEG
    texture_wavelength_m: float = TEXTURE_WAVELENGTH_M
    friction_ripple: float = 0.0
    striker_contact_s: float = DEFAULT_IMPULSE_DURATION_S  # the striker's contact time on the rim (s); simulate_trial's default

    @classmethod
    def from_material(cls, material: str, mass_kg: float, **overrides: float) -> "CupParameters":
        if material not in MATERIALS:
            raise ValueError(f"material must be one of {sorted(MATERIALS)}, got {material!r}")
        m = MATERIALS[material]
        params = cls(
            material=material,
            mass_kg=mass_kg,
            stiffness_n_per_m=m.stiffness_n_per_m,
            static_friction=m.static_friction,
            kinetic_friction=m.kinetic_friction,
            crush_force_n=m.crush_force_n,
            texture_wavelength_m=m.texture_wavelength_m,
            friction_ripple=m.friction_ripple,
            taper_deg=m.taper_deg,
            striker_contact_s=m.striker_contact_s,
        )
        params = dataclasses.replace(params, **overrides)
        params.validate()
        return params

    def validate(self) -> None:
        _check_range("mass_kg", self.mass_kg, *MASS_RANGE_KG, "kg")
        _check_range("stiffness_n_per_m", self.stiffness_n_per_m, 100.0, 1e7, "N/m")
        _check_range("static_friction", self.static_friction, 0.01, 5.0, "")
        _check_range("kinetic_friction", self.kinetic_friction, 0.01, self.static_friction, "(at most mu_s)")
        _check_range("taper_deg", self.taper_deg, *TAPER_RANGE_DEG, "deg")
        _check_range("texture_wavelength_m", self.texture_wavelength_m, 1e-6, 1e-2, "m")
        _check_range("friction_ripple", self.friction_ripple, 0.0, 0.95, "")
        _check_range("striker_contact_s", self.striker_contact_s, 1e-3, 0.1, "s")
        if not self.crush_force_n > 0:
            raise ValueError(f"crush_force_n must be > 0 N (inf for never), got {self.crush_force_n}")

    def holding_force_n(self, load_kg: float | None = None) -> float:
        """Least grasp force (the thumb's squeeze along the grasp axis) that holds ``load_kg``
        statically.

        Per side the wall takes ``F_N*(sin a + mu_s cos a)`` upwards while the thumb's
        axial force is ``F_N*(cos a - mu_s sin a)``; two sides carry the weight.
        """
        load = self.mass_kg if load_kg is None else load_kg
        a = math.radians(self.taper_deg)
        mu = self.static_friction
        per_newton = 2.0 * (math.sin(a) + mu * math.cos(a)) / (math.cos(a) - mu * math.sin(a))
        return load * GRAVITY_M_S2 / per_newton


def equivalent_stiffness_from_axial(axial_stiffness_n_per_m: float, taper_deg: float = CUP_TAPER_DEG) -> float:
    """Equivalent vertical stiffness per side, k_e, from a squeeze's axial stiffness (the
    motor's force along the grasp axis over the thumb's travel).

    Squeezing moves the thumb along its axis against both sides in series; each side's
    axial stiffness is ``k_n cos^2 a + k_t sin^2 a`` and its vertical one
    ``k_n sin^2 a + k_t cos^2 a`` with ``k_t = SHEAR_TO_NORMAL * k_n``.
    """
    a = math.radians(taper_deg)
    c2, s2 = math.cos(a) ** 2, math.sin(a) ** 2
    r = SHEAR_TO_NORMAL
    per_side_axial = 2.0 * axial_stiffness_n_per_m
    return per_side_axial * (s2 + r * c2) / (c2 + r * s2)


def check_texture_phase(texture_phase: float) -> None:
    if not (isinstance(texture_phase, numbers.Real) and math.isfinite(texture_phase) and 0.0 <= texture_phase < 1.0):
        raise ValueError(f"texture_phase must be in [0, 1) (a fraction of the wall texture's wavelength), got {texture_phase!r}")


def _check_range(name: str, value: float, low: float, high: float, unit: str) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and low <= value <= high):
        raise ValueError(f"{name} must be in [{low}, {high}] {unit}, got {value!r}")


class HandSimulator:
    """One hand and one cup in MuJoCo, stepped one 1 kHz sample at a time.

    Call :meth:`configure` with a cup, :meth:`grasp` with a grasp force, then
    :meth:`step` with the commanded grasp force and the striker's force.  After each step
    the attributes ``true_force_n`` (the load along the thumb FSR's tilted axis),
    ``grip_force_n`` (the thumb's squeeze along the grasp axis: the grip), ``normal_force_n``
    (thumb pad normal force on the wall), ``slide_velocity_m_s`` (cup's vertical sliding
    velocity past the pads, negative downwards), ``slid_m`` (distance slid this sample)
    and ``drop_m`` (how far the cup has moved down since the grasp settled) hold the
    ground truth.
    """

    def __init__(self, motor: MotorParameters | None = None, *, compiled_sample: bool = True) -> None:
        """compiled_sample: run each sample's physics steps in one compiled call (MuJoCo's
        C ``mj_step`` called from numba); False steps through the Python bindings, with
        identical results."""
        self.motor = motor or MotorParameters()
        self.model = mujoco.MjModel.from_xml_path(str(ASSET_PATH))
        self.data = mujoco.MjData(self.model)
        # The compiled path needs the structs' addresses, which the bindings expose as _address.
        self.compiled_sample = compiled_sample and itf.HAVE_COMPILED_SAMPLE and hasattr(self.data, "_address")
        m = self.model
        m.opt.timestep = PHYSICS_TIMESTEP_S
        self.frame_skip = FRAME_SKIP
        self._cup_body = m.body("cup").id
        self._cup_geom = m.geom("cup").id
        self._striker_mocap = m.body_mocapid[m.body("striker").id]
        cup_joint = m.joint("cup_free")
        thumb_joint = m.joint("thumb_flexion")
        self._cup_qpos = int(cup_joint.qposadr[0])
        self._cup_dof = int(cup_joint.dofadr[0])
        self._thumb_qpos = int(thumb_joint.qposadr[0])
        self._thumb_dof = int(thumb_joint.dofadr[0])
        self._addr = np.array([self._cup_qpos, self._cup_dof, self._thumb_qpos, self._thumb_dof], dtype=np.int64)
        self._motor_actuator = m.actuator("motor").id
        m.dof_armature[self._thumb_dof] = self.motor.reflected_mass_kg
        m.dof_damping[self._thumb_dof] = self.motor.back_emf_damping_n_s_per_m
        m.actuator_dynprm[self._motor_actuator, 0] = self.motor.electrical_time_constant_s
        m.actuator_gainprm[self._motor_actuator, 0] = self.motor.force_per_volt_n
        m.actuator_forcerange[self._motor_actuator] = (-self.motor.force_limit_n, self.motor.force_limit_n)
        m.actuator_ctrlrange[self._motor_actuator] = (-self.motor.max_voltage_v, self.motor.max_voltage_v)

        mujoco.mj_forward(m, self.data)
        site_names = ("thumb_pad", "finger_1_pad", "finger_2_pad")
        self._pad_sites = [m.site(name).id for name in site_names]
        self.pads, self.pad_state, self.pad_out = itf.new_pad_arrays(len(site_names))
        self.pads[0, itf.PAD_ON_THUMB] = 1.0
        self._cup_geometry = np.array([CUP_RADIUS_M, math.tan(math.radians(CUP_TAPER_DEG)), CUP_HEIGHT_M / 2])
        self._xfrc_cup = self.data.xfrc_applied[self._cup_body]
        # Views into MuJoCo's buffers, made once: each attribute access on MjData/MjModel
        # builds a new numpy view (about half a microsecond), and the step reads several.
        self._qpos, self._qvel, self._ctrl, self._actuator_force = self.data.qpos, self.data.qvel, self.data.ctrl, self.data.actuator_force
        self._body_mass, self._body_inertia = m.body_mass, m.body_inertia
        self._acc = np.zeros(itf.N_ACC)
        self._external = np.zeros(2)  # [upward external force on the cup (N), clear-acc flag]
        self._kernel_args = (
            self._qpos,
            self._qvel,
            self._addr,
            self.pads,
            self._cup_geometry,
            self.pad_state,
            self.pad_out,
            self._xfrc_cup,
            self.data.qfrc_applied,
            self._external,
            self._acc,
            PHYSICS_TIMESTEP_S,
        )
        self._striker_down = False
        # Constants of the compiled period loop, looked up once.
        self._model_ptr, self._data_ptr = (m._address, self.data._address) if self.compiled_sample else (0, 0)
        self._force_per_volt_n = self.motor.force_per_volt_n
        self._max_voltage_v = self.motor.max_voltage_v
        self._sim_state = np.zeros(itf.N_SIM_STATE)
        self._qpos_scratch = np.zeros(self.model.nq)
        self._onsets_out = np.zeros(4096)  # onsets confirmed within one run_period call
        # advance_period's leading arguments, which never change: built once, not per period.
        self._period_constants = (
            self._model_ptr, self._data_ptr, self.frame_skip, self._kernel_args, self._ctrl, self._motor_actuator, self._onsets_out, self._sim_state,
            self._cup_qpos + 2, DROP_DISTANCE_M, self._body_mass, self._body_inertia, self._cup_body, CUP_RADIUS_M, CUP_HEIGHT_M, self._qpos_scratch,
        )
        self.cup: CupParameters | None = None
        self.time_s = 0.0
        self.added_mass_kg = 0.0
        self._reset_outputs()

    # -- set-up -------------------------------------------------------------------------

    def configure(self, cup: CupParameters) -> None:
        """Put ``cup`` in the hand's model: mass, inertia, taper, pad stiffness, friction."""
        cup.validate()
        self.cup = cup
        self._cup_geometry[itf.CUP_TAN_TAPER] = math.tan(math.radians(cup.taper_deg))
        self._set_cup_mass(cup.mass_kg)
        self.model.geom_rgba[self._cup_geom] = CUP_RGBA.get(cup.material, CUP_RGBA["plastic"])
        a = math.radians(cup.taper_deg)
        # Each side's vertical stiffness must be k_e: k_n sin^2 a + k_t cos^2 a = k_e.
        k_t_side = cup.stiffness_n_per_m / (math.cos(a) ** 2 + math.sin(a) ** 2 / SHEAR_TO_NORMAL)
        k_n_side = k_t_side / SHEAR_TO_NORMAL
        for i, share in enumerate((1.0, 0.5, 0.5)):  # thumb alone against two fingers
            p = self.pads[i]
            p[itf.PAD_K_NORMAL] = share * k_n_side
            p[itf.PAD_K_TANGENT] = share * k_t_side
            p[itf.PAD_C_NORMAL] = share * k_n_side * KELVIN_VOIGT_TAU_S
            p[itf.PAD_C_TANGENT] = share * k_t_side * KELVIN_VOIGT_TAU_S
            p[itf.PAD_MU_STATIC] = cup.static_friction
            p[itf.PAD_MU_KINETIC] = cup.kinetic_friction
            p[itf.PAD_STRIBECK_V] = STRIBECK_VELOCITY_M_S
            tilt = math.radians(FSR_TILT_DEG) if i == 0 else 0.0  # only the thumb carries an FSR
            p[itf.PAD_SENSOR_COS] = math.cos(tilt)
            p[itf.PAD_SENSOR_SIN] = math.sin(tilt)
            p[itf.PAD_TEXTURE_WAVELENGTH] = cup.texture_wavelength_m
            p[itf.PAD_FRICTION_RIPPLE] = cup.friction_ripple

    def _set_cup_mass(self, mass_kg: float) -> None:
        m = self.model
        m.body_mass[self._cup_body] = mass_kg
        # Thin-walled cylinder of the cup's size.
        r, h = CUP_RADIUS_M, CUP_HEIGHT_M
        i_axial = mass_kg * r * r
        i_lateral = mass_kg * (r * r / 2 + h * h / 12)
        m.body_inertia[self._cup_body] = (i_lateral, i_lateral, i_axial)
        # MuJoCo caches mass-derived constants; mj_setConst recomputes them but resets
        # qpos to qpos0 on the way, so the state is put back.
        d = self.data
        qpos = d.qpos.copy()
        mujoco.mj_setConst(m, d)
        d.qpos[:] = qpos

    def grasp(self, grasp_force_n: float, texture_phase: float = 0.0) -> None:
        """Start a trial: the cup is placed in the hand, which closes at ``grasp_force_n``.

        The pads are pre-loaded to the grasp force, the cup's weight is handed over
        smoothly, and the grasp settles; then the clock is set to zero.

        texture_phase: where the pads are placed on the wall's texture, as a fraction of its
            wavelength, in [0, 1).  0 and 0.5 both put them where the friction is its mean;
            at 0 a slide first runs into a dip of the texture, at 0.5 up an asperity.  A pad
            placed where the texture cannot hold the cup slides during the hand-over to where
            it can (``thumb_texture_phase`` says where it came to rest).  0 is where every
            grasp was placed before this argument existed, and what the calibration was
            chosen with (``python -m eval.paper`` reports what other placements do).
        """
        if self.cup is None:
            raise RuntimeError("configure() a cup before grasp()")
        check_texture_phase(texture_phase)
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        self._set_cup_mass(self.cup.mass_kg)
        self.added_mass_kg = 0.0
        self.pad_state[:] = 0.0
        self.pad_state[:, itf.STATE_SLID_PATH] = texture_phase * self.pads[:, itf.PAD_TEXTURE_WAVELENGTH]
        # Pad points at the cup's surface, thumb at q = 0.
        tan_a = self._cup_geometry[itf.CUP_TAN_TAPER]
        cos_a = 1.0 / math.sqrt(1.0 + tan_a * tan_a)
        # Fingers opposite the thumb, one above and one below its height, so that each side's
        # shear-normal coupling mirrors the other's and a vertical knock stays vertical.
        anchors = (
            (-CUP_RADIUS_M, 0.0),
            (CUP_RADIUS_M + FINGER_Z_OFFSET_M * tan_a, FINGER_Z_OFFSET_M),
            (CUP_RADIUS_M - FINGER_Z_OFFSET_M * tan_a, -FINGER_Z_OFFSET_M),
        )
        for i, (x, z) in enumerate(anchors):
            self.pads[i, itf.PAD_ANCHOR_X : itf.PAD_ANCHOR_Z + 1] = (x, 0.0, z)
        # Pre-load: the thumb and the fingers each penetrate by half the closing travel
        # (equal stiffness per side), which puts the thumb's axial force at the grasp force.
        depth_m = grasp_force_n / (self.pads[0, itf.PAD_K_NORMAL] * cos_a * cos_a)
        d.qpos[self._thumb_qpos] = 2.0 * depth_m
        d.qpos[self._cup_qpos] = depth_m
        d.qpos[self._cup_qpos + 3 : self._cup_qpos + 7] = (1.0, 0.0, 0.0, 0.0)
        d.act[self._motor_actuator] = grasp_force_n / self.motor.force_per_volt_n
        self._reset_outputs()
        self.time_s = -(HANDOVER_S + SETTLE_S)
        n_handover = int(round(HANDOVER_S / SAMPLE_PERIOD_S))
        n_settle = int(round(SETTLE_S / SAMPLE_PERIOD_S))
        weight_n = self.cup.mass_kg * GRAVITY_M_S2
        for k in range(n_handover + n_settle):
            frac = min(1.0, (k + 1) / n_handover)
            support = 0.5 * (1 + math.cos(math.pi * frac)) * weight_n
            self.step(grasp_force_n, 0.0, support_n=support)
        self.time_s = 0.0
        self._z_reference = float(d.qpos[self._cup_qpos + 2])
        self.slid_total_m = 0.0
        self.drop_m = 0.0

    def _reset_outputs(self) -> None:
        self.true_force_n = 0.0
        self.grip_force_n = 0.0
        self.normal_force_n = 0.0
        self.slide_velocity_m_s = 0.0
        self.slid_m = 0.0
        self.slid_total_m = 0.0
        self.drop_m = 0.0
        self.max_pad_normal_force_n = 0.0  # largest pad normal force during the last sample
        self._z_reference = 0.0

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
        """Advance one sensor sample.

        grasp_command_n: grasp force the low-level controller asks the motor for (N); it
            sets the armature voltage through the stall relation, clipped to the supply.
        striker_force_n: striker's downward force on the cup's rim (N), held for the sample.
        support_n: upward force of the experimenter's hand during the hand-over (N).
        pour_rate_kg_s, pour_speed_m_s: liquid poured in: the cup gains mass and the
            stream's momentum ``rate*speed`` pushes down.
        """
        m, d = self.model, self.data
        if pour_rate_kg_s > 0.0:
            self.added_mass_kg += pour_rate_kg_s * SAMPLE_PERIOD_S
            self._set_cup_mass(self.cup.mass_kg + self.added_mass_kg)
        d.ctrl[self._motor_actuator] = self._voltage(grasp_command_n)
        external = self._external
        external[0] = support_n - striker_force_n - pour_rate_kg_s * pour_speed_m_s
        external[1] = 1.0  # first physics step of the sample: the kernel clears acc
        acc = self._acc
        if self.compiled_sample:
            itf.advance_sample(m._address, d._address, self.frame_skip, *self._kernel_args)
        else:
            step, kernel, args = mujoco.mj_step, itf.interface_forces, self._kernel_args
            for _ in range(self.frame_skip):
                kernel(*args)
                step(m, d)
        # The sensor integrates over its sample period (the FSR's polymer and the ADC's
        # anti-alias filter are slower than the physics step).
        n = self.frame_skip
        self.true_force_n = max(0.0, acc[itf.ACC_THUMB_AXIS_FORCE] / n)
        self.grip_force_n = acc[itf.ACC_THUMB_GRIP_FORCE] / n
        self.normal_force_n = acc[itf.ACC_THUMB_NORMAL_FORCE] / n
        self.slide_velocity_m_s = acc[itf.ACC_THUMB_SLIDE_VZ] / n
        self.slid_m = acc[itf.ACC_MAX_SLIDE_STEP] * n
        self.slid_total_m += self.slid_m
        self.max_pad_normal_force_n = acc[itf.ACC_MAX_NORMAL_FORCE]
        self.drop_m = self._z_reference - d.qpos[self._cup_qpos + 2]
        self.time_s += SAMPLE_PERIOD_S
        self._striker_down = striker_force_n > 0

    def _voltage(self, command_n: float) -> float:
        """Armature voltage for a commanded grasp force: the stall relation, clipped to the supply."""
        vmax = self._max_voltage_v
        return min(vmax, max(-vmax, command_n / self._force_per_volt_n))

    def run_period(self, command_n: float, striker_n, pour_kg_s, pour_speed_m_s: float, first_sample: int, n_samples: int, fsr, history, history_pos, onsets, crush_limit_n: float, out) -> int:
        """Compiled samples (``interface.advance_period``) from ``first_sample`` of the
        schedules ``striker_n``/``pour_kg_s`` until ``out`` counts ``n_samples`` or the
        call stops (returns its reason); the attributes are brought up to date after."""
        sim_state = self._sim_state
        sim_state[0] = self.time_s
        sim_state[1] = self._z_reference
        sim_state[2] = self.slid_total_m
        sim_state[3] = self.drop_m
        sim_state[4] = self.added_mass_kg
        voltage = self._voltage(command_n)
        before = out[itf.OUTP_SAMPLES]
        reason = itf.advance_period(
            *self._period_constants, self.cup.mass_kg, striker_n, pour_kg_s, pour_speed_m_s, fsr.vector, fsr.state, fsr.noise_block,
            history, history_pos, onsets.state, crush_limit_n, voltage, first_sample, n_samples, out,
        )
        # One conversion each to Python floats: cheaper than item reads, and plain floats after.
        self.time_s, _, self.slid_total_m, self.drop_m, self.added_mass_kg = sim_state.tolist()
        values = out.tolist()
        if values[itf.OUTP_SAMPLES] > before:
            self.true_force_n = values[itf.OUTP_TRUE_FORCE]
            self.grip_force_n = values[itf.OUTP_GRIP_FORCE]
            self.normal_force_n = values[itf.OUTP_NORMAL_FORCE]
            self.slide_velocity_m_s = values[itf.OUTP_SLIDE_VZ]
            self.slid_m = values[itf.OUTP_SLID]
            self.max_pad_normal_force_n = values[itf.OUTP_MAX_NORMAL]
            self._striker_down = values[itf.OUTP_STRIKER] > 0
        n_onsets = int(values[itf.OUTP_N_ONSETS])
        if n_onsets:
            onsets.onsets_s.extend(self._onsets_out[:n_onsets].tolist())
            out[itf.OUTP_N_ONSETS] = 0.0
        return reason

    def sync_visuals(self) -> None:
        """Put the striker where a picture should show it (rendering only)."""
        top = float(self.data.qpos[self._cup_qpos + 2]) + CUP_HEIGHT_M / 2
        self.data.mocap_pos[self._striker_mocap, 2] = top + 0.03 + (0.0 if self._striker_down else 0.01)

    @property
    def thumb_texture_phase(self) -> float:
        """Where the thumb's pad is on the wall's texture now, as a fraction of its wavelength:
        where ``grasp`` placed it plus what it has slid since, the hand-over included (a pad
        placed on a dip slides to where the texture holds it)."""
        return float(self.pad_state[0, itf.STATE_SLID_PATH] / self.pads[0, itf.PAD_TEXTURE_WAVELENGTH]) % 1.0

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
