"""
International Standard Atmosphere (ISO 2533 / ICAO Doc 7488), troposphere and lower stratosphere.

Valid from -2 km to 20 km geopotential altitude.
"""

import math

from ground_sim.model._jit import jit

T0_ISA = 288.15        # [K] sea-level temperature
P0_ISA = 101325.0      # [Pa] sea-level pressure
RHO0_ISA = 1.225       # [kg/m^3] sea-level density
R_AIR = 287.05287      # [J/(kg K)] specific gas constant of air
GAMMA_AIR = 1.4        # [-] ratio of specific heats
G_ISA = 9.80665        # [m/s^2] standard gravity
LAPSE = -0.0065        # [K/m] troposphere temperature gradient
H_TROPO = 11000.0      # [m] tropopause
A0_ISA = math.sqrt(GAMMA_AIR * R_AIR * T0_ISA)   # [m/s] sea-level speed of sound


@jit
def isa(h):
    """
    Return (temperature [K], pressure [Pa], density [kg/m^3], speed of sound [m/s]) at h [m].

    ``h`` is geopotential altitude above mean sea level, clamped to [-2000, 20000] m.

    """
    if h < -2000.0:
        h = -2000.0
    elif h > 20000.0:
        h = 20000.0
    if h <= H_TROPO:
        t = T0_ISA + LAPSE * h
        p = P0_ISA * (t / T0_ISA) ** (-G_ISA / (LAPSE * R_AIR))
    else:
        t11 = T0_ISA + LAPSE * H_TROPO
        p11 = P0_ISA * (t11 / T0_ISA) ** (-G_ISA / (LAPSE * R_AIR))
        t = t11
        p = p11 * math.exp(-G_ISA * (h - H_TROPO) / (R_AIR * t11))
    rho = p / (R_AIR * t)
    a = math.sqrt(GAMMA_AIR * R_AIR * t)
    return t, p, rho, a


@jit
def calibrated_airspeed(v_true, mach, p):
    """
    Calibrated airspeed [m/s] from true airspeed [m/s], Mach [-] and static pressure [Pa].

    Subsonic isentropic impact pressure referred to sea-level ISA (no position error).

    """
    if v_true <= 0.0:
        return 0.0
    qc = p * ((1.0 + 0.2 * mach * mach) ** 3.5 - 1.0)
    return A0_ISA * math.sqrt(5.0 * ((qc / P0_ISA + 1.0) ** (2.0 / 7.0) - 1.0))
