"""6-DoF AUV model (thesis (3-1)-(3-17); Fossen 2011 ch. 6-8; Prestero 2001 for the REMUS-100 terms).

State ``s = [x, y, z, phi, theta, psi, u, v, w, p, q, r]`` (12,): position in {n} (NED, m), Euler
angles (rad), body velocities **relative to the water** (m/s) and body rates (rad/s). Body frame FRD
with its origin at the centre of gravity (thesis (3-8)); the centre of buoyancy is ``BG`` above it.
Generalised force ``tau = [X, Y, Z, K, M, N]`` (N, N m).

With a current constant and irrotational in {n}, Fossen's relative-velocity form (Fossen 2011,
ch. 8, ocean currents; it needs C_RB parameterised independently of the linear velocity, which
holds at the CG) is exact:

    eta_dot = J(eta) nu_r + [v_c^n; 0]                                   (3-1)-(3-4)
    M nu_r_dot + C(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau + tau_lift      (3-6), (3-17)

with M = M_RB + M_A (3-7)-(3-9) (M_A including the sway-yaw and heave-pitch couplings of Prestero),
C = C_RB + C_A (3-10)-(3-12) in Fossen's skew-symmetric forms, D the diagonal linear + quadratic
damping (3-13)/(3-14), g the restoring forces with the metacentric height (3-15), and tau_lift the
body/fin lift and cross-flow drag of Prestero (the parts of his combined coefficients that are not
added mass). The reduced model (3-18)-(3-21) is this model with roll, pitch and sway suppressed and
the off-diagonal terms dropped.

Two implementations of the same equations: the matrix functions (:func:`mass_matrix`,
:func:`coriolis_matrix`, ..., :func:`six_dof_dynamics`) read like the thesis and serve tests and
analysis; :func:`six_dof_rhs` is the same right-hand side in scalar arithmetic on precomputed
:class:`SixDofCoefficients` (no small-array numpy calls), for the simulation loop. Tests check that
they agree.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from auv_dock_guidance.core.frames import rotation_body_to_ned

from .sim_params import SimVehicleParams

__all__ = [
    "SixDofCoefficients",
    "coriolis_matrix",
    "damping_matrix",
    "kinematics_matrix",
    "kinetic_energy",
    "lift_forces",
    "mass_matrix",
    "potential_energy",
    "restoring_forces",
    "six_dof_dynamics",
    "six_dof_rhs",
]

Array = NDArray[np.float64]


# --------------------------------------------------------------------------------------------------
# Matrix form (thesis notation)
# --------------------------------------------------------------------------------------------------


def kinematics_matrix(eta: Array) -> Array:
    """J(eta) of (3-2): blockdiag(R_b^n (3-3), T(Theta) (3-4)) for eta = [x, y, z, phi, theta, psi].

    Singular at theta = +-pi/2 (excluded by (3-5)).
    """
    phi, theta, psi = float(eta[3]), float(eta[4]), float(eta[5])
    rot = rotation_body_to_ned(phi, theta, psi)
    cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
    tt = st / ct
    trans = np.array([[1.0, sf * tt, cf * tt], [0.0, cf, -sf], [0.0, sf / ct, cf / ct]])
    j = np.zeros((6, 6))
    j[:3, :3] = rot
    j[3:, 3:] = trans
    return j


def _added_mass_matrix(p: SimVehicleParams) -> Array:
    """M_A (Fossen's sign: positive definite) of (3-9) with Prestero's couplings Y_rdot, N_vdot,
    Z_qdot, M_wdot."""
    a = -np.diag([p.x_udot, p.y_vdot, p.z_wdot, p.k_pdot, p.m_qdot, p.n_rdot])
    a[1, 5], a[5, 1] = -p.y_rdot, -p.n_vdot
    a[2, 4], a[4, 2] = -p.z_qdot, -p.m_wdot
    return a


def mass_matrix(p: SimVehicleParams) -> Array:
    """M = M_RB + M_A (3-7)-(3-9) (6, 6); M_RB = diag(m, m, m, I_x, I_y, I_z) at the CG (3-8)."""
    m_rb = np.diag(
        [
            p.mass_kg,
            p.mass_kg,
            p.mass_kg,
            p.inertia_xx_kg_m2,
            p.inertia_yy_kg_m2,
            p.inertia_zz_kg_m2,
        ]
    )
    return m_rb + _added_mass_matrix(p)


def _skew(a: Array) -> Array:
    """S(a) with S(a) b = a x b."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def coriolis_matrix(nu: Array, p: SimVehicleParams) -> Array:
    """C(nu) = C_RB(nu) + C_A(nu) (3-10)-(3-12) in Fossen's (2011, ch. 3 and 6) forms, (6, 6).

    C_RB = [[m S(nu2), 0], [0, -S(I_0 nu2)]] (origin at the CG; independent of nu1, so the
    relative-velocity form holds in a constant current), C_A = [[0, -S(a1)], [-S(a1), -S(a2)]] with
    [a1; a2] = M_A nu. Both are skew-symmetric, so nu^T C(nu) nu = 0 for a symmetric M_A.
    """
    nu = np.asarray(nu, dtype=float)
    nu2 = nu[3:]
    inertia = np.diag([p.inertia_xx_kg_m2, p.inertia_yy_kg_m2, p.inertia_zz_kg_m2])
    c_rb = np.zeros((6, 6))
    c_rb[:3, :3] = p.mass_kg * _skew(nu2)
    c_rb[3:, 3:] = -_skew(inertia @ nu2)
    a = _added_mass_matrix(p) @ nu
    s1, s2 = _skew(a[:3]), _skew(a[3:])
    c_a = np.zeros((6, 6))
    c_a[:3, 3:] = -s1
    c_a[3:, :3] = -s1
    c_a[3:, 3:] = -s2
    return c_rb + c_a


def damping_matrix(nu: Array, p: SimVehicleParams) -> Array:
    """D(nu) = -diag{X_u + X_u|u| |u|, ..., N_r + N_r|r| |r|} (3-13)/(3-14), positive semi-definite."""
    a = np.abs(np.asarray(nu, dtype=float))
    return -np.diag(
        [
            p.x_u + p.x_uu * a[0],
            p.y_v + p.y_vv * a[1],
            p.z_w + p.z_ww * a[2],
            p.k_p + p.k_pp * a[3],
            p.m_q + p.m_qq * a[4],
            p.n_r + p.n_rr * a[5],
        ]
    )


def lift_forces(nu: Array, p: SimVehicleParams) -> Array:
    """Body/fin lift and cross-flow drag acting on the vehicle (Prestero 2001 ch. 3), (6,).

    Y = Y_uv u v + Y_ur u r + Y_r|r| r|r|,   Z = Z_uw u w + Z_uq u q + Z_q|q| q|q|,
    M = M_uw u w + M_uq u q + M_w|w| w|w|,   N = N_uv u v + N_ur u r + N_v|v| v|v|.
    """
    u, v, w, _, q, r = (float(a) for a in nu)
    return np.array(
        [
            0.0,
            p.y_uv * u * v + p.y_ur * u * r + p.y_rr * r * abs(r),
            p.z_uw * u * w + p.z_uq * u * q + p.z_qq * q * abs(q),
            0.0,
            p.m_uw * u * w + p.m_uq * u * q + p.m_ww * w * abs(w),
            p.n_uv * u * v + p.n_ur * u * r + p.n_vv * v * abs(v),
        ]
    )


def restoring_forces(eta: Array, p: SimVehicleParams) -> Array:
    """g(eta) (3-15) in Fossen's (2011, ch. 4) general form, origin at the CG, CB at (0, 0, -BG).

    [(W - B) s_theta, -(W - B) c_theta s_phi, -(W - B) c_theta c_phi, BG B c_theta s_phi,
    BG B s_theta, 0].
    """
    phi, theta = float(eta[3]), float(eta[4])
    net = p.weight_n - p.buoyancy_n
    bg_b = p.metacentric_height_m * p.buoyancy_n
    return np.array(
        [
            net * math.sin(theta),
            -net * math.cos(theta) * math.sin(phi),
            -net * math.cos(theta) * math.cos(phi),
            bg_b * math.cos(theta) * math.sin(phi),
            bg_b * math.sin(theta),
            0.0,
        ]
    )


def six_dof_dynamics(
    state: Array, tau: Array, p: SimVehicleParams, current_n: Sequence[float] = (0.0, 0.0, 0.0)
) -> Array:
    """Right-hand side of (3-17) in matrix form (reference implementation), (12,).

    Parameters
    ----------
    state : (12,) [eta; nu_r] as in the module docstring.
    tau : (6,) generalised thrust [X, Y, Z, K, M, N] (N, N m).
    p : model coefficients.
    current_n : (3,) water velocity in {n} (m/s), constant and irrotational.
    """
    state = np.asarray(state, dtype=float)
    eta, nu = state[:6], state[6:]
    force = (
        np.asarray(tau, dtype=float)
        + lift_forces(nu, p)
        - coriolis_matrix(nu, p) @ nu
        - damping_matrix(nu, p) @ nu
        - restoring_forces(eta, p)
    )
    eta_dot = kinematics_matrix(eta) @ nu
    eta_dot[:3] += np.asarray(current_n, dtype=float)
    return np.concatenate([eta_dot, np.linalg.solve(mass_matrix(p), force)])


def kinetic_energy(nu: Array, p: SimVehicleParams) -> float:
    """T = 1/2 nu^T M nu (J) of the rigid body plus the added (fluid) mass."""
    nu = np.asarray(nu, dtype=float)
    return 0.5 * float(nu @ mass_matrix(p) @ nu)


def potential_energy(eta: Array, p: SimVehicleParams) -> float:
    """Potential of g(eta) (J): BG B (1 - cos phi cos theta) - (W - B) z (zero at the upright origin),
    so that d/dt (T + V) = nu^T (tau + tau_lift - D nu) in still water."""
    phi, theta, z = float(eta[3]), float(eta[4]), float(eta[2])
    return (
        p.metacentric_height_m * p.buoyancy_n * (1.0 - math.cos(phi) * math.cos(theta))
        - (p.weight_n - p.buoyancy_n) * z
    )


# --------------------------------------------------------------------------------------------------
# Fast scalar form
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class SixDofCoefficients:
    """Floats of :class:`SimVehicleParams` arranged for :func:`six_dof_rhs`: M^-1 by blocks (surge,
    roll, the sway-yaw and heave-pitch 2x2 blocks), M_A entries for C_A, damping, lift, restoring."""

    m: float
    ix: float
    iy: float
    iz: float
    # added mass (Fossen sign, positive) and couplings
    au: float
    av: float
    aw: float
    ap: float
    aq: float
    ar: float
    a_vr: float  # M_A[1, 5] = -Y_rdot
    a_rv: float  # M_A[5, 1] = -N_vdot
    a_wq: float  # M_A[2, 4] = -Z_qdot
    a_qw: float  # M_A[4, 2] = -M_wdot
    # inverse mass matrix blocks
    inv_u: float
    inv_p: float
    inv_vv: float
    inv_vr: float
    inv_rv: float
    inv_rr: float
    inv_ww: float
    inv_wq: float
    inv_qw: float
    inv_qq: float
    # damping (drag coefficients, negative)
    xu: float
    xuu: float
    yv: float
    yvv: float
    zw: float
    zww: float
    kp: float
    kpp: float
    mq: float
    mqq: float
    nr: float
    nrr: float
    # lift and cross-flow
    yuv: float
    zuw: float
    muw: float
    nuv: float
    yur: float
    zuq: float
    muq: float
    nur: float
    yrr: float
    zqq: float
    mww: float
    nvv: float
    # restoring
    net_weight: float  # W - B
    bg_b: float  # BG * B

    @classmethod
    def from_params(cls, p: SimVehicleParams) -> SixDofCoefficients:
        """Precompute the coefficients (and M^-1) of ``p``."""
        mm = mass_matrix(p)
        inv = np.linalg.inv(mm)
        a = _added_mass_matrix(p)
        return cls(
            m=p.mass_kg,
            ix=p.inertia_xx_kg_m2,
            iy=p.inertia_yy_kg_m2,
            iz=p.inertia_zz_kg_m2,
            au=a[0, 0],
            av=a[1, 1],
            aw=a[2, 2],
            ap=a[3, 3],
            aq=a[4, 4],
            ar=a[5, 5],
            a_vr=a[1, 5],
            a_rv=a[5, 1],
            a_wq=a[2, 4],
            a_qw=a[4, 2],
            inv_u=inv[0, 0],
            inv_p=inv[3, 3],
            inv_vv=inv[1, 1],
            inv_vr=inv[1, 5],
            inv_rv=inv[5, 1],
            inv_rr=inv[5, 5],
            inv_ww=inv[2, 2],
            inv_wq=inv[2, 4],
            inv_qw=inv[4, 2],
            inv_qq=inv[4, 4],
            xu=p.x_u,
            xuu=p.x_uu,
            yv=p.y_v,
            yvv=p.y_vv,
            zw=p.z_w,
            zww=p.z_ww,
            kp=p.k_p,
            kpp=p.k_pp,
            mq=p.m_q,
            mqq=p.m_qq,
            nr=p.n_r,
            nrr=p.n_rr,
            yuv=p.y_uv,
            zuw=p.z_uw,
            muw=p.m_uw,
            nuv=p.n_uv,
            yur=p.y_ur,
            zuq=p.z_uq,
            muq=p.m_uq,
            nur=p.n_ur,
            yrr=p.y_rr,
            zqq=p.z_qq,
            mww=p.m_ww,
            nvv=p.n_vv,
            net_weight=p.weight_n - p.buoyancy_n,
            bg_b=p.metacentric_height_m * p.buoyancy_n,
        )


def six_dof_rhs(
    s: Sequence[float],
    tau: Sequence[float],
    k: SixDofCoefficients,
    cn: float = 0.0,
    ce: float = 0.0,
    cd: float = 0.0,
    cos: Callable[[Any], Any] = math.cos,
    sin: Callable[[Any], Any] = math.sin,
) -> list[float]:
    """:func:`six_dof_dynamics` in scalar arithmetic: ``d s / dt`` (12 floats) for the state ``s``
    (12 floats), generalised thrust ``tau`` (6 floats) and the current (cn, ce, cd) in {n} (m/s).

    Only ``+ - * /``, ``abs``, ``cos`` and ``sin`` touch the scalars, so CasADi SX symbols (with
    ``casadi.cos``/``casadi.sin``) build the same operations in the same order
    (:func:`auv_dock_sim.core.vehicle.plant_step_function`).
    """
    _, _, _, phi, theta, psi, u, v, w, p, q, r = s
    tx, ty, tz, tk, tm, tn = tau
    cf, sf = cos(phi), sin(phi)
    ct, st = cos(theta), sin(theta)
    cp, sp = cos(psi), sin(psi)

    # (3-1)-(3-4): eta_dot = J(eta) nu + current
    xd = ct * cp * u + (sf * st * cp - cf * sp) * v + (cf * st * cp + sf * sp) * w + cn
    yd = ct * sp * u + (sf * st * sp + cf * cp) * v + (cf * st * sp - sf * cp) * w + ce
    zd = -st * u + sf * ct * v + cf * ct * w + cd
    phid = p + (sf * q + cf * r) * st / ct
    thetad = cf * q - sf * r
    psid = (sf * q + cf * r) / ct

    # C_RB(nu) nu = [m nu2 x nu1; nu2 x I nu2]
    m = k.m
    crb_x = m * (q * w - r * v)
    crb_y = m * (r * u - p * w)
    crb_z = m * (p * v - q * u)
    crb_k = (k.iz - k.iy) * q * r
    crb_m = (k.ix - k.iz) * r * p
    crb_n = (k.iy - k.ix) * p * q
    # C_A(nu) nu = [nu2 x a1; nu1 x a1 + nu2 x a2], [a1; a2] = M_A nu
    a1x = k.au * u
    a1y = k.av * v + k.a_vr * r
    a1z = k.aw * w + k.a_wq * q
    a2x = k.ap * p
    a2y = k.aq * q + k.a_qw * w
    a2z = k.ar * r + k.a_rv * v
    ca_x = q * a1z - r * a1y
    ca_y = r * a1x - p * a1z
    ca_z = p * a1y - q * a1x
    ca_k = v * a1z - w * a1y + q * a2z - r * a2y
    ca_m = w * a1x - u * a1z + r * a2x - p * a2z
    ca_n = u * a1y - v * a1x + p * a2y - q * a2x
    # D(nu) nu (3-14) enters with a minus sign: the drag terms below are the forces themselves
    au_, av_, aw_ = abs(u), abs(v), abs(w)
    ap_, aq_, ar_ = abs(p), abs(q), abs(r)
    # g(eta) (3-15)
    net, bgb = k.net_weight, k.bg_b
    g_x = net * st
    g_y = -net * ct * sf
    g_z = -net * ct * cf
    g_k = bgb * ct * sf
    g_m = bgb * st

    fx = tx + (k.xu + k.xuu * au_) * u - crb_x - ca_x - g_x
    fy = (
        ty
        + (k.yv + k.yvv * av_) * v
        + k.yuv * u * v
        + k.yur * u * r
        + k.yrr * r * ar_
        - crb_y
        - ca_y
        - g_y
    )
    fz = (
        tz
        + (k.zw + k.zww * aw_) * w
        + k.zuw * u * w
        + k.zuq * u * q
        + k.zqq * q * aq_
        - crb_z
        - ca_z
        - g_z
    )
    fk = tk + (k.kp + k.kpp * ap_) * p - crb_k - ca_k - g_k
    fm = (
        tm
        + (k.mq + k.mqq * aq_) * q
        + k.muw * u * w
        + k.muq * u * q
        + k.mww * w * aw_
        - crb_m
        - ca_m
        - g_m
    )
    fn = (
        tn
        + (k.nr + k.nrr * ar_) * r
        + k.nuv * u * v
        + k.nur * u * r
        + k.nvv * v * av_
        - crb_n
        - ca_n
    )

    return [
        xd,
        yd,
        zd,
        phid,
        thetad,
        psid,
        k.inv_u * fx,
        k.inv_vv * fy + k.inv_vr * fn,
        k.inv_ww * fz + k.inv_wq * fm,
        k.inv_p * fk,
        k.inv_qw * fz + k.inv_qq * fm,
        k.inv_rv * fy + k.inv_rr * fn,
    ]
