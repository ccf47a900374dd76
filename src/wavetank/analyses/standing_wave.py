"""The standing wave (``initial.surface = "cosine"``): period, energy loss and the 4th crest."""
from __future__ import annotations

import math

from ..diagnostics import analysis
from .base import Analysis


def standing_wave_metrics(case, t, e, eta_mid, depth, status: str | None = "completed") -> dict:
    """Period (fit over the whole record), energy loss and 4th-crest amplitude after 4 periods.

    A figure the record cannot give is None with its reason in ``<figure>_reason``: a run that
    failed (its record ends in a blow-up) measures nothing; the amplitude ratio and the energy
    loss after 4 periods need a record of 4 periods."""
    g = case.fluid.gravity
    k = case.initial.wavenumber(case.domain.length)
    T = analysis.standing_wave_period(k, depth, g)
    # two layers (air of thickness h_a under a rigid lid): ω² = gk(ρw − ρa)/(ρw coth kd + ρa coth kh_a)
    rw, ra = case.fluid.rho_water, case.fluid.rho_air
    h_air = case.domain.height - depth
    w2l = math.sqrt(g * k * (rw - ra) / (rw / math.tanh(k * depth) + ra / math.tanh(k * h_air)))
    out = {"period_theory": T, "period_theory_two_layer": 2 * math.pi / w2l,
           "period_measured": None, "energy_loss_after_4_periods": None,
           "amplitude_ratio_after_4_periods": None, "fundamental_amplitude": None,
           "fundamental_decay_rate": None}
    measured = ("period_measured", "fundamental_amplitude", "fundamental_decay_rate",
                "energy_loss_after_4_periods", "amplitude_ratio_after_4_periods")
    if status == "failed":
        for k in measured:
            out[f"{k}_reason"] = "the run failed: its record ends in the blow-up"
        return out
    if len(t) < 10 or t[-1] - t[0] < T:
        for k in measured:
            out[f"{k}_reason"] = (f"the record ({t[-1] - t[0] if len(t) else 0:.3g} s) is "
                                  f"shorter than a period ({T:.4g} s)")
        return out
    w = 2 * math.pi / T
    w2 = math.sqrt(2 * k * g * math.tanh(2 * k * depth))
    fit = analysis.fit_standing_wave(t, eta_mid, w, w2)
    out["period_measured"] = fit["period"]
    out["fundamental_amplitude"] = fit["amplitude"]
    out["fundamental_decay_rate"] = fit["decay_rate"]
    total = e[:, 0] + e[:, 1]
    if t[-1] >= 4 * T:
        out["energy_loss_after_4_periods"] = float(1.0 - analysis.value_at(t, total, 4 * T)
                                                   / total[0])
    else:
        for k in ("energy_loss_after_4_periods", "amplitude_ratio_after_4_periods"):
            out[f"{k}_reason"] = (f"the record ends at t = {t[-1]:.4g} s, before 4 periods "
                                  f"(4 T = {4 * T:.4g} s)")
        return out
    # at x = L/2 the surface starts in a trough (cos(kL/2) = -1 for k = 2π/L); crests at
    # T/2, 3T/2, ...: the 4th crest is near 3.5 T
    tc, ec = analysis.crests(t, eta_mid)
    keep = ec > 0.2 * case.initial.amplitude      # real crests, not ripples in a trough
    tc, ec = tc[keep], ec[keep]
    if len(tc) >= 4:
        out["amplitude_ratio_after_4_periods"] = float(ec[3] / case.initial.amplitude)
        out["fourth_crest_time"] = float(tc[3])
    else:
        out["amplitude_ratio_after_4_periods_reason"] = (
            f"{len(tc)} crests above 0.2 a at x = L/2 in 4 periods (the ratio takes the 4th)")
    return out


class StandingWave(Analysis):
    name = "standing_wave"

    def applies(self, case) -> bool:
        return case.initial.surface == "cosine"

    def figures(self, record) -> dict:
        c = record.case
        return standing_wave_metrics(c, record.t, record.energy,
                                     record.gauge(0.5 * c.domain.length), record.still_depth,
                                     status=record.status)

    def gauge_theory(self, record):
        c = record.case
        k = c.initial.wavenumber(c.domain.length)
        return {x: analysis.linear_standing_wave(x, record.t, c.initial.amplitude, k,
                                                 record.still_depth, c.fluid.gravity)
                for x in record.gauge_x}
