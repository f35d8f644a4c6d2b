"""Deployable-rib structure: Euler-Bernoulli beams hinged with a support strut (core), plus node.

Core API (numpy/scipy/stdlib only, SI units):

- :func:`rib_deflection`, :func:`solve_rib`, :func:`solve_ribs` -> :class:`RibSolution`:
  hinge at ``x = 0``, strut at ``a``, free tip; Macaulay moment (paper eq. 12), double
  integration of ``-M/EI`` (eq. 13) with ``delta(0) = delta(a) = 0``; :class:`RibInfluence`
  holds the per-unit-load matrices for fixed geometry (what makes the batch call cheap).
- :class:`IBeamSection`: I-beam area and second moment.
- :class:`Material`, :data:`TI_6AL_4V`, :class:`RibDesign` (taper, EI(x), mass, nodes),
  :func:`rib_length_m`.
"""

from rib_structure.beam import (
    IntegrationMethod,
    RibInfluence,
    RibSolution,
    influence_for,
    rib_deflection,
    solve_rib,
    solve_ribs,
)
from rib_structure.design import TI_6AL_4V, Material, RibDesign, rib_length_m
from rib_structure.errors import RibStructureError
from rib_structure.section import IBeamSection

__all__ = [
    "TI_6AL_4V",
    "IBeamSection",
    "IntegrationMethod",
    "Material",
    "RibDesign",
    "RibInfluence",
    "RibSolution",
    "RibStructureError",
    "influence_for",
    "rib_deflection",
    "rib_length_m",
    "solve_rib",
    "solve_ribs",
]
