"""
The environment of a scenario while it is flown: air, runway, failures and events.

:func:`scenario_aircraft` applies the scenario's aircraft overrides (mass, CG, thrust rating,
stabilizer) and :func:`pack_options` its airport (pressure altitude from the elevation and
QNH, ISA deviation); :class:`Environment` then runs beside the simulator. Before each step (or
chunk of steps) the harness calls :meth:`Environment.update`, which fires the events whose
trigger is met, sets the air mass on the simulator (mean wind with the logarithmic shear at
the CG height, turbulence advanced by the air distance flown, discrete gusts) and the engine
failures, and :meth:`Environment.command`, which applies the command-level faults and
actions (actuator jam / runaway / slow, brake failure, reject, set input, the RTO autobrake)
to the pilot's or the law's command. :meth:`Environment.measurements` corrupts the control law's
inputs (bias, freeze). Called as ``environment(t, sim, u)`` it is the closed loop's hook.
Everything is deterministic: the same scenario and seed give bit-identical time histories.

Frames: the runway frame is NED turned to the runway heading (``x_e`` along the runway);
a wind that blows from ``from_deg`` (true) moves the air towards ``from_deg + 180``; the
turbulence components are along the aircraft's heading (``u``), to its right (``v``) and
down (``w``).
"""

from dataclasses import replace
import math

import numpy as np

from ground_sim.aircraft import load_aircraft
from ground_sim.aircraft import with_cg_shift
from ground_sim.model.runway import ANTISKID
from ground_sim.model.wind import INTENSITY_W20
from ground_sim.model.wind import log_shear
from ground_sim.model.wind import one_minus_cosine
from ground_sim.model.wind import Turbulence
from ground_sim.state import INPUT_NAMES
from ground_sim.state import L
from ground_sim.state import U
from ground_sim.state import X
from ground_sim.state import Y
from ground_sim.units import DEG
from ground_sim.units import FT
from ground_sim.units import KT
from ground_sim.units import LBF

#: surface name -> (command index in U, lag index in L)
SURFACE_INDEX = {'elevator': (U.DELTA_E, L.DELTA_E), 'stabilizer': (U.DELTA_IH, L.DELTA_IH),
                 'aileron': (U.DELTA_A, L.DELTA_A), 'rudder': (U.DELTA_R, L.DELTA_R)}
#: a sensor fault's bias unit in the scenario file -> SI: theta [deg -> rad], q [deg/s ->
#: rad/s], h_gear [ft -> m]
SENSOR_SCALE = {'theta': DEG, 'q': DEG, 'h_gear': FT}
IDLE_LEVER = 0.05              # [-] a lever at or below this is at idle (autobrake, reject)
AUTOBRAKE_ARM_KT = 60.0        # [kt] RTO autobrake arms on the ground below this wheel speed
AUTOBRAKE_FIRE_KT = 90.0       # [kt] and fires above this when the levers go to idle


def pressure_altitude(elevation, qnh):
    """Pressure altitude [m] of a field at ``elevation`` [m] with QNH ``qnh`` [Pa]."""
    p_field = qnh * (1.0 - 2.25577e-5 * elevation) ** 5.25588
    return 44330.77 * (1.0 - (p_field / 101325.0) ** 0.190263)


def scenario_aircraft(scenario, aircraft=None):
    """
    The aircraft of a scenario: its file with the mass, CG, thrust and stabilizer overrides.

    ``aircraft`` replaces the scenario's file. Without a stabilizer override, a changed mass
    or CG gets the take-off stabilizer from the trim (:func:`ground_sim.linear.trim.
    takeoff_stabilizer`, what a crew's trim card gives).

    """
    o = scenario.aircraft
    ac = aircraft if aircraft is not None else load_aircraft(o.file or None)
    moved = o.mass_kg is not None or o.cg_mac_pct is not None
    if moved:
        cg = ac.geometry.cg_frac_mac if o.cg_mac_pct is None else o.cg_mac_pct / 100.0
        dx = (ac.geometry.cg_frac_mac - cg) * ac.geometry.cbar     # forward [m]
        ac = with_cg_shift(ac, dx, mass=o.mass_kg)
    if not o.nose_wheel_steering and ac.landing_gear is not None:
        g = ac.landing_gear
        ac = replace(ac, landing_gear=replace(g, nose=replace(g.nose, steer_limit=0.0)))
    if o.pedal_force_limit_lbf is not None:
        ac = pedal_limited(ac, o.pedal_force_limit_lbf * LBF)
    if o.thrust_rating != 1.0:
        ac = replace(ac, engines=replace(ac.engines, T0_each=ac.engines.T0_each
                                         * o.thrust_rating))
    if o.stabilizer_deg is not None:
        ac = replace(ac, actuators=replace(ac.actuators,
                                           stabilizer_takeoff=o.stabilizer_deg * DEG))
    elif moved and ac.landing_gear is not None:
        from ground_sim.linear.trim import takeoff_stabilizer
        ac = replace(ac, actuators=replace(ac.actuators,
                                           stabilizer_takeoff=takeoff_stabilizer(ac)))
    return ac


