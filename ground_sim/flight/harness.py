"""
The one closed loop: simulator + pilot + optional pitch law + environment + event detector.

Pure Python, no ROS. :class:`ClosedLoop` steps a :class:`ground_sim.sim.Simulator` in *ticks*
of ``tick_steps`` physics steps holding one command, as the sim node does per loop tick. At
each tick, on the state the simulator is in:

1. the event detector (:class:`ground_sim.flight.events.EventDetector`) takes the sample
   ``(t, x, y)`` through the simulator's read-only views;
2. the pilot acts, at its own period: :class:`DirectLawPilot` (the offline takeoff's
   attitude-flying pilot on the elevator), :class:`FbwStickPilot` (the same rotation as a
   stick rate demand) or :class:`ProfilePilot` (a :class:`ground_sim.pilots.scripted.
   ScriptedPilot` profile whose Joy axes/buttons and override pairs go through the sim
   node's :class:`ground_sim.runtime.command_mux.CommandMux`, as the sim node arbitrates);
3. the pitch law, when there is one, runs at its own rate through the FBW node's loop
   (:class:`PitchLawLoop` around :class:`ground_sim.runtime.fbw_loop.FbwLoop`), its elevator
   held between periods (zero-order hold);
4. the command is formed (:class:`FixedCommand` or :class:`MuxCommand`), then handed to the
   *environment* hook, which may change it or the simulator (wind, failures: the coming
   scenario layer);
5. a row of the time histories is recorded every ``record_every`` physics steps;
6. the flight ends when the pilot is done, a ``stop_on`` event happened, the simulator
   terminated or the time limit passed; otherwise the simulator advances one tick.

:func:`run_takeoff` (``ground-sim takeoff``) and :func:`fly` (``ground-sim fly``, the profile
tests) are thin wrappers.
"""

from dataclasses import dataclass
from dataclasses import field
import math

import numpy as np

from ground_sim.runtime.fbw_loop import fallback_mapping
from ground_sim.runtime.fbw_loop import FbwLoop
from ground_sim.flight.channels import CHANNELS
from ground_sim.flight.events import EventDetector
from ground_sim.flight.events import flight_summary
from ground_sim.flight.events import SCREEN_HEIGHT
from ground_sim.pilots.mapping import pilot_command
from ground_sim.pilots.mapping import surface_deflection
from ground_sim.pilots.scripted import fbw_stick
from ground_sim.pilots.scripted import lateral_rates
from ground_sim.pilots.scripted import lateral_demand
from ground_sim.pilots.scripted import lateral_gains
from ground_sim.pilots.scripted import PitchPilot
from ground_sim.pilots.scripted import profile_rotation_speed
from ground_sim.pilots.scripted import sample_from_named
from ground_sim.pilots.scripted import ScriptedPilot
from ground_sim.state import L
from ground_sim.state import N_U
from ground_sim.state import OUTPUT_NAMES
from ground_sim.state import STATE_NAMES
from ground_sim.state import U
from ground_sim.state import X
from ground_sim.state import Y
from ground_sim.units import DEG
from ground_sim.units import KT

__all__ = ('CHANNELS', 'SCREEN_HEIGHT', 'PitchPilot', 'fbw_stick', 'ClosedLoop', 'FlightOutcome',
           'FixedCommand', 'MuxCommand', 'DirectLawPilot', 'FbwStickPilot', 'ProfilePilot',
           'PitchLawLoop', 'TakeoffResult', 'FlightResult', 'run_takeoff', 'fly',
           'takeoff_command')


def steps_per(period, dt, what):
    """
    Physics steps in ``period`` [s] at step ``dt`` [s] (at least 1).

    Raises ValueError naming ``what`` when the period is not a whole number of steps
    (within 1e-6 of a step).

    """
    n = period / dt
    k = max(1, int(round(n)))
    if abs(n - k) > 1e-6 * max(n, 1.0) and n > 1.0:
        raise ValueError(f'{what}: period {period} s is not a whole number of {dt} s steps')
    return k


# ------------------------------------------------------------------------------ commands
def takeoff_command(aircraft):
    """
    The offline takeoff's command [state.U]: brakes off, full thrust, take-off stabilizer.

    Parameters
    ----------
    aircraft : Aircraft
        Gives ``actuators.stabilizer_takeoff`` [rad].

    Returns
    -------
    ndarray, shape (8,)

    """
    u = np.zeros(N_U)
    u[U.THROTTLE_L] = u[U.THROTTLE_R] = 1.0
    u[U.DELTA_IH] = aircraft.actuators.stabilizer_takeoff
    return u


