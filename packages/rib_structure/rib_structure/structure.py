"""All the ribs of one vehicle: what the rib_structure node (and the direct transport) serve."""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from rib_structure.beam import RibInfluence, RibSolution, influence_for, solve_ribs
from rib_structure.design import RibDesign
from rib_structure.errors import RibStructureError


@dataclass(frozen=True)
class RibStructure:
    """`rib_count` identical ribs of `design`, discretised at the nodes `x_m` (m from the hinge).

    Attributes:
        design: the rib design (section, taper, material, strut).
        x_m: node positions (n_node,), x_m[0] = 0 at the hinge, x_m[-1] = the rib length.
        rib_count: number of ribs.
        flexible: False gives zero deflection (a rigid skirt), whatever the loads.
        ei_nm2: EI at the nodes (N m^2), derived from the design.
    """

    design: RibDesign
    x_m: NDArray[np.float64]
    rib_count: int
    flexible: bool = True
    ei_nm2: NDArray[np.float64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        x = np.asarray(self.x_m, dtype=float)
        if x.ndim != 1 or x.size < 2:
            raise RibStructureError(f"x_m must be a 1-D array of >= 2 nodes, got shape {x.shape}")
        if abs(x[-1] - self.design.length_m) > 1e-9 * self.design.length_m:
            raise RibStructureError(
                f"x_m[-1] = {x[-1]} m is not the rib length {self.design.length_m} m"
            )
        if self.rib_count < 1:
            raise RibStructureError(f"rib_count must be >= 1, got {self.rib_count}")
        object.__setattr__(self, "x_m", x)
        object.__setattr__(self, "ei_nm2", np.asarray(self.design.ei_at(x), dtype=float))

    def respond(self, loads_n: NDArray[np.float64]) -> RibSolution:
        """Deflection, slope, moment and reactions of every rib under nodal loads (N).

        `loads_n` has shape (rib_count, n_node), positive in the deflection direction.
        """
        loads = np.asarray(loads_n, dtype=float)
        if loads.shape != (self.rib_count, self.x_m.size):
            raise RibStructureError(
                f"loads_n must have shape {(self.rib_count, self.x_m.size)}, got {loads.shape}"
            )
        if not self.flexible:
            zeros = np.zeros_like(loads)
            return RibSolution(
                zeros,
                zeros.copy(),
                zeros.copy(),
                np.zeros(self.rib_count),
                np.zeros(self.rib_count),
            )
        return solve_ribs(self.x_m, loads, self.ei_nm2, self.design.strut_m)

    def deflections(self, loads_n: NDArray[np.float64]) -> NDArray[np.float64]:
        """Deflections only (m), shape (rib_count, n_node): ``respond(loads_n).deflection_m``.

        The same influence matrix and product as :meth:`respond` (so the same values), without
        the slope, moment and reactions (the direct transport calls this every step).
        """
        loads = np.asarray(loads_n, dtype=float)
        if loads.shape != (self.rib_count, self.x_m.size):
            raise RibStructureError(
                f"loads_n must have shape {(self.rib_count, self.x_m.size)}, got {loads.shape}"
            )
        if not self.flexible:
            return np.zeros_like(loads)
        return self._influence.deflection(loads)

    @functools.cached_property
    def _influence(self) -> RibInfluence:
        """The cached influence matrices :func:`solve_ribs` uses for this structure."""
        return influence_for(self.x_m, self.ei_nm2, self.design.strut_m)
