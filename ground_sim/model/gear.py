"""
Landing gear: oleo-pneumatic struts in series with the tires, tire friction, tail contact.

Strut (Milwitzky & Cook, NACA Rep. 1154; Currey 1988), stroke s >= 0 from full extension,
s_dot > 0 compressing:

- air spring  F_a(s) = A_a (p_a0 (V0 / (V0 - A_a s))^n - p_atm)   (polytropic, absolute p)
- orifice     F_h = K_h s_dot |s_dot|, K_h = rho A_h^3 / (2 Cd^2 A_n^2), separate rebound orifice
- linear damping c_lin s_dot (the calibrated take-off damping of the aircraft data, AD 4.4)
- seal friction mu_seal F_a tanh(s_dot / 0.01 m/s)
- end stops: the stroke is held in [0, s_max]; beyond a stop the tire alone takes the load.

The tire is a linear spring k_t with damping c_t (per gear, all tires). The wheel is massless
and the stroke is set by the quasi-static split of the load between the air spring and the
tire: F_a(s) cos(phi) cos(theta) = k_t delta with delta = d0 - s cos(phi) cos(theta), where d0
is the interference of the unloaded tire with the runway at full strut extension. So the strut
needs no state of its own (the 12 rigid-body states of the paper stay the whole state), a
preloaded strut stays at full extension until the tire load exceeds the preload, and the
stroke rate follows from the implicit derivative of the split. The damping forces of strut
and tire are added to the spring force: N = k_t delta + c_t delta_dot + F_d cos(phi) cos(theta),
never negative (no pull), zero when the tire is off the runway.

Tire forces (Hanke 747 model as in doc/aircraft_data.md 3.5 and 5): wheel drag
-(mu_roll + mu_breakout(v) + mu_brake b) N tanh(v_x / v_stiction), side force
-mu_side N tanh(C_alpha alpha_t / mu_side) with the slip angle alpha_t = atan2(v_y, |v_x| + v0),
the resultant held within mu_side N. v_x, v_y are the contact-point velocities along and across
the wheel, whose heading includes the nose-wheel steering angle.
"""

import math

from ground_sim.model._jit import jit
from ground_sim.model.layout import G_AA
from ground_sim.model.layout import G_BRAKE
from ground_sim.model.layout import G_CLIN
from ground_sim.model.layout import G_CT
from ground_sim.model.layout import G_KH_C
from ground_sim.model.layout import G_KH_R
from ground_sim.model.layout import G_KT
from ground_sim.model.layout import G_MUSEAL
from ground_sim.model.layout import G_NPOLY
from ground_sim.model.layout import G_PA0
from ground_sim.model.layout import G_R0
from ground_sim.model.layout import G_SMAX
from ground_sim.model.layout import G_V0
from ground_sim.model.layout import G_X
from ground_sim.model.layout import G_Y
from ground_sim.model.layout import G_Z0

P_ATM = 101325.0     # [Pa] ambient pressure on the strut's outer face
V_SEAL = 0.01        # [m/s] regularisation of the seal friction sign


@jit
def air_spring(s, area, p0, v0, n):
    """
    Air-spring force [N] and stiffness [N/m] at stroke s [m].

    ``area`` [m^2] pneumatic area, ``p0`` [Pa] absolute pressure at full extension,
    ``v0`` [m^3] air volume at full extension, ``n`` [-] polytropic exponent.

    """
    vol = v0 - area * s
    ratio = v0 / vol
    if n != 1.0:    # pow(x, 1) == x: the isothermal strut skips the pow
        ratio = ratio ** n
    force = area * (p0 * ratio - P_ATM)
    stiffness = area * p0 * ratio * n * area / vol
    return force, stiffness


@jit
def strut_damping(s_dot, f_air, kh_comp, kh_reb, c_lin, mu_seal):
    """
    Damping force [N] along the strut at stroke rate s_dot [m/s] (> 0 compressing).

    Orifice K_h s_dot |s_dot| (``kh_comp`` or ``kh_reb`` [N s^2/m^2]), linear ``c_lin``
    [N s/m] and seal friction ``mu_seal`` f_air tanh(s_dot / V_SEAL).

    """
    kh = kh_comp if s_dot >= 0.0 else kh_reb
    return kh * s_dot * abs(s_dot) + c_lin * s_dot + mu_seal * f_air * math.tanh(s_dot / V_SEAL)


@jit
def isothermal_stroke(d0, cz, kt, area, p0, v0):
    """
    Closed-form stroke [m] of the split F_a(s) cz = kt (d0 - s cz) for n = 1.

    With the air volume w = V0 - A s the balance is the quadratic
    (kt cz / A) w^2 + (kt d0 - kt cz V0 / A + A cz p_atm) w - A cz p0 V0 = 0, whose one
    positive root is taken in its cancellation-free form. Exact for isothermal struts, the
    starting point of Newton's method otherwise.

    """
    a = kt * cz / area
    b = kt * d0 - kt * cz * v0 / area + area * cz * P_ATM
    c = -area * cz * p0 * v0
    sq = math.sqrt(b * b - 4.0 * a * c)
    if b >= 0.0:
        w = 2.0 * c / (-b - sq)
    else:
        w = (sq - b) / (2.0 * a)
    return (v0 - w) / area


