"""The deflection-only paths (`RibStructure.deflections`, `RibInfluence.deflection`) against the
full solution and the closed-form tip deflection of a propped cantilever with an overhang."""

from __future__ import annotations

import numpy as np
import pytest
from rib_structure import (
    IBeamSection,
    RibDesign,
    RibInfluence,
    RibStructureError,
    influence_for,
    solve_ribs,
)
from rib_structure.structure import RibStructure

SECTION = IBeamSection(width_m=0.20, depth_m=0.40, thickness_m=0.02)


def _structure(taper: float = 0.7, flexible: bool = True) -> RibStructure:
    design = RibDesign(length_m=6.12, strut_m=1.1, root_section=SECTION, taper_ratio=taper)
    return RibStructure(design, np.linspace(0.0, 6.12, 16), rib_count=12, flexible=flexible)


def test_deflections_are_exactly_those_of_the_full_solution() -> None:
    ribs = _structure()
    loads = np.random.default_rng(0).normal(0.0, 3e3, (12, 16))
    assert np.array_equal(ribs.deflections(loads), ribs.respond(loads).deflection_m)
    assert np.array_equal(
        ribs.deflections(loads),
        solve_ribs(ribs.x_m, loads, ribs.ei_nm2, ribs.design.strut_m).deflection_m,
    )
    rigid = _structure(flexible=False)
    assert np.array_equal(rigid.deflections(loads), np.zeros_like(loads))
    with pytest.raises(RibStructureError, match="shape"):
        ribs.deflections(loads[:3])
    with pytest.raises(RibStructureError, match="finite"):
        ribs.deflections(np.full((12, 16), np.nan))


def test_influence_deflection_matches_solve_and_a_closed_form_tip_load() -> None:
    x = np.linspace(0.0, 6.0, 13)
    ei, a, p = np.full(13, 2.0e6), 1.5, 1000.0
    influence = influence_for(x, ei, a, "exact")
    assert influence is influence_for(x.copy(), ei.copy(), a, "exact")  # the cached matrices
    loads = np.zeros(13)
    loads[-1] = p
    # overhang c = L - a with a tip load: tip deflection P c^2 (a + c) / (3 EI)
    c = 6.0 - a
    assert influence.deflection(loads)[-1] == pytest.approx(p * c * c * (a + c) / (3 * 2.0e6), rel=1e-12)
    assert np.array_equal(influence.deflection(loads), influence.solve(loads).deflection_m)
    per_rib = RibInfluence.build(x, np.vstack([ei, 2.0 * ei]), a)
    two = np.vstack([loads, loads])
    assert np.array_equal(per_rib.deflection(two), per_rib.solve(two).deflection_m)
    with pytest.raises(RibStructureError, match="per rib"):
        per_rib.deflection(loads)
