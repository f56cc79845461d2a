"""
The assembled 6-DOF model: paper Eq. 1-12 plus actuator and engine lags.

State ``xs`` (18): the 12 rigid-body states of Eq. 13 in the paper's order
[p q r x_e y_e z_e phi theta psi u_b v_b w_b], then the 6 lag states
[delta_e delta_ih delta_a delta_r thrust_r thrust_l] (``state.L``). Input ``u`` (8):
[brake_l brake_r delta_e delta_ih delta_a delta_r throttle_r throttle_l] (commands).

Flat earth, NED earth axes with the runway surface at z_e = 0, body FRD, Euler 3-2-1,
SI units and radians. References: Stevens, Lewis & Johnson (2015) Ch. 1-2; Etkin (1959).

Note on Eq. 3 of the paper: as printed it lacks the gyroscopic term -Ixz q r of
Izz r_dot - Ixz p_dot = (Ixx - Iyy) p q - Ixz q r + N (Stevens & Lewis Eq. 1.7-23). Without it
angular momentum is not conserved when Ixz != 0; the model uses the complete equation and
``test_physics`` checks the conservation.

The alpha-dot terms (CLalphadot, Cmalphadot) make the force depend on w_dot. They are linear
in alpha_dot, so the implicit equation is solved exactly: with alpha_dot_0 computed from the
accelerations without those terms, alpha_dot = alpha_dot_0 / (1 + qbar S CLalphadot cbar /
(2 V m V_xz)) (the lift increment is normal to the air velocity in the symmetry plane).
"""

import math

import numpy as np

