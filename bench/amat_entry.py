"""AMAT's 3-DOF propagation of the human-cargo ballistic entry (run by bench/performance.py).

Runs in an interpreter where the PyPI package `amat` (import name `AMAT`, 2.3.0) is importable:
AMAT pins numpy 1.26 / scipy 1.11, so `make bench` installs it into its own venv, `.venv-amat`.
Prints one JSON line: the propagation's wall time (`wall_s`, s, AMAT's import and set-up
excluded; the same figure again as `propagation_s`), the import time of AMAT (`import_s`) and its
set-up (`setup_s`: the planet, atmosphere table and vehicle), the peak deceleration (Earth g) and
peak dynamic pressure (Pa), to show it flew the same entry. bench/targets.py times the whole
process from outside.

Usage: `python bench/amat_entry.py ATMOSPHERE_DAT MASS_KG BETA_KG_M2 AREA_M2 H0_M V0_MPS FPA_DEG DT_S`
(AMAT's heading 0 deg is due east.)
"""

from __future__ import annotations

import json
import sys
import time


def main(argv: list[str]) -> None:
    start = time.perf_counter()
    from AMAT.planet import Planet  # type: ignore[import-not-found]
    from AMAT.vehicle import Vehicle  # type: ignore[import-not-found]

    imported = time.perf_counter()
    atmosphere, mass, beta, area, h0, v0, fpa, dt = argv
    planet = Planet("MARS")
    planet.loadAtmosphereModel(atmosphere, 0, 1, 2, 3)
    planet.h_skip = float(h0)  # back above the entry interface: skip-out (as entry-sim stops)
    planet.h_trap = 0.0  # to the ground, as the entry-sim runs
    vehicle = Vehicle("human-cargo", float(mass), float(beta), 0.0, float(area), 0.0, 2.8, planet)
    vehicle.setInitialState(float(h0) / 1e3, 0.0, 0.0, float(v0) / 1e3, 0.0, float(fpa), 0.0, 0.0)
    vehicle.setSolverParams(1e-6)
    set_up = time.perf_counter()
    vehicle.propogateEntry(1000.0, float(dt), 0.0)
    wall = time.perf_counter() - set_up
    print(json.dumps({
        "wall_s": wall,
        "propagation_s": wall,
        "import_s": imported - start,
        "setup_s": set_up - imported,
        "points": len(vehicle.tc),
        "peak_g": float(vehicle.acc_drag_g.max()),
        "peak_q_pa": float(vehicle.dyn_pres_atm.max() * 1.01325e5),
        "final_altitude_m": float(vehicle.h_kmc[-1] * 1e3),
    }))


if __name__ == "__main__":
    main(sys.argv[1:])
