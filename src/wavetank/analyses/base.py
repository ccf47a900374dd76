"""The analysis interface and the guarded runner."""
from __future__ import annotations

from pathlib import Path


class Analysis:
    """A plug-in that reads a finished run: ``applies(case)`` says whether it has anything to
    say about the case, ``figures(record)`` returns its keys for summary.json, ``plot`` may
    write figures beside the run. ``from_files``: whether it works on a run's output folder
    (``wavetank analyse``) or needs what only the running model kept."""

    name = "analysis"
    from_files = True

    def applies(self, case) -> bool:
        raise NotImplementedError

    def figures(self, record) -> dict:
        raise NotImplementedError

    def gauge_theory(self, record):
        """{gauge x: η(t)} to draw dashed under the gauges, or None."""
        return None

    def plot(self, record, figures: dict, out: Path) -> None:
        return None


def _error(err: BaseException) -> str:
    return f"{type(err).__name__}: {err}"


def run_analyses(record, analyses, *, files: bool = False) -> tuple[dict, dict]:
    """Each applicable analysis's figures, merged in order, and {name: "Error: message"} for
    those that raised: one analysis failing never costs the others or the run's summary."""
    figures, errors = {}, {}
    for a in analyses:
        if not a.applies(record.case) or (files and not a.from_files):
            continue
        try:
            figures.update(a.figures(record))
        except Exception as err:       # noqa: BLE001 -- reported under the analysis' name
            errors[a.name] = _error(err)
    return figures, errors


def run_plots(record, analyses, figures: dict, out: Path) -> dict:
    """The analyses' plots; {name: error} for those that raised."""
    errors = {}
    for a in analyses:
        if not a.applies(record.case):
            continue
        try:
            a.plot(record, figures, out)
        except Exception as err:       # noqa: BLE001
            errors[f"{a.name}.plot"] = _error(err)
    return errors