@jit
def solve_stroke(d0, cz, kt, area, p0, v0, n, s_max):
    """
    Quasi-static stroke [m] splitting the interference d0 [m] between strut and tire.

    Solves F_a(s) cz = kt (d0 - s cz) on [0, s_max] (safeguarded Newton). Returns
    (s, F_a(s), dF_a/ds, regime) with regime 0 at full extension, 1 stroking, 2 bottomed.

    """
    f0, k0 = air_spring(0.0, area, p0, v0, n)
    if f0 * cz >= kt * d0:
        return 0.0, f0, k0, 0
    fm, km = air_spring(s_max, area, p0, v0, n)
    if fm * cz <= kt * (d0 - s_max * cz):
        return s_max, fm, km, 2
    lo = 0.0
    hi = s_max
    s = isothermal_stroke(d0, cz, kt, area, p0, v0)
    if n == 1.0:
        f, k = air_spring(s, area, p0, v0, n)
        return s, f, k, 1
    s = min(max(s, 0.0), s_max)
    f = f0
    k = k0
    for _ in range(60):
        f, k = air_spring(s, area, p0, v0, n)
        g = f * cz - kt * (d0 - s * cz)
        if g > 0.0:
            hi = s
        else:
            lo = s
        step = g / ((k + kt) * cz)
        s_new = s - step
        if s_new <= lo or s_new >= hi:
            s_new = 0.5 * (lo + hi)
        if abs(s_new - s) < 1e-13:
            s = s_new
            break
        s = s_new
    f, k = air_spring(s, area, p0, v0, n)
    return s, f, k, 1


@jit
def strut_state(G, i, c, z_e, ub, vb, wb, p, q, r):
    """
    Stroke, loads and contact geometry of strut ``i``.

    ``c`` is the body-to-NED rotation (3x3), ``z_e`` [m] the CG down position, (ub, vb, wb)
    [m/s] and (p, q, r) [rad/s] body velocity and rate. Returns (s, s_dot, N, strut force, delta,
    rolling radius, d0) in [m, m/s, N, N, m, m, m]; N is the normal load on the runway.

    """
    rx = G[i, G_X]
    ry = G[i, G_Y]
    rz = G[i, G_Z0]
    r0 = G[i, G_R0]
    kt = G[i, G_KT]
    cz = c[2, 2]
    # interference of the unloaded tire at full strut extension
    z_axle = z_e + c[2, 0] * rx + c[2, 1] * ry + c[2, 2] * rz
    d0 = r0 + z_axle
    if d0 <= 0.0 or cz <= 0.1:
        return 0.0, 0.0, 0.0, 0.0, 0.0, r0, d0
    # downward velocity of the axle point at full extension
    vx = ub + q * rz - r * ry
    vy = vb + r * rx - p * rz
    vz = wb + p * ry - q * rx
    d0_dot = c[2, 0] * vx + c[2, 1] * vy + c[2, 2] * vz
    s, f_air, k_air, regime = solve_stroke(d0, cz, kt, G[i, G_AA], G[i, G_PA0], G[i, G_V0],
                                           G[i, G_NPOLY], G[i, G_SMAX])
    s_dot = 0.0
    f_damp = 0.0
    if regime == 1:
        s_dot = kt * d0_dot / (cz * (k_air + kt))
        f_damp = strut_damping(s_dot, f_air, G[i, G_KH_C], G[i, G_KH_R], G[i, G_CLIN],
                               G[i, G_MUSEAL])
    delta = d0 - s * cz
    delta_dot = d0_dot - s_dot * cz
    n_load = kt * delta + G[i, G_CT] * delta_dot + f_damp * cz
    if n_load < 0.0:
        n_load = 0.0
    return s, s_dot, n_load, n_load / cz, delta, r0 - delta, d0


@jit
def tire_forces(n_load, vx, vy, mu_roll, mu_bo, v_bo, mu_brake, brake, mu_side, corn,
                v_stic, v_slip0):
    """
    Tire drag and side force [N] along/across the wheel for normal load ``n_load`` [N].

    ``vx``, ``vy`` [m/s] contact-point velocity along and across the wheel; ``brake`` in [0, 1];
    ``corn`` [1/rad] cornering power per unit load. The resultant is held within mu_side N.

    """
    mu_r = mu_roll
    if abs(vx) < v_bo:
        mu_r += mu_bo * (1.0 - abs(vx) / v_bo)
    fx = -(mu_r + mu_brake * brake) * n_load * math.tanh(vx / v_stic)
    slip = math.atan2(vy, abs(vx) + v_slip0)
    fy = -mu_side * n_load * math.tanh(corn * slip / mu_side)
    f = math.sqrt(fx * fx + fy * fy)
    lim = mu_side * n_load
    if f > lim and f > 0.0:
        fx *= lim / f
        fy *= lim / f
    return fx, fy


@jit
def brake_input(G, i, brake_l, brake_r):
    """Brake demand [0..1] of strut ``i`` (column G_BRAKE: -1 none, 0 left, 1 right)."""
    ch = G[i, G_BRAKE]
    if ch == 0.0:
        return brake_l
    if ch == 1.0:
        return brake_r
    return 0.0
