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

Performance (docs/performance.md): the per-panel products of the mesh are packed once per mesh
update (:class:`entry_dynamics.aero.NewtonianPanels`: normals, A n and c x A n, the skirt block
recomputed in place), so an aerodynamic evaluation is two small matrix-vector products; the
flow state (DCM, body velocity, q, Mach, cp_max) of y_k is computed once and shared by the
rib-load evaluation on the previous mesh and the first RK4 stage on the new one; the inertia's
adjugate is computed once per mass update; an evaluation works on plain floats and returns only
the derivative; the step record is written straight into its row.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from atmosphere.sample import AtmosphereSample

from entry_dynamics import kernel
from entry_dynamics import state as st
from entry_dynamics.actuation import ActuatorSet
from entry_dynamics.actuators import Plant
from entry_dynamics.aero import (
    NewtonianPanels,
    aero_coefficient_values,
    cp_max_rayleigh,
    panel_geometry,
)
from entry_dynamics.aero_database import AeroDatabase, database_loads
from entry_dynamics.controller import Command, Sensors, command_of, report_names_of
from entry_dynamics.eom import derivatives_of_floats, inertia_terms
from entry_dynamics.errors import CommandError, NumericalError
from entry_dynamics.heating import sutton_graves_heat_flux_w_m2
from entry_dynamics.imu_model import ImuModel
from entry_dynamics.integrator import _renormalize, rk4_step
from entry_dynamics.load_transfer import rib_node_loads
from entry_dynamics.mass import MassProperties, mass_properties, with_point_masses
from entry_dynamics.mesh import deform_skirt, rib_node_positions, turned_rib_normals
from entry_dynamics.quaternion import dcm_components
from entry_dynamics.trajectory import COLUMNS, StepRecord, Trajectory
from entry_dynamics.vehicle import RunSettings, Vehicle

if TYPE_CHECKING:  # the extended model (scipy.special) is imported only by runs that use it
    from entry_dynamics.extended_aero import ExtendedAero, ExtendedPanels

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

    def tick(self, step: int, time_ns: int, y: np.ndarray) -> None:
        """A step without an atmosphere exchange (multi-rate): announce its time and state."""
        ...


Flow = tuple[
    tuple[float, float, float, float, float, float, float, float, float],
    float, float, float, float, float, float, float, float,
]
"""Flow state of one evaluation: (C_n2b entries row by row, vx, vy, vz (m/s, body frame,
relative to the air), speed (m/s), density (kg/m^3), q (Pa), Mach, cp_max)."""

Loads6 = tuple[float, float, float, float, float, float]
"""(Fx, Fy, Fz) N and (Mx, My, Mz) N m about the CG, body frame."""

@dataclass(frozen=True)
class Shape:
    """The forebody as flown at one step (for `/entry/shape`).

    Attributes:
        vertices_m: (nv, 3) deformed vertices, body frame, m.
        triangles: (nt, 3) vertex indices.
        cp: (nt,) pressure coefficient of each panel (Modified Newtonian's, or the extended
            model's with `aero.model: extended`).
        cp_max: the step's stagnation value (the colour scale's top).
    """

    vertices_m: np.ndarray
    triangles: np.ndarray
    cp: np.ndarray
    cp_max: float


CommandSource = Callable[[StepRecord, Sensors, ActuatorSet], Command]
"""(the step's record, its sensors, the actuators) -> the step's validated command (e.g. over
ROS: `entry_dynamics.ros.transport.RosTransport.command`)."""