class FixedCommand:
    """
    A fixed command whose elevator the pilot or the law sets (every tick).

    Parameters
    ----------
    u : array_like, shape (8,)
        Inputs in ``state.U`` order [rad, 0..1].

    """

    every = 1   # re-formed at every tick

    def __init__(self, u):
        self.u = np.array(u, dtype=float)

    def set_elevator(self, elevator, t):
        """Command the elevator [rad] from time ``t`` [s] on."""
        self.u[U.DELTA_E] = elevator

    def command(self, t):
        """The input vector to hold from ``t`` [s] (the internal array: copy to keep)."""
        return self.u


class MuxCommand:
    """
    The sim node's arbitration: a :class:`ground_sim.runtime.command_mux.CommandMux`.

    The pilot's Joy goes in as the joystick (wall clock fixed at 0, no deadline), its
    override pairs as the throttle/brake command topics and the law's elevator as a
    ``surfaces`` command, all stamped with simulation time.

    Parameters
    ----------
    aircraft : Aircraft
    timeout : float
        Freshness of the command topics [s] (the sim node's default 0.5 s).
    every : int
        Physics steps between two evaluations of the mux (the sim node's loop tick).

    """

    def __init__(self, aircraft, timeout=0.5, every=1):
        from ground_sim.runtime.command_mux import CommandMux
        self.mux = CommandMux(aircraft, throttle_timeout=timeout, brakes_timeout=timeout,
                              surfaces_timeout=timeout, joystick_deadline=1e9)
        self.every = int(every)

    def set_elevator(self, elevator, t):
        """Command the elevator [rad] as a ``surfaces`` message at ``t`` [s]."""
        self.mux.surfaces(('elevator',), (elevator,), t)

    def command(self, t):
        """The input vector the mux gives at ``t`` [s] (its internal array: copy to keep)."""
        return self.mux.command(t, 0.0)


# ------------------------------------------------------------------------------ pilots
class _RotationPilot:
    """
    Common part of the two offline takeoff pilots: neutral until V_R (a calibrated airspeed
    [m/s]), then, ``delay`` [s] later, a ramp at ``rotation_rate`` [rad/s] towards
    ``target_pitch`` [rad].
    """

    period = None        # [s] act at every tick
    done = False
    channels = ()

    def __init__(self, v_r, rotation_rate, target_pitch, delay=0.0):
        self.v_r = float(v_r)
        self.rotation_rate = float(rotation_rate)
        self.target_pitch = float(target_pitch)
        self.delay = float(delay)
        self.reset()

    def reset(self):
        """Back to the brake release: no rotation yet."""
        self.t_vr = None
        self.t_rot = None
        self.theta0 = 0.0
        self.theta_ref = 0.0

    def command(self, sim, tick_steps):
        """The command path: full thrust, brakes off, elevator from this pilot or the law."""
        return FixedCommand(takeoff_command(sim.aircraft))

    def _reference(self, t, x, y):
        if self.t_vr is None and y[Y.V_CAL] >= self.v_r:    # V_R is a calibrated airspeed
            self.t_vr = t
        if self.t_rot is None and self.t_vr is not None and t >= self.t_vr + self.delay:
            self.t_rot = t
            self.theta0 = x[X.THETA]
        theta_ref = q_ref = 0.0
        if self.t_rot is not None:
            theta_ref = min(self.theta0 + self.rotation_rate * (t - self.t_rot),
                            self.target_pitch)
            q_ref = self.rotation_rate if theta_ref < self.target_pitch else 0.0
        self.theta_ref = theta_ref
        return theta_ref, q_ref

    def record(self):
        """Extra channel values of this pilot (none)."""
        return ()


class DirectLawPilot(_RotationPilot):
    """
    The offline takeoff pilot in direct law: from the rotation (``delay`` after V_R), the
    elevator of a :class:`PitchPilot`.

    The attitude reference ramps at ``rotation_rate`` [rad/s] from the attitude where the
    rotation starts to ``target_pitch`` [rad]; the pilot acts at every tick (the physics
    rate in :func:`run_takeoff`).

    Parameters
    ----------
    v_r : float
        Rotation speed [m/s] (calibrated airspeed).
    rotation_rate : float
        [rad/s].
    target_pitch : float
        [rad].
    pitch_pilot : PitchPilot
    delay : float
        The rotation starts this long after V_R [s].

    """

    def __init__(self, v_r, rotation_rate, target_pitch, pitch_pilot=PitchPilot(), delay=0.0):
        self.pitch_pilot = pitch_pilot
        super().__init__(v_r, rotation_rate, target_pitch, delay)

    def act(self, loop, t, x, y):
        """Set the elevator [rad] from the attitude and rate [rad, rad/s] of ``x``."""
        theta_ref, q_ref = self._reference(t, x, y)
        if self.t_rot is not None:
            loop.commander.set_elevator(
                self.pitch_pilot.elevator(x[X.THETA], x[X.Q], theta_ref, q_ref), t)


