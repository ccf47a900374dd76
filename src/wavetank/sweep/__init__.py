"""Parameter studies: a base case, axes to vary, runs on a local pool or a Dask cluster, one
results table (``wavetank sweep SWEEP.toml``)."""
from .runner import point_state, run_point, run_sweep
from .spec import Point, Sweep, SweepError, SweepSpec, load_sweep
from .stats import Richardson, richardson, seed_statistics

__all__ = ["load_sweep", "run_sweep", "run_point", "point_state", "Sweep", "SweepSpec", "Point",
           "SweepError", "seed_statistics", "richardson", "Richardson"]
