"""Maljaars et al. (2017), Section 4.2.2 and Fig. 7: a solitary wave (H/d = 0.625) shoals,
plunges and breaks over a submerged bar, on an unstructured gmsh mesh (``cases/solitary_bar.toml``:
the bar's geometry and the Grilli et al. 1997 prediction are documented there).

Runs the full case once, keeping a light frame (mesh nodes, nodal pressure, water particles)
every ``--frame-every`` simulated seconds (saved to ``<out>/frames.npz``, so ``--replot``
redraws without a rerun), then writes into ``validation/results/``:

* ``fig7_shoaling.png``, ``fig7_plunging.png``, ``fig7_breaking.png``: the mesh coloured by
  pressure with the water particles (their outline is the free surface) over it, zoomed on the
  breaking region; ``fig7.png``: the three stacked; ``fig7_paper_times.png``: t = 4.5, 5.0,
  5.5 s, the paper's times;
* ``solitary_bar.json``: wall time, breaking time / position / depth, S0 and the predicted and
  observed breaker types, volume drift (particle count and area under the free surface), the
  locate cost on this mesh against a structured one, the frame times, and the run's summary.

The times are picked from the breaking detector's record (``wavetank.diagnostics.breaking``,
replayed on the saved frames with the installed code): *plunging* is the sample in the 0.3 s
after the onset of the multi-valued surface where that region is widest (the jet reaches
furthest, just before it lands), *shoaling* 0.4 s before the onset, *breaking* 0.3 s after the
plunging frame (the jet has landed on the water ahead, trapping air, and splashes up).

    python validation/solitary_bar.py                      # full case: about 20 min, 1 thread
    python validation/solitary_bar.py --set time.end=5.5   # shorter
    python validation/solitary_bar.py --reduced            # half resolution, a look (~3 min)
    python validation/solitary_bar.py --replot             # redraw from the saved frames
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from wavetank import Simulation, load_case
from wavetank.build import build_mesh
from wavetank.diagnostics.breaking import BreakingDetector, breaking_metrics
from wavetank.output.checkpoint import latest_checkpoint, read_checkpoint
from wavetank.output.files import atomic_write_json
from wavetank.output.snapshots import Frame, plot_frame, plot_frames
from wavetank.simulation import Every

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
CASE = ROOT / "cases" / "solitary_bar.toml"
REDUCED = ["mesh.size=0.05", "particles.spacing=0.007", "time.dt=0.002"]
SUMMARY_KEYS = ("status", "reason", "cells", "nodes", "particles", "particles_water",
                "particles_water_initial", "steps", "dt", "t_end", "wall_seconds",
                "seconds_per_step", "phase_seconds", "threads", "volume_drift",
                "max_abs_volume_drift", "surface_volume_drift", "max_abs_surface_volume_drift",
                "particles_created", "particles_removed", "wavemaker", "height_at_gauges",
                "crest_time_at_gauges", "celerity_measured", "celerity_theory")


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="case overrides, as for wavetank run")
    ap.add_argument("--reduced", action="store_true", help="half resolution (a quick look)")
    ap.add_argument("--out", default=None, help="run folder (not kept in git; default "
                    "validation/out/solitary_bar[_reduced])")
    ap.add_argument("--results", default=str(HERE / "results"), help="figures + JSON")
    ap.add_argument("--frame-every", type=float, default=0.025, help="s between frames")
    ap.add_argument("--frames-from", type=float, default=2.5, help="first frame time (s)")
    ap.add_argument("--replot", action="store_true",
                    help="redraw the figures from <out>/frames.npz and the run's records")
    args = ap.parse_args(argv)

    tag = "_reduced" if args.reduced else ""
    out_dir = Path(args.out or HERE / "out" / f"solitary_bar{tag}")
    results = Path(args.results)
    results.mkdir(parents=True, exist_ok=True)
    over = (REDUCED if args.reduced else []) + list(args.set) + ["output.progress=true"]
    case = load_case(CASE, over)

    if args.replot:
        old = json.loads((results / f"solitary_bar{tag}.json").read_text())
        frames, tri = load_frames(out_dir / "frames.npz")
        summary = json.loads((out_dir / "summary.json").read_text())
        report = render(case, summary, frames, tri, out_dir, results, tag)
        old.update(report)
        atomic_write_json(results / f"solitary_bar{tag}.json", old)
        return old

    t_build = time.perf_counter()
    sim = Simulation(case, out_dir, overwrite=True)
    build_s = time.perf_counter() - t_build
    model = sim.model
    ppc = model.particles.n / model.mesh.n_cells
    print(f"{case.run.name}: {model.mesh.n_cells} cells, {model.mesh.n_nodes} nodes, "
          f"{model.particles.n} particles ({ppc:.1f} per cell), {sim.steps_planned}; "
          f"built in {build_s:.1f} s", flush=True)
    frames: list[Frame] = []
    n_every = max(1, int(round(args.frame_every / case.time.dt)))

    def keep(m):
        if m.time >= args.frames_from - 1e-9:
            frames.append(Frame.of(m))

    sim.add_callback(Every(n_every), keep)
    t0 = time.perf_counter()
    try:
        summary = sim.run()
        failure = None
    except Exception as err:                      # a blow-up: report where and why
        failure = f"{type(err).__name__}: {err}"
        summary = json.loads((out_dir / "summary.json").read_text())
    wall = time.perf_counter() - t0
    print(f"wall time {wall:.0f} s ({wall / 60:.1f} min)", flush=True)
    tri = model.mesh.triangles
    save_frames(out_dir / "frames.npz", frames, tri)

    report = {
        "case": str(CASE.relative_to(ROOT)), "overrides": over, "reduced": args.reduced,
        "wall_seconds_run": wall, "wall_minutes_run": wall / 60.0, "build_seconds": build_s,
        "failure": failure, "particles_per_cell": ppc,
        "bed_points": case.bed.xz.tolist(), "still_water_level": case.initial.depth,
        "locate_cost": locate_cost(case),
        "summary": {k: summary.get(k) for k in SUMMARY_KEYS},
    }
    report.update(render(case, summary, frames, tri, out_dir, results, tag))
    atomic_write_json(results / f"solitary_bar{tag}.json", report)
    print(json.dumps(report["breaking"], indent=1))
    print(f"water particles {summary.get('particles_water_initial')} -> "
          f"{summary.get('particles_water')}; max |surface volume drift| "
          f"{summary.get('max_abs_surface_volume_drift')} (before breaking "
          f"{report['max_abs_surface_volume_drift_before_breaking']}); locate cost ratio "
          f"{report['locate_cost']['ratio']:.2f}")
    if failure:
        print("FAILED:", failure)
    return report


def render(case, summary, frames, tri, out_dir, results, tag) -> dict:
    """The PNGs and the breaking / volume part of the JSON."""
    bed = case.bed.profile()
    times = np.array([f.t for f in frames])
    arrays, _ = read_checkpoint(latest_checkpoint(out_dir))      # the diagnostics' records
    rows = np.asarray(arrays.get("diag_breaking", np.zeros((0, 8))))
    replayed, rrows = replay_detector(case, frames, tri)
    use = replayed if replayed.get("breaking_time") is not None else summary
    picked = pick_times(use.get("breaking_time"), rrows if use is replayed else rows, times)
    written = {}
    if frames:
        xb = use.get("breaking_position") or 8.0
        xlim = (max(0.0, xb - 3.5), min(case.domain.length, xb + 1.5))
        ylim = (0.0, 0.9)
        pmax = float(case.fluid.rho_water * case.fluid.gravity * case.initial.depth * 1.5)
        kw = dict(bed=bed, xlim=xlim, ylim=ylim, vmin=0.0, vmax=pmax)
        chosen = []
        for name in ("shoaling", "plunging", "breaking"):
            t = picked.get(name)
            if t is None:
                continue
            f = frames[int(np.argmin(np.abs(times - t)))]
            path = results / f"fig7_{name}{tag}.png"
            plot_frame(f, path, tri, titles=[f"{name}: t = {f.t:.3f} s"], **kw)
            written[name] = {"t": f.t, "file": path.name}
            chosen.append((name, f))
        if chosen:
            plot_frames([f for _, f in chosen], results / f"fig7{tag}.png", tri,
                        titles=[f"{n}: t = {f.t:.3f} s" for n, f in chosen],
                        suptitle="Solitary wave (H/d = 0.625) over a submerged bar: pressure on "
                                 "the mesh, water particles in white", **kw)
            written["stacked"] = f"fig7{tag}.png"
        paper = [frames[int(np.argmin(np.abs(times - tp)))] for tp in (4.5, 5.0, 5.5)
                 if times.min() - 0.05 <= tp <= times.max() + 0.05]
        if paper:
            plot_frames(paper, results / f"fig7_paper_times{tag}.png", tri,
                        titles=[f"t = {f.t:.3f} s (the paper's shoaling, plunging, breaking: "
                                "4.5, 5.0, 5.5 s)" for f in paper], **kw)
            written["paper_times"] = f"fig7_paper_times{tag}.png"
    keys = ("breaking", "kinematic", "front_slope", "slope_param", "breaker_type", "cavity",
            "max_crest")
    return {
        "breaking_sources": "breaking: the run's own detector (summary.json, the code the run "
                            "started with, sampled every output.interval); breaking_replayed: "
                            "the installed detector over the saved frames (water only, every "
                            "--frame-every s); where they differ the replay is the current code",
        "breaking": {k: v for k, v in summary.items() if k.startswith(keys)},
        "breaking_replayed": {k: v for k, v in replayed.items()
                              if k.startswith(keys + ("connected_area",))},
        "max_abs_surface_volume_drift_before_breaking": _sv_before(
            arrays, use.get("breaking_time")),
        "water_lost": _water_lost(out_dir, use.get("breaking_time")),
        "snapshots": written, "snapshot_times_picked": picked,
        "paper_times": {"shoaling": 4.5, "plunging": 5.0, "breaking": 5.5},
    }


def replay_detector(case, frames, tri):
    """The breaking detector of the installed wavetank run again over the saved frames (water
    positions only, every --frame-every s): the in-run record is that of the code the run
    started with."""
    if not frames:
        return {}, np.zeros((0, 8))
    bed = case.bed.profile()
    d = case.initial.depth
    nodes = frames[0].nodes.astype(float)
    p = nodes[tri]
    area = 0.5 * np.abs((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
                        - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1]))
    det = BreakingDetector(case.domain.length, case.domain.height, case.particles.spacing, bed,
                           d, cell_size=float(np.median(np.sqrt(2.0 * area))))
    for f in frames:
        det.sample_water(f.t, f.water)
    rows = det.array()
    out = breaking_metrics(rows, bed, d, case.wavemaker.height, d - float(bed(0.0)))
    # the water area under the bed-connected surface (spray left out), against t = 0
    from wavetank import build_model
    from wavetank.particles.state import WATER

    p0 = build_model(case).particles
    a0 = det.connected_area(p0.pos[p0.phase == WATER])
    tb = out.get("breaking_time")
    drift = np.array([det.connected_area(f.water, float(f.nodes[:, 0].min())) / a0 - 1.0
                      for f in frames])
    t = np.array([f.t for f in frames])
    out["connected_area_drift"] = {
        "t": t[::8].round(3).tolist(), "drift": drift[::8].round(5).tolist(),
        "max_abs_before_breaking": float(np.max(np.abs(drift[t <= tb]))) if tb else None,
        "at_breaking": float(np.interp(tb, t, drift)) if tb else None,
        "max_abs_to_breaking_plus_0.5s": float(np.max(np.abs(drift[t <= tb + 0.5])))
        if tb else None}
    out["breaking_criterion"] += (f" (replayed on the saved frames, every "
                                  f"{np.median(np.diff(rows[:, 0])):.3g} s from "
                                  f"t = {rows[0, 0]:.3g} s; no velocities saved, so no kinematic "
                                  "criterion)")
    return out, rows


def _water_lost(out_dir, tb) -> dict:
    """When water first left the flume (through the open top) and how much had left by the
    onset of breaking + 0.5 s and by the end (energy.csv's n_water)."""
    from wavetank.output.timeseries import read_csv_series

    cols, e = read_csv_series(Path(out_dir) / "energy.csv")
    t, n = e[:, cols.index("t")], e[:, cols.index("n_water")]
    lost = np.flatnonzero(n < n[0])
    after = (tb + 0.5) if tb is not None else t[-1]
    return {"n_water_initial": int(n[0]), "first_loss_t": float(t[lost[0]]) if lost.size else None,
            "lost_by_breaking_plus_0.5s": int(n[0] - n[t <= after][-1]),
            "lost_by_end": int(n[0] - n[-1])}


def pick_times(tb, rows: np.ndarray, times: np.ndarray) -> dict:
    """shoaling / plunging / breaking times from the detector's record (module docstring)."""
    if tb is None or times.size == 0:
        return {}
    tp = tb + 0.15
    if rows.size:
        t, n_mv = rows[:, 0], rows[:, 1]
        win = (t >= tb) & (t <= tb + 0.3) & (n_mv > 0)
        if win.any():
            tp = float(t[np.flatnonzero(win)[int(np.argmax(n_mv[win]))]])
    return {"shoaling": max(float(times.min()), tb - 0.4), "plunging": tp,
            "breaking": min(float(times.max()), tp + 0.3)}


def _sv_before(arrays, tb):
    """max |surface volume drift| up to the onset of breaking: afterwards the overturned jet
    traps air under the 'highest water particle' surface and the measure stops meaning
    volume."""
    t, sv = np.asarray(arrays["diag_t"]), np.asarray(arrays["diag_sv"])
    if sv.size == 0:
        return None
    keep = t <= (tb if tb is not None else np.inf)
    return float(np.max(np.abs(sv[keep] / sv[0] - 1.0)))


def save_frames(path: Path, frames, tri) -> None:
    if not frames:
        return
    n = np.array([len(f.water) for f in frames])
    np.savez(path, t=np.array([f.t for f in frames]), tri=tri,
             nodes=np.stack([f.nodes for f in frames]),
             pressure=np.stack([f.pressure for f in frames]),
             water=np.concatenate([f.water for f in frames]), n_water=n)


def load_frames(path: Path):
    with np.load(path) as z:                     # each z[key] reads the file again: once
        t, nodes, pres, water, n, tri = (z[k] for k in ("t", "nodes", "pressure", "water",
                                                         "n_water", "tri"))
    off = np.concatenate([[0], np.cumsum(n)])
    frames = [Frame(float(ti), nodes[i], pres[i], water[off[i]:off[i + 1]])
              for i, ti in enumerate(t)]
    return frames, tri


def locate_cost(case, n: int = 400_000, repeats: int = 5) -> dict:
    """Walk cost per particle after a step's worth of motion (0.3 cell, random) on the case's
    unstructured mesh and on a structured mesh of about the same cell count over the same
    rectangle (a best of ``repeats``, one thread)."""
    from wavetank.mesh import rectangle_mesh
    from wavetank.meshquery.locate import FOUND, locate_all

    um = build_mesh(case)
    L, H = case.domain.length, case.domain.height
    ny = max(1, int(round(np.sqrt(um.n_cells / 2 * H / L))))
    sm = rectangle_mesh(L, H, int(round(um.n_cells / 2 / ny)), ny)
    rng = np.random.default_rng(0)
    res = {}
    for name, m in (("unstructured", um), ("structured", sm)):
        c = rng.integers(0, m.n_cells, n)
        r1, r2 = rng.random(n), rng.random(n)
        f = r1 + r2 > 1
        r1[f], r2[f] = 1 - r1[f], 1 - r2[f]
        p = m.nodes[m.triangles[c]]
        pos = p[:, 0] + r1[:, None] * (p[:, 1] - p[:, 0]) + r2[:, None] * (p[:, 2] - p[:, 0])
        h = np.sqrt(2.0 * m.areas[c])
        moved = pos + (0.3 * h / np.sqrt(2))[:, None] * rng.standard_normal((n, 2))
        st, tg = np.empty(n, np.int64), np.empty(n, np.int64)
        c0 = c.copy()
        locate_all(moved, c0, m.inverse_maps, m.neighbours, 10_000, st, tg)
        ok = st == FOUND
        moved, c = np.ascontiguousarray(moved[ok]), c[ok]
        best = np.inf
        for _ in range(repeats):
            c0 = c.copy()
            t0 = time.perf_counter()
            locate_all(moved, c0, m.inverse_maps, m.neighbours, 10_000, st[:c.size],
                       tg[:c.size])
            best = min(best, time.perf_counter() - t0)
        res[name] = {"cells": int(m.n_cells), "ns_per_particle": 1e9 * best / c.size}
    res["ratio"] = res["unstructured"]["ns_per_particle"] / res["structured"]["ns_per_particle"]
    return res


if __name__ == "__main__":
    main()
