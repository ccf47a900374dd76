"""Diagnostics: energy and volume, free-surface gauges and profiles, record analysis."""
from .analysis import (
    crests,
    fit_standing_wave,
    linear_standing_wave,
    standing_wave_omega,
    standing_wave_period,
    value_at,
)
from .energy import water_energy
from .gauges import surface_elevation, surface_profile

__all__ = [
    "water_energy",
    "surface_elevation",
    "surface_profile",
    "fit_standing_wave",
    "crests",
    "value_at",
    "linear_standing_wave",
    "standing_wave_omega",
    "standing_wave_period",
]
