"""Transcription of the docking OCP (3-22)-(3-25) on a :class:`Grid` into one CasADi/IPOPT NLP.

Decision variables: the states at the grid's state points and the controls at its collocation
points (scaled by nominal magnitudes), plus tf when it is free. For the 7-state form (3-18)-(3-21)
the controls are the thrusts; for the 10-state form (4-16) the thrusts are states and the controls
their rates.

Constraints
* defects dX/ds - tf f(X, U) = 0 at the collocation points ((4-26), (4-34), (4-41)); LGR interval
  continuity (4-45) holds by construction (neighbouring intervals share the variable);
* boundary conditions X(0) = X0, X(tf) = Xf, and for 10 states T(0) = U0 (4-7), T(tf) from (4-8);
* |T| <= T_max, |r| <= r_max (3-42), |v| <= v_max (4-17) as variable bounds;
* no-fly spheres (3-43) at every state point and at ``per_gap`` points between neighbours (the
  state polynomial interpolated there), so the path cannot slip between checks.

Objective w_E J + w_T tf with J of (4-9) by the grid's quadrature ((4-28), (4-36), (4-44)):
J = sum_i q_i |T_i|^2 / T_max^2 (tf cancels in the normalised form).

Every problem datum that may change between re-plans (start, dock, heading, u_f, tf, current,
T_max, weights, zones) is an NLP parameter or a bound, so one NLP per grid and problem structure
serves all re-solves.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ..config import VehicleParams
from ..ipopt import WARM_START_OPTIONS, derivative_options, ipopt_problem
from ..model import Current, hydrodynamic_forces, reduced_dynamics, ten_state_dynamics
from ..nlp_parameters import ParameterLayout
from ..problem import DockingProblem
from .derivatives import kron_map, lifted_derivatives, to_dm
from .grid import Grid

FloatArray = NDArray[np.float64]

#: nominal magnitudes the decision variables are scaled by (conditioning only)
STATE_SCALE_7 = np.array([100.0, 100.0, 10.0, 1.0, 1.0, 1.0, 0.1])
THRUST_SCALE = np.array([10.0, 10.0, 10.0])
RATE_SCALE = np.array([0.5, 0.5, 0.5])


def parameter_layout(n_zones: int, moving_dock: bool = False) -> ParameterLayout:
    """The blocks of the NLP's parameter vector, in order (a moving station's velocity last)."""
    moving: dict[str, int] = {"dock_velocity": 3} if moving_dock else {}
    return ParameterLayout.of(
        x0=7,
        thrust0=3,  # X0 and U0 (4-7)
        pf=3,
        psi_f=1,
        u_f=1,
        tf=1,  # x_d, y_d, z_d, psi_f (unwrapped), u_f; tf when fixed
        current=2,  # c_x, c_y
        surge_thrust_max=1,  # T_u_max, the normaliser of (4-9)
        energy_weight=1,
        time_weight=1,
        zones=(n_zones, 4),  # (x, y, z, radius + margin) per zone
        **moving,  # v of the station (its position at tf: pf + v tf)
    )


@dataclass(frozen=True)
class Structure:
    """What fixes the NLP's shape: the NLP cache key together with the grid."""

    ten_state: bool
    free_time: bool
    free_surge: bool
    n_zones: int
    vehicle: VehicleParams
    nfz_per_gap: int
    nfz_max_spacing: float
    smooth_eps: float
    moving_dock: bool = False

    @classmethod
    def of(
        cls, problem: DockingProblem, nfz_per_gap: int, nfz_max_spacing: float, smooth_eps: float
    ) -> Structure:
        return cls(
            problem.formulation == "10-state",
            problem.free_time,
            problem.free_arrival_surge,
            len(problem.no_fly_zones),
            problem.vehicle,
            nfz_per_gap,
            nfz_max_spacing,
            smooth_eps,
            problem.moving_dock,
        )

    @property
    def nx(self) -> int:
        return 10 if self.ten_state else 7

    @property
    def state_scale(self) -> FloatArray:
        return np.concatenate([STATE_SCALE_7, THRUST_SCALE]) if self.ten_state else STATE_SCALE_7

    @property
    def control_scale(self) -> FloatArray:
        return RATE_SCALE if self.ten_state else THRUST_SCALE

    @property
    def parameter_layout(self) -> ParameterLayout:
        """The layout of the parameter vector of this structure's NLPs (any grid)."""
        return parameter_layout(self.n_zones, self.moving_dock)


