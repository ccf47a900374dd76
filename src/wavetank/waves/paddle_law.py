"""A validated case's paddle: its motion law (and, with active absorption, the feedback around
it), built straight from the case's ``[wavemaker]`` table, which the schema has checked.

Post-processing (``wavetank analyse``, the theory figures) reads the same laws from a saved
``case.toml`` through these functions, without building a model."""
from __future__ import annotations

from .motion import IrregularPaddle, RegularPaddle, Sinusoid, TimeSeries, solitary_law


def still_depth_at_paddle(case) -> float:
    """initial.depth less the bed's height at x = 0 (initial.depth is the still-water level)."""
    bed = case.bed.profile() if case.bed is not None else None
    return case.initial.depth - (float(bed(0.0)) if bed is not None else 0.0)


def hinge_depth(case) -> float:
    """The flap's hinge depth below still water (m), checked against the water depth."""
    depth = still_depth_at_paddle(case)
    hd = case.wavemaker.hinge_depth
    if hd is None:
        return depth
    if hd > depth * (1.0 + 1e-12):
        raise ValueError(f"wavemaker.hinge_depth = {hd:g} m is below the bed (the still-water "
                         f"depth at the paddle is {depth:g} m): use hinge_depth ≤ {depth:g}")
    return min(hd, depth)


def hinge_fraction(case) -> float:
    """d_h / d: 1 for a piston (the formulae's flap hinged at the bed is its limit)."""
    return hinge_depth(case) / still_depth_at_paddle(case) if case.wavemaker.kind == "flap" \
        else 1.0


def motion_from_case(case):
    """The paddle's motion law, or None for a closed basin."""
    wm = case.wavemaker
    if wm is None:
        return None
    d, g, t_end = still_depth_at_paddle(case), case.fluid.gravity, case.time.end
    if wm.motion == "solitary":
        return solitary_law(wm.height, wm.theory, d, g, t_end)
    if wm.motion == "sinusoid":
        return Sinusoid(wm.amplitude, wm.period, ramp=wm.ramp)
    if wm.motion == "regular":
        return RegularPaddle(wm.height, wm.period, d, g, ramp=wm.ramp, paddle=wm.kind,
                             hinge_fraction=hinge_fraction(case),
                             second_order=wm.second_order)
    if wm.motion == "irregular":
        return IrregularPaddle(wm.hs, wm.tp, wm.gamma, wm.duration or t_end, wm.seed, d, g,
                               ramp=wm.ramp, paddle=wm.kind, hinge_fraction=hinge_fraction(case))
    return TimeSeries.from_csv(wm.file)
