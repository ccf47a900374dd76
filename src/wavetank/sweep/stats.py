"""Statistics a study needs from its results table.

- :func:`seed_statistics`: several seeds of one sea: mean, standard deviation, count and the
  half-width of a 95% confidence interval of the mean (Student's t) per group.
- :func:`richardson`: a refinement ladder: the observed order of convergence and the
  Richardson-extrapolated value, with Roache's grid convergence index (GCI) of the finest run.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import optimize, stats


def seed_statistics(df: pd.DataFrame, keys: list[str], by: list[str] | None = None,
                    completed_only: bool = True) -> pd.DataFrame:
    """Mean, std, count and 95% CI half-width of ``keys`` over the rows of each ``by`` group
    (all rows together without ``by``); rows whose status is not 'completed' are left out."""
    d = df[df["status"] == "completed"] if completed_only and "status" in df else df
    groups = d.groupby(by) if by else [((), d)]
    out = []
    for label, g in groups:
        row = dict(zip(by or [], label if isinstance(label, tuple) else (label,)))
        for k in keys:
            x = pd.to_numeric(g[k], errors="coerce").dropna().to_numpy(float)
            n = len(x)
            mean = float(x.mean()) if n else math.nan
            std = float(x.std(ddof=1)) if n > 1 else math.nan
            half = float(stats.t.ppf(0.975, n - 1) * std / math.sqrt(n)) if n > 1 else math.nan
            row.update({f"{k}_mean": mean, f"{k}_std": std, f"{k}_count": n, f"{k}_ci95": half})
        out.append(row)
    return pd.DataFrame(out)


@dataclass(frozen=True)
class Richardson:
    order: float            # observed order p of f(h) = f0 + C h^p
    extrapolated: float     # f0, the value at h -> 0
    gci_fine: float         # Roache's GCI of the finest run (safety factor 1.25), relative
    h: tuple
    f: tuple


def richardson(h, f, safety: float = 1.25) -> Richardson:
    """Fit ``f(h) = f0 + C h^p`` to three or more runs of spacing ``h`` (any ratios).

    Three runs give the exact solution of the three equations (the classical formula when the
    ratio is constant); more runs give the least-squares fit. Raises ValueError where the runs
    do not converge monotonically (no order can be observed)."""
    h = np.asarray(h, float)
    f = np.asarray(f, float)
    if h.size < 3 or h.size != f.size:
        raise ValueError("a refinement ladder needs three or more (h, f) pairs")
    order = np.argsort(h)
    h, f = h[order], f[order]
    if np.any(np.diff(h) <= 0):
        raise ValueError("the spacings h must differ")
    d = np.diff(f)
    if not (np.all(d > 0) or np.all(d < 0)):
        raise ValueError(f"f does not change monotonically with h ({f.tolist()}): no order "
                         "of convergence can be observed; refine further or check the runs")

    def fit(p):
        A = np.column_stack([np.ones_like(h), h ** p])
        coef, *_ = np.linalg.lstsq(A, f, rcond=None)
        return coef, float(np.sum((A @ coef - f) ** 2))

    if h.size == 3:
        r21, r32 = h[1] / h[0], h[2] / h[1]
        e21, e32 = f[1] - f[0], f[2] - f[1]

        def g(p):   # zero where e32 / e21 = r21^p (r32^p - 1) / (r21^p - 1)
            return e32 * (r21 ** p - 1) - e21 * r21 ** p * (r32 ** p - 1)
        lo, hi = 1e-3, 20.0
        if g(lo) * g(hi) > 0:
            raise ValueError("no positive order fits these three runs")
        p = optimize.brentq(g, lo, hi)
    else:
        p = optimize.minimize_scalar(lambda q: fit(q)[1], bounds=(1e-3, 20.0),
                                     method="bounded").x
    (f0, c), _ = fit(p)
    r = h[1] / h[0]
    gci = safety * abs((f[1] - f[0]) / f[0]) / (r ** p - 1) if f[0] != 0 else math.nan
    return Richardson(order=float(p), extrapolated=float(f0), gci_fine=float(gci),
                      h=tuple(h.tolist()), f=tuple(f.tolist()))