def dynamics(structure: Structure, x: Any, u: Any, current: Current) -> Any:
    """f(X, U) of the formulation (numpy or CasADi), with the NLP's smoothing of |.|."""
    if structure.ten_state:
        return ten_state_dynamics(x, u, structure.vehicle, current, structure.smooth_eps)
    return reduced_dynamics(x, u, structure.vehicle, current, structure.smooth_eps)


class PsNlp:
    """The NLP of one (grid, structure); ``solve`` re-solves it for new parameters and bounds."""

    def __init__(self, grid: Grid, structure: Structure, ipopt_options: dict[str, Any]) -> None:
        self.grid, self.structure = grid, structure
        nx, nu = structure.nx, 3
        ns, nc = grid.n_state, grid.n_colloc
        self.nx, self.nu, self.ns, self.nc = nx, nu, ns, nc
        self.n_z = nx * ns + nu * nc + (1 if structure.free_time else 0)
        self.layout = par = structure.parameter_layout
        self.np = par.size
        sx, su = structure.state_scale, structure.control_scale

        z = ca.SX.sym("z", self.n_z)
        p = ca.SX.sym("p", self.np)
        xs = ca.reshape(z[: nx * ns], nx, ns)
        us = ca.reshape(z[nx * ns : nx * ns + nu * nc], nu, nc)
        x = ca.diag(ca.DM(sx)) @ xs
        u = ca.diag(ca.DM(su)) @ us
        tf = z[-1] * 100.0 if structure.free_time else p[par.index("tf")]
        self.tf_scale = 100.0

        xc = x[:, grid.colloc_index.tolist()]
        xsym, usym, csym = ca.SX.sym("x", nx), ca.SX.sym("u", nu), ca.SX.sym("c", 2)
        f = ca.Function(
            "f",
            [xsym, usym, csym],
            # a symbolic current: Current is typed for numbers, the model takes numbers or SX
            [dynamics(structure, xsym, usym, Current(csym[0], csym[1]))],  # type: ignore[arg-type]
        )
        fc = f.map(nc)(xc, u, ca.repmat(p[par["current"]], 1, nc))
        self.defect_scale = 1.0 / sx

        def defects(dx: Any) -> Any:
            """The scaled defects from dX/ds (nx, nc) at the collocation points."""
            return ca.vec(ca.diag(ca.DM(self.defect_scale)) @ (dx - tf * fc))

        tc = xc[7:10, :] if structure.ten_state else u
        energy = (
            ca.sum2(ca.sum1(tc**2) * ca.DM(grid.quadrature).T)
            / p[par.index("surge_thrust_max")] ** 2
        )
        objective = p[par.index("energy_weight")] * energy + p[par.index("time_weight")] * tf

        self.g_slices: dict[str, slice] = {}
        n = nx * nc
        self.g_slices["defect"] = slice(0, n)
        x0, xl = x[:, 0], x[:, ns - 1]
        bc = [(x0[:7] - p[par["x0"]]) / sx[:7]]
        if structure.ten_state:
            bc.append((x0[7:10] - p[par["thrust0"]]) / sx[7:10])
        pf, psi_f = p[par["pf"]], p[par.index("psi_f")]
        surge_f = p[par.index("u_f")]
        if structure.moving_dock:
            # the intercept: the station at tf, arrived at with u_f relative to it
            vd, cur = p[par["dock_velocity"]], p[par["current"]]
            pf = pf + vd * tf
            surge_f = surge_f + (vd[0] - cur[0]) * ca.cos(psi_f) + (vd[1] - cur[1]) * ca.sin(psi_f)
        bc.append((xl[:4] - ca.vertcat(pf, psi_f)) / sx[:4])
        if not structure.free_surge:
            bc.append((xl[4] - surge_f) / sx[4])
        bc.append(xl[5:7] / sx[5:7])
        if structure.ten_state:
            # (4-8): the arrival thrust holds u(tf) against drag, no heave force or yaw moment
            fx, _, _ = hydrodynamic_forces(xl[4], 0.0, 0.0, structure.vehicle, structure.smooth_eps)
            bc.append(ca.vertcat(xl[7] + fx, xl[8], xl[9]) / sx[7:10])
        bc_all = ca.vertcat(*bc)
        self.g_slices["boundary"] = slice(n, n + bc_all.shape[0])
        n += bc_all.shape[0]

        self.s_nfz = np.concatenate(
            [grid.s_state, grid.between_points(structure.nfz_per_gap, structure.nfz_max_spacing)]
        )
        self.n_nfz_points = self.s_nfz.size if structure.n_zones else 0

        def no_fly(pos: Any) -> list[Any]:
            """(3-43) per zone from the positions (3, n_nfz_points) at the checks."""
            out = []
            for m in range(structure.n_zones):
                q = p[par.row("zones", m)]
                d2 = ca.sum1((pos - ca.repmat(q[:3], 1, self.s_nfz.size)) ** 2)
                out.append(ca.vec(d2 / q[3] ** 2 - 1.0))
            return out

        if structure.n_zones:
            self.g_slices["nfz"] = slice(n, n + structure.n_zones * self.s_nfz.size)
            n += structure.n_zones * self.s_nfz.size
        self.n_g = n
        self.lbg = np.zeros(n)
        self.ubg = np.zeros(n)
        if structure.n_zones:
            self.ubg[self.g_slices["nfz"]] = np.inf

        # g as written, and as a function of the values of its linear maps (the derivatives)
        d_matrix = grid.differentiation
        e_matrix = grid.state_interpolation(self.s_nfz) if structure.n_zones else np.zeros((0, ns))
        g = [
            defects(x @ to_dm(sp.csr_matrix(d_matrix.T))),
            bc_all,
            *no_fly(x[:3, :] @ to_dm(sp.csr_matrix(e_matrix.T))),
        ]
        n_dx, n_pos = nx * nc, 3 * e_matrix.shape[0]
        self._w = w = ca.SX.sym("w", n_dx + n_pos)
        self._h = ca.vertcat(
            defects(ca.reshape(w[:n_dx], nx, nc)),
            bc_all,
            *no_fly(ca.reshape(w[n_dx:], 3, e_matrix.shape[0])),
        )
        positions = np.hstack([np.diag(sx[:3]), np.zeros((3, nx - 3))])
        self._lift = to_dm(
            sp.vstack(
                [kron_map(d_matrix, np.diag(sx), self.n_z), kron_map(e_matrix, positions, self.n_z)]
            )
        )

        self.objective = ca.Function("objective", [z, p], [objective])
        self.energy = ca.Function("energy", [z, p], [energy])
        nlp = {"x": z, "p": p, "f": objective, "g": ca.vertcat(*g)}
        self._nlp = nlp
        self._options = dict(ipopt_options)
        self._ipopt: tuple[ca.Function, dict[str, Any]] | None = None
        self._cold: Any = None
        self._warm: Any = None

    # -- solvers (built only when needed, an hp mesh after the first being only ever solved warm;
    # a second one shares the first's derivatives) ---------------------------------------------
    def has_solver(self, warm: bool) -> bool:
        return (self._warm if warm else self._cold) is not None

    def _ipopt_problem(self) -> tuple[ca.Function, dict[str, Any]]:
        """IPOPT's problem and its derivatives' options, derived once for both solvers."""
        if self._ipopt is None:
            z, p, f = self._nlp["x"], self._nlp["p"], self._nlp["f"]
            nlp = ipopt_problem(z, p, f, self._nlp["g"])
            derivatives = lifted_derivatives(nlp, z, p, f, self._w, self._h, self._lift)
            self._ipopt = nlp, derivative_options(derivatives)
        return self._ipopt

    def ipopt_options(self, warm: bool) -> dict[str, Any]:
        """IPOPT's options; ``warm``: started from the given primal and dual values."""
        opts = dict(self._options)
        if warm:
            opts.update(WARM_START_OPTIONS)
        return opts

    def _build(self, warm: bool) -> Any:
        problem, derivatives = self._ipopt_problem()
        options = {**self.ipopt_options(warm), **derivatives}
        return ca.nlpsol("ps_warm" if warm else "ps", "ipopt", problem, options)

    @property
    def solver(self) -> Any:
        """IPOPT from a primal guess (built on first use)."""
        if self._cold is None:
            self._cold = self._build(warm=False)
        return self._cold

    @property
    def warm_solver(self) -> Any:
        """IPOPT taking primal and dual starting values (built on first use)."""
        if self._warm is None:
            self._warm = self._build(warm=True)
        return self._warm

    # -- packing ------------------------------------------------------------------------------
    def pack(self, x: FloatArray, u: FloatArray, tf: float) -> FloatArray:
        """Decision vector from physical states (nx, ns), controls (3, nc) and tf."""
        sx, su = self.structure.state_scale, self.structure.control_scale
        parts: list[FloatArray | list[float]] = [
            (x / sx[:, None]).ravel(order="F"),
            (u / su[:, None]).ravel(order="F"),
        ]
        if self.structure.free_time:
            parts.append([tf / self.tf_scale])
        return np.concatenate(parts)

    def unpack(self, z: FloatArray, p: FloatArray) -> tuple[FloatArray, FloatArray, float]:
        """(states (nx, ns), controls (3, nc), tf) from a decision vector."""
        sx, su = self.structure.state_scale, self.structure.control_scale
        nx, ns, nc = self.nx, self.ns, self.nc
        x = z[: nx * ns].reshape((nx, ns), order="F") * sx[:, None]
        u = z[nx * ns : nx * ns + 3 * nc].reshape((3, nc), order="F") * su[:, None]
        tf = (
            float(z[-1] * self.tf_scale)
            if self.structure.free_time
            else float(p[self.layout.index("tf")])
        )
        return x, u, tf

    def parameters(
        self, problem: DockingProblem, final_heading: float, nfz_margin_m: float
    ) -> FloatArray:
        """The parameter vector for ``problem``; ``final_heading`` is psi_f on the branch the
        trajectory arrives on (unwrapped)."""
        uf = problem.arrival_surge_m_s if problem.arrival_surge_m_s is not None else 0.0
        tf = problem.arrival_time_s if problem.arrival_time_s is not None else 0.0
        return self.layout.pack(
            x0=problem.start,
            thrust0=problem.start_thrust,
            pf=problem.dock_position,
            psi_f=final_heading,
            u_f=uf,
            tf=tf,
            current=[problem.current.north, problem.current.east],
            surge_thrust_max=problem.limits.surge_thrust_n,
            energy_weight=problem.objective.energy_weight,
            time_weight=problem.objective.time_weight,
            zones=[
                [zone.north_m, zone.east_m, zone.depth_m, zone.radius_m + nfz_margin_m]
                for zone in problem.no_fly_zones
            ],
            **({"dock_velocity": problem.dock_velocity} if self.structure.moving_dock else {}),
        )

    def bounds(
        self,
        problem: DockingProblem,
        tf_range: tuple[float, float],
        surge_range: tuple[float, float],
    ) -> tuple[FloatArray, FloatArray]:
        """Variable bounds: (3-42) on thrusts and yaw rate, (4-17) on thrust rates, u_f and tf."""
        nx, ns, nc = self.nx, self.ns, self.nc
        sx, su = self.structure.state_scale, self.structure.control_scale
        xl = np.full((nx, ns), -np.inf)
        xu = np.full((nx, ns), np.inf)
        xl[6], xu[6] = -problem.limits.yaw_rate_rad_s, problem.limits.yaw_rate_rad_s
        ul = np.full((3, nc), -np.inf)
        uu = np.full((3, nc), np.inf)
        tmax = problem.thrust_limits
        if self.structure.ten_state:
            xl[7:10], xu[7:10] = -tmax[:, None], tmax[:, None]
            vmax = problem.thrust_rate_limits
            ul[:], uu[:] = -vmax[:, None], vmax[:, None]
        else:
            ul[:], uu[:] = -tmax[:, None], tmax[:, None]
        if self.structure.free_surge:  # relative to a moving station ((v - c) . a is constant)
            xl[4, -1], xu[4, -1] = np.asarray(surge_range) + problem.arrival_surge_offset()
        lo: list[FloatArray | list[float]] = [
            (xl / sx[:, None]).ravel(order="F"),
            (ul / su[:, None]).ravel(order="F"),
        ]
        hi: list[FloatArray | list[float]] = [
            (xu / sx[:, None]).ravel(order="F"),
            (uu / su[:, None]).ravel(order="F"),
        ]
        if self.structure.free_time:
            lo.append([tf_range[0] / self.tf_scale])
            hi.append([tf_range[1] / self.tf_scale])
        return np.concatenate(lo), np.concatenate(hi)

    # -- multipliers --------------------------------------------------------------------------
    def costates(self, lam_g: FloatArray) -> FloatArray:
        """Covector mapping lambda_i = -nu_i c / q_i (nc, nx) from the defect multipliers nu.

        With defects c (dX/ds - tf f) = 0 and objective sum_i tf q_i L_i, stationarity of the NLP
        Lagrangian in U_i reads dL/dU + lambda_i^T df/dU = 0 with this lambda: the discrete form of
        the continuous control condition for H = L + lambda^T f (LGL: Fahroo & Ross 2001; CGL:
        Fahroo & Ross 2002; LGR: Garg et al. 2011).
        """
        nu = lam_g[self.g_slices["defect"]].reshape((self.nc, self.nx))
        return -nu * self.defect_scale[None, :] / self.grid.quadrature[:, None]

    def transfer_duals(
        self, other: PsNlp, lam_g: FloatArray, lam_x: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """Multipliers of ``other`` (same structure, another grid) carried onto this grid, for
        warm starts between hp mesh iterations: defect multipliers through the costates
        (continuous in t), path and bound multipliers as densities per unit s."""
        out_g = np.zeros(self.n_g)
        lam = other.costates(lam_g)
        sc_old, sc_new = other.grid.s_colloc, self.grid.s_colloc
        lam_new = np.stack([np.interp(sc_new, sc_old, lam[:, j]) for j in range(self.nx)], axis=1)
        nu = -lam_new * self.grid.quadrature[:, None] / self.defect_scale[None, :]
        out_g[self.g_slices["defect"]] = nu.ravel()
        out_g[self.g_slices["boundary"]] = lam_g[other.g_slices["boundary"]]
        if self.structure.n_zones:
            old = other.nfz_multipliers(lam_g)
            new = np.stack([_density_transfer(other.s_nfz, row, self.s_nfz) for row in old])
            out_g[self.g_slices["nfz"]] = new.ravel()
        nx, ns0, nc0 = self.nx, other.ns, other.nc
        lx = lam_x[: nx * ns0].reshape((nx, ns0), order="F")
        lu = lam_x[nx * ns0 : nx * ns0 + 3 * nc0].reshape((3, nc0), order="F")
        x_new = np.stack([_density_transfer(other.grid.s_state, r, self.grid.s_state) for r in lx])
        u_new = np.stack([_density_transfer(sc_old, r, sc_new) for r in lu])
        parts = [x_new.ravel(order="F"), u_new.ravel(order="F")]
        if self.structure.free_time:
            parts.append(lam_x[-1:])
        return out_g, np.concatenate(parts)

    def nfz_multipliers(self, lam_g: FloatArray) -> FloatArray:
        """(n_zones, n_nfz_points) multipliers of the no-fly constraints (0 when inactive)."""
        if not self.structure.n_zones:
            return np.zeros((0, 0))
        return lam_g[self.g_slices["nfz"]].reshape((self.structure.n_zones, self.s_nfz.size))


def _density_transfer(s_old: FloatArray, values: FloatArray, s_new: FloatArray) -> FloatArray:
    """Point values (e.g. multipliers) at ``s_old`` to ``s_new``, interpolated as densities
    (value / local spacing), so their sum over an interval is kept."""
    order = np.argsort(s_old)
    so, vo = s_old[order], values[order]
    dens = vo / np.maximum(np.gradient(so), 1e-12)
    order_new = np.argsort(s_new)
    sn = s_new[order_new]
    out = np.empty_like(s_new)
    out[order_new] = np.interp(sn, so, dens) * np.gradient(sn)
    return out