class FbwStickPilot(_RotationPilot):
    """
    The offline takeoff pilot with a pitch law: from the rotation (``delay`` after V_R), the
    stick of :func:`fbw_stick`.

    Parameters
    ----------
    v_r : float
        Rotation speed [m/s] (calibrated airspeed).
    rotation_rate : float
        Pitch rate asked [rad/s].
    target_pitch : float
        Attitude where the pilot eases off [rad].
    full_aft : bool
        Full aft stick from the rotation on (abusive rotation).
    lateral : ground_sim.pilots.profile.LateralGains, optional
        Also fly wheel and pedals (:func:`ground_sim.pilots.scripted.lateral_demand`, a
        profile's lateral pilot) onto the aileron and rudder of ``aircraft``; none when None
        or not ``enabled``.
    aircraft : Aircraft
        Its surface limits (with ``lateral``).
    delay : float
        The rotation starts this long after V_R [s].

    """

    def __init__(self, v_r, rotation_rate, target_pitch, full_aft=False, lateral=None,
                 aircraft=None, delay=0.0):
        self.full_aft = bool(full_aft)
        self.lateral = None
        if lateral is not None and lateral.enabled:
            act = aircraft.actuators
            self.lateral = (lateral_gains(lateral), act.aileron_limits, act.rudder_limits)
        super().__init__(v_r, rotation_rate, target_pitch, delay)

    def reset(self):
        """Back to the brake release; the lateral pilot forgets its rates and trim."""
        super().reset()
        self._rates = [math.nan, 0.0, 0.0]     # lateral_rates: t_prev, y_prev, vy
        self._trim = 0.0

    def act(self, loop, t, x, y):
        """Move the stick of the law's loop (neutral before V_R), and wheel and pedals."""
        if loop.law is None:
            raise ValueError('FbwStickPilot needs a pitch law (ClosedLoop(law=...))')
        self._reference(t, x, y)
        fbw = loop.law.fbw
        stick = 0.0 if self.t_rot is None else fbw_stick(
            x[X.THETA], self.rotation_rate, self.target_pitch, fbw.law.config.q_max,
            self.full_aft)
        fbw.set_stick(stick, 0.0)
        if self.lateral is not None:
            gains, (a_lo, a_hi), (r_lo, r_hi) = self.lateral
            dt = lateral_rates(t, x[X.Y_E], self._rates)
            roll, yaw, self._trim = lateral_demand(x[X.Y_E], self._rates[2], x[X.PSI], x[X.R],
                                                   x[X.PHI], x[X.P], self._trim, dt, *gains)
            u = loop.commander.u    # the FixedCommand of command(): the direct-law mapping
            u[U.DELTA_A] = surface_deflection(roll, a_hi, a_lo)
            u[U.DELTA_R] = surface_deflection(yaw, r_lo, r_hi)


#: extra channels of a profile flight (name -> unit)
PROFILE_CHANNELS = {'phase': '', 'stick_pitch': '1', 'stick_roll': '1', 'pedal': '1',
                    'throttle_l': '1', 'throttle_r': '1', 'brake': '1', 'delta_r': 'rad'}


