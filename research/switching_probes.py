"""What the switches of ``mesh.diagonal = "switching"`` cost, and where: probes on the reduced
packet of ``tests/test_direction_bias.py`` (kd = 2, the sweep's rules at 0.75×, a 5 λ tank, 3
periods, Δt = T/800).

``--settings``: the cost (the right split's mean amplitude change per wavelength over +x and
−x, minus the switching +x figure) with one setting changed at a time: the particle shift off,
the volume correction off, the PIC fraction 0.01 and 0.04, Δt = T/400 with turns of 25 and 50
steps. ``--profile``: the water particles' kinetic + potential energy step by step, and its
change averaged by the step's place in the turn (does the loss come at the switch, or spread
over the turn?). Figures go to ``direction_bias.json`` under ``_switch_cost_probes``.

    python -m research.switching_probes --settings --profile
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
from research.direction_bias import packet_case, period_of, run, start_packet

from wavetank.build import build_model
from wavetank.case.load import apply_overrides, case_from_dict
from wavetank.output.files import atomic_write_json
from wavetank.particles.state import WATER

SMALL = dict(refine=0.75, sample=0.01, periods=3.0, wavelengths=5.0)
KD, DEPTH = 2.0, 0.5
REPORT = HERE / "results" / "direction_bias.json"


def potential_rate(res: dict) -> float:
    """The amplitude change per wavelength from the columns' potential energy alone (the
    surface's), smoothed over a period as ``run`` smooths the total."""
    s = res["series"]
    t, pe = np.array(s["t"]), np.array(s["potential"])
    T = t[-1] / res["periods"]
    w = max(1, int(round(T / (t[1] - t[0]))))
    ts, ps = (np.convolve(a, np.ones(w) / w, mode="valid") for a in (t, pe))
    i0 = int(np.argmin(np.abs(ts - T)))
    lam = 2 * np.pi * DEPTH / KD
    return float((ps[-1] / ps[i0]) ** (lam / (2.0 * abs(res["travel_m"]))))


_RUNS: dict[tuple, dict] = {}


def _run(direction: int, overrides: list[str]) -> dict:
    """direction_bias.run on the reduced packet, each set-up once (the right split's runs are
    shared by the settings that differ only in the turns)."""
    key = (direction, tuple(overrides))
    if key not in _RUNS:
        _RUNS[key] = run(KD, direction, overrides, **SMALL)
    return _RUNS[key]


def cost(overrides: list[str], switching: list[str]) -> dict:
    r = {}
    for name, d, extra in [("right+x", 1, []), ("right-x", -1, []),
                           ("switching+x", 1, ["mesh.diagonal=switching"] + switching)]:
        res = _run(d, overrides + extra)
        r[name] = res["amplitude_rate_per_wavelength"]
        r[name + "_potential"] = potential_rate(res)
        print(f"  {name}: {r[name]:.4f} (potential energy alone {r[name + '_potential']:.4f})",
              flush=True)
    r["cost"] = 0.5 * (r["right+x"] + r["right-x"]) - r["switching+x"]
    r["cost_potential"] = (0.5 * (r["right+x_potential"] + r["right-x_potential"])
                           - r["switching+x_potential"])
    return r


def settings() -> dict:
    T = period_of(KD / DEPTH, DEPTH, 9.81)
    cases = {"base": ([], []),
             "particles.shift_time=0": (["particles.shift_time=0"], []),
             "solver.volume_correction_time=0": (["solver.volume_correction_time=0"], []),
             "transfer.pic_fraction=0.01": (["transfer.pic_fraction=0.01"], []),
             "transfer.pic_fraction=0.04": (["transfer.pic_fraction=0.04"], []),
             "dt=T/400, turns of 25": ([f"time.dt={T / 400!r}"], ["mesh.switch_steps=25"]),
             "dt=T/400, turns of 50": ([f"time.dt={T / 400!r}"], ["mesh.switch_steps=50"])}
    out = {}
    for name, (over, sw) in cases.items():
        print(name, flush=True)
        out[name] = cost(over, sw)
        print(f"  cost {out[name]['cost']:.4f}", flush=True)
    return out


def profile(steps: int = 800, turn: int = 50) -> dict:
    """Energy change per step by the step's place in the turn, switching and right split."""
    out = {}
    for name, over in [("switching", ["mesh.diagonal=switching", f"mesh.switch_steps={turn}"]),
                       ("right", [])]:
        data = packet_case(KD, SMALL["refine"], periods=SMALL["periods"],
                           wavelengths=SMALL["wavelengths"])
        case = case_from_dict(apply_overrides(data, over), "<packet>")
        model = build_model(case)
        start_packet(model, case, KD, 1)
        p, dt = model.particles, case.time.dt
        m = p.area * case.fluid.rho_water

        def energy():
            w = p.phase == WATER
            return 0.5 * m * float(np.sum(p.vel[w] ** 2)) + \
                m * case.fluid.gravity * float(np.sum(p.pos[w, 1]))

        E = [energy()]
        for _ in range(steps):
            model.step(dt)
            E.append(energy())
        dE = np.diff(E)                       # dE[i]: over the step from n = i to i + 1
        k = np.arange(dE.size) % turn
        after_first = np.arange(dE.size) >= turn
        prof = np.array([dE[(k == j) & after_first].mean() for j in range(turn)])
        level = prof[-10:].mean()
        out[name] = {"dE_by_step_in_turn_J_per_m": prof.round(6).tolist(),
                     "level_last_10_J_per_m": float(level),
                     "excess_per_turn_J_per_m": float((prof - level).sum())}
        print(f"{name}: first steps of the turn {np.round(prof[:6] * 1e3, 2).tolist()} e-3, "
              f"level {level * 1e3:.2f} e-3 J/m per step, excess per turn "
              f"{out[name]['excess_per_turn_J_per_m'] * 1e3:.1f} e-3", flush=True)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--settings", action="store_true")
    ap.add_argument("--profile", action="store_true")
    ap.add_argument("--report", default=str(REPORT))
    a = ap.parse_args()
    path = Path(a.report)
    data = json.loads(path.read_text()) if path.exists() else {}
    entry = data.get("_switch_cost_probes", {})
    entry["about"] = __doc__.split("\n\n")[0].replace("\n", " ")
    if a.settings:
        entry["by_setting"] = settings()
    if a.profile:
        entry["energy_by_step_in_turn"] = profile()
    data["_switch_cost_probes"] = entry
    atomic_write_json(path, data)


if __name__ == "__main__":
    main()