def pedal_rudder_limit(aircraft, force):
    """
    Rudder deflection [rad] that a pedal force ``force`` [N] reaches (``aircraft.pedals``).

    Raises
    ------
    ValueError
        When the aircraft file has no ``pedals`` data.

    """
    p = aircraft.pedals
    if p is None:
        raise ValueError(f'aircraft.pedals: a pedal-force limit needs the pedal data, but the '
                         f'aircraft file of {aircraft.name!r} leaves them out')
    return max(force - p.breakout_force, 0.0) / p.force_gradient


def pedal_limited(aircraft, force):
    """The aircraft with its rudder travel cut where the pedal force ``force`` [N] ends it."""
    lim = pedal_rudder_limit(aircraft, force)
    lo, hi = aircraft.actuators.rudder_limits
    if lim >= min(-lo, hi):
        return aircraft
    return replace(aircraft, actuators=replace(aircraft.actuators,
                                               rudder_limits=(max(lo, -lim), min(hi, lim))))


def pack_options(scenario):
    """Options of :func:`ground_sim.model.packing.pack` for the scenario's airport [SI]."""
    ap = scenario.airport
    return {'field_elevation': pressure_altitude(ap.elevation_ft * FT, ap.qnh_hpa * 100.0),
            'isa_deviation': ap.isa_deviation_c}


def runway_setting(scenario):
    """The scenario's runway as :meth:`Simulator.set_runway` takes it (surface, depth [m],
    slope [rad], antiskid efficiency [-])."""
    rw = scenario.runway
    return rw.surface, rw.depth_mm * 1e-3, math.atan(rw.slope_pct / 100.0), ANTISKID[rw.antiskid]


class _Fired:
    """An event that fired: when its trigger was met and when its action is due [s]."""

    def __init__(self, event, t_trigger, delay):
        self.event = event
        self.t_trigger = t_trigger
        self.t_due = t_trigger + delay
        self.applied = False
        self.state = {}


