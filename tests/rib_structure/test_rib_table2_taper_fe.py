"""Paper Table 2 trend (load-point convergence) and tapered ribs against the independent FE beam.

Table 2 setup (paper IV.C): 6.12 m rib, strut at 1.1 m, EI = 42e6 N m^2. Line load: a uniform
pressure on the flat TPS panels of a 12-rib 70 deg cone; each rib carries the strip between the
mid-lines of its two neighbouring panels, of width 2 r sin(15 deg) with r = R_rigid + x sin 70.
Lumping by the paper's rule: the load of the row between stations k-1 and k goes to the OUTER
node k, the hinge node gets none. The reference is the FE beam with the continuous load.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from rib_structure import IBeamSection, RibDesign, rib_deflection, solve_rib
from rib_structure.fe_beam import fe_beam, fe_mesh, hat_lumped_loads

L_M = 6.12
A_M = 1.1
EI = 42.0e6
R_RIGID_M = 2.25
PRESSURE_PA = 10.0e3
LOAD_POINTS = (5, 15, 30, 60, 120)


def line_load_n_m(x: np.ndarray) -> np.ndarray:
    """Pressure times the rib's TPS strip width (N/m), growing linearly along the rib."""
    width = 2.0 * math.sin(math.radians(15.0)) * (R_RIGID_M + x * math.sin(math.radians(70.0)))
    return PRESSURE_PA * width


def outer_node_loads(x: np.ndarray) -> np.ndarray:
    """Paper lumping: row (x_{k-1}, x_k] load (exact integral: w is linear) on node k."""
    w = line_load_n_m(x)
    loads = np.zeros_like(x)
    loads[1:] = 0.5 * np.diff(x) * (w[:-1] + w[1:])
    return loads


def converged_tip_m() -> float:
    # Hermite elements are nodally exact for constant EI; 100 elements keep round-off ~1e-10.
    nodes = fe_mesh(L_M, A_M, 100)
    w, _ = fe_beam(nodes, lambda s: np.full(s.shape, EI), A_M, line_load_n_m=line_load_n_m)
    return float(w[-1])


def table2() -> tuple[float, dict[int, float], dict[int, float]]:
    """(converged tip, tip per n with the paper's trapezoid, tip per n integrated exactly)."""
    reference = converged_tip_m()
    trapezoid, exact = {}, {}
    for n in LOAD_POINTS:
        x = np.linspace(0.0, L_M, n + 1)
        loads = outer_node_loads(x)
        trapezoid[n] = float(rib_deflection(x, loads, np.full(x.size, EI), A_M)[-1])
        exact[n] = float(rib_deflection(x, loads, np.full(x.size, EI), A_M, method="exact")[-1])
    return reference, trapezoid, exact


def test_fe_reference_reproduces_closed_forms() -> None:
    # The reference itself: tip load and UDL-on-overhang closed forms.
    c = L_M - A_M
    nodes = fe_mesh(L_M, A_M, 40)
    loads = np.zeros_like(nodes)
    loads[-1] = 1e3
    w, theta = fe_beam(nodes, lambda s: np.full(s.shape, EI), A_M, point_loads_n=loads)
    assert w[-1] == pytest.approx(1e3 * c * c * (A_M + c) / (3 * EI), rel=1e-8)
    assert theta[-1] == pytest.approx(1e3 * c * (2 * A_M + 3 * c) / (6 * EI), rel=1e-8)
    w, _ = fe_beam(
        nodes, lambda s: np.full(s.shape, EI), A_M, line_load_n_m=lambda s: 2e3 * (s >= A_M)
    )
    assert w[-1] == pytest.approx(2e3 * c**3 * (4 * A_M + 3 * c) / (24 * EI), rel=1e-8)


