"""First-order actuators with position and rate limits."""

from ground_sim.model._jit import jit


@jit
def clamp(x, lo, hi):
    """Clamp x into [lo, hi]."""
    if x < lo:
        return lo
    if x > hi:
        return hi
    return x


@jit
def actuator_rate(command, position, tau, rate_limit, lo, hi):
    """
    Rate [unit/s] of a first-order actuator: clamp((clamp(cmd, lo, hi) - x) / tau, +-rate_limit).

    ``command`` and ``position`` in the surface unit (rad), ``tau`` [s], ``rate_limit`` [unit/s].

    """
    rate = (clamp(command, lo, hi) - position) / tau
    return clamp(rate, -rate_limit, rate_limit)
