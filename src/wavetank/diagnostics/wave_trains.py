"""Wave-train figures from gauge records (regular and irregular waves, issue #8).

* ``wave_train_figures(case, t, eta, gauge_x)``: heights at each gauge after the train has
  arrived, the same over one settled window common to all gauges, the generated height one
  wavelength out, the far-to-near ratios, the reflection coefficient and incident height from
  ``gauges.array`` and ``gauges.near_array`` (Mansard–Funke least squares over the band
  0.5–1.5 f; for regular waves also at the wave's own frequency, ``…_first_harmonic…``, with
  the array's best-fitting wavenumber), the spectral Hs and peak for irregular seas.
* ``wave_train_figures_of_run(run_dir)``: the same from a run's saved case and gauges.csv.
* ``linear_theory_figures`` / ``nls_theory_figures``: the same analysis of the records linear
  wavemaker theory (``waves.linear.linear_far_field``) and the deep-water NLS envelope
  (``waves.envelope``) give for the case's paddle and gauges: the references a run's figures
  are read against.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..case import Case, load_case
from ..output.timeseries import read_csv_header, read_csv_series
from ..waves.envelope import envelope_coefficients, nls_envelope
from ..waves.linear import group_velocity, linear_far_field, wavenumber
from . import wave_analysis as wa


# Periods after the wave group's arrival (ramp + x / c_g) before a gauge's record counts as
# settled: the front of a ramped train overshoots. In theory little: regular_deep's linear
# records overshoot under 2.3% at 10 wavelengths 2 periods on, the NLS envelope's 1.07–1.13 H
# there (within 2% four to six periods after that peak). The simulated front reads 1.3–1.4 H
# at 10–11 wavelengths, 1.10 H 4.9 periods past the arrival and 1.03 H 6.9 past it (12.5 m).
SETTLE_PERIODS = 8


def gauge_positions(run_dir: str | Path) -> list[float]:
    """The gauges' x (m) from the header of a run's gauges.csv."""
    return [float(v) for v in
            read_csv_header(Path(run_dir) / "gauges.csv")["gauge_x_m"].split()]


def wave_train_figures_of_run(run_dir: str | Path) -> dict:
    """:func:`wave_train_figures` of a finished (or stopped) run, from its saved ``case.toml``
    and ``gauges.csv``: re-measure a run without running it again."""
    run_dir = Path(run_dir)
    case = load_case(run_dir / "case.toml")
    if case.wavemaker is None or case.wavemaker.motion not in ("regular", "irregular"):
        raise ValueError(f"{run_dir}: not a wave-train run (wavemaker.motion must be "
                         "'regular' or 'irregular')")
    cols, data = read_csv_series(run_dir / "gauges.csv")
    xs = gauge_positions(run_dir)
    if len(xs) != len(cols) - 1:
        raise ValueError(f"{run_dir / 'gauges.csv'}: {len(xs)} gauge positions in the header "
                         f"for {len(cols) - 1} columns")
    return wave_train_figures(case, data[:, 0], data[:, 1:], xs)


def linear_theory_figures(case: Case, gauge_x, dt: float | None = None) -> dict:
    """:func:`wave_train_figures` of the records an ideal linear flume's gauges would give for
    the case's paddle motion (``waves.linear.linear_far_field``): what the same analysis
    reads of the ramp's front and the dispersion alone, to set against the run's."""
    from ..waves.paddle_law import motion_from_case as build_motion, still_depth_at_paddle

    wm = case.wavemaker
    law = build_motion(case)
    T = wm.period if wm.motion == "regular" else wm.tp
    xs = np.asarray(gauge_x, float)
    t, eta = linear_far_field(law.position, xs, case.time.end, still_depth_at_paddle(case),
                              case.fluid.gravity, paddle=wm.kind,
                              hinge_fraction=getattr(law, "hinge_fraction", 1.0),
                              f_max=(2.0 if wm.motion == "regular" else 3.0) / T,
                              dt=dt or case.output.interval)
    return wave_train_figures(case, t, eta.T, xs)


def nls_theory_figures(case: Case, gauge_x, dt: float | None = None) -> dict:
    """:func:`wave_train_figures` of the weakly nonlinear (deep-water NLS) envelope of the
    case's regular train, entering at the target height with the case's half-cosine ramp
    (``waves.envelope``): how far the front's overshoot and the Benjamin–Feir modulation go
    in theory. None for irregular waves and below kd = 2, where the deep-water envelope
    equation does not hold (below kd = 1.36 a train is not even Benjamin–Feir unstable)."""
    wm = case.wavemaker
    if wm.motion != "regular":
        return None
    d, g, T, end = case.initial.depth, case.fluid.gravity, wm.period, case.time.end
    xs = np.asarray(gauge_x, float)
    c = envelope_coefficients(T, d, g)
    if c["k0"] * d < 2.0:
        return None
    dt = dt or case.output.interval
    span = end + 2 * wm.ramp + float(xs.max(initial=0.0)) * c["inverse_group_velocity"]
    tau = np.arange(-0.25 * span, 1.5 * span, dt)
    r = np.clip(tau / wm.ramp, 0.0, 1.0) if wm.ramp > 0 else (tau >= 0).astype(float)
    down = np.clip((span - tau) / max(wm.ramp, T), 0.0, 1.0)     # back to rest after the run
    a = 0.5 * wm.height * 0.5 * (1 - np.cos(np.pi * r)) * 0.5 * (1 - np.cos(np.pi * down))
    order = np.argsort(xs)
    A, t_lab = nls_envelope(a, tau, xs[order], T, d, g)
    t = np.arange(0.0, end + 0.5 * dt, dt)
    w0 = 2 * math.pi / T
    eta = np.empty((t.size, xs.size))
    for i, j in enumerate(order):
        Aj = np.interp(t, t_lab[i], A[i].real) + 1j * np.interp(t, t_lab[i], A[i].imag)
        eta[:, j] = np.real(Aj * np.exp(1j * (c["k0"] * xs[j] - w0 * t)))
    return wave_train_figures(case, t, eta, xs)


def wave_train_figures(case: Case, t: np.ndarray, eta: np.ndarray, gauge_x) -> dict:
    """Regular waves: mean zero-crossing height at each gauge once the wave train has arrived
    (t > ramp + x/c_g + 2T), over the target; the generated height at the first gauge at least
    one wavelength from the paddle; the last gauge's height over it. The same heights over one
    *settled* window common to all gauges (from ramp + x_far/c_g + ``SETTLE_PERIODS`` T to the
    end; ``*_settled``). Irregular waves: spectral Hs and peak frequency at each gauge. Both:
    the reflection coefficient and the incident height from the gauge array, and with a
    ``near_array`` its incident height over the same window and the far one's over it."""
    wm, d, g = case.wavemaker, case.initial.depth, case.fluid.gravity
    gauge_x = np.asarray(gauge_x, float)
    T = wm.period if wm.motion == "regular" else wm.tp
    k = wavenumber(2 * math.pi / T, d, g)
    cg = group_velocity(k, d, g)
    wavelength = 2 * math.pi / k
    target = wm.height if wm.motion == "regular" else wm.hs
    out = {"wavelength": wavelength, "kd": k * d, "group_velocity": cg, "target_height": target}
    heights, harmonic = {}, {}
    for j, xg in enumerate(gauge_x):
        t_a = wm.ramp + xg / cg + 2 * T
        if t[-1] - t_a < 3 * T:
            continue
        sel = t >= t_a
        if wm.motion == "regular":
            h = wa.mean_height(t[sel], eta[sel, j], t_a, t[-1])
            if h is not None:
                heights[float(xg)] = h
            hh = wa.harmonic_heights(t[sel], eta[sel, j], T, t_a, t[-1])
            if hh is not None:
                harmonic[float(xg)] = hh
        else:
            f, S = wa.spectrum(t[sel], eta[sel, j], segments=4)
            heights[float(xg)] = wa.spectral_hs(f, S, 0.3 / T, 3.0 / T)
            # Hs over the last repeat period of the paddle signal where the record holds one
            # after the groups' arrival: exact for linear waves, where a window that is not
            # one reads the sea's groups (linear theory's irregular_jonswap: 0.90–1.18 of
            # the target at its gauges over 17–70 s)
            rp = _last_repeat_period(t, _repeat(case), t_a)
            if rp is not None:
                f1, S1 = wa.spectrum(t[rp], eta[rp, j], segments=1, taper=False)
                heights[float(xg)] = wa.spectral_hs(f1, S1, 0.3 / T, 3.0 / T)
                out.setdefault("hs_over_repeat_period_at_gauges", []).append(float(xg))
            out.setdefault("peak_frequency_at_gauges", {})[f"x{xg:g}"] = float(f[np.argmax(S)])
            out["spectral_bin"] = float(f[1] - f[0])
            out["target_peak_frequency"] = 1.0 / T
    out["height_at_gauges"] = {f"x{x:g}": h / target for x, h in heights.items()}
    if harmonic:
        # the first harmonic's height (what the transfer function predicts), the second's
        # over the first, and the mean level (m) over the same whole periods
        out["first_harmonic_height_at_gauges"] = {f"x{x:g}": h["first"] / target
                                                  for x, h in harmonic.items()}
        out["second_over_first_harmonic_at_gauges"] = {
            f"x{x:g}": h["second"] / h["first"] if h["first"] > 0 else None
            for x, h in harmonic.items()}
        out["mean_level_at_gauges"] = {f"x{x:g}": h["mean"] for x, h in harmonic.items()}
    x1 = _first_beyond(heights, wavelength)
    if x1 is not None:
        out["generated_height"] = heights[x1]
        out["generated_height_over_target"] = heights[x1] / target
        out["generated_height_gauge"] = x1
        if x1 in harmonic:
            out["generated_first_harmonic_over_target"] = harmonic[x1]["first"] / target
        far = max(heights)
        out["height_far_over_near"] = heights[far] / heights[x1]
        out["height_far_gauge"] = far
        out["wavelengths_between"] = (far - x1) / wavelength
    if wm.motion == "regular":
        out.update(_settled(case, t, eta, gauge_x, T, cg, wavelength, target))
    # the far array's window (the settled one where there is one); the near array's the same
    t_a = out["settled_window"][0] if "settled_window" in out else \
        wm.ramp + max(case.gauges.array, default=0.0) / cg + 2 * T
    n_per = max(1, int((t[-1] - t_a) / T))
    window = (t >= t[-1] - n_per * T - 1e-9) & (t >= t_a - 1e-9)
    if wm.motion == "irregular":
        # the paddle signal repeats every wm.duration (its components are whole harmonics of
        # 1/duration): where the record holds one repeat period after the peak's groups
        # have arrived, split exactly the last one, so each component falls on one bin and
        # none leaks into its neighbours (whose k differ): linear theory's incident-only
        # records read K_r 0.0005 over the 40–100 s repeat period of irregular_jonswap's
        # array, 0.048 over 10–70 s and 0.055 over 19.6–70 s (a window that is not one)
        rp = _last_repeat_period(t, _repeat(case), t_a)
        if rp is not None:
            window = rp
        out["array_window_is_repeat_period"] = rp is not None
    f_max = 1.5 / T if wm.motion == "regular" else 3.0 / T
    for suffix, xs in (("", case.gauges.array), ("_near_array", case.gauges.near_array)):
        if len(xs) < 2 or window.sum() <= 16:
            continue
        cols = [int(np.argmin(np.abs(gauge_x - a))) for a in xs]
        try:
            r = wa.incident_reflected(t[window], eta[window][:, cols].T, xs, d, g, 0.5 / T,
                                      f_max)
        except ValueError:
            continue
        h_i = r["hs_incident"] if wm.motion == "irregular" else r["hs_incident"] / math.sqrt(2)
        out[f"reflection_coefficient{suffix}"] = r["reflection_coefficient"]
        out[f"split_misfit{suffix}"] = r["misfit_over_incident"]
        out.update(_noise_figures(r, suffix))
        if wm.motion == "irregular":
            # the free waves about the peak only: from 1.5 fp up the split also reads the
            # peak's bound second harmonics (at 2 fp, travelling with 2 k_p, not k(2 f_p)),
            # and waves of 8–16 cells per wavelength (at 2–3 fp in irregular_jonswap) whose
            # energy differs by 20–50% between gauges 0.3 m apart
            r_p = wa.incident_reflected(t[window], eta[window][:, cols].T, xs, d, g, 0.5 / T,
                                        1.5 / T)
            out[f"reflection_coefficient_peak_band{suffix}"] = r_p["reflection_coefficient"]
            out[f"split_misfit_peak_band{suffix}"] = r_p["misfit_over_incident"]
            out.update(_noise_figures(r_p, f"_peak_band{suffix}"))
            if len(xs) >= 4:
                # the whole band again, with an incident bound wave fitted from 1.5 fp up
                r_b = wa.incident_reflected(t[window], eta[window][:, cols].T, xs, d, g,
                                            0.5 / T, f_max, bound_from=1.5 / T)
                out[f"reflection_coefficient_bound_fitted{suffix}"] = \
                    r_b["reflection_coefficient"]
                out[f"split_misfit_bound_fitted{suffix}"] = r_b["misfit_over_incident"]
                out[f"bound_hs{suffix}"] = r_b["hs_bound"]
                out.update(_noise_figures(r_b, f"_bound_fitted{suffix}"))
        out["incident_height_at_array" if not suffix else f"incident_height{suffix}"] = h_i
        out[f"array_window{suffix}"] = [float(t[window][0]), float(t[window][-1])]
        if wm.motion == "regular":
            out.update(_first_harmonic_split(t[window], eta[window][:, cols].T, xs, T, d, g,
                                             suffix or "_at_array"))
    if out.get("incident_height_near_array") and out.get("incident_height_at_array"):
        out["incident_far_over_near"] = (out["incident_height_at_array"]
                                         / out["incident_height_near_array"])
    far, near = (out.get(f"incident_first_harmonic_height{s}") for s in ("_at_array",
                                                                          "_near_array"))
    if far and near:
        out["incident_first_harmonic_far_over_near"] = far / near
    return out