class ProfilePilot:
    """
    A :class:`ground_sim.pilots.scripted.ScriptedPilot` flying a profile through the mux.

    Each step the pilot's output is decoded from its Joy axes (float32) and buttons by
    :func:`ground_sim.pilots.mapping.pilot_command` into the sim node's mux, with its
    override pairs on the throttle and brake inputs; with a pitch law the same Joy goes to
    the FBW loop (:meth:`ground_sim.runtime.fbw_loop.FbwLoop.on_joy`), as over ROS.

    Parameters
    ----------
    profile : Profile
    aircraft : Aircraft
    mapping : JoystickMapping
    q_max : float
        Full-stick pitch-rate demand of the FBW law [rad/s].
    rate_hz : float
        Pilot steps per second of simulation time [Hz].
    command_timeout : float
        Freshness of the mux's command topics [s].

    """

    channels = tuple(PROFILE_CHANNELS)

    def __init__(self, profile, aircraft, mapping, q_max, rate_hz=50.0, command_timeout=0.5):
        if not rate_hz > 0.0:
            raise ValueError(f'rate_hz must be positive [Hz], got {rate_hz}')
        self.pilot = ScriptedPilot(profile, aircraft, mapping, q_max=q_max)
        self.profile = profile
        self.mapping = mapping
        self.period = 1.0 / rate_hz
        self.command_timeout = float(command_timeout)
        self.out = None
        self.theta_ref = math.nan

    @property
    def done(self):
        """True once the profile is finished."""
        return self.pilot.done

    def reset(self):
        """Start the profile again."""
        self.pilot.reset()
        self.out = None

    def command(self, sim, tick_steps):
        """The command path: the sim node's mux, evaluated once per tick."""
        return MuxCommand(sim.aircraft, self.command_timeout, every=tick_steps)

    def act(self, loop, t, x, y):
        """One pilot step on the sample ``(t, x, y)``."""
        s = sample_from_named(t, dict(zip(STATE_NAMES, x)), dict(zip(OUTPUT_NAMES, y)))
        out = self.out = self.pilot.step(s)
        mux = loop.commander.mux
        mux.joystick(pilot_command(out.axes, out.buttons, self.mapping), 0.0)
        if out.throttle is not None:
            mux.throttle(out.throttle, t)
        if out.brakes is not None:
            mux.brakes(out.brakes, t)
        if loop.law is not None:
            loop.law.fbw.on_joy(out.axes, out.buttons, 0.0)

    def record(self):
        """Values of ``PROFILE_CHANNELS`` except the simulator's (phase and sticks)."""
        out = self.out
        if out is None:
            return ('', math.nan, math.nan, math.nan)
        c = out.command
        return (out.phase, c.pitch, c.roll, c.yaw)


# ------------------------------------------------------------------------------ law
class PitchLawLoop:
    """
    A pitch law in the loop as the FBW node runs it: :class:`FbwLoop` at the law's rate.

    Each period the loop takes the simulator's state and outputs by name (stamped with
    simulation time, so always fresh), steps the law and commands its elevator, which the
    command path holds until the next period.

    Parameters
    ----------
    law : PitchLaw
    mapping : JoystickMapping, optional
        For a pilot that sends Joy samples (:class:`ProfilePilot`); pitch only when None.

    Attributes
    ----------
    fbw : FbwLoop
    protection_was_active : bool
        True once the tail-strike protection limited the demand.

    """

    def __init__(self, law, mapping=None):
        self.fbw = FbwLoop(law, stale_timeout=1.0, joy_timeout=1e9,
                           mapping=fallback_mapping() if mapping is None else mapping)
        self.period = 1.0 / law.config.rate_hz
        self.protection_was_active = False

    def reset(self):
        """Reset the law and forget its inputs."""
        self.fbw.reset()
        self.protection_was_active = False

    def tick(self, loop, t, x, y):
        """One law period on the sample ``(t, x, y)`` [s, state.X, state.Y]."""
        fbw = self.fbw
        fbw.on_state(STATE_NAMES, x, t)
        fbw.on_outputs(OUTPUT_NAMES, y, t)
        tick = fbw.tick(t, 0.0)
        if tick.elevator is not None:
            loop.commander.set_elevator(tick.elevator, t)
        if fbw.last is not None and fbw.last.protection_active:
            self.protection_was_active = True

    def record(self):
        """``(theta_limit [rad], protection_active [0/1])`` of the last law output."""
        last = self.fbw.last
        if last is None:
            return math.nan, 0.0
        return last.theta_limit, float(last.protection_active)


# ------------------------------------------------------------------------------ the loop
@dataclass
class FlightOutcome:
    """
    What :meth:`ClosedLoop.run` returns.

    Attributes
    ----------
    detector : EventDetector
        Its ``events`` and ``extremes`` after the flight.
    history : dict
        Channel -> ndarray (``phase``: list of str), one row per ``record_every`` steps.
    reason : str
        ``done`` (pilot), the name of the ``stop_on`` event, ``time limit`` or the
        simulator's termination reason.
    protection_was_active : bool or None
        None without a law.

    """

    detector: EventDetector
    history: dict = field(repr=False)
    reason: str
    protection_was_active: object = None

    @property
    def events(self):
        """The detector's events."""
        return self.detector.events


