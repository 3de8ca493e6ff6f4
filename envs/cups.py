"""The cups: the papers' materials, each cup's parameters, and the least force that holds it.

A cup is a thin-walled truncated cone of the rig's size, its wall tapering outwards going
up at the pads (half-angle ``a``; 0 is a straight wall).  Its material brings the weight
paper's equivalent vertical stiffness ``k_e`` per contact side (Table I), the
silicone-on-material friction, the wall's texture, its crush force and the striker's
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
import numbers
from dataclasses import dataclass

from envs.disturbances import DEFAULT_IMPULSE_DURATION_S

GRAVITY_M_S2 = 9.81
CUP_TAPER_DEG = 0.0  # wall half-angle at the pads, unless a material says otherwise
SHEAR_TO_NORMAL = 0.5  # silicone layer: shear stiffness over normal stiffness
TEXTURE_WAVELENGTH_M = 4e-5  # the wall texture's asperity spacing, unless a material says otherwise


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