def _repeat(case) -> float:
    """The irregular paddle signal's repeat period: wavemaker.duration, by default the run's
    end (as ``waves.make_motion`` builds it)."""
    wm = case.wavemaker
    return wm.duration if wm.duration is not None else case.time.end


def _last_repeat_period(t: np.ndarray, duration: float, t_from: float) -> np.ndarray | None:
    """The samples of the record's last ``duration`` seconds (one repeat period of an
    irregular paddle signal, its end sample left out as the period's start again), or None
    where that period would begin before ``t_from``."""
    if t[-1] - duration < t_from - 1e-9:
        return None
    return (t >= t[-1] - duration - 1e-9) & (t < t[-1] - 1e-9)


def _noise_figures(split: dict, suffix: str) -> dict:
    """The split's noise floor and K_r with it taken out (three or more gauges), named with
    ``suffix``."""
    return {f"{key}{suffix}": split[key] for key in ("reflection_noise_floor",
                                                      "reflection_coefficient_noise_corrected")
            if key in split}


def _first_harmonic_split(t, etas, xs, T: float, d: float, g: float, suffix: str) -> dict:
    """The array's split at the wave's own frequency (``incident_reflected_harmonic``):
    ``reflection_coefficient_first_harmonic…``, ``incident_first_harmonic_height…`` (m), and
    with three gauges the best-fitting wavenumber over linear theory's and K_r with it."""
    r = wa.incident_reflected_harmonic(t, etas, xs, T, d, g)
    if r is None:
        return {}
    out = {f"reflection_coefficient_first_harmonic{suffix}": r["reflection_coefficient"],
           f"incident_first_harmonic_height{suffix}": r["incident_height"]}
    if "wavenumber_over_linear" in r:
        out[f"wavenumber_over_linear{suffix}"] = r["wavenumber_over_linear"]
        out[f"reflection_coefficient_fitted_k{suffix}"] = r["reflection_coefficient_fitted_k"]
    return out


