"""Drive wavetank from Python: load a case, change it, run it, and read the results back.

    python examples/flume_api.py                          # the piston flume as it is
    python examples/flume_api.py time.end=5 mesh.nx=110   # any --set overrides
"""
import sys
from pathlib import Path

import wavetank

HERE = Path(__file__).resolve().parent


def main(overrides, out="runs/flume_api"):
    case = wavetank.load_case(HERE / "piston_flume.toml", overrides)
    summary = wavetank.Simulation(case, out, overwrite=True).run()   # as `wavetank run --overwrite`
    run = wavetank.open_run(out)
    eta = run.gauges.iloc[:, 0]                             # the first gauge, one λ out
    print(f"{summary['status']}: {len(run.gauges)} samples; first gauge η from "
          f"{eta.min():.4f} to {eta.max():.4f} m; paddle stroke "
          f"{summary['wavemaker']['stroke']:.4f} m")
    return run


if __name__ == "__main__":
    main(sys.argv[1:])
