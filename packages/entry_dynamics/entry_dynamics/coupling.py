"""The coupling loop, written once: state -> freestream -> loads -> deflections -> integrate.

One step k at time t_k = k * dt_ns:

1. the transport is asked for the freestream at the state y_k (atmosphere);
2. Modified Newtonian pressures on the current mesh (deformed by the deflections of step k-1)
   are summed to rib-node loads (paper Fig. 6);
3. the transport is asked for the rib deflections under those loads (rib structure);
4. the deflections deform the mesh (and move the CG); the step's outputs are recorded and handed
   to the transport (aero, imu, telemetry);
5. y_k is integrated to y_k+1 by one RK4 step with the freestream and the deformed mesh held
   over the step (density follows the sampled scale height inside the step).

The direct transport calls the cores as functions; the ROS transport does the same exchanges
over topics. Both feed the same float64 values into this loop, so trajectories are bit-identical.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from atmosphere.sample import AtmosphereSample

from entry_dynamics import state as st
from entry_dynamics.aero import (
    AeroCoefficients,
    PanelGeometry,
    aero_coefficients,
    cp_max_rayleigh,
    newtonian_loads,
    panel_geometry,
    update_panel_geometry,
)
from entry_dynamics.aero_database import AeroDatabase, database_loads
from entry_dynamics.eom import derivatives
from entry_dynamics.errors import NumericalError
from entry_dynamics.heating import sutton_graves_heat_flux_w_m2
from entry_dynamics.integrator import rk4_step
from entry_dynamics.load_transfer import rib_node_loads
from entry_dynamics.mass import MassProperties, mass_properties
from entry_dynamics.mesh import deform, rib_node_positions
from entry_dynamics.quaternion import dcm_ned_to_body
from entry_dynamics.trajectory import COLUMNS, StepRecord, Trajectory
from entry_dynamics.vehicle import RunSettings, Vehicle

G0_MPS2 = 9.80665
"""Standard gravity used for g-loads (m/s^2)."""


class Transport(Protocol):
    """How the loop reaches the atmosphere and the rib structure, and where outputs go."""

    def freestream(self, step: int, time_ns: int, y: np.ndarray) -> AtmosphereSample:
        """The atmosphere at state `y` (13-vector, see `entry_dynamics.state`) for step `step`."""
        ...

    def rib_deflections(
        self, step: int, time_ns: int, loads_n: np.ndarray, node_positions_m: np.ndarray
    ) -> np.ndarray:
        """Deflections (n_rib, n_node) in m under rib-node loads (n_rib, n_node) in N.

        `node_positions_m` (n_rib, n_node, 3) are the body-frame node positions the loads were
        computed on (for the `/entry/rib_loads` message; the solvers do not need them).
        """
        ...

    def publish(self, step: int, time_ns: int, record: StepRecord) -> None:
        """Outputs of a finished step (aero, imu, telemetry)."""
        ...


@dataclass(frozen=True)
class _Evaluation:
    """Aerodynamics of one state on one mesh (internal)."""

    derivative: np.ndarray
    force_body_n: np.ndarray
    moment_body_nm: np.ndarray
    velocity_body_mps: np.ndarray
    freestream: AtmosphereSample
    density_kg_m3: float
    dynamic_pressure_pa: float
    mach: float
    panel_force_n: np.ndarray | None


class CouplingLoop:
    """Runs one coupled entry, step by step, against a transport.

    With `aero_database` (default None: Modified Newtonian on the mesh) the aerodynamics come
    from the table's CD/CL/Cm at the current Mach and total angle of attack instead, and no rib
    loads are computed (a database vehicle is rigid; its deflections stay zero).
    """

    def __init__(
        self,
        vehicle: Vehicle,
        settings: RunSettings,
        y0: np.ndarray,
        transport: Transport,
        on_step: Callable[[StepRecord], None] | None = None,
        aero_database: AeroDatabase | None = None,
    ) -> None:
        self.vehicle = vehicle
        self.aero_database = aero_database
        self.settings = settings
        self.transport = transport
        self.on_step = on_step
        self.step_index = 0
        self.y = np.array(y0, dtype=float)
        self.done = False
        self.stop_reason = ""
        self._records: list[StepRecord] = []
        n_rib, n_node = vehicle.rib_count, vehicle.rib_nodes
        self.deflection_m = np.zeros((n_rib, n_node))
        self._vertices = vehicle.mesh.vertices_m
        self._panels = panel_geometry(self._vertices, vehicle.mesh.triangles)
        self._mass = self._mass_properties(self._vertices)
        self._entry_altitude_m = float(self.y[st.R]) - settings.planet.radius_m

    # --- one evaluation of the aerodynamics -------------------------------------------------
    def _evaluate(
        self,
        y: np.ndarray,
        env: AtmosphereSample,
        panels: PanelGeometry,
        mass: MassProperties,
        need_panel_forces: bool = False,
    ) -> _Evaluation:
        planet = self.settings.planet
        density, sound = env.held_density_sound(float(y[st.R]) - planet.radius_m)
        c_n2b = dcm_ned_to_body(y[st.E0 : st.E3 + 1])
        v_ned = y[st.U : st.W + 1]
        if env.wind_north_mps or env.wind_east_mps or env.wind_down_mps:
            v_ned = v_ned - np.array([env.wind_north_mps, env.wind_east_mps, env.wind_down_mps])
        v_body = c_n2b @ v_ned
        vx, vy, vz = v_body.tolist()
        speed = math.sqrt(vx * vx + vy * vy + vz * vz)
        q_pa = 0.5 * density * speed * speed
        mach = speed / sound
        if self.aero_database is not None:
            geom = self.vehicle.geometry
            force, moment = database_loads(
                self.aero_database, v_body, q_pa, mach, geom.reference_area_m2, geom.reference_length_m
            )
            panel_force = None
        else:
            cp_max = cp_max_rayleigh(mach, env.gamma) if speed > 0 else 0.0
            loads = newtonian_loads(
                panels, v_body, q_pa, cp_max, mass.cg_body_m, need_panel_forces=need_panel_forces
            )
            force, moment, panel_force = loads.force_body_n, loads.moment_body_nm, loads.panel_force_n
        dy = derivatives(
            y, force, moment, self.vehicle.mass.total_mass_kg, mass.inertia_kgm2, planet,
        )
        return _Evaluation(dy, force, moment, v_body, env, density, q_pa, mach, panel_force)

    def _mass_properties(self, vertices: np.ndarray) -> MassProperties:
        if self.vehicle.rib_count:
            return mass_properties(self.vehicle.mass, rib_node_positions(self.vehicle.mesh, vertices))
        return mass_properties(self.vehicle.mass, np.zeros((0, 0, 3)))

    # --- the step ----------------------------------------------------------------------------
    def step(self) -> StepRecord | None:
        """Advance one step; returns its record, or None once the run has ended."""
        if self.done:
            return None
        k = self.step_index
        time_ns = k * self.settings.dt_ns
        y = self.y
        _check_finite(y, k, "state")

        env = self.transport.freestream(k, time_ns, y)
        if self.vehicle.rib_count and self.aero_database is None:
            before = self._evaluate(y, env, self._panels, self._mass, need_panel_forces=True)
            assert before.panel_force_n is not None
            loads = rib_node_loads(self.vehicle.mesh, before.panel_force_n, self.vehicle.load_transfer)
            _check_finite(loads, k, "rib loads")
            positions = rib_node_positions(self.vehicle.mesh, self._vertices)
            deflection = np.asarray(
                self.transport.rib_deflections(k, time_ns, loads, positions), dtype=float
            )
            _check_finite(deflection, k, "rib deflections")
            self.deflection_m = deflection
            self._vertices = deform(self.vehicle.mesh, deflection)
            mesh = self.vehicle.mesh
            self._panels = update_panel_geometry(
                self._panels, self._vertices, mesh.triangles, mesh.n_triangles - mesh.n_skirt_triangles
            )
            self._mass = self._mass_properties(self._vertices)
        else:
            loads = np.zeros((self.vehicle.rib_count, self.vehicle.rib_nodes))

        panels, mass = self._panels, self._mass
        first = self._evaluate(y, env, panels, mass)
        record = self._record(k, time_ns, y, first, mass, loads)
        self._records.append(record)
        self.transport.publish(k, time_ns, record)
        if self.on_step is not None:
            self.on_step(record)

        altitude = float(y[st.R] - self.settings.planet.radius_m)
        if altitude <= self.settings.stop_altitude_m:
            self.done, self.stop_reason = True, "stop_altitude"
        elif altitude > self._entry_altitude_m:
            # back above the entry interface: the vehicle skipped out of the atmosphere
            self.done, self.stop_reason = True, "skip_out"
        elif time_ns >= self.settings.max_time_ns:
            self.done, self.stop_reason = True, "max_time"
        if self.done:
            return record

        def rhs(_t: float, yy: np.ndarray) -> np.ndarray:
            if yy is y:
                return first.derivative
            return self._evaluate(yy, env, panels, mass).derivative

        self.y = rk4_step(rhs, time_ns * 1e-9, y, self.settings.dt_ns * 1e-9)
        self.step_index = k + 1
        return record

    def run(self) -> Trajectory:
        """Step until the stop altitude, a skip-out (back above the entry altitude) or the time
        limit; returns the whole trajectory."""
        while self.step() is not None:
            pass
        return self.trajectory()

    def trajectory(self) -> Trajectory:
        """The records so far as a column table."""
        return Trajectory.from_records(self._records, stop_reason=self.stop_reason)

    # --- outputs -----------------------------------------------------------------------------
    def _record(
        self,
        k: int,
        time_ns: int,
        y: np.ndarray,
        ev: _Evaluation,
        mass: MassProperties,
        loads_n: np.ndarray,
    ) -> StepRecord:
        planet = self.settings.planet
        geom = self.vehicle.geometry
        total_mass = self.vehicle.mass.total_mass_kg
        coeffs: AeroCoefficients = aero_coefficients(
            ev.force_body_n, ev.moment_body_nm, ev.velocity_body_mps, ev.dynamic_pressure_pa,
            geom.reference_area_m2, geom.reference_length_m,
        )
        speed = st.velocity_mps(y)
        accel = float(np.linalg.norm(ev.force_body_n)) / total_mass
        heat = sutton_graves_heat_flux_w_m2(
            ev.density_kg_m3, float(np.linalg.norm(ev.velocity_body_mps)),
            self.settings.nose_radius_m, self.settings.sutton_graves_k,
        )
        deflection = self.deflection_m
        max_defl = float(np.max(np.abs(deflection))) if deflection.size else 0.0
        tip = deflection[:, -1] if deflection.size else np.zeros(0)
        values = {
            "time_s": time_ns * 1e-9,
            "altitude_m": float(y[st.R] - planet.radius_m),
            "velocity_mps": speed,
            "mach": ev.mach,
            "dynamic_pressure_pa": ev.dynamic_pressure_pa,
            "heat_flux_w_cm2": heat * 1e-4,
            "g_load": accel / G0_MPS2,
            "deceleration_mps2": accel,
            "drag_coefficient": coeffs.cd,
            "angle_of_attack_deg": coeffs.alpha_deg,
            "max_rib_deflection_m": max_defl,
            "latitude_deg": math.degrees(float(y[st.LAT])),
            "longitude_deg": math.degrees(float(y[st.LON])),
            "flight_path_angle_deg": math.degrees(st.flight_path_angle_rad(y)),
            "heading_deg": math.degrees(st.heading_rad(y)),
            "lift_coefficient": coeffs.cl_lift,
            "axial_force_coefficient": coeffs.ca,
            "normal_force_coefficient": coeffs.cn,
            "side_force_coefficient": coeffs.cy,
            "pitch_moment_coefficient": coeffs.cm_pitch,
            "sideslip_deg": coeffs.beta_deg,
            "total_angle_of_attack_deg": coeffs.total_alpha_deg,
            "density_kg_m3": ev.density_kg_m3,
            "mean_tip_deflection_m": float(np.mean(tip)) if tip.size else 0.0,
            "cg_x_m": float(mass.cg_body_m[0]),
            "atmosphere_extrapolated": 1.0 if ev.freestream.extrapolated else 0.0,
            "step": float(k),
        }
        row = np.array([values[c] for c in COLUMNS], dtype=float)
        return StepRecord(
            step=k,
            time_ns=time_ns,
            values=row,
            y=y.copy(),
            force_body_n=ev.force_body_n.copy(),
            moment_body_nm=ev.moment_body_nm.copy(),
            specific_force_body_mps2=ev.force_body_n / total_mass,
            deflection_m=deflection.copy(),
            loads_n=np.asarray(loads_n, dtype=float).copy(),
        )


def _check_finite(values: np.ndarray, step: int, quantity: str) -> None:
    """NumericalError naming the step, the quantity and where: the state component by name,
    or (rib, node) of a rib-node array; "and N more" if several values are bad."""
    values = np.asarray(values)
    if np.all(np.isfinite(values)):
        return
    bad = np.argwhere(~np.isfinite(values))
    first = tuple(int(i) for i in bad[0]) if values.ndim else ()
    value = values[first] if values.ndim else values
    if quantity == "state" and values.ndim == 1 and values.size == st.STATE_SIZE:
        where = f" component {st.STATE_NAMES[first[0]]} (index {first[0]})"
    elif values.ndim == 2:
        where = f" at rib {first[0]}, node {first[1]}"
    else:
        where = f" at index {first}" if first else ""
    more = f" (and {len(bad) - 1} more)" if len(bad) > 1 else ""
    raise NumericalError(f"step {step}: non-finite {quantity}{where} = {float(value)!r}{more}")