class Environment:
    """
    One scenario's environment beside one :class:`ground_sim.sim.Simulator`.

    Parameters
    ----------
    scenario : ground_sim.flight.scenario.Scenario
    span : float
        Wing span [m] (gust rates).

    Attributes
    ----------
    fired : dict
        Event name -> {'t_trigger_s', 't_action_s'} of the events that fired so far.
    wind : ndarray (3,)
        The air velocity set at the last update, runway NED [m/s].
    gust_rates : ndarray (3,)
        (p_g, q_g, r_g) set at the last update [rad/s].
    wind_direction : ndarray (3,)
        Unit vector [-] of the mean wind's motion in the runway frame.
    gust_directions : list
        Per gust its unit vector [-] (None: vertical).
    turbulence_model : ground_sim.model.wind.Turbulence or None
        The turbulence filters and noise (None: no turbulence).

    """

    def __init__(self, scenario, span):
        self.scenario = scenario
        self.span = float(span)
        w = scenario.wind
        self.wind_direction = self._air_direction(w.from_deg)
        # each gust's direction, fixed by the file (None: vertical)
        self.gust_directions = [None if g.vertical else self._air_direction(
            w.from_deg if g.from_deg is None else g.from_deg) for g in w.gusts]
        self.turbulence_model = None
        t = w.turbulence
        if t is not None and (t.w20_kt is not None or t.intensity != 'none'):
            w20 = t.w20_kt * KT if t.w20_kt is not None else INTENSITY_W20[t.intensity]
            self.turbulence_model = Turbulence(t.model, w20, span, seed=t.seed)
        self.reset()

    def _air_direction(self, from_deg):
        """Unit vector [-] of the air's motion in the runway frame for a wind from ``from_deg``."""
        rel = (from_deg - self.scenario.runway.heading_deg) * DEG
        return np.array([-math.cos(rel), -math.sin(rel), 0.0])   # towards from + 180 deg

    def reset(self, sim=None):
        """Back to the start: no event fired, calm filters; set the runway on ``sim``."""
        self.fired = {}
        self._pending = []
        self._t_last = None
        self._air_distance = 0.0
        self._gust_start = [None] * len(self.scenario.wind.gusts)
        self._autobrake = {'armed': False, 'fired': False}
        self._last_cmd = None
        self._spoiler = 0.0
        self.wind = np.zeros(3)
        self.gust_rates = np.zeros(3)
        self.turbulence = np.zeros(6)
        if self.turbulence_model is not None:
            self.turbulence_model.reset()
        if sim is not None:
            sim.set_runway(*runway_setting(self.scenario))
            sim.set_engine_failure(0.0, 0.0)
            sim.set_spoilers(0.0)
            self.update(sim)

    # ------------------------------------------------------------------ per step
    def update(self, sim):
        """Fire the events due at ``sim.t`` and set the air for the coming steps."""
        t = sim.t
        x = sim.x_view
        y = sim.y_view
        dt = 0.0 if self._t_last is None else t - self._t_last
        self._t_last = t
        self._triggers(t, x, y)
        for f in self._pending:
            if not f.applied and t >= f.t_due:
                self._apply(f, sim, t)
        self._air(sim, x, y, dt)

    def _value(self, kind, t, x, y):
        if kind == 'time_s':
            return t
        if kind == 'cas_kt':
            return y[Y.V_CAL] / KT
        if kind == 'ground_speed_kt':
            return y[Y.GROUND_SPEED] / KT
        if kind == 'height_ft':
            return y[Y.H_GEAR] / FT
        if kind == 'pitch_deg':
            return x[X.THETA] / DEG
        return x[X.X_E]    # distance_m

    def _triggers(self, t, x, y):
        delay_pilot = self.scenario.pilot.reaction_delay_s
        for ev in self.scenario.events:
            if ev.name in self.fired:
                continue
            tr = ev.trigger
            if tr.kind == 'after':
                src = self.fired.get(tr.event)
                met = src is not None and t >= src['t_action_s']
            else:
                met = self._value(tr.kind, t, x, y) >= tr.value
            if met:
                extra = delay_pilot if ev.action.kind == 'reject' else 0.0
                f = _Fired(ev, t, tr.delay_s + extra)
                self.fired[ev.name] = {'t_trigger_s': t, 't_action_s': f.t_due}
                self._pending.append(f)

    def _apply(self, f, sim, t):
        a = f.event.action
        f.applied = True
        if a.kind == 'engine_cut':
            right, left = sim.engine_failure
            if a.engine == 'right':
                right = a.thrust_loss
            else:
                left = a.thrust_loss
            sim.set_engine_failure(right=right, left=left)
        elif a.kind in ('actuator_jam', 'actuator_runaway', 'actuator_slow'):
            iu, il = SURFACE_INDEX[a.surface]
            f.state['position'] = float(sim.lag_view[il])
            f.state['t0'] = t

    def _air(self, sim, x, y, dt):
        w = self.scenario.wind
        h = max(y[Y.H_CG], 0.0)
        speed = w.speed_kt * KT
        if w.shear:
            speed = log_shear(h, speed, w.z0_ft * FT)
        wind = self.wind_direction * speed
        psi = x[X.PSI]
        cps, sps = math.cos(psi), math.sin(psi)
        ds = max(y[Y.V_TRUE], 0.0) * dt
        self._air_distance += ds
        rates = np.zeros(3)
        if self.turbulence_model is not None:
            g = self.turbulence_model.step(ds, h)
            self.turbulence = g.copy()
            wind = wind + np.array([g[0] * cps - g[1] * sps, g[0] * sps + g[1] * cps, g[2]])
            rates = g[3:6].copy()
        for i, gust in enumerate(w.gusts):
            if self._gust_start[i] is None and sim.t >= gust.start_s:
                self._gust_start[i] = self._air_distance
            if self._gust_start[i] is None:
                continue
            v = one_minus_cosine(self._air_distance - self._gust_start[i],
                                 gust.amplitude_kt * KT, gust.length_m, gust.shape)
            d = self.gust_directions[i]
            wind = wind + (np.array([0.0, 0.0, v]) if d is None else v * d)
        self.wind = wind
        self.gust_rates = rates
        sim.set_air(wind, rates)

    # ------------------------------------------------------------------ command and sensors
    def command(self, u, sim):
        """
        The command after the scenario's faults and actions, for the coming steps.

        ``u`` (8) the pilot's or the law's command (not modified); returns a new array.

        """
        out = np.array(u, dtype=float)
        t = sim.t
        y = sim.y_view
        for f in self._pending:
            if not f.applied:
                continue
            a = f.event.action
            if a.kind == 'actuator_jam':
                out[SURFACE_INDEX[a.surface][0]] = f.state['position']
            elif a.kind == 'actuator_runaway':
                iu = SURFACE_INDEX[a.surface][0]
                pos = f.state['position'] + a.rate_deg_s * DEG * (t - f.state['t0'])
                end = a.value_deg * DEG if a.value_deg is not None else None
                if end is not None:
                    pos = min(pos, end) if a.rate_deg_s > 0.0 else max(pos, end)
                out[iu] = pos
            elif a.kind == 'actuator_slow':
                iu = SURFACE_INDEX[a.surface][0]
                prev = f.state.get('cmd', f.state['position'])
                dt = t - f.state.get('t_cmd', f.state['t0'])
                step = abs(a.rate_deg_s) * DEG * dt
                out[iu] = min(max(out[iu], prev - step), prev + step)
                f.state['cmd'] = out[iu]
                f.state['t_cmd'] = t
            elif a.kind == 'engine_cut':
                rec = self.scenario.pilot.recognition_s
                if t < f.t_due + rec:   # recognition: pedals and wheel where they were
                    held = f.state.setdefault('held', (self._last_cmd if self._last_cmd
                                                       is not None else out).copy())
                    out[U.DELTA_R] = held[U.DELTA_R]
                    out[U.DELTA_A] = held[U.DELTA_A]
            elif a.kind == 'reject':
                if t >= f.t_due + a.reaction_s:
                    out[U.THROTTLE_L] = out[U.THROTTLE_R] = 0.0
                    out[U.DELTA_E] = 0.0
                    if a.spoilers:
                        self._deploy_spoilers(sim, t - f.t_due - a.reaction_s)
                if t >= f.t_due + a.reaction_s + a.transition_s:
                    out[U.BRAKE_L] = out[U.BRAKE_R] = 1.0
            elif a.kind == 'set_input':
                out[INPUT_NAMES.index(a.input)] = a.value
        out = self._rto_autobrake(out, y)
        for f in self._pending:     # a failed brake gives nothing, whoever asks for it
            if f.applied and f.event.action.kind == 'brake_failure':
                out[U.BRAKE_L if f.event.action.side == 'left' else U.BRAKE_R] = 0.0
        self._last_cmd = out.copy()
        return out

    def _deploy_spoilers(self, sim, elapsed):
        """Ground spoilers ``elapsed`` [s] after the lever moved: a linear deployment."""
        spl = sim.aircraft.spoilers
        if spl is None:
            return
        frac = 1.0 if spl.deploy_time <= 0.0 else min(max(elapsed / spl.deploy_time, 0.0), 1.0)
        if frac != self._spoiler:
            self._spoiler = frac
            sim.set_spoilers(frac)

    def _rto_autobrake(self, u, y):
        ab = self._autobrake
        wheel_kt = y[Y.GROUND_SPEED] / KT
        on_ground = y[Y.WOW_LEFT] > 0.0 or y[Y.WOW_RIGHT] > 0.0
        if not self.scenario.aircraft.autobrake_rto:
            return u
        if on_ground and wheel_kt < AUTOBRAKE_ARM_KT:
            ab['armed'] = True
        if (ab['armed'] and not ab['fired'] and on_ground and wheel_kt > AUTOBRAKE_FIRE_KT
                and u[U.THROTTLE_L] <= IDLE_LEVER and u[U.THROTTLE_R] <= IDLE_LEVER):
            ab['fired'] = True
        if ab['fired']:
            u[U.BRAKE_L] = u[U.BRAKE_R] = 1.0
        return u

    def measurements(self, t, x, y):
        """
        The control law's view of the state ``x`` and outputs ``y`` after the sensor faults.

        Returns ``(x, y)`` themselves when no sensor fault is active, else modified copies:
        ``theta`` [rad] and ``q`` [rad/s] in ``x``, ``h_gear`` [m] in ``y``.

        """
        active = [f for f in self._pending if f.applied
                  and f.event.action.kind in ('sensor_bias', 'sensor_freeze')]
        if not active:
            return x, y
        x = np.array(x, dtype=float)
        y = np.array(y, dtype=float)
        where = {'theta': (x, X.THETA), 'q': (x, X.Q), 'h_gear': (y, Y.H_GEAR)}
        for f in active:
            a = f.event.action
            arr, i = where[a.sensor]
            if a.kind == 'sensor_bias':
                arr[i] += a.bias * SENSOR_SCALE[a.sensor]
            else:
                arr[i] = f.state.setdefault('held', float(arr[i]))
        return x, y

    def __call__(self, t, sim, u):
        """
        The :class:`ground_sim.flight.harness.ClosedLoop` hook: update, then the command.

        ``t`` [s] is the simulator's time (``sim.t``); returns the command for the tick.

        """
        self.update(sim)
        return self.command(u, sim)
