"""
The simulator: owns the state, steps the compiled model with fixed-step RK4.

Shared by the CLI, the tests, the control-law loops and the ROS sim node. No ROS here.
The model itself is stateless (``ground_sim.model.equations_of_motion.model``); the
:class:`Simulator` is the one owner of time, state and the last command.
"""

import math
from typing import NamedTuple

import numpy as np

from ground_sim.aircraft import Aircraft
from ground_sim.aircraft import load_aircraft
from ground_sim.model._jit import jit
from ground_sim.model.equations_of_motion import N_OUT
from ground_sim.model.equations_of_motion import N_XS
from ground_sim.model.equations_of_motion import N_RK4_WORK
from ground_sim.model.equations_of_motion import rk4_steps_into
from ground_sim.model.evaluate import evaluate
from ground_sim.model.evaluate import steady_lags
from ground_sim.model.layout import N_W
from ground_sim.model.layout import P_ANTISKID
from ground_sim.model.layout import P_DEPTH
from ground_sim.model.layout import P_FAIL_L
from ground_sim.model.layout import P_FAIL_R
from ground_sim.model.layout import P_SPOILER
from ground_sim.model.layout import P_GEAR_ON
from ground_sim.model.layout import P_GUST_P
from ground_sim.model.layout import P_GUST_Q
from ground_sim.model.layout import P_GUST_R
from ground_sim.model.layout import P_SLOPE
from ground_sim.model.layout import P_SURFACE
from ground_sim.model.layout import P_WIND_D
from ground_sim.model.layout import P_WIND_E
from ground_sim.model.layout import P_WIND_N
from ground_sim.model.packing import ANTISKID_EFFICIENCY
from ground_sim.model.packing import pack
from ground_sim.model.runway import surface_index
from ground_sim.state import INPUT_NAMES
from ground_sim.state import N_L
from ground_sim.state import N_U
from ground_sim.state import N_X
from ground_sim.state import U
from ground_sim.state import X
from ground_sim.state import Y

#: inputs that are fractions in [0, 1]; clamped there (documented clamp)
UNIT_INPUTS = (U.BRAKE_L, U.BRAKE_R, U.THROTTLE_R, U.THROTTLE_L)
assert tuple(int(i) for i in UNIT_INPUTS) == (0, 1, 6, 7)  # as hard-coded in _clean_input


class InputError(ValueError):
    """Raised for an input vector of the wrong length or with a non-finite entry."""


def validate_input(u):
    """
    Return a clean float64 copy of the 8-input command ``u``.

    Raises :class:`InputError` on a wrong length or a NaN/inf entry (naming it). Brakes and
    throttles are clamped to [0, 1]; surface commands are limited by the actuators.

    """
    arr = np.array(u, dtype=float).reshape(-1)
    if arr.shape != (N_U,):
        raise InputError(f'input must have {N_U} entries {INPUT_NAMES}, got {arr.size}')
    if not _clean_input(arr):
        bad = [INPUT_NAMES[i] for i in range(N_U) if not math.isfinite(arr[i])]
        raise InputError(f'non-finite input: {", ".join(bad)}')
    return arr


@jit
def all_finite(arr):
    """True when every entry of the 1-D array ``arr`` is finite (no temporary array)."""
    for i in range(arr.shape[0]):
        if not math.isfinite(arr[i]):
            return False
    return True


@jit
def _clean_input(arr):
    """Clamp the unit inputs of ``arr`` to [0, 1] in place; False if any entry is not finite."""
    for i in range(arr.shape[0]):
        if not math.isfinite(arr[i]):
            return False
    for i in (0, 1, 6, 7):   # brake_l, brake_r, throttle_r, throttle_l (UNIT_INPUTS)
        arr[i] = min(max(arr[i], 0.0), 1.0)
    return True


def _read_only(arr):
    """Return a view of ``arr`` that cannot be written through."""
    v = arr.view()
    v.flags.writeable = False
    return v


class StepResult(NamedTuple):
    """
    What one call of :meth:`Simulator.step` returns (copies, safe to keep).

    ``x`` (12) rigid-body states, ``lag`` (6) actuator/engine states, ``y`` outputs
    (``state.Y``), ``wrenches`` (4, 6) gear/tail force and moment in body FRD, ``terminated``
    with a ``reason`` when integration had to stop (non-finite state, runway excursion).

    """

    t: float
    x: np.ndarray
    lag: np.ndarray
    y: np.ndarray
    wrenches: np.ndarray
    terminated: bool = False
    reason: str = ''


