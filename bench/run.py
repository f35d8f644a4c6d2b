"""`make bench`: every benchmark of the project, printed as tables (not part of `make test`)."""

from __future__ import annotations

import runpy
from pathlib import Path

if __name__ == "__main__":
    here = Path(__file__).parent
    runpy.run_path(str(here / "targets.py"), run_name="__main__")  # issue 12: ~1.5 min
    print()
    runpy.run_path(str(here / "stepping.py"), run_name="__main__")  # where a step goes: ~10 s
    print()
    runpy.run_path(str(here / "performance.py"), run_name="__main__")
    print()
    runpy.run_path(str(here / "montecarlo.py"), run_name="__main__")  # issue 13: ~4 min more