from ground_sim.model._jit import borrow
from ground_sim.model._jit import jit
from ground_sim.model.actuators import actuator_rate
from ground_sim.model.actuators import clamp
from ground_sim.model.aero import ground_effect
from ground_sim.model.aero import induced_drag_factor
from ground_sim.model.aero import lift_curve
from ground_sim.model.atmosphere import calibrated_airspeed
from ground_sim.model.atmosphere import G_ISA
from ground_sim.model.atmosphere import GAMMA_AIR
from ground_sim.model.atmosphere import isa
from ground_sim.model.atmosphere import P0_ISA
from ground_sim.model.atmosphere import R_AIR
from ground_sim.model.engine import thrust_fraction_command
from ground_sim.model.engine import thrust_lapse
from ground_sim.model.gear import brake_input
from ground_sim.model.gear import strut_state
from ground_sim.model.gear import tire_forces
from ground_sim.model.layout import G_CORN
from ground_sim.model.layout import G_STEER
from ground_sim.model.layout import P_A_HI
from ground_sim.model.layout import P_A_LO
from ground_sim.model.layout import P_AERO_ON
from ground_sim.model.layout import P_B
from ground_sim.model.layout import P_BPR
from ground_sim.model.layout import P_CBAR
from ground_sim.model.layout import P_CD0
from ground_sim.model.layout import P_CDDE
from ground_sim.model.layout import P_CL0
from ground_sim.model.layout import P_CLA
from ground_sim.model.layout import P_CLAD
from ground_sim.model.layout import P_CLB
from ground_sim.model.layout import P_CLDA
from ground_sim.model.layout import P_CLDE
from ground_sim.model.layout import P_CLDR
from ground_sim.model.layout import P_CLIH
from ground_sim.model.layout import P_CLMAX
from ground_sim.model.layout import P_CLP
from ground_sim.model.layout import P_CLQ
from ground_sim.model.layout import P_CLR
from ground_sim.model.layout import P_CM0
from ground_sim.model.layout import P_CMA
from ground_sim.model.layout import P_CMAD
from ground_sim.model.layout import P_CMDE
from ground_sim.model.layout import P_CMIH
from ground_sim.model.layout import P_CMQ
from ground_sim.model.layout import P_CNB
from ground_sim.model.layout import P_CNDA
from ground_sim.model.layout import P_CNDR
from ground_sim.model.layout import P_CNP
from ground_sim.model.layout import P_CNR
from ground_sim.model.layout import P_CYB
from ground_sim.model.layout import P_CYDR
from ground_sim.model.layout import P_E_HI
from ground_sim.model.layout import P_E_LO
from ground_sim.model.layout import P_ENG_L_X
from ground_sim.model.layout import P_ENG_L_Y
from ground_sim.model.layout import P_ENG_L_Z
from ground_sim.model.layout import P_ENG_R_X
from ground_sim.model.layout import P_ENG_R_Y
from ground_sim.model.layout import P_ENG_R_Z
from ground_sim.model.layout import P_GEAR_ON
from ground_sim.model.layout import P_GRAV
from ground_sim.model.layout import P_H_FIELD
from ground_sim.model.layout import P_IDLE
from ground_sim.model.layout import P_IH_HI
from ground_sim.model.layout import P_IH_LO
from ground_sim.model.layout import P_IXX
from ground_sim.model.layout import P_IXZ
from ground_sim.model.layout import P_IYY
from ground_sim.model.layout import P_IZZ
from ground_sim.model.layout import P_KIND
from ground_sim.model.layout import P_MASS
from ground_sim.model.layout import P_MU_BO
from ground_sim.model.layout import P_MU_BRAKE
from ground_sim.model.layout import P_MU_ROLL
from ground_sim.model.layout import P_MU_SIDE
from ground_sim.model.layout import P_R_HI
from ground_sim.model.layout import P_R_LO
from ground_sim.model.layout import P_RATE_A
from ground_sim.model.layout import P_RATE_E
from ground_sim.model.layout import P_RATE_IH
from ground_sim.model.layout import P_RATE_R
from ground_sim.model.layout import P_S
from ground_sim.model.layout import P_T0
from ground_sim.model.layout import P_TAIL_C
from ground_sim.model.layout import P_TAIL_K
from ground_sim.model.layout import P_TAIL_MU
from ground_sim.model.layout import P_TAIL_X
from ground_sim.model.layout import P_TAIL_Y
from ground_sim.model.layout import P_TAIL_Z
from ground_sim.model.layout import P_TAU_A
from ground_sim.model.layout import P_TAU_E
from ground_sim.model.layout import P_TAU_ENG
from ground_sim.model.layout import P_TAU_IH
from ground_sim.model.layout import P_TAU_R
from ground_sim.model.layout import P_THRUST_ON
from ground_sim.model.layout import P_V_BO
from ground_sim.model.layout import P_V_SLIP0
from ground_sim.model.layout import P_V_STIC
from ground_sim.model.layout import P_WIND_D
from ground_sim.model.layout import P_WIND_E
from ground_sim.model.layout import P_WIND_N
from ground_sim.model.layout import P_XREF
from ground_sim.model.layout import P_GUST_P
from ground_sim.model.layout import P_GUST_Q
from ground_sim.model.layout import P_GUST_R
from ground_sim.model.layout import P_SLOPE
from ground_sim.model.layout import P_STEER_V0
from ground_sim.model.layout import P_STEER_V1
from ground_sim.model.layout import P_SURFACE
from ground_sim.model.layout import P_DEPTH
from ground_sim.model.layout import P_DT_ISA
from ground_sim.model.layout import P_SPL_DCD
from ground_sim.model.layout import P_SPL_LIFT
from ground_sim.model.layout import P_SPOILER
from ground_sim.model.layout import P_ANTISKID
from ground_sim.model.layout import P_FAIL_R
from ground_sim.model.layout import P_FAIL_L
from ground_sim.model.layout import P_TAU_SPOOL
from ground_sim.model.layout import P_WINDMILL_CD
from ground_sim.model.layout import G_TIRE_P
from ground_sim.model.layout import G_TIRE_W
from ground_sim.model.layout import G_NTIRE
from ground_sim.model.layout import W_TAIL
from ground_sim.model.runway import braking_mu
from ground_sim.model.runway import displacement_drag
from ground_sim.state import N_L
from ground_sim.state import N_X
from ground_sim.state import N_Y
from ground_sim.state import Y

N_XS = N_X + N_L   # integrated state: 12 rigid body + 6 lags
N_OUT = N_Y        # outputs, written by their state.Y names
assert N_XS == 18 and N_OUT == N_Y