class ClosedLoop:
    """
    One flight: simulator + pilot + optional pitch law + environment + event detector.

    Parameters
    ----------
    sim : Simulator
        Reset to its initial point when the loop starts (``reset=True``).
    pilot : DirectLawPilot or FbwStickPilot or ProfilePilot
        Or any object with ``period`` [s] (None: every tick), ``done``, ``channels``,
        ``reset()``, ``command(sim, tick_steps)`` (the command path), ``act(loop, t, x, y)``
        and ``record()`` (values of its ``channels``).
    law : PitchLawLoop, optional
        A pitch law in the loop at its own rate (direct law when None).
    environment : callable, optional
        ``environment(t, sim, u)`` before every tick: may change the command ``u`` (8,
        ``state.U``) in place, return a replacement command (None keeps ``u``), or act on
        the simulator (wind, failures). An object with a ``reset(sim)`` method is reset
        with the loop; one with a ``measurements(t, x, y)`` method returning ``(x, y)``
        changes what the pitch law measures (sensor faults), not the simulator.
    detector : EventDetector, optional
        Built from V_R and the simulator's runway half width when None (``v_r`` needed).
    v_r : float, optional
        Rotation speed [m/s] for the default detector.
    tick_steps : int
        Physics steps per tick (one command held, one detector sample).
    record_every : int
        Physics steps between two recorded rows (a multiple of ``tick_steps``).
    stop_on : tuple of str
        Events that end the flight (e.g. ``('screen_35ft',)``).
    t_max : float
        Time limit [s].

    """

    def __init__(self, sim, pilot, law=None, environment=None, detector=None, v_r=None,
                 tick_steps=1, record_every=10, stop_on=(), t_max=90.0):
        self.sim = sim
        self.pilot = pilot
        self.law = law
        self.environment = environment
        if detector is None:
            if v_r is None:
                raise ValueError('ClosedLoop: give a detector or v_r [m/s]')
            detector = EventDetector(v_r, runway_half_width=sim.runway_half_width)
        self.detector = detector
        self.tick_steps = int(tick_steps)
        if self.tick_steps < 1:
            raise ValueError(f'tick_steps must be >= 1, got {tick_steps}')
        self.record_every = int(record_every)
        self.stop_on = tuple(stop_on)
        self.t_max = float(t_max)
        dt = sim.dt
        self.pilot_steps = (self.tick_steps if pilot.period is None
                            else steps_per(pilot.period, dt, 'pilot'))
        self.law_steps = None if law is None else steps_per(law.period, dt, 'pitch law')
        for what, n in (('pilot period', self.pilot_steps), ('law period', self.law_steps),
                        ('record_every', self.record_every)):
            if n is not None and (n < 1 or n % self.tick_steps):
                raise ValueError(f'{what} ({n} steps) must be a multiple of tick_steps '
                                 f'({self.tick_steps})')
        self.channels = tuple(CHANNELS) + tuple(c for c in pilot.channels if c not in CHANNELS)
        self._measure = getattr(environment, 'measurements', None)
        self._plan = self._record_plan()
        self._extra = tuple(c for c in pilot.channels if c not in CHANNELS)
        self.commander = None
        self.u = None
        self.n = 0

    # -------------------------------------------------------------- pieces of a tick
    def reset(self):
        """Reset the simulator, pilot, law, environment, detector and histories."""
        sim = self.sim
        sim.reset()
        self.pilot.reset()
        if self.law is not None:
            self.law.reset()
        if hasattr(self.environment, 'reset'):
            self.environment.reset(sim)
        self.detector.reset()
        self.commander = self.pilot.command(sim, self.tick_steps)
        self.u = None
        self.n = 0
        self.history = {k: [] for k in self.channels}

    def _record(self, t, x, lag, y, u):
        h = self.history
        law = (math.nan, 0.0) if self.law is None else self.law.record()
        for name, kind, i in self._plan:
            if kind == 'x':
                v = x[i]
            elif kind == 'y':
                v = y[i]
            elif kind == 't':
                v = t
            elif kind == 'lag':
                v = lag[i]
            elif kind == 'u':
                v = u[i]
            elif kind == 'law':
                v = law[i]
            else:
                v = getattr(self.pilot, 'theta_ref', math.nan)
            h[name].append(float(v))
        if self._extra:
            values = dict(zip(('phase', 'stick_pitch', 'stick_roll', 'pedal'),
                              self.pilot.record()))
            values.update({'throttle_l': u[U.THROTTLE_L], 'throttle_r': u[U.THROTTLE_R],
                           'brake': 0.5 * (u[U.BRAKE_L] + u[U.BRAKE_R]),
                           'delta_r': lag[L.DELTA_R]})
            for name in self._extra:
                v = values.get(name, math.nan)
                h[name].append(v if isinstance(v, str) else float(v))

    @staticmethod
    def _record_plan():
        """(channel, kind, index) of every channel of ``CHANNELS``."""
        special = {'t': ('t', 0), 'delta_e': ('lag', int(L.DELTA_E)),
                   'delta_e_cmd': ('u', int(U.DELTA_E)), 'theta_ref': ('ref', 0),
                   'theta_limit': ('law', 0), 'protection_active': ('law', 1)}
        plan = []
        for name in CHANNELS:
            key = name.upper()
            if name in special:
                kind, i = special[name]
            elif key in X.__members__:
                kind, i = 'x', int(X[key])
            else:
                kind, i = 'y', int(Y[key])
            plan.append((name, kind, i))
        return tuple(plan)

    def step(self):
        """
        One tick; return '' to go on, or why the flight ends.

        Returns
        -------
        str
            See :attr:`FlightOutcome.reason`.

        """
        sim = self.sim
        n = self.n
        t = sim.t
        x = sim.x_view
        y = sim.y_view
        self.detector.update(t, x, y)
        if n % self.pilot_steps == 0:
            self.pilot.act(self, t, x, y)
        if self.law is not None and n % self.law_steps == 0:
            if self._measure is None:
                self.law.tick(self, t, x, y)
            else:
                self.law.tick(self, t, *self._measure(t, x, y))
        if self.u is None or n % self.commander.every == 0:
            self.u = self.commander.command(t)
        u = self.u
        if self.environment is not None:
            changed = self.environment(t, sim, u)
            if changed is not None:
                u = changed
        if n % self.record_every == 0:
            self._record(t, x, sim.lag_view, y, u)
        if self.pilot.done:
            return 'done'
        for name in self.stop_on:
            if name in self.detector.events:
                return name
        if t >= self.t_max:
            return 'time limit'
        res = sim.step(u, n=self.tick_steps)
        self.n += self.tick_steps
        if res.terminated:
            return res.reason or 'terminated'
        return ''

    def run(self, reset=True):
        """
        Fly until the end; return a :class:`FlightOutcome`.

        The final state of a flight that ends by termination is also seen by the detector
        and recorded, so every state the simulator went through is counted.

        """
        if reset:
            self.reset()
        while True:
            reason = self.step()
            if reason:
                break
        if self.sim.terminated:
            sim = self.sim
            u = sim.u_view
            self.detector.update(sim.t, sim.x_view, sim.y_view)
            self._record(sim.t, sim.x_view, sim.lag_view, sim.y_view, u)
        history = {k: (v if k == 'phase' else np.asarray(v, dtype=float))
                   for k, v in self.history.items()}
        prot = None if self.law is None else self.law.protection_was_active
        return FlightOutcome(self.detector, history, reason, prot)


