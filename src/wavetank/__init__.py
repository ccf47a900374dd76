"""wavetank: a numerical wave tank with the hybrid particle-mesh method of Maljaars et al. (2017).

Script and CLI build the same objects::

    from wavetank import load_case, Simulation
    case = load_case("cases/standing_wave.toml", ["time.end=4"])
    summary = Simulation(case, "runs/sw").run()

Results are read back with ``wavetank.open_run(folder)`` (:mod:`wavetank.results`).

A run keeps BLAS to one thread while it runs (``threadpoolctl``, inside ``Simulation.run``, ``wavetank.output.progress``):
wavetank's BLAS calls are short vector operations, where a thread pool costs more than it
gives. Importing wavetank changes nothing in the user's process.
"""
from .build import build_mesh, build_model
from .case import Case, CaseError, load_case
from .model import BlowUpError, Model
from .results import Run, open_run
from .simulation import Simulation

__all__ = ["load_case", "Case", "CaseError", "build_mesh", "build_model", "Model", "Simulation",
           "BlowUpError", "open_run", "Run"]
__version__ = "0.1.0"