class CouplingLoop:
    """Runs one coupled entry, step by step, against a transport.

    With `aero_database` (default None: Modified Newtonian on the mesh) the aerodynamics come
    from the table's CD/CL/Cm at the current Mach and total angle of attack instead, and no rib
    loads are computed (a database vehicle is rigid; its deflections stay zero).

    With `plant` (`entry_dynamics.actuators.Plant`) the vehicle has actuators, and with
    `controller` (an object with ``step(sensors) -> command``, `entry_dynamics.controller`)
    something commands them: it is called once per step, after the step's outputs are known
    and before the step is integrated, and its command acts over that step. A
    `command_source` does the same from elsewhere (the ROS transport: sensors out on topics,
    the command back from an avionics node); `report_names` are then the reports that
    controller declared. Without any of them, the loop runs exactly the unactuated code
    (bit-identical results).

    With `extended_aero` the panels carry the extended model (`entry_dynamics.extended_aero`: the
    free-molecular to continuum bridge with a shock-layer cp_max), vehicle and rib loads alike.
    """

    def __init__(
        self,
        vehicle: Vehicle,
        settings: RunSettings,
        y0: np.ndarray,
        transport: Transport,
        on_step: Callable[[StepRecord], None] | None = None,
        aero_database: AeroDatabase | None = None,
        plant: Plant | None = None,
        controller: Any = None,
        command_source: CommandSource | None = None,
        report_names: tuple[str, ...] = (),
        track_command_age: bool = False,
        imu: ImuModel | None = None,
        extended_aero: ExtendedAero | None = None,
        compiled: bool = True,
        keep_records: bool = True,
    ) -> None:
        self.vehicle = vehicle
        self.keep_records = keep_records
        """Keep every step's record for `trajectory` (False: a node whose records go out on
        topics only; no memory or garbage-collector work grows with the run)."""
        self.steps_taken = 0
        """Records produced so far (the trajectory's length when they are kept)."""
        self.compiled = compiled
        """Evaluate with the numba kernels (`entry_dynamics.kernel`); False runs the readable
        numpy functions they are tested against (the same results to round-off)."""
        if compiled:
            kernel.warm_up()
        self.imu = imu
        """The IMU error model (None: an ideal IMU); its samples go to `/entry/imu` and the
        controller's sensors, never into the trajectory's truth."""
        self.controller = controller
        self.command_source = command_source
        if controller is not None:
            report_names = report_names_of(controller)
        self.actuators: ActuatorSet | None = None
        if (plant is not None and plant.any) or controller is not None or command_source is not None:
            self.actuators = ActuatorSet(
                plant or Plant(), vehicle.rib_count, settings.dt_ns * 1e-9, report_names,
                track_command_age=track_command_age,
            )
        self._wants_shape: Callable[[], bool] | None = getattr(transport, "wants_shape", None)
        timing = getattr(transport, "timing_columns", ())
        self._timing: Callable[[], list[float]] | None = transport.timing_values if timing else None  # type: ignore[attr-defined]
        self.columns: tuple[str, ...] = (
            COLUMNS + (self.actuators.columns() if self.actuators else ()) + tuple(timing)
        )
        """The telemetry columns of every step record (`COLUMNS`, then the actuators', then a
        paced transport's wall-clock timing)."""
        self._mesh_hinge: np.ndarray | None = None
        self._skirt_vertices = np.array(vehicle.mesh.vertices_m[vehicle.mesh.skirt_vertex_start :])
        self._env: AtmosphereSample | None = None
        self._loads_n = np.zeros((vehicle.rib_count, vehicle.rib_nodes))
        self._chute: tuple[float, float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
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
        mesh = vehicle.mesh
        self._radius_m = settings.planet.radius_m
        self._total_mass_kg = vehicle.mass.total_mass_kg
        # the skirt triangles are the last block of the mesh and use only skirt vertices
        panel_args = (
            panel_geometry(mesh.vertices_m, mesh.triangles),
            mesh.triangles,
            mesh.n_triangles - mesh.n_skirt_triangles,
            mesh.skirt_vertex_start,
        )
        self._extended: ExtendedPanels | None = None
        self._panels: NewtonianPanels | ExtendedPanels
        if extended_aero is not None and aero_database is None:
            from entry_dynamics.extended_aero import ExtendedPanels

            self._panels = self._extended = ExtendedPanels(extended_aero, *panel_args)
        else:
            self._panels = NewtonianPanels(*panel_args)
        # rib node (j, k) in the skirt vertex block (what rib_node_positions takes globally)
        self._node_index = mesh.rib_node_vertex - mesh.skirt_vertex_start
        self._node_positions = rib_node_positions(mesh, mesh.vertices_m)
        if compiled:
            self._setup_kernel(settings)
        self._fused = compiled and self._kernel_panels and self.actuators is None
        """Step in two compiled calls around the rib solve (`_step_fused`): the unactuated
        Modified Newtonian vehicle. The separate calls of `step` give the same bits (a test)."""
        self._set_mass(self._node_positions)
        if compiled and vehicle.rib_count:
            # the undeformed skirt as the kernels build it, so that every later rebuild of an
            # undeformed mesh (e.g. an idle rib actuator's) gives the same bits
            self._deform(self.deflection_m)
        self._entry_altitude_m = float(self.y[st.R]) - settings.planet.radius_m

    def _setup_kernel(self, settings: RunSettings) -> None:
        """The arrays the compiled kernels work on (built once)."""
        mesh = self.vehicle.mesh
        self._planet_arr = kernel.planet_array(settings.planet)
        self._env_arr = np.zeros(kernel.ENV_SIZE)
        self._env_of: AtmosphereSample | None = None
        self._flow_arr = np.zeros(kernel.FLOW_SIZE)
        self._loads_arr = np.zeros(6)
        self._deriv_arr = np.zeros(st.STATE_SIZE)
        # the kernel path for the panels: Modified Newtonian (the extended model stays numpy)
        self._kernel_panels = self._extended is None and self.aero_database is None
        self._newtonian_arr = self.aero_database is None and self._extended is None
        panels = self._panels if isinstance(self._panels, NewtonianPanels) else self._panels.geometry
        self._normals, self._load_matrix = panels.normals, panels.load_matrix
        # the rigid panels' sums as a quadratic form in the flow direction (they never move)
        self._rigid_sums = np.zeros(kernel.RIGID_SIZE)
        kernel.rigid_panels(self._normals, self._load_matrix, panels.first, self._rigid_sums)
        n_rib, n_node = self.vehicle.rib_count, self.vehicle.rib_nodes
        self._rib_loads_arr = np.zeros((n_rib, n_node))
        self._skirt_arr = np.zeros((max(mesh.n_vertices - mesh.skirt_vertex_start, 0), 3))
        self._zero_hinge = np.zeros(n_rib)
        self._tail_triangles = np.ascontiguousarray(
            mesh.triangles[mesh.n_triangles - mesh.n_skirt_triangles :] - mesh.skirt_vertex_start,
            dtype=np.int64,
        )
        # writable copies: numba compiles read-only arrays (the mesh's are frozen) separately
        self._load_index = np.array(mesh.skirt_load_index, dtype=np.int64)
        self._panel_rib_normal = np.array(mesh.skirt_panel_rib_normal, dtype=np.float64)
        self._rib_basis = np.array(mesh.rib_basis_m, dtype=np.float64)
        self._node_row = np.array(self._node_index, dtype=np.int64).reshape(-1)
        self._rib_x = np.array(mesh.rib_x_m, dtype=np.float64)
        # each azimuth of the skirt interpolates at most two ribs: their indices and weights
        interp = np.asarray(mesh.skirt_interp, dtype=np.float64)
        self._interp_rib = np.zeros((interp.shape[0], 2), dtype=np.int64)
        self._interp_weight = np.zeros((interp.shape[0], 2))
        for az, row in enumerate(interp):
            ribs = np.flatnonzero(row)
            self._interp_rib[az, : ribs.size] = ribs
            self._interp_weight[az, : ribs.size] = row[ribs]
        self._mass_arrays = (
            np.array(self.vehicle.mass.rib_node_mass_kg, dtype=np.float64).reshape(-1),
            self.vehicle.mass.total_mass_kg, self.vehicle.mass.rigid_mass_kg,
            np.array(self.vehicle.mass.rigid_cg_body_m, dtype=np.float64),
            np.array(self.vehicle.mass.rigid_inertia_kgm2, dtype=np.float64),
        )
        geom = self.vehicle.geometry
        self._consts = np.array([
            self._radius_m, settings.pressure_scale, self.vehicle.mass.total_mass_kg,
            settings.dt_ns * 1e-9, geom.reference_area_m2, geom.reference_length_m,
            settings.nose_radius_m, settings.sutton_graves_k,
        ], dtype=np.float64)
        # stand-ins for the structural outputs on the steps that hold the structure
        self._held_positions = np.empty((self._node_row.shape[0], 3))
        self._held_inertia = np.empty((3, 3))
        self._split = self.vehicle.load_transfer == "split"
        self._has_ribs = self.vehicle.rib_count > 0
        self._node_shape = (*self._node_index.shape, 3)

    def _env_array(self, env: AtmosphereSample) -> np.ndarray:
        """The kernels' array of `env` (rebuilt when the sample changes)."""
        if env is not self._env_of:
            self._env_arr = kernel.env_array(env)
            self._env_of = env
        return self._env_arr

    # --- one evaluation of the aerodynamics -------------------------------------------------
    def _set_mass(self, node_positions_m: np.ndarray) -> None:
        """Mass properties with the rib-node masses at `node_positions_m` (n_rib, n_node, 3)
        (and the actuators' ballast position and propellant used)."""
        if self.compiled:
            node_mass, total, rigid, rigid_cg, rigid_inertia = self._mass_arrays
            cg, inertia = np.empty(3), np.empty((3, 3))
            kernel.mass_properties(
                node_mass, np.array(node_positions_m, dtype=np.float64).reshape(-1, 3),
                total, rigid, rigid_cg, rigid_inertia, cg, inertia,
            )
            self._mass = MassProperties(mass_kg=total, cg_body_m=cg, inertia_kgm2=inertia)
        else:
            self._mass = mass_properties(self.vehicle.mass, node_positions_m)
        if self.actuators is not None and self.actuators.changes_mass:
            masses, points = self.actuators.mass_points()
            if masses.size and self.compiled:
                cg_out, inertia_out = np.empty(3), np.empty((3, 3))
                total = kernel.add_point_masses(self._mass.mass_kg, self._mass.cg_body_m,
                                                self._mass.inertia_kgm2, masses, points, cg_out,
                                                inertia_out)
                if not total > 0.0:
                    with_point_masses(self._mass, masses, points)  # raises, naming the mass
                self._mass = MassProperties(mass_kg=total, cg_body_m=cg_out, inertia_kgm2=inertia_out)
            elif masses.size:
                self._mass = with_point_masses(self._mass, masses, points)
            self._total_mass_kg = self._mass.mass_kg
        cx, cy, cz = self._mass.cg_body_m.tolist()
        self._cg = (cx, cy, cz)
        if self.compiled:
            self._cg_arr = np.array(self._cg)
            self._inertia_arr = kernel.inertia_terms(self._mass.inertia_kgm2)
            if not self._inertia_arr[18] > 0.0:
                inertia_terms(self._mass.inertia_kgm2)  # raises, naming the determinant
        else:
            self._inertia = inertia_terms(self._mass.inertia_kgm2)

    def _flow(self, s: list[float], env: AtmosphereSample, y: np.ndarray | None = None) -> Flow:
        """Flow state at the state values `s` (``y.tolist()``) in the held freestream `env`.

        Compiled: from the array `y` by `kernel.flow_state`, left in ``_flow_arr`` too (where
        the loads of this flow read it)."""
        if self.compiled:
            f = self._flow_arr
            kernel.flow_state(np.asarray(y, dtype=np.float64), self._env_array(env), self._radius_m,
                              self.settings.pressure_scale, self._newtonian_arr, f)
            if self._extended is not None and f[kernel.SPEED] > 0:
                density, sound = env.held_density_sound(s[st.R] - self._radius_m)
                f[kernel.CP_MAX] = (self._extended.set_flow(f[kernel.SPEED], density, sound, env)
                                    * self.settings.pressure_scale)
            return self._flow_values()
        density, sound = env.held_density_sound(s[st.R] - self._radius_m)
        c = dcm_components(s[st.E0], s[st.E1], s[st.E2], s[st.E3])
        u, v, w = s[st.U], s[st.V], s[st.W]
        if env.wind_north_mps or env.wind_east_mps or env.wind_down_mps:
            u, v, w = u - env.wind_north_mps, v - env.wind_east_mps, w - env.wind_down_mps
        vx = c[0] * u + c[1] * v + c[2] * w
        vy = c[3] * u + c[4] * v + c[5] * w
        vz = c[6] * u + c[7] * v + c[8] * w
        speed = math.sqrt(vx * vx + vy * vy + vz * vz)
        q_pa = 0.5 * density * speed * speed
        mach = speed / sound
        # pressure_scale: the aerodynamic uncertainty factor on the continuum cp_max (x 1.0 leaves
        # every bit as it was)
        if self._extended is not None and speed > 0:
            cp_max = self._extended.set_flow(speed, density, sound, env) * self.settings.pressure_scale
        else:
            newtonian = self.aero_database is None and speed > 0
            cp_max = cp_max_rayleigh(mach, env.gamma) * self.settings.pressure_scale if newtonian else 0.0
        return c, vx, vy, vz, speed, density, q_pa, mach, cp_max

    def _loads(self, flow: Flow) -> Loads6:
        """Aerodynamic force and moment about the CG on the current mesh."""
        _c, vx, vy, vz, _speed, _density, q_pa, mach, cp_max = flow
        if self.aero_database is not None:
            geom = self.vehicle.geometry
            force, moment = database_loads(
                self.aero_database, np.array([vx, vy, vz]), q_pa, mach,
                geom.reference_area_m2, geom.reference_length_m,
            )
            fx, fy, fz = np.asarray(force, dtype=float).tolist()
            mx, my, mz = np.asarray(moment, dtype=float).tolist()
            return fx, fy, fz, mx, my, mz
        if self.compiled and self._kernel_panels:  # the flow of the last _flow call is `flow`
            kernel.force_moment(self._normals, self._load_matrix, self._rigid_sums, self._flow_arr,
                                self._cg_arr, self._loads_arr)
            fx, fy, fz, mx, my, mz = self._loads_arr.tolist()
            return fx, fy, fz, mx, my, mz
        return self._panels.force_moment(vx, vy, vz, q_pa, cp_max, self._cg)

    def _derivative(self, y: np.ndarray, s: list[float], flow: Flow, loads: Loads6) -> np.ndarray:
        """dy/dt (13,) at the state `y` (its values `s`) with the flow state's DCM and the given
        loads."""
        if self.compiled:
            out = np.empty(st.STATE_SIZE)
            self._loads_arr[:] = loads
            kernel.derivative(y, self._flow_arr, self._loads_arr, self._total_mass_kg,
                              self._inertia_arr, self._planet_arr, out)
            return out
        return derivatives_of_floats(
            s, flow[0], loads[:3], loads[3:], self._total_mass_kg, self._inertia,
            self.settings.planet,
        )

    def _stage(self, y: np.ndarray, env: AtmosphereSample) -> np.ndarray:
        """dy/dt at `y` on the current mesh and mass (an RK4 stage)."""
        s = y.tolist()
        flow = self._flow(s, env, y)
        return self._derivative(y, s, flow, self._loads(flow))

    def _actuated_loads(self, flow: Flow, time_s: float, h_s: float) -> tuple[Loads6, Loads6]:
        """(aero + RCS + parachute loads, parachute loads alone) `h_s` into the step."""
        aero = self._loads(flow)
        assert self.actuators is not None
        _c, vx, vy, vz, _speed, _density, q_pa, _mach, _cp = flow
        rcs, chute = self.actuators.loads(time_s, h_s, vx, vy, vz, q_pa, self._cg)
        total = tuple(a + b + c for a, b, c in zip(aero, rcs, chute, strict=True))
        return total, chute  # type: ignore[return-value]

    def _actuated_stage(self, y: np.ndarray, env: AtmosphereSample, t_s: float, t0_s: float) -> np.ndarray:
        """dy/dt at `y` at time `t_s` of the step that began at `t0_s`, actuators included."""
        s = y.tolist()
        flow = self._flow(s, env, y)
        total, _chute = self._actuated_loads(flow, t_s, t_s - t0_s)
        return self._derivative(y, s, flow, total)

    def _actuation(self, act: ActuatorSet) -> np.ndarray:
        """The actuators over this step as `kernel.rk4_actuated` takes them (`kernel.ACT_SIZE`)."""
        out = np.zeros(kernel.ACT_SIZE)
        rcs, chute = act.plant.rcs, act.plant.parachute
        if rcs is not None:
            out[0:3], out[3:6], out[6] = act.torque_nm, act.torque_cmd_nm, rcs.time_constant_s
        if chute is not None and act.deployment is not None:
            out[7:12] = (1.0, act.deployment.time_ns * 1e-9, chute.inflation_time_s,
                         chute.drag_coefficient, chute.area_m2)
            out[12:15] = chute.attachment_body_m
        return out

    def _deform(self, deflection: np.ndarray) -> None:
        """Deform the skirt (and the hinge offsets, if actuated) and update panels and mass."""
        mesh = self.vehicle.mesh
        hinge = None
        if self.actuators is not None and self.actuators.plant.ribs is not None:
            hinge = self.actuators.hinge_rad.copy()
            self._mesh_hinge = hinge
        if self.compiled and self._kernel_panels and not (
            self.actuators is not None and self.actuators.changes_mass
        ):
            self._deform_compiled(deflection, hinge)
            return
        if self.compiled:
            defl = np.array(deflection, dtype=np.float64)  # writable, contiguous: one kernel type
            if defl.shape != self._rib_loads_arr.shape or not np.isfinite(defl).all():
                deform_skirt(mesh, defl, hinge)  # raises, naming what is wrong
            skirt = np.empty_like(self._skirt_arr)
            kernel.deform_skirt(self._rib_basis, self._rib_x, defl,
                                self._zero_hinge if hinge is None else hinge,
                                self._interp_rib, self._interp_weight, skirt)
            if self._kernel_panels:
                kernel.update_tail(skirt, self._tail_triangles, self._panels.first, self._normals,
                                   self._load_matrix)
            else:
                self._panels.update_tail(skirt)
        else:
            skirt = deform_skirt(mesh, deflection, hinge)
            self._panels.update_tail(skirt)
        self._skirt_vertices = skirt
        self._node_positions = skirt[self._node_index]
        self._set_mass(self._node_positions)

    def _deform_compiled(self, deflection: np.ndarray, hinge: np.ndarray | None) -> None:
        """`_deform` of the Modified Newtonian vehicle without mass-moving actuators: one kernel."""
        defl = np.array(deflection, dtype=np.float64)  # writable, contiguous: one kernel type
        if defl.shape != self._rib_loads_arr.shape:
            deform_skirt(self.vehicle.mesh, defl, hinge)  # raises GeometryError naming the shape
        skirt = np.empty_like(self._skirt_arr)
        positions = np.empty((self._node_row.shape[0], 3))
        cg, inertia = np.empty(3), np.empty((3, 3))
        node_mass, total, rigid, rigid_cg, rigid_inertia = self._mass_arrays
        terms = kernel.deform_and_mass(
            self._rib_basis, self._rib_x, defl, self._zero_hinge if hinge is None else hinge,
            self._interp_rib, self._interp_weight, self._tail_triangles, self._panels.first,
            self._normals, self._load_matrix, self._node_row, node_mass, total, rigid, rigid_cg,
            rigid_inertia, skirt, positions, cg, inertia,
        )
        if terms.size == 0:
            deform_skirt(self.vehicle.mesh, defl, hinge)  # raises NumericalError (not finite)
        if not terms[18] > 0.0:
            inertia_terms(inertia)  # raises, naming the determinant
        self._skirt_vertices = skirt
        self._node_positions = positions.reshape((*self._node_index.shape, 3))
        self._mass = MassProperties(mass_kg=total, cg_body_m=cg, inertia_kgm2=inertia)
        cx, cy, cz = cg.tolist()
        self._cg = (cx, cy, cz)
        self._cg_arr = cg
        self._inertia_arr = terms

    # --- the step ----------------------------------------------------------------------------
    def step(self) -> StepRecord | None:
        """Advance one step; returns its record, or None once the run has ended."""
        if self.done:
            return None
        k = self.step_index
        time_ns = k * self.settings.dt_ns
        y = self.y
        _check_finite(y, k, "state")

        if k % self.settings.atmosphere_every_steps == 0 or self._env is None:
            env = self.transport.freestream(k, time_ns, y)
            self._env = env
        else:  # multi-rate: the sample is held (its density follows the sampled scale height)
            env = self._env
            self.transport.tick(k, time_ns, y)
        if self._fused:
            return self._step_fused(k, time_ns, y, env)
        s = y.tolist()
        flow = self._flow(s, env, y)  # shared by the rib loads and the first RK4 stage
        act = self.actuators
        structure_due = k % self.settings.structure_every_steps == 0
        if self.vehicle.rib_count and self.aero_database is None and not structure_due:
            # multi-rate: the deflections (and their loads) are held; turned ribs still turn
            loads = self._loads_n
            if act is not None and act.plant.ribs is not None and (
                self._mesh_hinge is None or not np.array_equal(self._mesh_hinge, act.hinge_rad)
            ):
                self._deform(self.deflection_m)
            elif act is not None and act.changes_mass:
                self._set_mass(self._node_positions)
        elif self.vehicle.rib_count and self.aero_database is None:
            mesh = self.vehicle.mesh
            rib_normal = None
            if act is not None and act.plant.ribs is not None:
                # the ribs turned since the mesh was last built: turn them before loading them
                if self._mesh_hinge is None or not np.array_equal(self._mesh_hinge, act.hinge_rad):
                    self._deform(self.deflection_m)
                rib_normal = turned_rib_normals(mesh, act.hinge_rad)
            # skirt panel forces on the mesh of step k-1 (only skirt panels load the ribs)
            _c, vx, vy, vz, _speed, _density, q_pa, _mach, cp_max = flow
            if self.compiled and self._kernel_panels:
                normal = self._panel_rib_normal
                if rib_normal is not None:
                    normal = np.ascontiguousarray(rib_normal[mesh.panel_rib[mesh.skirt_panels]])
                loads = np.empty_like(self._rib_loads_arr)
                kernel.rib_loads(self._normals, self._load_matrix, self._panels.first, self._flow_arr,
                                 normal, self._load_index, self.vehicle.load_transfer == "split", loads)
            else:
                panel_force = self._panels.tail_panel_forces(vx, vy, vz, q_pa, cp_max)
                loads = rib_node_loads(mesh, panel_force, self.vehicle.load_transfer, rib_normal)
            _check_finite(loads, k, "rib loads")
            deflection = np.asarray(
                self.transport.rib_deflections(k, time_ns, loads, self._node_positions), dtype=float
            )
            _check_finite(deflection, k, "rib deflections")
            self.deflection_m = deflection
            self._loads_n = loads
            self._deform(deflection)
        else:
            loads = np.zeros((self.vehicle.rib_count, self.vehicle.rib_nodes))
            if act is not None and act.changes_mass:
                self._set_mass(self._node_positions)

        if act is None:
            aero = self._loads(flow)
            first = self._derivative(y, s, flow, aero)
            record = self._record(k, time_ns, s, y, flow, aero, env, loads)
        else:
            total, self._chute = self._actuated_loads(flow, time_ns * 1e-9, 0.0)
            first = self._derivative(y, s, flow, total)
            record = self._record(k, time_ns, s, y, flow, self._loads(flow), env, loads)
        record = self._with_imu(record, y)
        if act is not None:
            self._command(record, flow)
        self._emit(k, time_ns, record, lambda: flow)

        self.stop_reason = self._stop_reason(y, time_ns)
        if self.stop_reason:
            self.done = True
            return record

        t0 = time_ns * 1e-9
        if act is None and self.compiled and self._kernel_panels:
            self.y = self._rk4(y, first, self._env_array(env))
            self.step_index = k + 1
            return record
        if act is not None and self.compiled and self._kernel_panels:
            self.y = np.empty(st.STATE_SIZE)
            if not kernel.rk4_actuated(y, first, self.settings.dt_ns * 1e-9, t0, self._env_array(env),
                                       self._radius_m, self.settings.pressure_scale, self._normals,
                                       self._load_matrix, self._rigid_sums, self._cg_arr,
                                       self._total_mass_kg, self._inertia_arr, self._planet_arr,
                                       self._actuation(act),
                                       self.y):
                _renormalize(self.y, st.QUATERNION)  # raises NumericalError naming the norm
            act.advance()
            self.step_index = k + 1
            return record
        if act is None:
            def rhs(_t: float, yy: np.ndarray) -> np.ndarray:
                if yy is y:
                    return first
                return self._stage(yy, env)
        else:
            def rhs(_t: float, yy: np.ndarray) -> np.ndarray:
                if yy is y:
                    return first
                return self._actuated_stage(yy, env, _t, t0)

        if self.compiled:  # renormalised as the fused kernel does (bit-identical when idle)
            self.y = rk4_step(rhs, t0, y, self.settings.dt_ns * 1e-9, quaternion_slice=None)
            if not kernel.renormalize(self.y):
                _renormalize(self.y, st.QUATERNION)  # raises NumericalError naming the norm
        else:
            self.y = rk4_step(rhs, t0, y, self.settings.dt_ns * 1e-9)
        if act is not None:
            act.advance()
        self.step_index = k + 1
        return record

    def _with_imu(self, record: StepRecord, y: np.ndarray) -> StepRecord:
        """The step's record with the IMU model's samples (as it is for an ideal IMU)."""
        if self.imu is None:
            return record
        accel, rate = self.imu.sample(record.specific_force_body_mps2, y[st.BODY_RATES])
        return dataclasses.replace(record, imu_specific_force_mps2=accel, imu_rate_rad_s=rate)

    def _emit(self, k: int, time_ns: int, record: StepRecord, flow: Callable[[], Flow]) -> None:
        """Count the step's record (and keep it, with `keep_records`) and hand it out:
        `/entry/shape` when due and wanted (`flow()`: the step's flow state), the transport,
        `on_step`."""
        self.steps_taken += 1
        if self.keep_records:
            self._records.append(record)
        every = self.settings.shape_every_steps
        if every and k % every == 0 and self._wants_shape is not None and self._wants_shape():
            self.transport.publish_shape(k, time_ns, self.shape(flow()))  # type: ignore[attr-defined]
        self.transport.publish(k, time_ns, record)
        if self.on_step is not None:
            self.on_step(record)

    def _stop_reason(self, y: np.ndarray, time_ns: int) -> str:
        """Why the run ends at the step that starts at `y` ("" if it goes on)."""
        altitude = float(y[st.R] - self.settings.planet.radius_m)
        if altitude <= self.settings.stop_altitude_m:
            return "stop_altitude"
        if altitude > self._entry_altitude_m:
            return "skip_out"  # back above the entry interface: it skipped out of the atmosphere
        if time_ns >= self.settings.max_time_ns:
            return "max_time"
        return ""

    def _step_fused(self, k: int, time_ns: int, y: np.ndarray, env: AtmosphereSample) -> StepRecord:
        """`step` of the unactuated Modified Newtonian vehicle after its freestream: the flow and
        rib loads in one compiled call, the rib solve, then the structural update, loads, first
        stage, telemetry row and RK4 step in another (`kernel.structure_and_step`). The same
        kernels in the same order as `step`'s separate calls, so the same bits."""
        env_arr = self._env_array(env)
        flow = self._flow_arr
        due = self._has_ribs and k % self.settings.structure_every_steps == 0
        loads = np.empty_like(self._rib_loads_arr) if due else self._loads_n
        total = kernel.flow_and_rib_loads(
            y, env_arr, self._radius_m, self.settings.pressure_scale, self._normals,
            self._load_matrix, self._panels.first, self._panel_rib_normal, self._load_index,
            self._split, due, flow, loads,
        )
        if due:
            if not math.isfinite(total):
                _check_finite(loads, k, "rib loads")  # raises, naming the rib and node
            deflection = np.array(
                self.transport.rib_deflections(k, time_ns, loads, self._node_positions), dtype=np.float64
            )
            if deflection.shape != loads.shape:
                _check_finite(deflection, k, "rib deflections")
                deform_skirt(self.vehicle.mesh, deflection, None)  # raises, naming the shape
            skirt, positions = np.empty_like(self._skirt_arr), np.empty_like(self._held_positions)
            cg, inertia, terms = np.empty(3), np.empty((3, 3)), np.empty(19)
        else:  # the structure is held (multi-rate) or there is none
            deflection = self.deflection_m
            skirt, positions, inertia = self._skirt_arr, self._held_positions, self._held_inertia
            cg, terms = self._cg_arr, self._inertia_arr
        node_mass, _total, rigid, rigid_cg, rigid_inertia = self._mass_arrays
        stop = self._stop_reason(y, time_ns)
        aero, k1 = np.empty(9), np.empty(st.STATE_SIZE)
        row, y_next = np.empty(kernel.RECORD_SIZE), np.empty(st.STATE_SIZE)
        code = kernel.structure_and_step(
            due, self._rib_basis, self._rib_x, deflection, self._zero_hinge, self._interp_rib,
            self._interp_weight, self._tail_triangles, self._panels.first, self._normals,
            self._load_matrix, self._rigid_sums, self._node_row, node_mass, rigid, rigid_cg,
            rigid_inertia, skirt,
            positions, cg, inertia, terms, y, flow, env_arr, self._planet_arr, self._consts,
            time_ns * 1e-9, k, bool(env.extrapolated), not stop, aero, k1, row, y_next,
        )
        if code == kernel.STEP_DEFLECTION:
            _check_finite(deflection, k, "rib deflections")  # raises, naming the rib and node
        if due:
            self.deflection_m, self._loads_n = deflection, loads
            if code == kernel.STEP_INERTIA:
                inertia_terms(inertia)  # raises, naming the determinant
            self._skirt_vertices = skirt
            self._node_positions = positions.reshape(self._node_shape)
            cx, cy, cz = cg.tolist()
            self._cg, self._cg_arr, self._inertia_arr = (cx, cy, cz), cg, terms
        if code == kernel.STEP_ROW:
            fx, fy, fz, mx, my, mz = aero[:6].tolist()
            loads6 = (fx, fy, fz, mx, my, mz)
            row, _sensed = self._record_row(k, time_ns, y.tolist(), self._flow_values(), loads6, env)
        if self._timing is not None:
            row = np.concatenate([row, self._timing()])
        # the record holds the step's own arrays, not copies: the three vectors are views of
        # `aero`; y, the deflections and the loads are never written after they are made (the
        # next state, deflections and loads are new arrays; held ones are shared read-only)
        record = StepRecord(
            step=k, time_ns=time_ns, values=row, y=y, force_body_n=aero[:3],
            moment_body_nm=aero[3:6], specific_force_body_mps2=aero[6:],
            deflection_m=self.deflection_m, loads_n=loads, columns=self.columns,
        )
        record = self._with_imu(record, y)
        self._emit(k, time_ns, record, self._flow_values)  # `flow` still holds the step's
        if stop:
            self.done, self.stop_reason = True, stop
            return record
        if code == kernel.STEP_QUATERNION:
            _renormalize(y_next, st.QUATERNION)  # raises NumericalError naming the norm
        self.y = y_next
        self.step_index = k + 1
        return record

    def _flow_values(self) -> Flow:
        """The flow state of the last compiled `flow_state` call as a `Flow` tuple."""
        fl = self._flow_arr.tolist()
        return (fl[0], fl[1], fl[2], fl[3], fl[4], fl[5], fl[6], fl[7], fl[8]), *fl[9:]  # type: ignore[return-value]

    def _rk4(self, y: np.ndarray, first: np.ndarray, env: np.ndarray) -> np.ndarray:
        """`integrator.rk4_step` of the unactuated Modified Newtonian vehicle, compiled whole."""
        out = np.empty(st.STATE_SIZE)
        if not kernel.rk4_step(y, first, self.settings.dt_ns * 1e-9, env, self._radius_m,
                               self.settings.pressure_scale, self._normals, self._load_matrix,
                               self._rigid_sums, self._cg_arr, self._total_mass_kg, self._inertia_arr,
                               self._planet_arr, out):
            _renormalize(out, st.QUATERNION)  # raises NumericalError naming the norm
        return out

    def shape(self, flow: Flow) -> Shape:
        """The current (deformed) forebody and each panel's pressure coefficient."""
        mesh = self.vehicle.mesh
        vertices = np.array(mesh.vertices_m, dtype=np.float64)
        if self.vehicle.rib_count:
            vertices[mesh.skirt_vertex_start :] = self._skirt_vertices
        _c, vx, vy, vz, speed, _density, _q, _mach, cp_max = flow
        if speed > 0 and self._extended is not None:
            # the extended panels' coefficients in the step's flow (its set_flow was this flow's)
            cp = self._extended.pressure_coefficients(vx, vy, vz, cp_max)
        elif speed > 0:
            s = np.array([vx, vy, vz]) / speed @ self._panels.normals
            cp = cp_max * np.maximum(s, 0.0) ** 2
        else:
            cp = np.zeros(mesh.n_triangles)
        return Shape(vertices_m=vertices, triangles=mesh.triangles, cp=cp, cp_max=float(cp_max))

    # --- actuators and the controller --------------------------------------------------------
    def sensors(self, record: StepRecord, flow: Flow) -> Sensors:
        """What the controller sees at the step of `record` (truth; ideal IMU)."""
        act = self.actuators
        assert act is not None
        y = record.y.tolist()
        f = record.sensed_specific_force_mps2.tolist()
        w = record.sensed_rate_rad_s.tolist()
        return Sensors(
            time_s=record.time_ns * 1e-9,
            step=record.step,
            specific_force_mps2=(f[0], f[1], f[2]),
            angular_rate_rad_s=(w[0], w[1], w[2]),
            attitude_quaternion_wxyz=(y[st.E0], y[st.E1], y[st.E2], y[st.E3]),
            altitude_m=y[st.R] - self._radius_m,
            latitude_rad=y[st.LAT],
            longitude_rad=y[st.LON],
            velocity_ned_mps=(y[st.U], y[st.V], y[st.W]),
            mach=flow[7],
            dynamic_pressure_pa=flow[6],
            angle_of_attack_rad=math.radians(record["angle_of_attack_deg"]),
            sideslip_rad=math.radians(record["sideslip_deg"]),
            total_angle_of_attack_rad=math.radians(record["total_angle_of_attack_deg"]),
            rcs_torque_nm=tuple(act.torque_nm.tolist()),
            moving_mass_offset_m=tuple(act.offset_m.tolist()),
            rib_hinge_rad=tuple(act.hinge_rad.tolist()),
            parachute_deployed=act.deployment is not None,
            mass_kg=self._total_mass_kg,
        )

    def _command(self, record: StepRecord, flow: Flow) -> None:
        """Ask the controller for the step's command, apply it, and record it."""
        act = self.actuators
        assert act is not None
        command = command_of(None, act.n_rib, record.step)
        if self.command_source is not None:
            command = self.command_source(record, self.sensors(record, flow), act)
        elif self.controller is not None:
            try:
                raw = self.controller.step(self.sensors(record, flow))
            except Exception as err:
                text = str(err).strip().splitlines()
                raise CommandError(
                    f"step {record.step}: the controller raised {type(err).__name__}"
                    + (f": {text[0]}" if text else "")
                ) from err
            command = command_of(raw, act.n_rib, record.step, act.report_names)
        act.apply(command, record.step, record.time_ns, flow[7])
        act.fill_commands(record.values, len(COLUMNS))

    def run(self) -> Trajectory:
        """Step until the stop altitude, a skip-out (back above the entry altitude) or the time
        limit; returns the whole trajectory."""
        while self.step() is not None:
            pass
        return self.trajectory()

    def trajectory(self) -> Trajectory:
        """The records so far as a column table (empty without `keep_records`)."""
        return Trajectory.from_records(self._records, stop_reason=self.stop_reason)

    # --- outputs -----------------------------------------------------------------------------
    def _record(
        self,
        k: int,
        time_ns: int,
        s: list[float],
        y: np.ndarray,
        flow: Flow,
        aero: Loads6,
        env: AtmosphereSample,
        loads_n: np.ndarray,
    ) -> StepRecord:
        """The step's record; its row is written in `COLUMNS` order (checked by the tests)."""
        speed_air, q_pa = flow[4], flow[6]
        fx, fy, fz, mx, my, mz = aero
        total_mass = self._total_mass_kg
        deflection = self.deflection_m
        if self.compiled and speed_air > 0.0 and math.isfinite(speed_air) and q_pa > 0.0:
            geom = self.vehicle.geometry
            row = np.empty(kernel.RECORD_SIZE)
            kernel.record_row(
                time_ns * 1e-9, k, y, self._flow_arr, np.array(aero), np.array(self._chute[:3]),
                total_mass, geom.reference_area_m2, geom.reference_length_m,
                self.settings.nose_radius_m, self.settings.sutton_graves_k,
                np.array(deflection, dtype=np.float64), self._cg[0], bool(env.extrapolated),
                self._radius_m, row,
            )
            if self.actuators is not None:
                px, py, pz = self._chute[:3]
                fx, fy, fz = fx + px, fy + py, fz + pz
        else:
            row, (fx, fy, fz) = self._record_row(k, time_ns, s, flow, aero, env)
        if self.actuators is not None:
            px, py, pz = self._chute[:3]
            extra = self.actuators.values(
                total_mass, self._cg, time_ns * 1e-9, math.sqrt(px * px + py * py + pz * pz)
            )
            row = np.concatenate([row, extra])
        if self._timing is not None:
            row = np.concatenate([row, self._timing()])
        force = np.array([fx, fy, fz])
        return StepRecord(
            step=k,
            time_ns=time_ns,
            values=row,
            y=y.copy(),
            force_body_n=force,
            moment_body_nm=np.array([mx, my, mz]),
            specific_force_body_mps2=force / total_mass,
            deflection_m=deflection.copy(),
            loads_n=np.asarray(loads_n, dtype=float).copy(),
            columns=self.columns,
        )

    def _record_row(
        self, k: int, time_ns: int, s: list[float], flow: Flow, aero: Loads6, env: AtmosphereSample
    ) -> tuple[np.ndarray, tuple[float, float, float]]:
        """The numpy reference of `kernel.record_row`: (the row, the sensed force in N)."""
        geom = self.vehicle.geometry
        total_mass = self._total_mass_kg
        _c, vx, vy, vz, speed_air, density, q_pa, mach, _cp = flow
        fx, fy, fz, mx, my, mz = aero
        (ca, cy, cn, _cl_roll, cm_pitch, _cn_yaw, cd, cl_lift, _drag, _lift, alpha_deg, beta_deg,
         total_alpha_deg) = aero_coefficient_values(
            (fx, fy, fz), (mx, my, mz), (vx, vy, vz), q_pa,
            geom.reference_area_m2, geom.reference_length_m,
        )
        r, lat, lon, u, v, w = s[: st.W + 1]
        if self.actuators is not None:  # the parachute's drag is aerodynamic too (sensed)
            px, py, pz = self._chute[:3]
            fx, fy, fz = fx + px, fy + py, fz + pz
        accel = math.sqrt(fx * fx + fy * fy + fz * fz) / total_mass
        heat = sutton_graves_heat_flux_w_m2(
            density, speed_air, self.settings.nose_radius_m, self.settings.sutton_graves_k
        )
        deflection = self.deflection_m
        if deflection.size:
            max_defl = float(np.abs(deflection).max())
            tip = deflection[:, -1]
            mean_tip = float(tip.sum()) / tip.size
        else:
            max_defl = mean_tip = 0.0
        row = np.array(
            [
                time_ns * 1e-9,  # time_s
                r - self._radius_m,  # altitude_m
                math.sqrt(u * u + v * v + w * w),  # velocity_mps (state.velocity_mps)
                mach,
                q_pa,  # dynamic_pressure_pa
                heat * 1e-4,  # heat_flux_w_cm2
                accel / G0_MPS2,  # g_load
                accel,  # deceleration_mps2
                cd,  # drag_coefficient
                alpha_deg,  # angle_of_attack_deg
                max_defl,  # max_rib_deflection_m
                math.degrees(lat),
                math.degrees(lon),
                math.degrees(math.atan2(-w, math.hypot(u, v))),  # state.flight_path_angle_rad
                math.degrees(math.atan2(v, u)),  # heading_deg (state.heading_rad)
                cl_lift,  # lift_coefficient
                ca,  # axial_force_coefficient
                cn,  # normal_force_coefficient
                cy,  # side_force_coefficient
                cm_pitch,  # pitch_moment_coefficient
                beta_deg,  # sideslip_deg
                total_alpha_deg,  # total_angle_of_attack_deg
                density,  # density_kg_m3
                mean_tip,  # mean_tip_deflection_m
                self._cg[0],  # cg_x_m
                1.0 if env.extrapolated else 0.0,  # atmosphere_extrapolated
                float(k),  # step
            ]
        )
        return row, (fx, fy, fz)

def _check_finite(values: np.ndarray, step: int, quantity: str) -> None:
    """NumericalError naming the step, the quantity and where: the state component by name,
    or (rib, node) of a rib-node array; "and N more" if several values are bad."""
    values = np.asarray(values)
    # fast path: any NaN or infinity makes the float sum non-finite (a sum that overflows from
    # finite values falls through to the exact test); a short vector (the state) is summed on
    # floats, three times faster than numpy's sum for 13 values
    short = values.ndim == 1 and values.size <= 32
    if values.dtype == np.float64 and math.isfinite(sum(values.tolist()) if short else float(values.sum())):
        return
    if np.isfinite(values).all():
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