# ------------------------------------------------------------------------------ takeoff
@dataclass
class TakeoffResult:
    """Events (time [s], distance [m], speed [m/s]) and the recorded time histories."""

    events: dict
    summary: dict
    history: dict = field(repr=False)
    reason: str = ''


def run_takeoff(aircraft=None, rotation_rate=2.5 * DEG, target_pitch=8.0 * DEG, vr=None,
                dt=1e-3, t_max=90.0, record_every=10, pilot=PitchPilot(), sim=None, law=None,
                full_aft=False, environment=None, lateral=None, rotation_delay=0.0):
    """
    Fly the scripted takeoff and return a :class:`TakeoffResult`.

    Brake release at full thrust, stick neutral until V_R, then a rotation at
    ``rotation_rate`` towards ``target_pitch`` (the FCTM's "smooth continuous rotation at
    VR"); ends at 35 ft wheel height (the screen height), stopped on the runway (the
    detector's ``stop``: a rejected takeoff of the ``environment``) or at the time limit. A
    :class:`ClosedLoop` with a :class:`DirectLawPilot` (or :class:`FbwStickPilot` and a
    :class:`PitchLawLoop` with ``law``), one tick per physics step.

    Parameters
    ----------
    aircraft : Aircraft, optional
    rotation_rate : float
        Pitch-attitude reference rate during rotation [rad/s].
    target_pitch : float
        Attitude the reference ramps to [rad].
    vr : float, optional
        Rotation speed [m/s]; paper Eq. 15 from the aircraft data by default.
    dt : float
        Physics step [s].
    t_max : float
        Time limit [s].
    record_every : int
        Record one sample every this many physics steps.
    pilot : PitchPilot
        Gains of the direct-law pilot.
    sim : Simulator, optional
        Use this simulator (reset at rest) instead of building one.
    law : ground_sim.fcs.control_laws.PitchLaw, optional
        Fly by wire: the pilot moves the stick (:func:`fbw_stick`) and the law commands the
        elevator at its own rate (zero-order hold); direct law with :class:`PitchPilot`
        when None.
    full_aft : bool
        With ``law``: hold full aft stick from V_R (abusive rotation).
    environment : callable, optional
        See :class:`ClosedLoop`.
    lateral : ground_sim.pilots.profile.LateralGains, optional
        With ``law``: the pilot also keeps the centre line (:class:`FbwStickPilot`);
        ValueError without a law.
    rotation_delay : float
        The rotation starts this long after V_R [s].

    """
    from ground_sim.flight.start import rest_simulator
    from ground_sim.linear.cases import rotation_speed

    sim = sim or rest_simulator(aircraft, dt=dt)
    vr = rotation_speed(sim.aircraft) if vr is None else vr
    if law is None:
        if lateral is not None or full_aft:
            raise ValueError('run_takeoff: lateral and full_aft need a pitch law (law=...)')
        flyer = DirectLawPilot(vr, rotation_rate, target_pitch, pilot, rotation_delay)
        law_loop = None
    else:
        flyer = FbwStickPilot(vr, rotation_rate, target_pitch, full_aft, lateral,
                              sim.aircraft, rotation_delay)
        law_loop = PitchLawLoop(law)
    loop = ClosedLoop(sim, flyer, law=law_loop, environment=environment, v_r=vr,
                      tick_steps=1, record_every=record_every,
                      stop_on=('screen_35ft', 'stop'), t_max=t_max)
    out = loop.run()
    summary = flight_summary(
        out.detector, bool(out.protection_was_active),
        rotation_rate_deg_s=rotation_rate / DEG, target_pitch_deg=target_pitch / DEG,
        control='direct law' if law is None else 'fbw pitch law')
    reason = '' if out.reason == 'screen_35ft' else out.reason
    return TakeoffResult(dict(out.events), summary, out.history, reason)


