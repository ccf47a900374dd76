"""Diagnostics: post-processing of gauge records (fits, crests, linear theory)."""
from .analysis import (
    crests,
    fit_standing_wave,
    linear_standing_wave,
    standing_wave_omega,
    standing_wave_period,
    value_at,
)

__all__ = [
    "fit_standing_wave",
    "crests",
    "value_at",
    "linear_standing_wave",
    "standing_wave_omega",
    "standing_wave_period",
]