@jit
def body_to_ned(phi, theta, psi):
    """Rotation matrix [-] taking body FRD components to NED (Euler 3-2-1)."""
    c = np.empty((3, 3))
    body_to_ned_into(c, phi, theta, psi)
    return c


@jit
def body_to_ned_into(c, phi, theta, psi):
    """
    Fill ``c`` (3x3) with :func:`body_to_ned` (phi, theta, psi [rad]) without allocating.

    Returns (sin phi, cos phi, sin theta, cos theta) [-] for the kinematics.

    """
    cph = math.cos(phi)
    sph = math.sin(phi)
    cth = math.cos(theta)
    sth = math.sin(theta)
    cps = math.cos(psi)
    sps = math.sin(psi)
    c[0, 0] = cth * cps
    c[0, 1] = sph * sth * cps - cph * sps
    c[0, 2] = cph * sth * cps + sph * sps
    c[1, 0] = cth * sps
    c[1, 1] = sph * sth * sps + cph * cps
    c[1, 2] = cph * sth * sps - sph * cps
    c[2, 0] = -sth
    c[2, 1] = sph * cth
    c[2, 2] = cph * cth
    return sph, cph, sth, cth


@jit
def steering_fade(v_ground, v0, v1):
    """
    Share [-] of the pedal's nose-wheel steering at ground speed ``v_ground`` [m/s].

    1 up to ``v0`` [m/s], 0 from ``v1`` [m/s], linear in between (``v1 <= v0``: no fade).

    """
    if v1 <= v0 or v_ground <= v0:
        return 1.0
    if v_ground >= v1:
        return 0.0
    return (v1 - v_ground) / (v1 - v0)


@jit
def engine_rate(throttle, thrust, fail, idle, tau, tau_spool):
    """
    Rate [1/s] of an engine's thrust fraction ``thrust`` [-] for ``throttle`` [0..1].

    First-order lag (``tau`` [s]) to the steady thrust of the throttle; an engine with a
    thrust loss ``fail`` [-] (1 = failed) heads for ``(1 - fail)`` of it, spooling down with
    ``tau_spool`` [s].

    """
    target = thrust_fraction_command(throttle, idle) * (1.0 - fail)
    if fail > 0.0 and target < thrust:
        return (target - thrust) / tau_spool
    return (target - thrust) / tau


@jit
def _add_wrench(fm, fx, fy, fz, rx, ry, rz):
    """Add force (fx, fy, fz) [N] applied at body point r [m] to fm = [F, M] (moment about CG)."""
    fm[0] += fx
    fm[1] += fy
    fm[2] += fz
    fm[3] += ry * fz - rz * fy
    fm[4] += rz * fx - rx * fz
    fm[5] += rx * fy - ry * fx


@jit
def model(xs, u, P, G, k_hb, k_val, a_tab, dcl_tab, dcm_tab, dxs, y, wr):
    """
    Evaluate the model: fill dxs (18) [SI/s], outputs y (37, ``state.Y``) and wrenches wr (4, 6).

    ``wr`` rows are nose, left main, right main and tail contact: force [N] and moment [N m]
    in body FRD about the CG. ``u`` holds the commands; surfaces act through the actuator lag
    states in ``xs[12:16]`` and thrust through the engine lag states ``xs[16:18]``.
    Returns the ground-effect factor K [-].

    """
    return model_work(xs, u, P, G, k_hb, k_val, a_tab, dcl_tab, dcm_tab, dxs, y, wr,
                      np.empty((3, 3)), np.empty(6), True)