# ------------------------------------------------------------------------------ profiles
@dataclass
class FlightResult:
    """
    An offline flight of a profile (:func:`fly`).

    Attributes
    ----------
    events : dict
        The takeoff events of :class:`ground_sim.flight.events.EventDetector`
        (``{'t_s', 'x_m', 'v_true_mps', 'v_cal_kt'}``).
    transitions : list of tuple
        ``(phase, t)`` in order.
    summary : dict
        :attr:`flight_summary` plus the profile's own figures (``profile_done``,
        ``final_phase``, ``v_r_kt``, ``abort_t_s``, ``stop_distance_from_abort_m``,
        ``stop_distance_from_release_m``, ``liftoff_heading_deg``,
        ``liftoff_lateral_offset_m``, ``height_reached_x_m``/``_t_s``,
        ``engine_failure_t_s``/``_v_cal_kt``, ``max_pedal``): SI, plus degrees and kt where
        named so.
    history : dict
        Channel -> array (``phase``: list), one row per pilot step.
    reason : str
        Why the flight ended (``done``, ``time limit`` or the simulator's reason).
    phases : dict
        The pilot's milestones (:attr:`ground_sim.pilots.scripted.ScriptedPilot.events`).
    flight_summary : dict
        :func:`ground_sim.flight.events.flight_summary` alone: the ``summary`` of
        ``ground-sim up --json`` and ``ground-sim fly --json``.

    """

    events: dict
    transitions: list
    summary: dict
    history: dict = field(repr=False)
    reason: str = ''
    phases: dict = field(default_factory=dict)
    flight_summary: dict = field(default_factory=dict)


