"""The progress bar: during the first step (numba compiles the kernels on a fresh install) it
says so instead of showing an ETA; the rate and ETA are measured from the end of that step."""
from __future__ import annotations

import time

from wavetank import load_case
from wavetank.output.progress import progress_bar as _progress_bar


def test_first_step_says_compiling_then_eta_excludes_it(capsys):
    case = load_case(None, ["time.end=10"])
    bar = _progress_bar(case, True, 0.0)
    first = capsys.readouterr().err
    assert "compiling kernels (first run only)" in first and "<" not in first
    time.sleep(0.3)                  # a slow first step: compiling
    bar.update(0.005)
    assert bar.format_dict["initial"] == bar.n == 0.005
    for _ in range(4):
        bar.update(1.0)              # fast steps from here on
    d = bar.format_dict
    rate = (d["n"] - d["initial"]) / d["elapsed"]
    # 4 s of simulated time in far less than the 0.3 s the first step took: an ETA from the
    # whole record would be over (10 - 4) / (4 / 0.3) = 0.45 s; the bar's is far under it
    assert (d["total"] - d["n"]) / rate < 0.1
    bar.close()
    assert "compiling" not in bar.bar_format


def test_no_bar_when_disabled():
    assert _progress_bar(load_case(None, []), False, 0.0) is None
