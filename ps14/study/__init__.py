"""The speed/accuracy study of Brennan's diffuse cube mapping (``ps14 study``, docs/study.md).

- :mod:`.runner`: every method (number model x engine x face size x filter x diffuse-map source)
  timed and measured against the float64 truth; cost against the number of lights; the CSVs.
- :mod:`.sweeps`: stability sweeps, one parameter at a time, with measured boundaries and the
  table of recorded ones that ``tests/test_stability.py`` pins.
- :mod:`.charts`: the PNG/SVG charts (matplotlib, Agg).
- :mod:`.records`: a study's CSVs read back into the records above, and its charts redrawn from them
  (``ps14 study --redraw DIR``).
"""

from __future__ import annotations

from ps14.study.runner import StudyConfig, StudyResult, run_study

__all__ = ["StudyConfig", "StudyResult", "run_study"]
