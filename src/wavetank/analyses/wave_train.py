"""Regular and irregular wave trains: heights along the flume, harmonics, spectra
(``diagnostics.wave_trains.wave_train_figures``)."""
from __future__ import annotations

import numpy as np

from .base import Analysis


class WaveTrain(Analysis):
    name = "wave_train"

    def applies(self, case) -> bool:
        return case.wavemaker is not None and case.wavemaker.motion in ("regular", "irregular")

    def figures(self, record) -> dict:
        from ..diagnostics.wave_trains import wave_train_figures

        return wave_train_figures(record.case, record.t, record.eta, record.gauge_x)

    def plot(self, record, m: dict, out) -> None:
        from ..diagnostics import wave_analysis as wa
        from ..output.plots import plot_height_along_flume, plot_spectra
        from ..waves.linear import jonswap

        case, wm = record.case, record.case.wavemaker
        if m.get("height_at_gauges"):
            xs = [float(k[1:]) for k in m["height_at_gauges"]]
            settled = None
            if m.get("height_at_gauges_settled"):
                w = m["settled_window"]
                settled = ([float(k[1:]) for k in m["height_at_gauges_settled"]],
                           list(m["height_at_gauges_settled"].values()),
                           f"settled window {w[0]:.1f}–{w[1]:.1f} s")
            plot_height_along_flume(xs, list(m["height_at_gauges"].values()),
                                    out / "height_along_flume.png", m["wavelength"],
                                    title=f"{case.run.name}: wave height along the flume",
                                    settled=settled)
        if wm.motion == "irregular":
            t, eta, gx = record.t, record.eta, record.gauge_x
            j = int(np.argmin(np.abs(gx - (case.gauges.array or case.gauges.x)[0])))
            t_a = wm.ramp + gx[j] / m["group_velocity"] + 2 * wm.tp
            sel = t >= t_a
            if sel.sum() > 64:
                f, S = wa.spectrum(t[sel], eta[sel, j], segments=4)
                plot_spectra(f, S, jonswap(f, wm.hs, wm.tp, wm.gamma), out / "spectrum.png",
                             title=f"{case.run.name}: spectrum at x = {gx[j]:g} m")