def fly(profile, sim=None, mapping=None, rate_hz=50.0, t_max=150.0, loop_rate_hz=100.0,
        law_config=None, environment=None, stop_on=(), runway_length=None,
        runway_half_width=None):
    """
    Fly a profile offline through the simulator node's and the FBW node's pure logic.

    A :class:`ClosedLoop` with a :class:`ProfilePilot` (its Joy through the sim node's
    command mux) and, for a ``fbw`` profile, a :class:`PitchLawLoop` at the law's rate.

    Parameters
    ----------
    profile : Profile or str
        Profile or its name/path.
    sim : Simulator, optional
        Reset to rest first; a default simulator (1 ms step) when None.
    mapping : JoystickMapping, optional
        ``config/joystick.yaml`` when None.
    rate_hz : float
        Pilot rate [Hz] (a multiple of the loop tick).
    t_max : float
        Time limit [s].
    loop_rate_hz : float
        The sim node's loop rate [Hz]: one command held per tick, events sampled per tick.
    law_config : PitchLawConfig, optional
        ``config/control_laws.yaml`` when None.
    environment : callable, optional
        See :class:`ClosedLoop`.
    stop_on : tuple of str
        Detector events that end the flight besides the pilot's end (e.g. ``('stop',)``
        for a takeoff rejected by a scenario event).
    runway_length : float, optional
        Runway length [m] for the detector's runway exit.
    runway_half_width : float, optional
        Runway half width [m] for the detector's runway exit (default: the simulator's).

    Returns
    -------
    FlightResult

    """
    from ground_sim.fcs.control_laws import load_pitch_law_config
    from ground_sim.fcs.control_laws import PitchLaw
    from ground_sim.fcs.control_laws import TailGeometry
    from ground_sim.flight.start import rest_simulator
    from ground_sim.pilots.mapping import load_mapping
    from ground_sim.pilots.profile import load_profile

    if isinstance(profile, str):
        profile = load_profile(profile)
    sim = sim or rest_simulator()
    ac = sim.aircraft
    mapping = load_mapping() if mapping is None else mapping
    law_cfg = (load_pitch_law_config(aircraft=ac) if law_config is None else law_config)
    flyer = ProfilePilot(profile, ac, mapping, law_cfg.q_max, rate_hz=rate_hz)
    law = None
    if profile.control == 'fbw':
        law = PitchLawLoop(PitchLaw(law_cfg, TailGeometry.from_aircraft(ac)), mapping)
    tick = steps_per(1.0 / loop_rate_hz, sim.dt, 'loop_rate_hz')
    v_r = profile_rotation_speed(profile, ac)
    stop_speed = profile.abort.stop_speed_mps if profile.abort is not None else None
    det = EventDetector(v_r, runway_half_width=(sim.runway_half_width if runway_half_width is None
                                                else runway_half_width),
                        runway_length=runway_length,
                        **({} if stop_speed is None else {'stop_speed': stop_speed}))
    loop = ClosedLoop(sim, flyer, law=law, environment=environment, detector=det,
                      tick_steps=tick, record_every=steps_per(1.0 / rate_hz, sim.dt, 'pilot'),
                      stop_on=stop_on, t_max=t_max)
    out = loop.run()
    pilot = flyer.pilot
    common = flight_summary(det, bool(out.protection_was_active), profile=profile.name,
                            control=profile.control)
    summary = dict(common)
    summary.update(_profile_figures(pilot, det.events, out.history))
    return FlightResult(dict(det.events), list(pilot.transitions), summary, out.history,
                        out.reason, dict(pilot.events), common)


def _profile_figures(pilot, events, hist):
    """The profile's own figures of :attr:`FlightResult.summary`."""
    ph = pilot.events
    s = {'v_r_kt': pilot.v_r / KT, 'profile_done': pilot.done, 'final_phase': pilot.phase}
    if 'abort' in ph:
        s['abort_t_s'] = ph['abort']['t_s']
        if 'stop' in events:
            s['stop_distance_from_abort_m'] = events['stop']['x_m'] - ph['abort']['x_m']
            s['stop_distance_from_release_m'] = events['stop']['x_m'] - ph['release']['x_m']
    t = hist['t']
    if 'main_gear_liftoff' in events and len(t):
        i = min(int(np.searchsorted(t, events['main_gear_liftoff']['t_s'])), len(t) - 1)
        s['liftoff_heading_deg'] = float(hist['psi'][i] / DEG)
        s['liftoff_lateral_offset_m'] = float(hist['y_e'][i])
    if 'height_reached' in ph:
        s['height_reached_x_m'] = ph['height_reached']['x_m']
        s['height_reached_t_s'] = ph['height_reached']['t_s']
    if 'engine_failure' in ph:
        t_ef = ph['engine_failure']['t_s']
        s['engine_failure_t_s'] = t_ef
        s['engine_failure_v_cal_kt'] = ph['engine_failure']['v_cal_kt']
        after = t >= t_ef
        s['max_pedal'] = float(np.max(np.abs(hist['pedal'][after]), initial=0.0))
    return s