def _first_beyond(heights: dict, wavelength: float):
    """The nearest gauge at least one wavelength from the paddle, or None."""
    near = [x for x in heights if x >= wavelength * (1 - 1e-6)]
    return min(near) if near else None


def _settled(case: Case, t, eta, gauge_x, T: float, cg: float, wavelength: float,
             target: float) -> dict:
    """Heights over whole periods from ramp + x_far / c_g + SETTLE_PERIODS T to the end, the
    same window at every gauge inside the flume; {} if that leaves under 4 periods."""
    inside = gauge_x[(gauge_x > 0.0) & (gauge_x < case.domain.length)]
    if not inside.size:
        return {}
    t_s = case.wavemaker.ramp + float(inside.max()) / cg + SETTLE_PERIODS * T
    n_per = int((t[-1] - t_s) / T)
    if n_per < 4:
        return {}
    t_s = t[-1] - n_per * T
    sel = t >= t_s
    hs, fh = {}, {}
    for j, xg in enumerate(gauge_x):
        if not 0.0 < xg < case.domain.length:
            continue
        h = wa.mean_height(t[sel], eta[sel, j], t_s, t[-1])
        hh = wa.harmonic_heights(t[sel], eta[sel, j], T, t_s, t[-1])
        if h is not None:
            hs[float(xg)] = h
        if hh is not None:
            fh[float(xg)] = hh["first"]
    out = {"settled_window": [float(t_s), float(t[-1])],
           "height_at_gauges_settled": {f"x{x:g}": h / target for x, h in hs.items()},
           "first_harmonic_height_at_gauges_settled": {f"x{x:g}": h / target
                                                       for x, h in fh.items()}}
    x1 = _first_beyond(hs, wavelength)
    if x1 is not None:
        far = max(hs)
        out["height_far_over_near_settled"] = hs[far] / hs[x1]
        if x1 in fh and far in fh and fh[x1] > 0:
            out["first_harmonic_far_over_near_settled"] = fh[far] / fh[x1]
    return out