@jit
def model_work(xs, u, P, G, k_hb, k_val, a_tab, dcl_tab, dcm_tab, dxs, y, wr, c, fm,
               outputs):
    """
    :func:`model` with its work arrays: ``c`` (3x3) and ``fm`` (6) are overwritten.

    With ``outputs`` False the air-data and flight-path outputs of ``y`` (calibrated
    airspeed, flight-path angle, ground speed, coefficients, ...) are left as they were: the
    inner RK4 stages need only ``dxs`` (the same derivative, bit for bit).

    """
    p = xs[0]
    q = xs[1]
    r = xs[2]
    z_e = xs[5]
    phi = xs[6]
    theta = xs[7]
    psi = xs[8]
    ub = xs[9]
    vb = xs[10]
    wb = xs[11]
    de = xs[12]
    dih = xs[13]
    da = xs[14]
    dr = xs[15]
    m = P[P_MASS]
    g = P[P_GRAV]
    sph, cph, sth, cth = body_to_ned_into(c, phi, theta, psi)
    for j in range(6):
        fm[j] = 0.0
    for i in range(4):
        for j in range(6):
            wr[i, j] = 0.0

    # ---------------- atmosphere and air data
    h_cg = -z_e
    tk, pres, rho, a_sound = isa(P[P_H_FIELD] + h_cg)
    if P[P_DT_ISA] != 0.0:
        # off-standard day: same pressure at the pressure altitude, warmer (or colder) air
        tk += P[P_DT_ISA]
        rho = pres / (R_AIR * tk)
        a_sound = math.sqrt(GAMMA_AIR * R_AIR * tk)
    wn = P[P_WIND_N]
    we = P[P_WIND_E]
    wd = P[P_WIND_D]
    ua = ub - (c[0, 0] * wn + c[1, 0] * we + c[2, 0] * wd)
    va = vb - (c[0, 1] * wn + c[1, 1] * we + c[2, 1] * wd)
    wa = wb - (c[0, 2] * wn + c[1, 2] * we + c[2, 2] * wd)
    v_air = math.sqrt(ua * ua + va * va + wa * wa)
    v_xz = math.sqrt(ua * ua + wa * wa)
    alpha = math.atan2(wa, ua) if v_xz > 1e-9 else 0.0
    beta = math.asin(clamp(va / v_air, -1.0, 1.0)) if v_air > 1e-9 else 0.0
    qbar = 0.5 * rho * v_air * v_air
    mach = v_air / a_sound
    v_n = v_air if v_air > 1.0 else 1.0
    S = P[P_S]
    b = P[P_B]
    cbar = P[P_CBAR]
    xref = P[P_XREF]
    # rates relative to the air mass (MIL-F-8785C gust rates, model.wind)
    qhat = (q - P[P_GUST_Q]) * cbar / (2.0 * v_n)
    phat = (p - P[P_GUST_P]) * b / (2.0 * v_n)
    rhat = (r - P[P_GUST_R]) * b / (2.0 * v_n)

    # ---------------- landing gear (needed first: wheel height drives the ground effect)
    h_gear = 1e9
    for i in range(3):
        s, s_dot, n_load, f_strut, delta, r_roll, d0 = strut_state(G, i, c, z_e, ub, vb, wb,
                                                                   p, q, r)
        if -d0 < h_gear:
            h_gear = -d0
        y[Y.STROKE_NOSE + i] = s
        y[Y.STROKE_RATE_NOSE + i] = s_dot
        y[Y.LOAD_NOSE + i] = n_load
        y[Y.STRUT_FORCE_NOSE + i] = f_strut
        y[Y.WOW_NOSE + i] = 1.0 if n_load > 0.0 else 0.0
        y[Y.CLEARANCE_NOSE + i] = -d0
        if n_load <= 0.0 or P[P_GEAR_ON] == 0.0:
            continue
        # contact point, body: axle (stroked) plus rolling radius along earth-down
        rx = G[i, 0] + r_roll * c[2, 0]
        ry = G[i, 1] + r_roll * c[2, 1]
        rz = G[i, 2] - s + r_roll * c[2, 2]
        cvx = ub + q * rz - r * ry
        cvy = vb + r * rx - p * rz
        cvz = wb + p * ry - q * rx
        vn_n = c[0, 0] * cvx + c[0, 1] * cvy + c[0, 2] * cvz
        vn_e = c[1, 0] * cvx + c[1, 1] * cvy + c[1, 2] * cvz
        # wheel heading: body x turned by the steering angle, projected on the runway
        # pedal steering, fading linearly from P_STEER_V0 to P_STEER_V1 of ground speed
        steer = -G[i, G_STEER] * dr / P[P_R_HI] if P[P_R_HI] > 0.0 else 0.0
        if steer != 0.0:
            steer *= steering_fade(math.sqrt(vn_n * vn_n + vn_e * vn_e), P[P_STEER_V0],
                                   P[P_STEER_V1])
        cs = math.cos(steer)
        ss = math.sin(steer)
        fn = c[0, 0] * cs + c[0, 1] * ss
        fe = c[1, 0] * cs + c[1, 1] * ss
        fnorm = math.sqrt(fn * fn + fe * fe)
        fn /= fnorm
        fe /= fnorm
        vx = vn_n * fn + vn_e * fe
        vy = -vn_n * fe + vn_e * fn
        brake = brake_input(G, i, u[0], u[1])
        # runway surface: available braking friction, side friction scaled alike
        surface = int(P[P_SURFACE])
        mu_brake = P[P_MU_BRAKE]
        mu_side = P[P_MU_SIDE]
        if surface != 0:
            mu_avail = braking_mu(surface, vx, mu_brake, G[i, G_TIRE_P], P[P_ANTISKID])
            mu_side *= mu_avail / mu_brake
            mu_brake = mu_avail
        fx, fy = tire_forces(n_load, vx, vy, P[P_MU_ROLL], P[P_MU_BO], P[P_V_BO],
                             mu_brake, clamp(brake, 0.0, 1.0), mu_side,
                             G[i, G_CORN], P[P_V_STIC], P[P_V_SLIP0])
        if surface != 0 and P[P_DEPTH] > 0.0:
            fx -= (G[i, G_NTIRE] * displacement_drag(surface, P[P_DEPTH], vx, G[i, G_TIRE_W],
                                                     G[i, G_TIRE_P])
                   * math.tanh(vx / P[P_V_STIC]))
        f_n = fx * fn - fy * fe
        f_e = fx * fe + fy * fn
        f_d = -n_load
        bx = c[0, 0] * f_n + c[1, 0] * f_e + c[2, 0] * f_d
        by = c[0, 1] * f_n + c[1, 1] * f_e + c[2, 1] * f_d
        bz = c[0, 2] * f_n + c[1, 2] * f_e + c[2, 2] * f_d
        _add_wrench(wr[i], bx, by, bz, rx, ry, rz)
    if h_gear < 0.0:
        h_gear = 0.0

    # tail contact (aft body): a stiff skid so that a strike stays on the runway
    tx = P[P_TAIL_X]
    ty = P[P_TAIL_Y]
    tz = P[P_TAIL_Z]
    h_tail = -(z_e + c[2, 0] * tx + c[2, 1] * ty + c[2, 2] * tz)
    y[Y.TAIL_CLEARANCE] = h_tail
    y[Y.TAIL_STRIKE] = 1.0 if h_tail <= 0.0 else 0.0
    if h_tail < 0.0 and P[P_GEAR_ON] != 0.0:
        tvx = ub + q * tz - r * ty
        tvy = vb + r * tx - p * tz
        tvz = wb + p * ty - q * tx
        v_down = c[2, 0] * tvx + c[2, 1] * tvy + c[2, 2] * tvz
        n_t = P[P_TAIL_K] * (-h_tail) + P[P_TAIL_C] * v_down
        if n_t > 0.0:
            vn_n = c[0, 0] * tvx + c[0, 1] * tvy + c[0, 2] * tvz
            vn_e = c[1, 0] * tvx + c[1, 1] * tvy + c[1, 2] * tvz
            vh = math.sqrt(vn_n * vn_n + vn_e * vn_e)
            scale = -P[P_TAIL_MU] * n_t * math.tanh(vh / P[P_V_STIC]) / (vh + 1e-12)
            f_n = scale * vn_n
            f_e = scale * vn_e
            f_d = -n_t
            bx = c[0, 0] * f_n + c[1, 0] * f_e + c[2, 0] * f_d
            by = c[0, 1] * f_n + c[1, 1] * f_e + c[2, 1] * f_d
            bz = c[0, 2] * f_n + c[1, 2] * f_e + c[2, 2] * f_d
            _add_wrench(wr[W_TAIL], bx, by, bz, tx, ty, tz)
    for i in range(4):
        for j in range(6):
            fm[j] += wr[i, j]

    # ---------------- aerodynamics
    k_ge, dcl_ge, dcm_ge = ground_effect(alpha, h_gear, b, k_hb, k_val, a_tab, dcl_tab, dcm_tab)
    cl_wb = lift_curve(P[P_CL0] + P[P_CLA] * alpha, P[P_CLMAX])
    cl = (cl_wb + P[P_CLQ] * qhat + P[P_CLDE] * de + P[P_CLIH] * dih + dcl_ge)
    # ground spoilers: lift x (1 - f (1 - k_lift)), drag + f dCD at deployed fraction f
    spl = P[P_SPOILER]
    if spl > 0.0:
        cl *= 1.0 - spl * (1.0 - P[P_SPL_LIFT])
    phi_ge = induced_drag_factor(h_cg, b)
    cd = (P[P_CD0] + P[P_KIND] * phi_ge * cl * cl + P[P_CDDE] * abs(de)
          + spl * P[P_SPL_DCD])
    cm = (P[P_CM0] + P[P_CMA] * alpha + P[P_CMQ] * qhat + P[P_CMDE] * de
          + P[P_CMIH] * dih + dcm_ge)
    cy = P[P_CYB] * beta + P[P_CYDR] * dr
    croll = (P[P_CLB] * beta + P[P_CLP] * phat + P[P_CLR] * rhat + P[P_CLDA] * da
             + P[P_CLDR] * dr)
    cn = (P[P_CNB] * beta + P[P_CNP] * phat + P[P_CNR] * rhat + P[P_CNDA] * da
          + P[P_CNDR] * dr)
    ca = math.cos(alpha)
    sa = math.sin(alpha)
    aero_on = P[P_AERO_ON]
    qs = qbar * S * aero_on
    ax = qs * (-cd * ca + cl * sa)
    ay = qs * cy
    az = qs * (-cd * sa - cl * ca)
    fm[0] += ax
    fm[1] += ay
    fm[2] += az
    fm[3] += qs * b * croll
    fm[4] += qs * cbar * cm - xref * az
    fm[5] += qs * b * cn + xref * ay

    # ---------------- engines
    lapse = thrust_lapse(mach, P[P_BPR], pres / P0_ISA)
    # a failed engine windmills: drag of its nacelle, on top of its decaying thrust
    wm_r = P[P_WINDMILL_CD] * qbar * S if P[P_FAIL_R] >= 1.0 else 0.0
    wm_l = P[P_WINDMILL_CD] * qbar * S if P[P_FAIL_L] >= 1.0 else 0.0
    t_r = (P[P_T0] * xs[16] * lapse - wm_r) * P[P_THRUST_ON]
    t_l = (P[P_T0] * xs[17] * lapse - wm_l) * P[P_THRUST_ON]
    _add_wrench(fm, t_r, 0.0, 0.0, P[P_ENG_R_X], P[P_ENG_R_Y], P[P_ENG_R_Z])
    _add_wrench(fm, t_l, 0.0, 0.0, P[P_ENG_L_X], P[P_ENG_L_Y], P[P_ENG_L_Z])

    # ---------------- translational accelerations without the alpha-dot terms (Eq. 10-12)
    # gravity in the runway frame (x_e along the runway surface, sloped up by P_SLOPE)
    if P[P_SLOPE] != 0.0:
        gx = -g * math.sin(P[P_SLOPE])
        gz = g * math.cos(P[P_SLOPE])
    else:           # the same numbers without the trigonometry
        gx = -g * 0.0
        gz = g
    udot = vb * r - wb * q + c[0, 0] * gx + c[2, 0] * gz + fm[0] / m
    vdot = wb * p - ub * r + c[0, 1] * gx + c[2, 1] * gz + fm[1] / m
    wdot = ub * q - vb * p + c[0, 2] * gx + c[2, 2] * gz + fm[2] / m
    # alpha-dot, solved exactly (see the module docstring)
    alpha_dot = 0.0
    if v_xz > 1.0:
        ad0 = (ua * wdot - wa * udot) / (v_xz * v_xz)
        kad = qs * P[P_CLAD] * cbar / (2.0 * v_n) / (m * v_xz)
        alpha_dot = ad0 / (1.0 + kad)
    adhat = alpha_dot * cbar / (2.0 * v_n)
    dcl_ad = P[P_CLAD] * adhat
    dax = qs * dcl_ad * sa
    daz = -qs * dcl_ad * ca
    udot += dax / m
    wdot += daz / m
    cl += dcl_ad
    cm += P[P_CMAD] * adhat
    fm[0] += dax
    fm[2] += daz
    fm[4] += qs * cbar * P[P_CMAD] * adhat - xref * daz

    # ---------------- rotational dynamics (Eq. 1-3, with the complete Eq. 3)
    ixx = P[P_IXX]
    iyy = P[P_IYY]
    izz = P[P_IZZ]
    ixz = P[P_IXZ]
    rhs_l = fm[3] + (iyy - izz) * q * r + ixz * p * q
    rhs_n = fm[5] + (ixx - iyy) * p * q - ixz * q * r
    det = ixx * izz - ixz * ixz
    pdot = (izz * rhs_l + ixz * rhs_n) / det
    rdot = (ixz * rhs_l + ixx * rhs_n) / det
    qdot = (fm[4] + (izz - ixx) * p * r - ixz * (p * p - r * r)) / iyy

    # ---------------- kinematics (Eq. 4-9)
    dxs[0] = pdot
    dxs[1] = qdot
    dxs[2] = rdot
    dxs[3] = c[0, 0] * ub + c[0, 1] * vb + c[0, 2] * wb
    dxs[4] = c[1, 0] * ub + c[1, 1] * vb + c[1, 2] * wb
    dxs[5] = c[2, 0] * ub + c[2, 1] * vb + c[2, 2] * wb
    dxs[6] = p + math.tan(theta) * (q * sph + r * cph)
    dxs[7] = q * cph - r * sph
    dxs[8] = (q * sph + r * cph) / cth
    dxs[9] = udot
    dxs[10] = vdot
    dxs[11] = wdot

    # ---------------- actuators and engines
    dxs[12] = actuator_rate(u[2], de, P[P_TAU_E], P[P_RATE_E], P[P_E_LO], P[P_E_HI])
    dxs[13] = actuator_rate(u[3], dih, P[P_TAU_IH], P[P_RATE_IH], P[P_IH_LO], P[P_IH_HI])
    dxs[14] = actuator_rate(u[4], da, P[P_TAU_A], P[P_RATE_A], P[P_A_LO], P[P_A_HI])
    dxs[15] = actuator_rate(u[5], dr, P[P_TAU_R], P[P_RATE_R], P[P_R_LO], P[P_R_HI])
    dxs[16] = engine_rate(u[6], xs[16], P[P_FAIL_R], P[P_IDLE], P[P_TAU_ENG], P[P_TAU_SPOOL])
    dxs[17] = engine_rate(u[7], xs[17], P[P_FAIL_L], P[P_IDLE], P[P_TAU_ENG], P[P_TAU_SPOOL])

    # ---------------- outputs (state.Y)
    if not outputs:
        return k_ge
    gs = math.sqrt(dxs[3] * dxs[3] + dxs[4] * dxs[4])
    vin = math.sqrt(gs * gs + dxs[5] * dxs[5])
    y[Y.ALPHA] = alpha
    y[Y.BETA] = beta
    y[Y.V_TRUE] = v_air
    y[Y.V_CAL] = calibrated_airspeed(v_air, mach, pres)
    y[Y.H_CG] = h_cg
    # load factors in standard g (not the simulated g, which the tests may set to 0)
    y[Y.NZ] = -(fm[2]) / (m * G_ISA)
    y[Y.NX] = fm[0] / (m * G_ISA)
    y[Y.GAMMA] = math.asin(clamp(-dxs[5] / vin, -1.0, 1.0)) if vin > 1e-9 else 0.0
    y[Y.GROUND_SPEED] = gs
    y[Y.H_GEAR] = h_gear
    y[Y.CL] = cl
    y[Y.CD] = cd
    y[Y.CM] = (cm - xref * (az + daz) / (qbar * S * cbar)) if qs > 0.0 else 0.0
    y[Y.THRUST_R] = t_r
    y[Y.THRUST_L] = t_l
    y[Y.MACH] = mach
    y[Y.QBAR] = qbar
    return k_ge


