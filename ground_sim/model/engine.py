"""
Turbofan thrust: Bartel & Young (2008) take-off thrust lapse with Mach, first-order lag.

Bartel, M. and Young, T. M., "Simplified thrust and fuel consumption models for modern
two-shaft turbofan engines", J. Aircraft 45(4), 2008 (as implemented in OpenAP ``thrust.py``).
"""

import math

from ground_sim.model._jit import jit


@jit
def thrust_lapse(mach, bpr, pressure_ratio):
    """
    Thrust ratio T/T0 [-] at Mach [-] for bypass ratio ``bpr`` [-].

    T/T0 = p/p0 * (1 - 0.377 (1+B) / sqrt((1+0.82 B) G0) M + (0.23 + 0.19 sqrt(B)) M^2),
    G0 = 0.0606 B + 0.6337 (take-off rating). The pressure ratio p/p0 [-] scales it with
    altitude (1 at sea level). Never negative.

    """
    g0 = 0.0606 * bpr + 0.6337
    r = (1.0 - 0.377 * (1.0 + bpr) / math.sqrt((1.0 + 0.82 * bpr) * g0) * mach
         + (0.23 + 0.19 * math.sqrt(bpr)) * mach * mach)
    r *= pressure_ratio
    return r if r > 0.0 else 0.0


@jit
def thrust_fraction_command(throttle, idle_fraction):
    """Steady thrust fraction [-] for throttle in [0, 1] (clamped): idle + (1 - idle) throttle."""
    if throttle < 0.0:
        throttle = 0.0
    elif throttle > 1.0:
        throttle = 1.0
    return idle_fraction + (1.0 - idle_fraction) * throttle
