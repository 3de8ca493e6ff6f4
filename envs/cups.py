"""The cups: the papers' materials, each cup's parameters, and the least force that holds it.

A cup is a thin-walled truncated cone of the rig's size, its wall tapering outwards going
up at the pads (half-angle ``a``; 0 is a straight wall).  Its material brings the weight
paper's equivalent vertical stiffness ``k_e`` per contact side (Table I), the
silicone-on-material friction and the wall's roughness, its crush force and the striker's
contact time on its rim.

The least holding force (the thumb's squeeze along the grasp axis) at static friction
``mu_s``: per side the wall takes ``F_N (sin a + mu_s cos a)`` upwards while the thumb's
axial force is ``F_N (cos a - mu_s sin a)``, and two sides carry the weight, so

    F_h = m g (cos a - mu_s sin a) / (2 (sin a + mu_s cos a)).

How the calibrated values were chosen is in ``docs/model.md``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from envs.disturbances import DEFAULT_IMPULSE_DURATION_S

GRAVITY_M_S2 = 9.81
CUP_TAPER_DEG = 0.0  # wall half-angle at the pads, unless a material says otherwise
SHEAR_TO_NORMAL = 0.5  # silicone layer: shear stiffness over normal stiffness
SETTLED_HOLD_S = 0.15  # the contact's age when a grasp has settled (HandSimulator.grasp: hand-over + settling)

# Rate-and-state friction (Baumberger & Caroli, Adv. Phys. 55, 279, 2006; Dieterich 1979;
# Ruina 1983), as fractions of mu0 where the literature gives them so; each inside its range.
RS_A_RATIO = 0.015  # a/mu0, direct effect: 0.01-0.02 for polymers and rocks
RS_B_RATIO = 0.10  # b/mu0, aging: 0.05-0.15
RS_DC_M = 10e-6  # D_c: a few to about 20 um for rough contacts (D_c/v: 1-2 ms at the slips' 5-10 mm/s)
RS_V0_M_S = 1e-6  # v0: about 1 um/s
# The wall's roughness: a stationary Ornstein-Uhlenbeck fluctuation of the friction limit
# along the slid path; friction fluctuates by less than about +-10 % in steady sliding.
ROUGHNESS_AMPLITUDE = 0.03  # standard deviation, relative (a few percent)
ROUGHNESS_CORRELATION_M = 20e-6  # correlation length along the slid path (m), about a contact's size
ROUGHNESS_STEP_M = 2e-6  # profile resolution (m): a tenth of the correlation length
ROUGHNESS_LENGTH_M = 0.05  # profile length (m): longer than any slide before a drop (20 mm)

RS_RANGES = {  # the literature's ranges, enforced
    "rs_a_ratio": (0.01, 0.02, ""),
    "rs_b_ratio": (0.05, 0.15, ""),
    "rs_dc_m": (2e-6, 20e-6, "m"),
    "rs_v0_m_s": (1e-7, 1e-5, "m/s"),
    "roughness_amplitude": (0.0, 0.10, ""),
    "roughness_correlation_m": (5e-6, 100e-6, "m"),
}


@dataclass(frozen=True)
class CupMaterial:
    """A cup material: the paper's equivalent stiffness, the silicone-on-material static
    friction, the crush force, and the wall's taper and the striker's contact time.

    The static friction (at the settled hold time, ``SETTLED_HOLD_S``) is chosen so every
    Table I object is held at the lowest grasp force the weight paper used for it (metal a:
    0.42 kg at 1 N).  It is high for silicone because the papers' grasp force is the
    thumb's squeeze only.  The taper and the contact time are described in
    ``docs/model.md``.
    """

    name: str
    stiffness_n_per_m: float  # k_e, equivalent vertical stiffness per contact side (Table I)
    static_friction: float  # mu_s at the settled hold time
    crush_force_n: float  # normal pad force at which the wall buckles (inf: never)
    taper_deg: float = CUP_TAPER_DEG  # the wall's half-angle at the pads (deg), outwards going up
    striker_contact_s: float = DEFAULT_IMPULSE_DURATION_S  # how long the striker's hit on the rim lasts (s): the softer the rim, the longer


MATERIALS: dict[str, CupMaterial] = {
    "metal": CupMaterial("metal", 107117.0, 2.6, math.inf, taper_deg=0.75, striker_contact_s=0.00275),
    "plastic": CupMaterial("plastic", 38343.0, 1.5, 25.0, taper_deg=6.0, striker_contact_s=0.0055),
    "paper": CupMaterial("paper", 9738.0, 1.6, 8.0, taper_deg=4.0, striker_contact_s=0.0075),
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
    static_friction: float  # mu_s at the settled hold time (SETTLED_HOLD_S)
    crush_force_n: float
    taper_deg: float = CUP_TAPER_DEG
    striker_contact_s: float = DEFAULT_IMPULSE_DURATION_S  # the striker's contact time on the rim (s); simulate_trial's default
    rs_a_ratio: float = RS_A_RATIO  # rate-and-state a/mu0
    rs_b_ratio: float = RS_B_RATIO  # rate-and-state b/mu0
    rs_dc_m: float = RS_DC_M  # rate-and-state D_c (m)
    rs_v0_m_s: float = RS_V0_M_S  # rate-and-state v0 (m/s)
    roughness_amplitude: float = ROUGHNESS_AMPLITUDE  # relative standard deviation of the friction limit along the path
    roughness_correlation_m: float = ROUGHNESS_CORRELATION_M  # its correlation length (m)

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
            crush_force_n=m.crush_force_n,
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
        _check_range("taper_deg", self.taper_deg, *TAPER_RANGE_DEG, "deg")
        _check_range("striker_contact_s", self.striker_contact_s, 1e-3, 0.1, "s")
        for name, (low, high, unit) in RS_RANGES.items():
            _check_range(name, getattr(self, name), low, high, unit)
        if not self.crush_force_n > 0:
            raise ValueError(f"crush_force_n must be > 0 N (inf for never), got {self.crush_force_n}")

    @property
    def mu0(self) -> float:
        """Rate-and-state ``mu0``: the coefficient that gives ``static_friction`` at rest after
        ``SETTLED_HOLD_S`` of contact, ``mu0*(1 + (b/mu0)*ln(1 + t*v0/D_c)) = mu_s``."""
        aging = math.log1p(SETTLED_HOLD_S * self.rs_v0_m_s / self.rs_dc_m)
        return self.static_friction / (1.0 + self.rs_b_ratio * aging)

    def holding_force_n(self, load_kg: float | None = None) -> float:
        """Least grasp force (the thumb's squeeze along the grasp axis) that holds ``load_kg``
        statically at ``static_friction``.

        Per side the wall takes ``F_N*(sin a + mu_s cos a)`` upwards while the thumb's
        axial force is ``F_N*(cos a - mu_s sin a)``; two sides carry the weight.
        """
        load = self.mass_kg if load_kg is None else load_kg
        a = math.radians(self.taper_deg)
        mu = self.static_friction
        per_newton = 2.0 * (math.sin(a) + mu * math.cos(a)) / (math.cos(a) - mu * math.sin(a))
        return load * GRAVITY_M_S2 / per_newton


def roughness_profiles(rng: np.random.Generator | None, n_pads: int, cup: CupParameters) -> np.ndarray:
    """One roughness profile per pad, ``eps`` every ``ROUGHNESS_STEP_M`` of slid path: an
    Ornstein-Uhlenbeck process of standard deviation ``roughness_amplitude`` and correlation
    length ``roughness_correlation_m``, stationary from its first point, drawn exactly
    (``eps[k+1] = rho*eps[k] + amplitude*sqrt(1 - rho^2)*xi``, ``rho = exp(-step/length)``).
    ``rng`` None gives a smooth wall (zeros)."""
    n = int(round(ROUGHNESS_LENGTH_M / ROUGHNESS_STEP_M))
    if rng is None or cup.roughness_amplitude == 0.0:
        return np.zeros((n_pads, n))
    from scipy.signal import lfilter

    rho = math.exp(-ROUGHNESS_STEP_M / cup.roughness_correlation_m)
    xi = rng.standard_normal((n_pads, n))
    xi[:, 1:] *= math.sqrt(1.0 - rho * rho)
    return cup.roughness_amplitude * lfilter([1.0], [1.0, -rho], xi, axis=1)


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


def _check_range(name: str, value: float, low: float, high: float, unit: str) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and low <= value <= high):
        raise ValueError(f"{name} must be in [{low}, {high}] {unit}, got {value!r}")