@jit
def rk4_advance(xs, u, dt, P, G, k_hb, k_val, a_tab, dcl_tab, dcm_tab, k1, k2, k3, k4, tmp, y,
                wr, c, fm):
    """
    One classical RK4 step of ``dt`` [s] from ``xs`` whose derivative ``k1`` is given.

    ``xs`` is advanced in place; ``k2``, ``k3``, ``k4``, ``tmp`` (N_XS), ``c`` (3x3) and
    ``fm`` (6) are work arrays; ``wr`` and part of ``y`` are overwritten by the stage
    evaluations (which skip the air-data outputs). Returns False when the new state
    is not finite (``xs`` then holds it: the caller restores or stops).

    """
    for j in range(N_XS):
        tmp[j] = xs[j] + 0.5 * dt * k1[j]
    model_work(tmp, u, P, G, k_hb, k_val, a_tab, dcl_tab, dcm_tab, k2, y, wr, c, fm, False)
    for j in range(N_XS):
        tmp[j] = xs[j] + 0.5 * dt * k2[j]
    model_work(tmp, u, P, G, k_hb, k_val, a_tab, dcl_tab, dcm_tab, k3, y, wr, c, fm, False)
    for j in range(N_XS):
        tmp[j] = xs[j] + dt * k3[j]
    model_work(tmp, u, P, G, k_hb, k_val, a_tab, dcl_tab, dcm_tab, k4, y, wr, c, fm, False)
    ok = True
    for j in range(N_XS):
        xs[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        if not math.isfinite(xs[j]):
            ok = False
    return ok


#: size of the work array of :func:`rk4_steps_into` [floats]
N_RK4_WORK = 5 * N_XS + 15


@jit
def rk4_steps(xs, u, n, dt, P, G, k_hb, k_val, a_tab, dcl_tab, dcm_tab, y, wr):
    """
    Advance ``xs`` in place by ``n`` classical RK4 steps of ``dt`` [s] with constant input u.

    Fills ``y`` and ``wr`` at the final state. Returns False (and stops) as soon as the state
    is not finite. :func:`rk4_steps_into` with a new work array.

    """
    work = np.empty(N_RK4_WORK)
    return rk4_steps_into(xs, u, n, dt, P, G, k_hb, k_val, a_tab, dcl_tab, dcm_tab, y, wr,
                          work)


@jit
def rk4_steps_into(xs, u, n, dt, P, G, k_hb, k_val, a_tab, dcl_tab, dcm_tab, y, wr, work):
    """
    :func:`rk4_steps` with the caller's ``work`` array (:data:`N_RK4_WORK` floats): the
    stages and scratch live there, borrowed, so no allocation per call (the caller holds
    ``work``, which the borrowed views must not outlive).

    """
    wk = borrow(work)
    k1 = wk[0:N_XS]
    k2 = wk[N_XS:2 * N_XS]
    k3 = wk[2 * N_XS:3 * N_XS]
    k4 = wk[3 * N_XS:4 * N_XS]
    tmp = wk[4 * N_XS:5 * N_XS]
    c = wk[5 * N_XS:5 * N_XS + 9].reshape((3, 3))
    fm = wk[5 * N_XS + 9:]
    # borrowed views (no reference counting in the loop: model._jit.borrow)
    xs = borrow(xs)
    u = borrow(u)
    P = borrow(P)
    G = borrow(G)
    k_hb = borrow(k_hb)
    k_val = borrow(k_val)
    a_tab = borrow(a_tab)
    dcl_tab = borrow(dcl_tab)
    dcm_tab = borrow(dcm_tab)
    y = borrow(y)
    wr = borrow(wr)
    for _ in range(n):
        model_work(xs, u, P, G, k_hb, k_val, a_tab, dcl_tab, dcm_tab, k1, y, wr, c, fm, False)
        if not rk4_advance(xs, u, dt, P, G, k_hb, k_val, a_tab, dcl_tab, dcm_tab, k1, k2, k3,
                           k4, tmp, y, wr, c, fm):
            return False
    model_work(xs, u, P, G, k_hb, k_val, a_tab, dcl_tab, dcm_tab, k1, y, wr, c, fm, True)
    return True
