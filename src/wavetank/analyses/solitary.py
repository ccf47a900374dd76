"""A solitary wave from the paddle: crest height and position from a profile, celerity from
the gauges."""
from __future__ import annotations

import math

from ..diagnostics import analysis
from .base import Analysis

# the paper's figure: the profile at t = 8 s; its keys also under their old names
_T8_ALIASES = {"crest_height": "crest_height_t8",
               "crest_height_over_target": "crest_height_t8_over_target",
               "crest_height_peak_sample_over_target": "crest_height_t8_peak_sample_over_target",
               "crest_fit_rms_residual_over_target": "crest_fit_rms_residual_t8_over_target",
               "crest_position": "crest_position_t8",
               "crest_position_theory": "crest_position_theory_t8",
               "crest_position_theory_exact_celerity":
                   "crest_position_theory_exact_celerity_t8"}


def solitary_metrics(case, record, t_profile: float = 8.0) -> dict:
    """Crest height and position from the profile at ``t_profile`` (``crest_profile_time``),
    celerity from the gauges.

    Each crest is a least-squares fit of A sech²((x − x0)/w) to the upper half of the pulse
    (``analysis.fit_pulse``): the particles' η is noisy (about ±1.5% of H sample to sample),
    and the largest sample is biased upwards by that noise. The largest samples (refined by a
    parabola) are kept as ``*_peak_sample``. At t_profile = 8 s (the paper's figure) each
    crest key is also written under its old name with ``_t8``."""
    from ..waves import exact_celerity, first_order

    H, d, g = case.wavemaker.height, case.initial.depth, case.fluid.gravity
    wave1 = first_order(H, d, g)
    out = {"target_height": H, "celerity_theory": exact_celerity(H, d, g),
           "celerity_sqrt_g_d_plus_h": math.sqrt(g * (d + H)),
           "crest_profile_time": float(t_profile),
           "crest_height": None, "crest_position": None, "crest_position_theory": None,
           "crest_position_theory_exact_celerity": None,
           "celerity_measured": None, "height_at_gauges": {}}
    t0 = record.paddle_t0
    prof = record.profiles.get(round(t_profile, 9))
    if prof is not None:
        fit = analysis.fit_pulse(*prof)
        _, ep, _ = analysis.highest_peak(*prof)
        out["crest_height"] = fit["height"]
        out["crest_height_over_target"] = fit["height"] / H
        out["crest_height_peak_sample_over_target"] = float(ep / H)
        out["crest_fit_rms_residual_over_target"] = fit["rms_residual"] / H
        out["crest_position"] = fit["x0"]
        if t0 is not None:
            out["crest_position_theory"] = float(wave1.c * (t_profile - t0))
            out["crest_position_theory_exact_celerity"] = float(
                out["celerity_theory"] * (t_profile - t0))
    t, eta = record.t, record.eta
    peaks = []
    for j, xg in enumerate(record.gauge_x):
        if xg <= 0.0 or xg >= case.domain.length:
            continue
        tp, hp, interior = analysis.highest_peak(t, eta[:, j])
        if interior and hp > 0.5 * H:
            fit = analysis.fit_pulse(t, eta[:, j])
            peaks.append((float(xg), fit["x0"], fit["height"], hp))
    peaks.sort()
    out["height_at_gauges"] = {f"x{xg:g}": h / H for xg, _, h, _ in peaks}
    out["height_at_gauges_peak_sample"] = {f"x{xg:g}": hp / H for xg, _, _, hp in peaks}
    out["crest_time_at_gauges"] = {f"x{xg:g}": tc for xg, tc, _, _ in peaks}
    if len(peaks) >= 2:
        (xa, ta, _, _), (xb, tb, _, _) = peaks[0], peaks[-1]
        out["celerity_measured"] = (xb - xa) / (tb - ta)
        out["celerity_gauges"] = [xa, xb]
    if abs(t_profile - 8.0) < 1e-12:
        out.update({old: out[new] for new, old in _T8_ALIASES.items() if new in out})
    return out


class Solitary(Analysis):
    name = "solitary"

    def __init__(self, profile_time: float = 8.0):
        self.profile_time = float(profile_time)

    def applies(self, case) -> bool:
        return case.wavemaker is not None and case.wavemaker.motion == "solitary"

    def figures(self, record) -> dict:
        return solitary_metrics(record.case, record, self.profile_time)