def test_table2_trend_load_points() -> None:
    reference, trapezoid, exact = table2()
    errors = {n: trapezoid[n] / reference - 1.0 for n in LOAD_POINTS}
    tips = [trapezoid[n] for n in LOAD_POINTS]
    # Deflection decreases monotonically with the number of load points, from above.
    assert all(t0 > t1 for t0, t1 in itertools.pairwise(tips))
    assert all(e > 0.0 for e in errors.values())
    # First-order convergence (outward load shift of h/2): error halves as n doubles.
    for n in (15, 30, 60):
        assert 1.7 < errors[n] / errors[2 * n] < 2.3
    # Paper: 10.0 / 5.1 / 3.1 / 1.5 / 0.7 %. Our load gives about 1.6 x the paper's errors: the
    # outward-lumping error is ~ (h/2) * (d delta_tip/dx) / delta_tip, which even for a pure
    # tip load is 5.7 % at n = 15 on this beam; a load growing along the rib gives more.
    assert errors[15] < 0.10
    assert errors[120] < 0.015
    # The integration alone (same lumped loads, exact vs trapezoid) is well under 5 % at n >= 15.
    for n in LOAD_POINTS[1:]:
        assert abs(trapezoid[n] / exact[n] - 1.0) < 0.01


def test_split_rule_converges_second_order_under_one_percent_at_15() -> None:
    # Each row's load half on each of its nodes (entry_dynamics load_transfer rule "split"):
    # the row resultant sits at the row centre, so the lumping error is O(h^2), like the
    # trapezoid integration's (which dominates and makes the tip slightly low).
    reference = converged_tip_m()
    errors = {}
    for n in LOAD_POINTS:
        x = np.linspace(0.0, L_M, n + 1)
        rows = outer_node_loads(x)[1:]
        loads = np.zeros_like(x)
        loads[:-1] += 0.5 * rows
        loads[1:] += 0.5 * rows
        errors[n] = float(rib_deflection(x, loads, np.full(x.size, EI), A_M)[-1]) / reference - 1.0
    assert abs(errors[15]) < 0.01
    for n in (15, 30, 60):
        assert 3.0 < errors[n] / errors[2 * n] < 5.0  # second order: quarter per doubling


def test_exact_method_matches_fe_with_the_same_lumped_loads() -> None:
    for n in (5, 15):
        x = np.linspace(0.0, L_M, n + 1)
        loads = outer_node_loads(x)
        nodes = fe_mesh(L_M, A_M, 60, x)
        fe_loads = np.zeros_like(nodes)
        fe_loads[np.searchsorted(nodes, x)] = loads
        w, _ = fe_beam(nodes, lambda s: np.full(s.shape, EI), A_M, point_loads_n=fe_loads)
        exact = rib_deflection(x, loads, np.full(x.size, EI), A_M, method="exact")
        np.testing.assert_allclose(
            exact, w[np.searchsorted(nodes, x)], rtol=0, atol=1e-8 * abs(w[-1])
        )


@pytest.mark.parametrize("taper", [0.75, 0.5, 0.25])
def test_tapered_rib_converges_to_fe(taper: float) -> None:
    section = IBeamSection(0.2, 0.4, 0.02)
    rib = RibDesign(L_M, A_M, section, taper_ratio=taper)
    # FE: EI(x) of the tapered I-beam integrated by Gauss inside elements, continuous load.
    nodes = fe_mesh(L_M, A_M, 120)
    w_fe, _ = fe_beam(nodes, rib.ei_at, A_M, line_load_n_m=line_load_n_m)
    reference = float(w_fe[-1])
    errors: dict[str, list[float]] = {"trapezoid": [], "exact": []}
    for n in (30, 60, 120, 240):
        x = rib.nodes(n)
        loads = hat_lumped_loads(x, line_load_n_m, np.array([]))
        for method, errs in errors.items():
            sol = solve_rib(x, loads, rib.ei_at(x), A_M, method=method)  # type: ignore[arg-type]
            errs.append(abs(float(sol.deflection_m[-1]) / reference - 1.0))
            if n == 240:
                interp = np.interp(nodes, x, sol.deflection_m)
                assert np.abs(interp - w_fe).max() < 2e-3 * abs(reference)
    for errs in errors.values():
        assert errs[-1] < 3e-4
        assert all(1.7 < e0 / e1 < 4.6 for e0, e1 in itertools.pairwise(errs))
    # A softer (tapered) rib deflects more than the untapered one.
    untapered = RibDesign(L_M, A_M, section)
    x = rib.nodes(60)
    loads = outer_node_loads(x)
    assert (
        rib_deflection(x, loads, rib.ei_at(x), A_M)[-1]
        > rib_deflection(x, loads, untapered.ei_at(x), A_M)[-1]
    )
