"""The run-up on a beach (``probes.runup``): its maximum, time and shoreline from probes.csv
(``diagnostics.runup.runup_maximum``: the 3-sample running median, so one sample that jumps
cannot set the maximum)."""
from __future__ import annotations

from .base import Analysis


class Runup(Analysis):
    name = "runup"

    def applies(self, case) -> bool:
        return bool(case.probes.runup)

    def figures(self, record) -> dict:
        from ..diagnostics.runup import runup_maximum_from_csv

        if record.out is None:
            return {"runup_max": None, "runup_max_reason": "the run's folder is not known"}
        return runup_maximum_from_csv(record.out / "probes.csv")
