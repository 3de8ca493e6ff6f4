"""Engineered features from the FSR stream: FFT weight estimate, Haar-DWT slip energy, the
grip-force-decline model, the FSR-read load, and feature groups as observations.

Plain numpy and pywavelets (the observation wrapper also needs gymnasium), no MuJoCo, so
the same code runs on simulated traces and on recorded ones (``python -m features analyze``).
"""

from features.slip import (
    PAPER_A1,
    PAPER_A2,
    SLIP_THRESHOLD_D1SQ,
    GripDeclineFit,
    SlipDetector,
    fit_grip_decline,
    haar_d1_energy,
    haar_d1_energy_per_sample,
    predict_grip_decline,
    slip_declarations,
)
from features.load import LoadTracker, load_trace
from features.stiffness import StiffnessEstimate, estimate_stiffness
from features.streaming import ImpulseOnsetDetector, StreamingMassEstimator
from features.weight import MASS_METHODS, MassEstimate, estimate_mass, frequency_from_mass, mass_from_frequency
from features.observations import DEFAULT_FEATURE_GROUPS, FEATURE_GROUPS, FeatureObservation, validate_feature_groups

__all__ = [
    "DEFAULT_FEATURE_GROUPS",
    "FEATURE_GROUPS",
    "MASS_METHODS",
    "PAPER_A1",
    "PAPER_A2",
    "SLIP_THRESHOLD_D1SQ",
    "FeatureObservation",
    "GripDeclineFit",
    "ImpulseOnsetDetector",
    "LoadTracker",
    "MassEstimate",
    "SlipDetector",
    "StiffnessEstimate",
    "StreamingMassEstimator",
    "estimate_mass",
    "estimate_stiffness",
    "fit_grip_decline",
    "haar_d1_energy",
    "haar_d1_energy_per_sample",
    "load_trace",
    "frequency_from_mass",
    "mass_from_frequency",
    "predict_grip_decline",
    "slip_declarations",
    "validate_feature_groups",
]
