"""Euler-Bernoulli deflection of a deployable rib: hinge, strut, free tip (paper eqs. 12-13).

Geometry and sign convention
----------------------------
The rib is a beam along ``x`` (m) from the hinge at ``x = 0`` (pinned) to the free tip at
``x = L``, with a pinned support strut at ``x = a`` (``0 < a < L``, anywhere: it need not sit on
a node). Point loads ``F_n`` (N) act at the nodes ``x_n`` and are positive in the deflection
direction (for the decelerator: the aerodynamic load, pushing the rib aft). Deflections
``delta`` (m) are positive in that same direction.

- Reactions ``R_end`` (hinge) and ``R_ss`` (strut) are positive *opposing* the loads, from
  force and moment equilibrium about the hinge::

      R_end + R_ss = sum F_n,        R_ss a = sum F_n x_n.

  A load beyond the strut makes ``R_ss > sum F`` and ``R_end < 0`` (the hinge pulls).
- Bending moment by Macaulay (paper eq. 12), the moment about ``x`` of the forces on the hinge
  side of the section::

      M(x) = R_end x + R_ss <x - a> - sum_{x_n <= x} F_n (x - x_n).

  ``M(0) = M(L) = 0``; a load on the overhang gives ``M <= 0`` (hogging over the strut).
- Curvature (paper eq. 13): ``M = -EI delta''``, i.e. ``kappa = delta'' = -M / EI``. A load at
  the tip beyond the strut therefore deflects the tip in the ``+`` direction, and the span
  between hinge and strut bows the other way (``delta < 0`` there).
- ``delta(0) = 0`` and ``delta(a) = 0``; the slope at the hinge is whatever satisfies both.

Integration
-----------
The strut point is inserted into the node grid when it is not a node (no snapping): ``M(a)`` is
evaluated exactly from eq. 12 (``M`` is piecewise linear between load points and the strut) and
``EI(a)`` is the linear interpolation of the nodal ``EI``. Curvature is integrated twice along
the augmented grid, ``delta(a) = 0`` is imposed on it, and values are returned at the original
nodes only. Two integration rules (``method``):

- ``"trapezoid"`` (default; the paper's method): cumulative trapezoid for the slope, then
  cumulative trapezoid of the slope for the deflection. Second order in the node spacing; for
  point loads and constant ``EI`` the slope is exact but the deflection is not (part of the mesh
  dependence in the paper's Table 2).
- ``"exact"``: the curvature is taken as piecewise linear between grid points (the nodal values
  ``-M/EI`` joined by straight lines) and integrated exactly: the slope by trapezoid (exact for a
  linear integrand) and the deflection with the cubic term included, per interval
  ``h I1_i + h^2 (kappa_i / 3 + kappa_{i+1} / 6)``. With constant ``EI`` the moment of point
  loads is exactly piecewise linear between the grid points, so this is the exact
  Euler-Bernoulli solution (closed forms to round-off). With varying ``EI`` it is exact for the
  linearly interpolated curvature, second order in the node spacing; add zero-load nodes to
  resolve a taper more finely.

Evaluation
----------
The problem is linear in the loads. For a given ``(x_m, ei_nm2, strut_m, method)`` the
algorithm above is run once on one unit load per node (vectorised over those unit cases),
giving influence matrices (:class:`RibInfluence`); any load set is then a matrix product.
:func:`solve_ribs` (all ribs of a vehicle at once, no Python loop over ribs), :func:`solve_rib`
and :func:`rib_deflection` go through a small LRU cache of these keyed on the argument values,
so a time-stepping loop with fixed geometry pays a few matrix products per call and the same
inputs always give bit-identical outputs.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rib_structure.errors import RibStructureError

FloatArray = NDArray[np.float64]
IntegrationMethod = Literal["trapezoid", "exact"]

_METHODS: tuple[str, ...] = ("trapezoid", "exact")


@dataclass(frozen=True)
class RibSolution:
    """Beam solution at the nodes of one rib (1-D arrays) or of many ribs (2-D arrays).

    Shapes: ``(n_node,)`` from :func:`solve_rib`, ``(n_rib, n_node)`` from :func:`solve_ribs`;
    the reactions are 0-d arrays (use ``float(...)``) for one rib and ``(n_rib,)`` for many.
    Sign convention: see the module docstring (loads and deflections positive in the same
    direction, reactions positive opposing the loads, ``M = -EI delta''``).

    Attributes:
        deflection_m: deflection ``delta`` at the nodes (m), 0 at the hinge and at the strut.
        slope_rad: slope ``d delta / dx`` at the nodes (rad, small-angle).
        moment_nm: bending moment ``M`` of eq. 12 at the nodes (N m).
        reaction_hinge_n: hinge reaction ``R_end`` (N).
        reaction_strut_n: strut reaction ``R_ss`` (N).
    """

    deflection_m: FloatArray
    slope_rad: FloatArray
    moment_nm: FloatArray
    reaction_hinge_n: FloatArray
    reaction_strut_n: FloatArray

    @property
    def tip_deflection_m(self) -> FloatArray:
        """Deflection at the free tip (last node) (m): 0-d for one rib, ``(n_rib,)`` for many."""
        return self.deflection_m[..., -1]


def _as_float_array(value: ArrayLike, name: str) -> FloatArray:
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise RibStructureError(f"{name} must be numeric, got {value!r}") from exc
    return array


def _first_bad(mask: NDArray[np.bool_]) -> tuple[int, ...]:
    """Index of the first True entry of a boolean array."""
    flat = int(np.argmax(mask.ravel()))
    return tuple(int(i) for i in np.unravel_index(flat, mask.shape))


def _validate_nodes(x: FloatArray) -> None:
    if x.ndim != 1 or x.shape[0] < 2:
        raise RibStructureError(
            f"x_m must be a 1-D array of at least 2 node positions, got shape {x.shape}"
        )
    steps = np.diff(x)
    # Fast path: x[0] == 0, strictly increasing (False for any NaN) and a finite tip imply
    # every node finite and valid.
    if x[0] == 0.0 and (steps > 0.0).all() and math.isfinite(x[-1]):
        return
    finite = np.isfinite(x)
    if not finite.all():
        (i,) = _first_bad(~finite)
        raise RibStructureError(f"x_m must be finite, got x_m[{i}] = {float(x[i])!r}")
    if x[0] != 0.0:
        raise RibStructureError(f"x_m[0] must be 0 (the hinge), got {float(x[0])!r}")
    (i,) = _first_bad(~(steps > 0.0))
    raise RibStructureError(
        f"x_m must be strictly increasing, got x_m[{i + 1}] = {float(x[i + 1])!r} "
        f"<= x_m[{i}] = {float(x[i])!r}"
    )


def _validate_strut(strut_m: float, length_m: float) -> float:
    try:
        a = float(strut_m)
    except (TypeError, ValueError) as exc:
        raise RibStructureError(f"strut_m must be a number, got {strut_m!r}") from exc
    if not (math.isfinite(a) and 0.0 < a < length_m):
        raise RibStructureError(
            f"strut_m must lie strictly inside (0, L) = (0, {length_m!r}) m, got {strut_m!r}"
        )
    return a


def _validate_ei(ei: FloatArray, n_rib: int, n_node: int) -> None:
    if ei.shape not in ((n_node,), (n_rib, n_node)):
        raise RibStructureError(
            f"ei_nm2 must have shape ({n_node},) or ({n_rib}, {n_node}), got {ei.shape}"
        )
    good = np.isfinite(ei) & (ei > 0.0)
    if not good.all():
        index = _first_bad(~good)
        raise RibStructureError(
            f"ei_nm2 must be finite and > 0, got ei_nm2[{', '.join(map(str, index))}] = "
            f"{float(ei[index])!r}"
        )


def _validate_loads(loads: FloatArray, n_node: int, ndim: int) -> None:
    if loads.ndim != ndim or loads.shape[-1] != n_node:
        expected = f"({n_node},)" if ndim == 1 else f"(n_rib, {n_node})"
        raise RibStructureError(f"loads_n must have shape {expected}, got {loads.shape}")
    if math.isfinite(float(loads.sum())):  # NaN or inf anywhere makes the sum non-finite
        return
    finite = np.isfinite(loads)
    if not finite.all():
        index = _first_bad(~finite)
        raise RibStructureError(
            f"loads_n must be finite, got loads_n[{', '.join(map(str, index))}] = "
            f"{float(loads[index])!r}"
        )


def _solve(x: FloatArray, loads: FloatArray, ei: FloatArray, a: float, method: str) -> RibSolution:
    """Core of the solver on validated inputs: x (N,), loads (R, N), ei (N,) or (R, N)."""
    n_rib, n_node = loads.shape
    # k: first node at or beyond the strut (1 <= k <= n_node - 1 since 0 < a < L).
    k = int(np.searchsorted(x, a))
    on_node = bool(x[k] == a)
    if on_node:
        xa, loads_a, ei_a = x, loads, ei
    else:
        # Augmented grid: the strut point inserted at index k, carrying no load, with EI
        # linearly interpolated between nodes k-1 and k (eq. 12 is then exact there too).
        xa = np.empty(n_node + 1)
        xa[:k] = x[:k]
        xa[k] = a
        xa[k + 1 :] = x[k:]
        loads_a = np.zeros((n_rib, n_node + 1))
        loads_a[:, :k] = loads[:, :k]
        loads_a[:, k + 1 :] = loads[:, k:]
        weight = (a - x[k - 1]) / (x[k] - x[k - 1])
        ei_a = np.empty((*ei.shape[:-1], n_node + 1))
        ei_a[..., :k] = ei[..., :k]
        ei_a[..., k] = ei[..., k - 1] + weight * (ei[..., k] - ei[..., k - 1])
        ei_a[..., k + 1 :] = ei[..., k:]
    n_a = xa.shape[0]

    # Reactions from force and moment equilibrium about the hinge.
    cum_f = np.cumsum(loads_a, axis=1)
    cum_fx = np.cumsum(loads_a * xa, axis=1)
    reaction_strut = cum_fx[:, -1] / a
    reaction_hinge = cum_f[:, -1] - reaction_strut
    # Eq. 12, with sum_{x_n <= x_i} F_n (x_i - x_n) = x_i cumF_i - cumFx_i.
    moment = (
        xa * (reaction_hinge[:, None] - cum_f)
        + cum_fx
        + reaction_strut[:, None] * np.maximum(xa - a, 0.0)
    )

    # Eq. 13: kappa = delta'' = -M / EI, integrated twice from the hinge.
    kappa = moment / -ei_a
    h = np.diff(xa)
    half_h = 0.5 * h
    slope_rel = np.empty((n_rib, n_a))
    slope_rel[:, 0] = 0.0
    np.cumsum((kappa[:, :-1] + kappa[:, 1:]) * half_h, axis=1, out=slope_rel[:, 1:])
    if method == "trapezoid":
        inc2 = (slope_rel[:, :-1] + slope_rel[:, 1:]) * half_h
    else:
        inc2 = (slope_rel[:, :-1] + kappa[:, :-1] * (h / 3.0) + kappa[:, 1:] * (h / 6.0)) * h
    deflection = np.empty((n_rib, n_a))
    deflection[:, 0] = 0.0
    np.cumsum(inc2, axis=1, out=deflection[:, 1:])
    # delta(a) = 0 fixes the hinge slope.
    slope_hinge = deflection[:, k] / -a
    deflection += slope_hinge[:, None] * xa
    deflection[:, k] = 0.0  # exactly (the formula leaves round-off there)
    slope = slope_rel + slope_hinge[:, None]
    if not on_node:
        keep = np.arange(n_a) != k
        deflection = deflection[:, keep]
        slope = slope[:, keep]
        moment = moment[:, keep]
    return RibSolution(
        deflection_m=deflection,
        slope_rad=slope,
        moment_nm=moment,
        reaction_hinge_n=reaction_hinge,
        reaction_strut_n=reaction_strut,
    )


def _check_method(method: str) -> None:
    if method not in _METHODS:
        raise RibStructureError(f"method must be one of {_METHODS}, got {method!r}")


@dataclass(frozen=True, eq=False)
class RibInfluence:
    """The rib solution per unit nodal load, for fixed nodes, EI, strut position and method.

    The beam problem is linear in the loads, so for fixed geometry every nodal output is a
    matrix product: row ``j`` of each ``*_per_n`` matrix is the response to 1 N at node ``j``
    (computed by the very algorithm of the module docstring, one unit load per node), and
    ``solution = loads_n @ matrix``. :func:`solve_ribs` builds these once per distinct
    ``(x_m, ei_nm2, strut_m, method)`` (small LRU cache keyed on the values) and then only
    multiplies, which is what makes the per-time-step call cheap. Build one explicitly with
    :meth:`build` to hold it yourself.

    Attributes:
        x_m: node positions (m), ``(n_node,)``.
        strut_m: strut position (m).
        method: integration method (``"trapezoid"`` or ``"exact"``).
        deflection_m_per_n: deflection per unit load (m/N), ``(n_node, n_node)``, or
            ``(n_rib, n_node, n_node)`` when EI was given per rib.
        slope_rad_per_n: slope per unit load (rad/N), same shape as ``deflection_m_per_n``.
        moment_nm_per_n: moment per unit load (m), ``(n_node, n_node)``.
        reaction_hinge_per_n: hinge reaction per unit load, ``1 - x_m / a`` (-), ``(n_node,)``.
        reaction_strut_per_n: strut reaction per unit load, ``x_m / a`` (-), ``(n_node,)``.
    """

    x_m: FloatArray
    strut_m: float
    method: str
    deflection_m_per_n: FloatArray
    slope_rad_per_n: FloatArray
    moment_nm_per_n: FloatArray
    reaction_hinge_per_n: FloatArray
    reaction_strut_per_n: FloatArray

    @classmethod
    def build(
        cls,
        x_m: ArrayLike,
        ei_nm2: ArrayLike,
        strut_m: float,
        *,
        method: IntegrationMethod = "trapezoid",
    ) -> RibInfluence:
        """Influence matrices for nodes ``x_m``, stiffness ``ei_nm2`` and strut ``strut_m``.

        Arguments as :func:`solve_ribs` (``ei_nm2`` of shape ``(n_node,)`` or
        ``(n_rib, n_node)``).

        Raises:
            RibStructureError: naming the bad argument and value.
        """
        _check_method(method)
        x = _as_float_array(x_m, "x_m")
        _validate_nodes(x)
        ei = _as_float_array(ei_nm2, "ei_nm2")
        n_node = x.shape[0]
        n_rib = ei.shape[0] if ei.ndim == 2 else 1
        _validate_ei(ei, n_rib, n_node)
        a = _validate_strut(strut_m, float(x[-1]))
        unit = np.eye(n_node)
        if ei.ndim == 1:
            response = _solve(x, unit, ei, a, method)
            deflection, slope = response.deflection_m, response.slope_rad
        else:
            response = _solve(
                x, np.tile(unit, (n_rib, 1)), np.repeat(ei, n_node, axis=0), a, method
            )
            deflection = response.deflection_m.reshape(n_rib, n_node, n_node)
            slope = response.slope_rad.reshape(n_rib, n_node, n_node)
            response = _solve(x, unit, ei[0], a, method)  # moment and reactions: EI-free
        arrays = tuple(
            np.ascontiguousarray(array)
            for array in (
                x.copy(),
                deflection,
                slope,
                response.moment_nm,
                response.reaction_hinge_n,
                response.reaction_strut_n,
            )
        )
        for array in arrays:
            array.setflags(write=False)
        return cls(
            x_m=arrays[0],
            strut_m=a,
            method=method,
            deflection_m_per_n=arrays[1],
            slope_rad_per_n=arrays[2],
            moment_nm_per_n=arrays[3],
            reaction_hinge_per_n=arrays[4],
            reaction_strut_per_n=arrays[5],
        )

    @property
    def per_rib(self) -> bool:
        """True when EI (hence deflection and slope) was given separately for each rib."""
        return self.deflection_m_per_n.ndim == 3

    def _checked_loads(self, loads_n: ArrayLike) -> FloatArray:
        loads = _as_float_array(loads_n, "loads_n")
        n_node = self.x_m.shape[0]
        if self.per_rib:
            n_rib = self.deflection_m_per_n.shape[0]
            if loads.shape != (n_rib, n_node):
                raise RibStructureError(
                    f"loads_n must have shape ({n_rib}, {n_node}) (EI given per rib), "
                    f"got {loads.shape}"
                )
        _validate_loads(loads, n_node, ndim=2 if loads.ndim == 2 else 1)
        return loads

    def deflection(self, loads_n: ArrayLike) -> FloatArray:
        """Deflections (m) alone for nodal loads (N): ``solve(loads_n).deflection_m``.

        The same product as :meth:`solve` (so the same values) without computing the slope,
        moment and reactions; what the direct transport's per-step rib solve needs.

        Raises:
            RibStructureError: on a bad shape or a non-finite load.
        """
        matrix = self.deflection_m_per_n
        if (type(loads_n) is np.ndarray and loads_n.dtype == np.float64 and loads_n.ndim == 2
                and matrix.ndim == 2 and loads_n.shape[1] == matrix.shape[0]
                and math.isfinite(float(np.add.reduce(loads_n, axis=None)))):
            # the per-step call (a float64 (n_rib, n_node) array, finite): what the checks
            # below would pass, tested once (NaN or inf anywhere makes the sum non-finite);
            # np.dot is the same BLAS product as `@` for two matrices, with less dispatch
            # around it (3 against 5 us per step in a coupled entry, bench/stepping.py)
            return np.asarray(np.dot(loads_n, matrix))
        loads = self._checked_loads(loads_n)
        if self.per_rib:
            return np.matmul(loads[:, None, :], matrix)[:, 0, :]
        return np.asarray(loads @ matrix)

    def solve(self, loads_n: ArrayLike) -> RibSolution:
        """Solution for nodal loads (N), ``(n_node,)`` (one rib) or ``(n_rib, n_node)``.

        Per-rib influences (``per_rib``) need 2-D loads with one row per rib.

        Raises:
            RibStructureError: on a bad shape or a non-finite load.
        """
        loads = self._checked_loads(loads_n)
        if self.per_rib:
            deflection = np.matmul(loads[:, None, :], self.deflection_m_per_n)[:, 0, :]
            slope = np.matmul(loads[:, None, :], self.slope_rad_per_n)[:, 0, :]
        else:
            deflection = loads @ self.deflection_m_per_n
            slope = loads @ self.slope_rad_per_n
        return RibSolution(
            deflection_m=deflection,
            slope_rad=slope,
            moment_nm=loads @ self.moment_nm_per_n,
            reaction_hinge_n=np.asarray(loads @ self.reaction_hinge_per_n),
            reaction_strut_n=np.asarray(loads @ self.reaction_strut_per_n),
        )


@functools.lru_cache(maxsize=32)
def _cached_influence(
    x_bytes: bytes, ei_bytes: bytes, ei_shape: tuple[int, ...], strut_m: float, method: str
) -> RibInfluence:
    x = np.frombuffer(x_bytes, dtype=np.float64)
    ei = np.frombuffer(ei_bytes, dtype=np.float64).reshape(ei_shape)
    return RibInfluence.build(x, ei, strut_m, method=method)  # type: ignore[arg-type]


def influence_for(
    x_m: ArrayLike, ei_nm2: ArrayLike, strut_m: float, method: IntegrationMethod = "trapezoid"
) -> RibInfluence:
    """The cached :class:`RibInfluence` that :func:`solve_ribs` uses for these arguments.

    Arguments as :func:`solve_ribs`. Holding it saves the cache look-up (``x_m`` and
    ``ei_nm2`` are keyed by value) on every call.

    Raises:
        RibStructureError: naming the bad argument and value.
    """
    _check_method(method)
    x = _as_float_array(x_m, "x_m")
    ei = _as_float_array(ei_nm2, "ei_nm2")
    try:
        a = float(strut_m)
    except (TypeError, ValueError) as exc:
        raise RibStructureError(f"strut_m must be a number, got {strut_m!r}") from exc
    if x.ndim != 1:
        _validate_nodes(x)  # raises with the shape in the message
    return _cached_influence(x.tobytes(), ei.tobytes(), ei.shape, a, method)


def solve_ribs(
    x_m: ArrayLike,
    loads_n: ArrayLike,
    ei_nm2: ArrayLike,
    strut_m: float,
    *,
    method: IntegrationMethod = "trapezoid",
) -> RibSolution:
    """Solve many ribs sharing node positions and strut position, vectorised over ribs.

    Args:
        x_m: node positions along the rib (m), shape ``(n_node,)``, ``x_m[0] == 0`` (hinge),
            strictly increasing, free tip at ``x_m[-1] = L``.
        loads_n: point loads at the nodes (N), shape ``(n_rib, n_node)``, positive in the
            deflection direction.
        ei_nm2: bending stiffness at the nodes (N m^2, > 0), shape ``(n_node,)`` (shared by all
            ribs) or ``(n_rib, n_node)``.
        strut_m: support strut position ``a`` (m), ``0 < a < L``; need not be a node.
        method: ``"trapezoid"`` (paper, default) or ``"exact"`` (see the module docstring).

    Returns:
        :class:`RibSolution` with ``(n_rib, n_node)`` arrays and ``(n_rib,)`` reactions.

    Raises:
        RibStructureError: on a bad shape, non-finite value, ``x_m[0] != 0``, non-increasing
            ``x_m``, ``strut_m`` outside ``(0, L)``, ``EI <= 0`` or an unknown method.

    The geometry-dependent part is cached (see :class:`RibInfluence`): repeated calls with the
    same ``x_m``, ``ei_nm2``, ``strut_m`` and ``method`` cost a few matrix products.
    """
    loads = _as_float_array(loads_n, "loads_n")
    if loads.ndim != 2:
        raise RibStructureError(f"loads_n must have shape (n_rib, n_node), got {loads.shape}")
    ei = _as_float_array(ei_nm2, "ei_nm2")
    if ei.ndim == 2 and ei.shape[0] != loads.shape[0]:
        raise RibStructureError(
            f"ei_nm2 must have shape (n_node,) or (n_rib, n_node) = ({loads.shape[0]}, "
            f"{loads.shape[1]}), got {ei.shape}"
        )
    return influence_for(x_m, ei, strut_m, method).solve(loads)


def solve_rib(
    x_m: ArrayLike,
    loads_n: ArrayLike,
    ei_nm2: ArrayLike,
    strut_m: float,
    *,
    method: IntegrationMethod = "trapezoid",
) -> RibSolution:
    """Solve one rib: deflection, slope, moment and reactions (arguments as :func:`rib_deflection`).

    Returns:
        :class:`RibSolution` with ``(n_node,)`` arrays and 0-d reaction arrays.
    """
    loads = _as_float_array(loads_n, "loads_n")
    if loads.ndim != 1:
        raise RibStructureError(f"loads_n must have shape (n_node,), got {loads.shape}")
    ei = _as_float_array(ei_nm2, "ei_nm2")
    if ei.ndim != 1:
        raise RibStructureError(f"ei_nm2 must have shape (n_node,), got {ei.shape}")
    return influence_for(x_m, ei, strut_m, method).solve(loads)


def rib_deflection(
    x_m: ArrayLike,
    loads_n: ArrayLike,
    ei_nm2: ArrayLike,
    strut_m: float,
    *,
    method: IntegrationMethod = "trapezoid",
) -> FloatArray:
    """Deflections (m) at the nodes of one rib hinged at ``x = 0`` with a strut at ``strut_m``.

    Args:
        x_m: node positions along the rib (m), shape ``(n_node,)``, strictly increasing,
            ``x_m[0] == 0`` is the pinned hinge, the free tip is at ``x_m[-1] = L``.
        loads_n: point loads at the nodes (N), shape ``(n_node,)``, positive in the deflection
            direction.
        ei_nm2: bending stiffness at the nodes (N m^2, > 0), shape ``(n_node,)``; may vary
            (taper).
        strut_m: pinned support strut position ``a`` (m), ``0 < a < L``; need not be a node
            (it is inserted into the integration grid, not snapped).
        method: ``"trapezoid"`` (the paper's double trapezoid, default) or ``"exact"``
            (exact for piecewise-linear curvature; see the module docstring).

    Returns:
        Deflection at each node (m), shape ``(n_node,)``: 0 at the hinge and at the strut, a
        load at the tip beyond the strut deflects the tip in the ``+`` direction.

    Raises:
        RibStructureError: naming the bad argument and value.
    """
    return solve_rib(x_m, loads_n, ei_nm2, strut_m, method=method).deflection_m
