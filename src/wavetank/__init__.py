"""wavetank: a numerical wave tank with the hybrid particle-mesh method of Maljaars et al. (2017).

Script and CLI build the same objects::

    from wavetank import load_case, Simulation
    case = load_case("cases/standing_wave.toml", ["time.end=4"])
    summary = Simulation(case, "runs/sw").run()

numpy's BLAS is kept to one thread unless the user says otherwise (``OPENBLAS_NUM_THREADS``):
wavetank's BLAS calls are short vector operations, and measured with another process on the
machine a 13 000-long dot product took 8 ms on BLAS's threads against 6 µs on one. It takes
effect when wavetank is imported before numpy (the ``wavetank`` command).
"""
import os as _os

for _v in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_v, "1")

from .build import build_mesh, build_model  # noqa: E402
from .case import Case, CaseError, load_case  # noqa: E402
from .model import BlowUpError, Model  # noqa: E402
from .simulation import Simulation  # noqa: E402

__all__ = ["load_case", "Case", "CaseError", "build_mesh", "build_model", "Model", "Simulation",
           "BlowUpError"]
__version__ = "0.1.0"
