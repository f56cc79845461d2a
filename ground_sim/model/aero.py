"""
Aerodynamics: linear derivatives, drag polar, CLmax limit, and ground effect.

Coefficients are about the aero reference point (0.25 cbar), flaps 5, gear down. Ground effect
follows the structure of ESDU 72023 as the paper describes it (Section 4.1): near the ground a
wing needs less incidence for a given CL (change of incidence ``d_alpha`` at given CL) and gives
more CL at the new incidence; the tail sees less downwash. For a linear lift curve the two
ESDU steps add up to one increment at fixed incidence, dCL_GE(alpha, h/b) = -CLalpha d_alpha +
dCL, which is what the Boeing 747 simulator tables give directly (Hanke & Nordwall 1970, scaled
by the factor K(h/b)); the reduced tail downwash appears as the nose-down dCm_GE(alpha, h/b).
:func:`ground_effect` gives both; :func:`incidence_change` expresses them in the ESDU terms,
the incidence change at given CL ``-dCL_GE / CLalpha`` and the tail downwash change
``-dCm_GE / Cmih`` (rad, negative: less downwash).
"""

import math

from ground_sim.model._jit import jit
from ground_sim.model.layout import P_CLA
from ground_sim.model.layout import P_CMIH

CL_SOFT_WIDTH = 0.1   # [-] width of the smooth approach of CL to CLmax


@jit
def interp(x, xs, ys):
    """Linear interpolation of the table (xs, ys) at scalar x, held constant outside it."""
    n = xs.shape[0]
    if x <= xs[0]:
        return ys[0]
    if x >= xs[n - 1]:
        return ys[n - 1]
    i = 1
    while xs[i] < x:
        i += 1
    f = (x - xs[i - 1]) / (xs[i] - xs[i - 1])
    return ys[i - 1] + f * (ys[i] - ys[i - 1])


@jit
def ground_effect(alpha, h_gear, b, k_hb, k_val, alpha_tab, dcl_tab, dcm_tab):
    """
    Ground-effect increments at angle of attack ``alpha`` [rad] and wheel height ``h_gear`` [m].

    Returns (K [-], dCL [-], dCm [-]) with K = K(h_gear / b) the height factor (1 on the
    ground, 0 above about 0.46 span), dCL = K dCL_tab(alpha), dCm = K dCm_tab(alpha).
    Tables are linearly interpolated and held constant outside their range.

    """
    hb = h_gear / b
    if hb < 0.0:
        hb = 0.0
    k = interp(hb, k_hb, k_val)
    if k == 0.0:
        return 0.0, 0.0, 0.0
    return k, k * interp(alpha, alpha_tab, dcl_tab), k * interp(alpha, alpha_tab, dcm_tab)


@jit
def induced_drag_factor(h_wing, b):
    """Wieselsberger/McCormick factor phi = (16h/b)^2 / (1 + (16h/b)^2) [-], h_wing [m], b [m]."""
    if h_wing <= 0.0:
        return 0.0
    x = 16.0 * h_wing / b
    return x * x / (1.0 + x * x)


@jit
def lift_curve(cl_linear, cl_max):
    """
    Wing-body CL [-] with a smooth CLmax limit.

    Equal to ``cl_linear`` up to CLmax - w, then approaches CLmax exponentially (C1), so the
    stall caps lift without a kink that would spoil trim and linearization.

    """
    knee = cl_max - CL_SOFT_WIDTH
    if cl_linear <= knee:
        return cl_linear
    return cl_max - CL_SOFT_WIDTH * math.exp(-(cl_linear - knee) / CL_SOFT_WIDTH)


def incidence_change(alpha, h_gear, P, b, tables):
    """
    ESDU view of the ground effect at (alpha [rad], h_gear [m]): (d_alpha [rad], d_eps [rad]).

    ``d_alpha`` is the change of incidence at given CL (negative: less incidence needed),
    ``d_eps`` the change of tail downwash (negative: less downwash). Plain Python, for reports.

    """
    _, dcl, dcm = ground_effect(alpha, h_gear, b, *tables)
    # the tail sees alpha + i_h - eps: a downwash change d_eps acts like d_ih = -d_eps
    return -dcl / P[P_CLA], -dcm / P[P_CMIH]