def pack_runway(P, surface='dry', depth=0.0, slope=0.0, antiskid=ANTISKID_EFFICIENCY):
    """
    Write a runway condition into a packed parameter vector ``P`` (:meth:`Simulator.set_runway`).

    Raises InputError (nothing written) for an unknown surface or a value out of range.

    """
    idx = surface_index(surface)
    for name, v, lo, hi in (('depth', depth, 0.0, 0.1), ('slope', slope, -0.05, 0.05),
                            ('antiskid', antiskid, 0.0, 1.0)):
        if not (math.isfinite(v) and lo <= v <= hi):
            raise InputError(f'runway {name} must be within [{lo}, {hi}], got {v!r}')
    P[P_SURFACE] = float(idx)
    P[P_DEPTH] = float(depth)
    P[P_SLOPE] = float(slope)
    P[P_ANTISKID] = float(antiskid)


class Simulator:
    """
    Fixed-step RK4 simulation of one aircraft.

    Parameters
    ----------
    aircraft : Aircraft or str or None
        Aircraft data or a YAML path (default aircraft when None).
    dt : float
        Physics time step [s] (default 1 ms).
    substeps : int
        RK4 sub-steps per physics step (dt / substeps each).
    runway_half_width : float
        Lateral excursion [m] beyond which the run is terminated.
    initial : OperatingPoint, optional
        Where :meth:`reset` without arguments puts the aircraft (anything with ``x`` (12),
        ``u`` (8) and optionally ``lag`` (6)), e.g. the rest point of
        :func:`ground_sim.linear.trim.rest_on_runway`
        (:func:`ground_sim.flight.start.rest_simulator` builds both). Required when the gear
        is on; without gear the default is the origin at rest.
    **pack_options
        Passed to :func:`ground_sim.model.packing.pack` (wind, switches).

    """

    def __init__(self, aircraft=None, dt=1e-3, substeps=1, runway_half_width=60.0,
                 initial=None, **pack_options):
        if aircraft is None or isinstance(aircraft, str):
            aircraft = load_aircraft(aircraft)
        if not isinstance(aircraft, Aircraft):
            raise TypeError('aircraft must be an Aircraft, a YAML path or None')
        if not (dt > 0.0 and math.isfinite(dt)):
            raise ValueError(f'dt must be a positive number of seconds, got {dt}')
        if int(substeps) < 1:
            raise ValueError(f'substeps must be >= 1, got {substeps}')
        self.aircraft = aircraft
        self.md = pack(aircraft, **pack_options)
        self.dt = float(dt)
        self.substeps = int(substeps)
        self.runway_half_width = float(runway_half_width)
        self._xs = np.zeros(N_XS)
        self._xs_before = np.zeros(N_XS)
        self._work = np.empty(N_RK4_WORK)      # RK4 stages and scratch, reused every step
        self._u = np.zeros(N_U)
        self._y = np.zeros(N_OUT)
        self._wr = np.zeros((N_W, 6))
        self._steps = 0
        self._t0 = 0.0
        self.terminated = False
        self.reason = ''
        self.initial = initial
        if initial is not None or self.md.P[P_GEAR_ON] == 0.0:
            self.reset()

    # ------------------------------------------------------------------ state access
    @property
    def t(self):
        """Simulation time [s] (t0 + steps * dt, no accumulated round-off)."""
        return self._t0 + self._steps * self.dt

    @property
    def x(self):
        """Copy of the 12 rigid-body states (``state.X``)."""
        return self._xs[:N_X].copy()

    @property
    def lag(self):
        """Copy of the 6 lag states (``state.L``)."""
        return self._xs[N_X:].copy()

    @property
    def u(self):
        """Copy of the last command (``state.U``)."""
        return self._u.copy()

    @property
    def y(self):
        """Copy of the outputs at the current state (``state.Y``)."""
        return self._y.copy()

    @property
    def wrenches(self):
        """Copy of the (4, 6) gear and tail wrenches [N, N m] in body FRD about the CG."""
        return self._wr.copy()

    @property
    def x_view(self):
        """
        Read-only view (no copy) of the 12 rigid-body states (``state.X``) [SI, rad].

        It follows the simulator as it steps; copy it to keep a value. Valid until the next
        :meth:`reset` (take it again after one).

        """
        return _read_only(self._xs[:N_X])

    @property
    def lag_view(self):
        """Read-only view (no copy) of the 6 lag states (``state.L``) [rad, -]."""
        return _read_only(self._xs[N_X:])

    @property
    def xs_view(self):
        """Read-only view (no copy) of the whole state: the 12 rigid-body states, then the 6
        lags [SI, rad] (what the compiled environment and batch engine read)."""
        return _read_only(self._xs)

    @property
    def y_view(self):
        """
        Read-only view (no copy) of the outputs at the current state (``state.Y``) [SI, rad].

        Follows the simulator as it steps; valid until the next :meth:`reset` or termination.

        """
        return _read_only(self._y)

    @property
    def u_view(self):
        """Read-only view (no copy) of the last command (``state.U``), until the next step."""
        return _read_only(self._u)

    def output(self, name):
        """One output by its ``state.Y`` name, e.g. ``'tail_clearance'``."""
        return float(self._y[Y[name.upper()]])

    def result(self):
        """Current :class:`StepResult`."""
        xs = self._xs.copy()
        return StepResult(self.t, xs[:N_X], xs[N_X:], self._y.copy(), self._wr.copy(),
                          self.terminated, self.reason)

    # ------------------------------------------------------------------ reset / step
    def reset(self, op=None, x0=None, u0=None, lag0=None, t0=0.0):
        """
        Reset to the operating point ``op`` (or :attr:`initial`), or to ``x0``/``u0``/``lag0``.

        ``op`` has ``x`` (12), ``u`` (8) and optionally ``lag`` (6); ``x0`` (12) and ``u0`` (8)
        override it. Without either, :attr:`initial` is used; without gear
        (``Simulator(gear=False)``, physics tests) the default is the origin at rest. Lags
        default to their steady state for the command. Time restarts at ``t0`` [s].

        """
        op = self.initial if (op is None and x0 is None) else op
        if op is not None:
            x0 = op.x if x0 is None else x0
            u0 = op.u if u0 is None else u0
            lag0 = getattr(op, 'lag', None) if lag0 is None else lag0
        if x0 is None and self.md.P[P_GEAR_ON] == 0.0:
            x0 = np.zeros(N_X)   # no gear to rest on: start at the origin, at rest
        elif x0 is None:
            raise InputError('no initial point: pass an operating point, or build the '
                             'simulator with ground_sim.flight.start.rest_simulator')
        u0 = validate_input(np.zeros(N_U) if u0 is None else u0)
        x0 = np.array(x0, dtype=float).reshape(-1)
        if x0.shape != (N_X,) or not np.all(np.isfinite(x0)):
            raise InputError(f'x0 must be {N_X} finite numbers (state.X order)')
        lag = steady_lags(self.md, u0) if lag0 is None else np.array(lag0, dtype=float)
        if lag.shape != (N_L,) or not np.all(np.isfinite(lag)):
            raise InputError(f'lag0 must be {N_L} finite numbers (state.L order)')
        self._xs = np.concatenate([x0, lag])
        self._u = u0
        self._t0 = float(t0)
        self._steps = 0
        self.terminated = False
        self.reason = ''
        _, self._y, self._wr = evaluate(self.md, self._xs, self._u)
        return self.result()

    def step(self, u=None, n=1):
        """
        Advance ``n`` physics steps holding command ``u`` (8; the last command when None).

        Raises :class:`InputError` on a bad command (the state is left untouched). After a
        termination (non-finite state, runway excursion) further steps do nothing until
        :meth:`reset`.

        """
        if u is not None:
            self._u = validate_input(u)
        if self.terminated:
            return self.result()
        n = int(n)
        if n < 1:
            raise ValueError(f'n must be >= 1, got {n}')
        np.copyto(self._xs_before, self._xs)   # rollback point, no allocation per call
        ok = rk4_steps_into(self._xs, self._u, n * self.substeps, self.dt / self.substeps,
                            *self.md.args, self._y, self._wr, self._work)
        if not ok:
            np.copyto(self._xs, self._xs_before)
            self.terminated = True
            self.reason = ('non-finite state (physics diverged); state and time held at '
                           'the start of the step() call that diverged')
            _, self._y, self._wr = evaluate(self.md, self._xs, self._u)
        else:
            self._steps += n
            if abs(self._xs[X.Y_E]) > self.runway_half_width:
                self.terminated = True
                self.reason = f'runway excursion: |y_e| > {self.runway_half_width} m'
        return self.result()

    # ------------------------------------------------------------------ environment
    def set_air(self, wind_ned=(0.0, 0.0, 0.0), gust_rates=(0.0, 0.0, 0.0)):
        """
        Set the air mass for the next steps: its velocity and its rotation.

        ``wind_ned`` [m/s] the air velocity in the runway's NED frame (mean wind, shear and
        turbulence summed by the caller, e.g. :mod:`ground_sim.model.wind`); ``gust_rates``
        (p_g, q_g, r_g) [rad/s], the aerodynamics seeing ``p - p_g``, ``q - q_g``, ``r - r_g``.
        Held until set again (also across :meth:`reset`).

        """
        vals = np.array(tuple(wind_ned) + tuple(gust_rates), dtype=float)
        if vals.shape != (6,) or not np.all(np.isfinite(vals)):
            raise InputError('set_air needs 3 finite wind components [m/s] and 3 finite gust '
                             f'rates [rad/s], got {wind_ned!r}, {gust_rates!r}')
        P = self.md.P
        P[P_WIND_N], P[P_WIND_E], P[P_WIND_D] = vals[:3]
        P[P_GUST_P], P[P_GUST_Q], P[P_GUST_R] = vals[3:]

    def set_runway(self, surface='dry', depth=0.0, slope=0.0, antiskid=ANTISKID_EFFICIENCY):
        """
        Set the runway condition for the next steps.

        ``surface`` a name of :data:`ground_sim.model.runway.SURFACES`; loose contaminant
        ``depth`` [m]; ``slope`` [rad] (> 0 uphill along +x_e, gravity tilted in the runway
        frame); the antiskid efficiency [-] of 25.109(c)(2) (used on a smooth wet runway).

        """
        pack_runway(self.md.P, surface, depth, slope, antiskid)

    @property
    def wind(self):
        """Air velocity in force, runway NED [m/s] (:meth:`set_air`), a new array."""
        P = self.md.P
        return np.array([P[P_WIND_N], P[P_WIND_E], P[P_WIND_D]])

    @property
    def runway(self):
        """(surface index, contaminant depth [m], slope [rad]) in force (:meth:`set_runway`)."""
        P = self.md.P
        return (float(P[P_SURFACE]), float(P[P_DEPTH]), float(P[P_SLOPE]))

    @property
    def engine_failure(self):
        """(right, left) thrust loss [-] in force (:meth:`set_engine_failure`)."""
        return float(self.md.P[P_FAIL_R]), float(self.md.P[P_FAIL_L])

    def set_engine_failure(self, right=0.0, left=0.0):
        """
        Set the thrust loss [-] of each engine for the next steps.

        0 healthy; 1 failed: the thrust spools down with the packed spool-down time constant
        and the nacelle windmills (drag); in between, a partial loss of thrust.

        """
        for name, v in (('right', right), ('left', left)):
            if not (math.isfinite(v) and 0.0 <= v <= 1.0):
                raise InputError(f'{name} engine thrust loss must be within [0, 1], got {v!r}')
        self.md.P[P_FAIL_R] = float(right)
        self.md.P[P_FAIL_L] = float(left)

    @property
    def spoilers(self):
        """Ground-spoiler deployed fraction [-] in force (:meth:`set_spoilers`)."""
        return float(self.md.P[P_SPOILER])

    def set_spoilers(self, fraction):
        """
        Set the ground spoilers' deployed fraction [-] (0 stowed .. 1 fully up) for the next steps.

        Fully up, the lift is multiplied by the aircraft's ``spoilers.lift_factor`` and the drag
        coefficient grows by ``spoilers.delta_CD``; an aircraft without ``spoilers`` data
        (factor 1, increment 0) is not affected. The deployment ramp is the caller's.

        """
        if not (math.isfinite(fraction) and 0.0 <= fraction <= 1.0):
            raise InputError(f'spoiler fraction must be within [0, 1], got {fraction!r}')
        self.md.P[P_SPOILER] = float(fraction)
