"""
The batched compiled engine: N offline FBW takeoffs advanced together in one numba call.

Structure of arrays, one row per aircraft, ``numba.prange`` over the aircraft; each row runs
the loop of :func:`ground_sim.flight.harness.run_takeoff` with a pitch law (``law=``): at
every physics step (one tick per step)

1. the event detector (:class:`ground_sim.flight.events.EventDetector`: V_R, nose-wheel and
   main-gear lift-off, 35 ft, stop, tail strike, runway exit; max pitch and min tail
   clearance from V_R on, the other extremes) on the state the aircraft is in;
2. the FBW stick pilot (:class:`ground_sim.flight.harness.FbwStickPilot`: neutral until the
   calibrated airspeed reaches V_R, then :func:`ground_sim.pilots.scripted.fbw_stick`);
3. the pitch law (:meth:`ground_sim.fcs.control_laws.PitchLaw.step`: pitch-rate command,
   SAS, tail-strike protection, weight-on-wheels modes with debounce, anti-windup) at its
   own rate, on its inputs after the sensor faults, its elevator held between periods;
4. with a scenario (``environment=``) the :class:`ground_sim.flight.environment.Environment`
   update and command: the events (every trigger and action: engine cuts and the pilot's
   recognition time, actuator and sensor faults, brake failures, rejects with the RTO
   autobrake and spoilers, set inputs) and the air (wind, shear, turbulence, gusts);
5. the end tests (35 ft, stopped after a reject, time limit), then one RK4 step of the
   compiled kernel (:func:`ground_sim.model.equations_of_motion.model`, with the actuators,
   engines and gear) and the simulator's termination rules (non-finite state: the step is
   undone; runway excursion).

The same floating-point operations in the same order as the Python objects, so a batch row
equals the single-aircraft harness bit for bit (test_campaign_batch). One saving that keeps
that: the kernel evaluation at the end of a step (the outputs the next tick reads) is the
next step's first RK4 stage whenever the command did not change, and is then reused
(9 of 10 steps at a 100 Hz law and a 1 ms step).

:func:`law_step` and :func:`fbw_stick` are the compiled law and pilot on their own (the
law's configuration and state as float arrays, :data:`LAW_CONFIG` and :data:`LAW_STATE`),
tested step by step against the Python versions.
"""

import math

import numba
import numpy as np

from ground_sim.fcs.control_laws import WOW_THRESHOLD
from ground_sim.flight.environment import AUTOBRAKE_ARM_KT
from ground_sim.flight.environment import AUTOBRAKE_FIRE_KT
from ground_sim.flight.environment import IDLE_LEVER
from ground_sim.flight.environment import SENSOR_SCALE
from ground_sim.flight.environment import SURFACE_INDEX
from ground_sim.flight.events import MOVING_SPEED
from ground_sim.flight.events import STOP_SPEED
from ground_sim.flight.scenario import SENSORS
from ground_sim.model._jit import borrow
from ground_sim.model._jit import jit
from ground_sim.model.layout import P_FAIL_L
from ground_sim.model.layout import P_FAIL_R
from ground_sim.model.layout import P_GUST_P
from ground_sim.model.layout import P_GUST_Q
from ground_sim.model.layout import P_GUST_R
from ground_sim.model.layout import P_SPOILER
from ground_sim.model.layout import P_WIND_D
from ground_sim.model.layout import P_WIND_E
from ground_sim.model.layout import P_WIND_N
from ground_sim.model.wind import gust_shape
from ground_sim.model.wind import log_shear
from ground_sim.model.wind import low_altitude_scales
from ground_sim.model.wind import N_STATE as N_TURB_STATE
from ground_sim.model.wind import turbulence_step
from ground_sim.pilots.mapping import surface_deflection
from ground_sim.pilots.scripted import fbw_stick as scripted_fbw_stick
from ground_sim.pilots.scripted import lateral_demand
from ground_sim.pilots.scripted import lateral_gains
from ground_sim.pilots.scripted import lateral_rates
from ground_sim.model.equations_of_motion import model_work
from ground_sim.model.equations_of_motion import N_OUT
from ground_sim.model.equations_of_motion import N_XS
from ground_sim.model.equations_of_motion import rk4_advance
from ground_sim.state import INPUT_NAMES
from ground_sim.state import N_U
from ground_sim.state import N_X
from ground_sim.state import U
from ground_sim.state import X
from ground_sim.state import Y
from ground_sim.units import DEG
from ground_sim.units import FT
from ground_sim.units import KT

#: fields of the law configuration array (PitchLawConfig and TailGeometry), in order
LAW_CONFIG = ('q_max', 'k_ff', 'k_q', 'k_i', 'elevator_trim', 'elevator_min', 'elevator_max',
              'sas_enabled', 'protection_enabled', 'margin', 't_anticipation',
              'protection_off_height', 'wow_debounce', 'dt', 'x_tail', 'z_tail', 'x_main',
              'z_axle_full_extension', 'tire_radius', 'tire_stiffness')
#: fields of the law state array
LAW_STATE = ('integrator', 'mode', 'pending', 'pending_time', 'has_last', 'elevator', 'q_cmd',
             'q_cmd_pilot', 'theta_limit', 'protection_active', 'saturated')
#: the law's outputs of a step (the fields of LawOutputs), ``mode`` 0/1/2 (MODES order)
LAW_OUT = ('elevator', 'q_cmd', 'q_cmd_pilot', 'mode', 'theta_limit', 'protection_active',
           'integrator', 'saturated')
#: events of a batch row, in EventDetector's order (each: t [s], x_e [m], v_true [m/s],
#: v_cal [kt], and the pitch attitude theta [rad] at the event)
EVENTS = ('v_r', 'nose_wheel_liftoff', 'main_gear_liftoff', 'screen_35ft', 'stop',
          'tail_strike', 'runway_exit')
#: running extremes of a batch row (EventDetector.extremes; NaN = None before V_R)
EXTREMES = ('max_pitch', 'min_tail_clearance', 'max_abs_y_e', 'max_abs_psi', 'max_abs_phi',
            'max_ground_speed', 'max_h_gear')
#: end reason codes
REASONS = ('', 'screen_35ft', 'time limit', 'non-finite state', 'runway excursion', 'stop')
#: channels recorded every ``record_every`` steps (harness names)
RECORD = ('t', 'x_e', 'theta', 'q', 'v_cal', 'h_gear', 'tail_clearance', 'delta_e_cmd')

#: the environment of a row (:func:`env_array`): wind, shear, turbulence, the number of
#: events and the pilot's recognition time [s], the gusts, the noise row, the RTO autobrake
#: (1: armed by the aircraft), the ground spoilers' deployment time [s] (NaN: no spoilers
#: data); then :data:`MAX_GUSTS` gusts and :data:`MAX_EVENTS` events
ENV = ('active', 'wind_mps', 'shear', 'z0_m', 'dir_n', 'dir_e', 'dir_d', 'turbulence',
       'w20_mps', 'span_m') + tuple(f'tau_{a}{k}' for a in 'uvw' for k in range(3)) \
    + tuple(f'weight_{a}{k}' for a in 'uvw' for k in range(3)) \
    + ('events', 'recognition_s', 'gusts', 'noise_row', 'autobrake', 'spoiler_deploy_s')
MAX_GUSTS = 4
#: fields of each gust after :data:`ENV`
GUST = ('start_s', 'length_m', 'amplitude_mps', 'ramp', 'vertical', 'dir_n', 'dir_e', 'dir_d')
MAX_EVENTS = 8
#: fields of each event after the gusts: the trigger (index in :data:`TRIGGER_KINDS`), its
#: value (the scenario's unit: s, kt, kt, ft, deg, m), the source event (trigger ``after``),
#: the delay [s] (a reject's includes the pilot's reaction delay); the action (index in
#: :data:`EVENT_ACTIONS`), its target, amount and two more parameters:
#:
#: ================= =================== ==================== ============ ==============
#: action            target              amount               p4           p5
#: ================= =================== ==================== ============ ==============
#: engine_cut        1 left, 0 right     thrust lost [-]
#: actuator_*        ``state.U`` index   rate [rad/s] (slow:  ``state.L``  runaway end
#:                                       its magnitude)       index        [rad] or NaN
#: sensor_*          :data:`SENSOR_NAMES` bias [rad, rad/s, m]
#: brake_failure     ``state.U`` index
#: reject                                reaction [s]         transition   spoilers (1/0)
#:                                                            [s]
#: set_input         ``state.U`` index   value [SI]
#: ================= =================== ==================== ============ ==============
EVENT = ('trigger', 'value', 'source', 'delay_s', 'action', 'target', 'amount', 'p4', 'p5')
TRIGGER_KINDS = ('time_s', 'cas_kt', 'ground_speed_kt', 'height_ft', 'pitch_deg', 'distance_m',
                 'after')
T_AFTER = TRIGGER_KINDS.index('after')
#: the scenario actions the batch engine flies: all of them
EVENT_ACTIONS = ('engine_cut', 'sensor_bias', 'sensor_freeze', 'actuator_jam',
                 'actuator_runaway', 'actuator_slow', 'brake_failure', 'reject', 'set_input')
(A_CUT, A_BIAS, A_FREEZE, A_JAM, A_RUNAWAY, A_SLOW, A_BRAKE, A_REJECT, A_SET) = range(
    len(EVENT_ACTIONS))
#: the law inputs a sensor fault acts on (the scenario's names)
SENSOR_NAMES = SENSORS
N_ENV = len(ENV) + MAX_GUSTS * len(GUST) + MAX_EVENTS * len(EVENT)
(E_ON, E_WIND, E_SHEAR, E_Z0, E_DIR, _, _, E_TURB, E_W20, E_SPAN) = range(10)
E_TAU = 10
E_WEIGHT = 19
E_NEV, E_REC, E_NGUST, E_NOISE, E_AUTOBRAKE, E_SPL = range(28, 34)
E_GUST = len(ENV)
E_EVENT = E_GUST + MAX_GUSTS * len(GUST)
(V_TRIG, V_VALUE, V_SRC, V_DELAY, V_ACTION, V_TARGET, V_AMOUNT, V_P4, V_P5) = range(
    len(EVENT))
#: the environment's running state: t_last (NaN: none yet), air distance [m], events fired
#: so far, the noise row, gust starts [m of air distance] (NaN: not yet), turbulence filters
#: and gusts (model.wind.turbulence_step), the aileron and rudder commands at the start of
#: the step [rad] (NaN at the first), the RTO autobrake armed and fired, the ground
#: spoilers' fraction set [-], the indices of the events in firing order
#: (:data:`MAX_EVENTS` slots, the first ``ES_NFIRED`` used); then per event
#: :data:`EVENT_STATE`
ES_TLAST, ES_DIST, ES_NFIRED, ES_NOISE = range(4)
ES_GUST = 4
ES_Z = ES_GUST + MAX_GUSTS
ES_OUT = ES_Z + N_TURB_STATE
ES_PREV = ES_OUT + 6
ES_AB_ARMED, ES_AB_FIRED, ES_SPOILER = ES_PREV + 2, ES_PREV + 3, ES_PREV + 4
ES_ORDER = ES_PREV + 5
ES_EVENT = ES_ORDER + MAX_EVENTS
#: an event's state: fired, the time its action is due [s], applied, the sensor value it
#: holds (sensor_freeze; NaN: none yet), the aileron and rudder held during the pilot's
#: recognition (engine_cut; NaN: none yet), an actuator fault's surface position and time
#: when applied [rad, s], and its last command and time (slow; NaN: none yet)
EVENT_STATE = ('fired', 't_due', 'applied', 'held', 'held_a', 'held_r', 'position', 't0',
               'cmd', 't_cmd')
(F_FIRED, F_DUE, F_APPLIED, F_HELD, F_HELD_A, F_HELD_R, F_POS, F_T0, F_CMD,
 F_TCMD) = range(len(EVENT_STATE))
N_ENV_STATE = ES_EVENT + MAX_EVENTS * len(EVENT_STATE)

#: the lateral pilot of a row (:func:`ground_sim.pilots.scripted.lateral_demand`'s gains,
#: then the aileron and rudder limits [rad]); ``on`` 0: no wheel and pedals
LATERAL = ('on', 'k_psi', 'k_r', 'k_i', 'k_y', 'k_vy', 'psi_lim', 'k_phi', 'k_p', 'a_lo',
           'a_hi', 'r_lo', 'r_hi')

_LC = {n: i for i, n in enumerate(LAW_CONFIG)}
_LS = {n: i for i, n in enumerate(LAW_STATE)}
(C_QMAX, C_KFF, C_KQ, C_KI, C_TRIM, C_EMIN, C_EMAX, C_SAS, C_PROT, C_MARGIN, C_TANT, C_POFF,
 C_DEB, C_DT, C_XT, C_ZT, C_XM, C_ZA, C_RT, C_KT) = range(len(LAW_CONFIG))
(S_INT, S_MODE, S_PEND, S_PTIME, S_HAS, S_EL, S_QC, S_QP, S_TL, S_PROT, S_SAT) = range(
    len(LAW_STATE))
_Q, _THETA, _X_E, _Y_E, _PSI, _PHI = int(X.Q), int(X.THETA), int(X.X_E), int(X.Y_E), \
    int(X.PSI), int(X.PHI)
_V_TRUE, _V_CAL, _GS = int(Y.V_TRUE), int(Y.V_CAL), int(Y.GROUND_SPEED)
_H_CG = int(Y.H_CG)
_L_NOSE, _L_LEFT, _L_RIGHT = int(Y.LOAD_NOSE), int(Y.LOAD_LEFT), int(Y.LOAD_RIGHT)
_S_LEFT, _S_RIGHT = int(Y.STROKE_LEFT), int(Y.STROKE_RIGHT)
_W_NOSE, _W_LEFT, _W_RIGHT = int(Y.WOW_NOSE), int(Y.WOW_LEFT), int(Y.WOW_RIGHT)
_H_GEAR, _TAIL = int(Y.H_GEAR), int(Y.TAIL_CLEARANCE)
_DE, _DA, _DR = int(U.DELTA_E), int(U.DELTA_A), int(U.DELTA_R)
_BL, _BR, _TL, _TR = int(U.BRAKE_L), int(U.BRAKE_R), int(U.THROTTLE_L), int(U.THROTTLE_R)
# environment.IDLE_LEVER [-], AUTOBRAKE_ARM_KT, AUTOBRAKE_FIRE_KT [kt]
_IDLE, _AB_ARM_KT, _AB_FIRE_KT = IDLE_LEVER, AUTOBRAKE_ARM_KT, AUTOBRAKE_FIRE_KT
_P, _R = int(X.P), int(X.R)
_WOW = WOW_THRESHOLD
_STOP, _MOVING = STOP_SPEED, MOVING_SPEED       # [m/s]

_njit = jit


# ------------------------------------------------------------------------------ pilot, law
_lateral_demand = _njit(lateral_demand)
_surface_deflection = _njit(surface_deflection)


_lateral_rates = _njit(lateral_rates)


@_njit
def _lateral(t, xs, u, lat, lst):
    """FbwStickPilot's wheel and pedals (``lst``: prev t (NaN: none), prev y_e, vy, trim)."""
    dt = _lateral_rates(t, xs[_Y_E], lst)
    roll, yaw, lst[3] = _lateral_demand(xs[_Y_E], lst[2], xs[_PSI], xs[_R], xs[_PHI], xs[_P],
                                        lst[3], dt, lat[1], lat[2], lat[3], lat[4], lat[5],
                                        lat[6], lat[7], lat[8])
    u[_DA] = _surface_deflection(roll, lat[10], lat[9])
    u[_DR] = _surface_deflection(yaw, lat[11], lat[12])


#: :func:`ground_sim.pilots.scripted.fbw_stick`, compiled: stick [-1, 1]
fbw_stick = _njit(scripted_fbw_stick)


@_njit
def law_reset(s):
    """:meth:`PitchLaw.reset` on the state array ``s`` (:data:`LAW_STATE`)."""
    s[:] = 0.0
    s[S_PEND] = -1.0


@_njit
def law_step(c, s, stick, q, theta, wow_nose, wow_main, main_stroke, main_load, h_gear, out):
    """
    :meth:`ground_sim.fcs.control_laws.PitchLaw.step`, compiled.

    Parameters
    ----------
    c : ndarray
        :data:`LAW_CONFIG` [SI, rad; flags 0/1; ``dt`` = 1 / rate_hz s].
    s : ndarray
        :data:`LAW_STATE`, updated in place.
    stick : float
        [-1, 1], aft positive.
    q, theta : float
        [rad/s, rad].
    wow_nose, wow_main : bool
    main_stroke, main_load, h_gear : float
        [m, N, m].
    out : ndarray
        Gets :data:`LAW_OUT`.

    """
    if not (math.isfinite(q) and math.isfinite(theta) and math.isfinite(main_stroke)
            and math.isfinite(h_gear) and math.isfinite(main_load)):
        if s[S_HAS] == 0.0:
            trim = min(max(c[C_TRIM], c[C_EMIN]), c[C_EMAX])
            s[S_HAS] = 1.0
            s[S_EL] = trim
            s[S_QC] = 0.0
            s[S_QP] = 0.0
            s[S_TL] = math.nan
            s[S_PROT] = 0.0
            s[S_SAT] = 0.0
        _law_out(s, out)
        return
    if not math.isfinite(stick):
        stick = 0.0
    stick = min(max(stick, -1.0), 1.0)
    # mode logic with debounce (PitchLaw._update_mode)
    raw_mode = 0.0 if wow_nose else (1.0 if wow_main else 2.0)
    if raw_mode == s[S_MODE]:
        s[S_PEND] = -1.0
    else:
        if raw_mode != s[S_PEND]:
            s[S_PEND] = raw_mode
            s[S_PTIME] = 0.0
        s[S_PTIME] += c[C_DT]
        if s[S_PTIME] >= c[C_DEB] - 1e-12:
            s[S_MODE] = raw_mode
            s[S_PEND] = -1.0
    q_pilot = stick * c[C_QMAX]
    defl = max(main_load, 0.0) / c[C_KT]
    z_contact = c[C_ZA] - main_stroke + c[C_RT] - defl
    theta_limit = math.atan2(z_contact - c[C_ZT] + max(h_gear, 0.0), c[C_XM] - c[C_XT]) \
        - c[C_MARGIN]
    q_cmd = q_pilot
    protect = False
    if c[C_PROT] != 0.0 and h_gear < c[C_POFF]:
        q_allowed = (theta_limit - theta) / c[C_TANT]
        if q_cmd > q_allowed:
            q_cmd = q_allowed
            protect = True
    sas = c[C_SAS] != 0.0
    err = q_cmd - q if sas else 0.0
    raw = -(c[C_KFF] * q_cmd + c[C_KQ] * err + c[C_KI] * s[S_INT]) + c[C_TRIM]
    if not sas:
        raw = -(c[C_KFF] + c[C_KQ]) * q_cmd + c[C_TRIM]
    elevator = min(max(raw, c[C_EMIN]), c[C_EMAX])
    saturated = elevator != raw
    integrate = sas and s[S_MODE] != 0.0
    if integrate and not (saturated and (raw - elevator) * (-err) > 0.0):
        s[S_INT] += err * c[C_DT]
    if s[S_MODE] == 0.0:
        s[S_INT] = 0.0
    s[S_HAS] = 1.0
    s[S_EL] = elevator
    s[S_QC] = q_cmd
    s[S_QP] = q_pilot
    s[S_TL] = theta_limit
    s[S_PROT] = 1.0 if protect else 0.0
    s[S_SAT] = 1.0 if saturated else 0.0
    _law_out(s, out)


@_njit
def _law_out(s, out):
    out[0] = s[S_EL]
    out[1] = s[S_QC]
    out[2] = s[S_QP]
    out[3] = s[S_MODE]
    out[4] = s[S_TL]
    out[5] = s[S_PROT]
    out[6] = s[S_INT]
    out[7] = s[S_SAT]


def law_config_array(config, geometry):
    """:data:`LAW_CONFIG` array of a PitchLawConfig and a TailGeometry."""
    values = {f: float(getattr(config, f)) for f in LAW_CONFIG[:13]}
    values['dt'] = 1.0 / config.rate_hz
    for f in LAW_CONFIG[14:]:
        values[f] = float(getattr(geometry, f))
    return np.array([values[f] for f in LAW_CONFIG])


# ------------------------------------------------------------------------------ detector
@_njit
def _mark(ev, k, t, xs, y):
    ev[k, 0] = t
    ev[k, 1] = xs[_X_E]
    ev[k, 2] = y[_V_TRUE]
    ev[k, 3] = y[_V_CAL] / KT
    ev[k, 4] = xs[_THETA]


@_njit
def _detect(t, xs, y, v_r, half_width, screen, ev, ex, flags):
    """EventDetector.update (runway length None); flags: [after_vr, armed]."""
    if flags[0] == 0.0 and y[_V_CAL] >= v_r:
        flags[0] = 1.0
        _mark(ev, 0, t, xs, y)
    if flags[0] != 0.0:
        if math.isnan(ev[2, 0]):
            if math.isnan(ev[1, 0]) and y[_L_NOSE] <= 0.0:
                _mark(ev, 1, t, xs, y)
            if not math.isnan(ev[1, 0]) and y[_L_LEFT] <= 0.0 and y[_L_RIGHT] <= 0.0:
                _mark(ev, 2, t, xs, y)
        if math.isnan(ev[3, 0]) and not math.isnan(ev[2, 0]) and y[_H_GEAR] >= screen:
            _mark(ev, 3, t, xs, y)
        theta = xs[_THETA]
        if math.isnan(ex[0]) or theta > ex[0]:
            ex[0] = theta
        tail = y[_TAIL]
        if math.isnan(ex[1]) or tail < ex[1]:
            ex[1] = tail
    gs = y[_GS]
    loaded = y[_L_NOSE] > 0.0 or y[_L_LEFT] > 0.0 or y[_L_RIGHT] > 0.0
    if gs >= _MOVING:
        flags[1] = 1.0
    elif flags[1] != 0.0 and gs < _STOP and math.isnan(ev[4, 0]) and loaded:
        _mark(ev, 4, t, xs, y)
    if math.isnan(ev[5, 0]) and y[_TAIL] <= 0.0:
        _mark(ev, 5, t, xs, y)
    ye = abs(xs[_Y_E])
    if math.isnan(ev[6, 0]) and loaded and ye > half_width:
        _mark(ev, 6, t, xs, y)
    if ye > ex[2]:
        ex[2] = ye
    v = abs(xs[_PSI])
    if v > ex[3]:
        ex[3] = v
    v = abs(xs[_PHI])
    if v > ex[4]:
        ex[4] = v
    if gs > ex[5]:
        ex[5] = gs
    if y[_H_GEAR] > ex[6]:
        ex[6] = y[_H_GEAR]


# ------------------------------------------------------------------------------ environment
_log_shear = _njit(log_shear)
_low_altitude_scales = _njit(low_altitude_scales)


_gust_shape = _njit(gust_shape)


@_njit
def _env_update(t, xs, y, P, ep, es, xi):
    """
    :meth:`ground_sim.flight.environment.Environment.update`, compiled: the events
    (:func:`_env_events`), the mean wind with its shear, Dryden/von Karman turbulence
    (``xi``: this row's noise, 4 per update) and the discrete gusts, written into ``P`` like
    :meth:`Simulator.set_air`. Returns True when ``P`` changed (the air or a failure): the
    next RK4 step then evaluates its first stage again.

    """
    if math.isnan(es[ES_TLAST]):
        dt = 0.0
    else:
        dt = t - es[ES_TLAST]
    es[ES_TLAST] = t
    cut = _env_events(t, xs, y, P, ep, es)
    # the air (Environment._air)
    h = max(y[_H_CG], 0.0)
    speed = ep[E_WIND]
    if ep[E_SHEAR] != 0.0:
        speed = _log_shear(h, speed, ep[E_Z0])
    wn = ep[E_DIR] * speed
    we = ep[E_DIR + 1] * speed
    wd = ep[E_DIR + 2] * speed
    psi = xs[_PSI]
    cps = math.cos(psi)
    sps = math.sin(psi)
    ds = max(y[_V_TRUE], 0.0) * dt
    es[ES_DIST] += ds
    gp = 0.0
    gq = 0.0
    gr = 0.0
    if ep[E_TURB] != 0.0:
        su, sv, sw, lu, lv, lw = _low_altitude_scales(h, ep[E_W20])
        row = int(es[ES_NOISE])
        es[ES_NOISE] += 1.0
        g = es[ES_OUT:ES_OUT + 6]
        turbulence_step(es[ES_Z:ES_Z + N_TURB_STATE], g,
                        ep[E_TAU:E_TAU + 9].reshape((3, 3)),
                        ep[E_WEIGHT:E_WEIGHT + 9].reshape((3, 3)), ds, su, sv, sw, lu, lv, lw,
                        ep[E_SPAN], xi[row])
        wn = wn + (g[0] * cps - g[1] * sps)
        we = we + (g[0] * sps + g[1] * cps)
        wd = wd + g[2]
        gp = g[3]
        gq = g[4]
        gr = g[5]
    for i in range(int(ep[E_NGUST])):
        o = E_GUST + i * len(GUST)
        if math.isnan(es[ES_GUST + i]) and t >= ep[o]:
            es[ES_GUST + i] = es[ES_DIST]
        if math.isnan(es[ES_GUST + i]):
            continue
        v = _gust_shape(es[ES_DIST] - es[ES_GUST + i], ep[o + 2], ep[o + 1], ep[o + 3] != 0.0)
        if ep[o + 4] != 0.0:
            wn = wn + 0.0
            we = we + 0.0
            wd = wd + v
        else:
            wn = wn + v * ep[o + 5]
            we = we + v * ep[o + 6]
            wd = wd + v * ep[o + 7]
    changed = (cut or P[P_WIND_N] != wn or P[P_WIND_E] != we or P[P_WIND_D] != wd
               or P[P_GUST_P] != gp or P[P_GUST_Q] != gq or P[P_GUST_R] != gr)
    P[P_WIND_N] = wn
    P[P_WIND_E] = we
    P[P_WIND_D] = wd
    P[P_GUST_P] = gp
    P[P_GUST_Q] = gq
    P[P_GUST_R] = gr
    return changed


@_njit
def _trigger_value(kind, t, xs, y):
    """Environment._value: the quantity of a trigger kind (scenario units: s, kt, ft, deg, m)."""
    if kind == 0:
        return t
    if kind == 1:
        return y[_V_CAL] / KT
    if kind == 2:
        return y[_GS] / KT
    if kind == 3:
        return y[_H_GEAR] / FT
    if kind == 4:
        return xs[_THETA] / DEG
    return xs[_X_E]


@_njit
def _env_events(t, xs, y, P, ep, es):
    """
    Environment._triggers then _apply: fire the events whose trigger is met (in the file's
    order, each once) and apply the actions due (in firing order). Returns True when an
    engine cut changed ``P``.

    """
    n_ev = int(ep[E_NEV])
    for k in range(n_ev):
        v = E_EVENT + k * len(EVENT)
        f = ES_EVENT + k * len(EVENT_STATE)
        if es[f + F_FIRED] != 0.0:
            continue
        kind = int(ep[v + V_TRIG])
        if kind == T_AFTER:     # the source's action is due
            g = ES_EVENT + int(ep[v + V_SRC]) * len(EVENT_STATE)
            met = es[g + F_FIRED] != 0.0 and t >= es[g + F_DUE]
        else:
            met = _trigger_value(kind, t, xs, y) >= ep[v + V_VALUE]
        if met:
            es[f + F_FIRED] = 1.0
            es[f + F_DUE] = t + ep[v + V_DELAY]
            es[ES_ORDER + int(es[ES_NFIRED])] = k
            es[ES_NFIRED] += 1.0
    cut = False
    for r in range(int(es[ES_NFIRED])):
        k = int(es[ES_ORDER + r])
        f = ES_EVENT + k * len(EVENT_STATE)
        if es[f + F_APPLIED] != 0.0 or t < es[f + F_DUE]:
            continue
        es[f + F_APPLIED] = 1.0
        v = E_EVENT + k * len(EVENT)
        a = int(ep[v + V_ACTION])
        if a == A_CUT:
            cut = True
            if ep[v + V_TARGET] != 0.0:
                P[P_FAIL_L] = ep[v + V_AMOUNT]
            else:
                P[P_FAIL_R] = ep[v + V_AMOUNT]
        elif a == A_JAM or a == A_RUNAWAY or a == A_SLOW:
            es[f + F_POS] = xs[N_X + int(ep[v + V_P4])]
            es[f + F_T0] = t
    return cut


@_njit
def _spoilers(elapsed, P, ep, es):
    """Environment._deploy_spoilers: a linear deployment ``elapsed`` [s] after the levers."""
    deploy = ep[E_SPL]
    if math.isnan(deploy):      # no spoilers data
        return False
    frac = 1.0 if deploy <= 0.0 else min(max(elapsed / deploy, 0.0), 1.0)
    if frac != es[ES_SPOILER]:
        es[ES_SPOILER] = frac
        P[P_SPOILER] = frac
        return True
    return False


@_njit
def _env_command(t, ur, u, y, P, ep, es):
    """
    Environment.command: ``u`` = the pilot's and the law's command ``ur`` after the actions
    applied (in firing order): actuator jam, runaway and slow; the wheel and pedals held
    during the pilot's recognition time after an engine cut (the command of the step before,
    ``es[ES_PREV:]``; at the first step this one); a reject (levers to idle, elevator
    neutral, spoilers, then full braking); set inputs; then the RTO autobrake and failed
    brakes. Returns True when ``P`` changed (the spoilers).

    """
    for j in range(N_U):
        u[j] = ur[j]
    changed = False
    for r in range(int(es[ES_NFIRED])):
        k = int(es[ES_ORDER + r])
        f = ES_EVENT + k * len(EVENT_STATE)
        if es[f + F_APPLIED] == 0.0:
            continue
        v = E_EVENT + k * len(EVENT)
        a = int(ep[v + V_ACTION])
        iu = int(ep[v + V_TARGET])
        if a == A_JAM:
            u[iu] = es[f + F_POS]
        elif a == A_RUNAWAY:
            pos = es[f + F_POS] + ep[v + V_AMOUNT] * (t - es[f + F_T0])
            end = ep[v + V_P5]
            if not math.isnan(end):
                pos = min(pos, end) if ep[v + V_AMOUNT] > 0.0 else max(pos, end)
            u[iu] = pos
        elif a == A_SLOW:
            prev = es[f + F_POS] if math.isnan(es[f + F_CMD]) else es[f + F_CMD]
            dt = t - (es[f + F_T0] if math.isnan(es[f + F_TCMD]) else es[f + F_TCMD])
            step = ep[v + V_AMOUNT] * dt
            u[iu] = min(max(u[iu], prev - step), prev + step)
            es[f + F_CMD] = u[iu]
            es[f + F_TCMD] = t
        elif a == A_CUT:
            if t < es[f + F_DUE] + ep[E_REC]:
                if math.isnan(es[f + F_HELD_A]):
                    first = math.isnan(es[ES_PREV])     # no step before: this command
                    es[f + F_HELD_A] = u[_DA] if first else es[ES_PREV]
                    es[f + F_HELD_R] = u[_DR] if first else es[ES_PREV + 1]
                u[_DR] = es[f + F_HELD_R]
                u[_DA] = es[f + F_HELD_A]
        elif a == A_REJECT:
            reaction = ep[v + V_AMOUNT]
            if t >= es[f + F_DUE] + reaction:
                u[_TL] = 0.0
                u[_TR] = 0.0
                u[_DE] = 0.0
                if ep[v + V_P5] != 0.0 and _spoilers(t - es[f + F_DUE] - reaction, P, ep,
                                                     es):
                    changed = True
            if t >= es[f + F_DUE] + reaction + ep[v + V_P4]:
                u[_BL] = 1.0
                u[_BR] = 1.0
        elif a == A_SET:
            u[iu] = ep[v + V_AMOUNT]
    if ep[E_AUTOBRAKE] != 0.0:      # Environment._rto_autobrake
        wheel_kt = y[_GS] / KT
        on_ground = y[_W_LEFT] > 0.0 or y[_W_RIGHT] > 0.0
        if on_ground and wheel_kt < _AB_ARM_KT:
            es[ES_AB_ARMED] = 1.0
        if (es[ES_AB_ARMED] != 0.0 and es[ES_AB_FIRED] == 0.0 and on_ground
                and wheel_kt > _AB_FIRE_KT and u[_TL] <= _IDLE and u[_TR] <= _IDLE):
            es[ES_AB_FIRED] = 1.0
        if es[ES_AB_FIRED] != 0.0:
            u[_BL] = 1.0
            u[_BR] = 1.0
    for r in range(int(es[ES_NFIRED])):     # a failed brake gives nothing, whoever asks
        k = int(es[ES_ORDER + r])
        v = E_EVENT + k * len(EVENT)
        if es[ES_EVENT + k * len(EVENT_STATE) + F_APPLIED] != 0.0 and \
                ep[v + V_ACTION] == A_BRAKE:
            u[int(ep[v + V_TARGET])] = 0.0
    return changed


@_njit
def _measure(xs, y, ep, es, out):
    """
    Environment.measurements: the law's theta [rad], q [rad/s] and h_gear [m] into ``out``
    after the sensor faults applied (in firing order; a freeze holds the value it reads first).

    """
    out[0] = xs[_THETA]
    out[1] = xs[_Q]
    out[2] = y[_H_GEAR]
    for r in range(int(es[ES_NFIRED])):
        k = int(es[ES_ORDER + r])
        f = ES_EVENT + k * len(EVENT_STATE)
        if es[f + F_APPLIED] == 0.0:
            continue
        v = E_EVENT + k * len(EVENT)
        action = ep[v + V_ACTION]
        j = int(ep[v + V_TARGET])
        if action == A_BIAS:
            out[j] += ep[v + V_AMOUNT]
        elif action == A_FREEZE:
            if math.isnan(es[f + F_HELD]):
                es[f + F_HELD] = out[j]
            out[j] = es[f + F_HELD]


# ------------------------------------------------------------------------------ the loop
#: a row's loop state (``fly_batch``'s ``st``): the first RK4 stage and the command it was
#: evaluated at, the law's state and outputs, the detector's flags, the lateral pilot's
#: state, then rotating, k1_valid, protection, n, n_rec, the step it was forked at (-1)
#: and the time the pilot saw V_R (NaN: not yet)
ST_K1 = 0
ST_UE = ST_K1 + N_XS
ST_LS = ST_UE + N_U
ST_LO = ST_LS + len(LAW_STATE)
ST_FLAGS = ST_LO + len(LAW_OUT)
ST_LAT = ST_FLAGS + 2
ST_SC = ST_LAT + 4
ST_UR = ST_SC + 7
N_ST = ST_UR + N_U
#: a row's work array (:func:`_run`): RK4 stages k2..k4, scratch, the state before the
#: step, the body-to-NED matrix, forces and moments, the law's measured inputs
N_RUN_WORK = 5 * N_XS + 18


@_njit
def _record(row, t, xs, y, u):
    """One row of :data:`RECORD` (the harness's channels of the same names)."""
    row[0] = t
    row[1] = xs[_X_E]
    row[2] = xs[_THETA]
    row[3] = xs[_Q]
    row[4] = y[_V_CAL]
    row[5] = y[_H_GEAR]
    row[6] = y[_TAIL]
    row[7] = u[_DE]


@_njit
def _same(a, b):
    """Element-wise equal, NaN equal to NaN."""
    for j in range(a.shape[0]):
        if a[j] != b[j] and not (math.isnan(a[j]) and math.isnan(b[j])):
            return False
    return True


@_njit
def _copy_row(i, j, n_rec, xs, y, wr, u, P, ev, ex, rec, es, st):
    """Row ``j`` takes row ``i``'s flight (its own law state and outputs stay)."""
    xs[j, :] = xs[i, :]
    y[j, :] = y[i, :]
    wr[j, :, :] = wr[i, :, :]
    u[j, :] = u[i, :]
    P[j, :] = P[i, :]
    ev[j, :, :] = ev[i, :, :]
    ex[j, :] = ex[i, :]
    rec[j, :n_rec, :] = rec[i, :n_rec, :]
    es[j, :] = es[i, :]
    st[j, :ST_LS] = st[i, :ST_LS]
    st[j, ST_FLAGS:] = st[i, ST_FLAGS:]


@_njit
def _run(i, K, resume, xs_a, y_a, wr_a, u_a, P_a, G_a, khb_a, kval_a, atab_a, dcl_a, dcm_a,
         pilot_a, lc_a, dt, t_max, law_steps, screen, ev_a, ex_a, status_a, rec_a,
         record_every, ep_a, es_a, xi_a, lat_a, st_a, work):
    """
    Fly row ``i`` of :func:`fly_batch` to its end (``resume``: from its forked state).

    With ``K`` > 1 rows ``i+1 .. i+K-1`` are the same flight with other laws: their laws run
    in lockstep on row ``i``'s samples while their law's state and output equal row ``i``'s
    (the flights are then the same, bit for bit); at the first law step where one differs,
    that row takes a copy of row ``i``'s flight at that point (forked, resumed later by
    :func:`_fly_batch`); the rows never forked take row ``i``'s end.

    """
    n_ls = len(LAW_STATE)
    n_lo = len(LAW_OUT)
    # borrowed views: no reference counting in the loop (ground_sim.model._jit.borrow); the
    # caller holds ``work`` (:data:`N_RUN_WORK` floats) and every array argument
    wk = borrow(work)
    k2, k3, k4 = wk[0:N_XS], wk[N_XS:2 * N_XS], wk[2 * N_XS:3 * N_XS]
    tmp, before = wk[3 * N_XS:4 * N_XS], wk[4 * N_XS:5 * N_XS]
    c = wk[5 * N_XS:5 * N_XS + 9].reshape((3, 3))
    fm = wk[5 * N_XS + 9:5 * N_XS + 15]
    meas = wk[5 * N_XS + 15:5 * N_XS + 18]
    xs, y, wr, u, P, G = borrow(xs_a[i]), borrow(y_a[i]), borrow(wr_a[i]), borrow(u_a[i]), \
        borrow(P_a[i]), borrow(G_a[i])
    khb, kval, atab, dcl, dcm = borrow(khb_a[i]), borrow(kval_a[i]), borrow(atab_a[i]), \
        borrow(dcl_a[i]), borrow(dcm_a[i])
    pilot, lc, ev, ex, rec = borrow(pilot_a[i]), borrow(lc_a[i]), borrow(ev_a[i]), \
        borrow(ex_a[i]), borrow(rec_a[i])
    ep, es, lat, st = borrow(ep_a[i]), borrow(es_a[i]), borrow(lat_a[i]), borrow(st_a[i])
    xi = borrow(xi_a[int(ep[E_NOISE])])     # the turbulence noise of its seed
    status = status_a[i]
    k1 = st[ST_K1:ST_K1 + N_XS]
    u_eval = st[ST_UE:ST_UE + N_U]
    ls = st[ST_LS:ST_LS + n_ls]
    lo = st[ST_LO:ST_LO + n_lo]
    flags = st[ST_FLAGS:ST_FLAGS + 2]
    lst = st[ST_LAT:ST_LAT + 4]
    sc = st[ST_SC:ST_SC + 7]
    ur = st[ST_UR:ST_UR + N_U]      # the pilot's and the law's command (u: after the actions)
    env = ep[E_ON] != 0.0
    v_r, rate, target, full_aft, half_width = pilot[0], pilot[1], pilot[2], pilot[3], pilot[4]
    delay = pilot[5]
    q_max = lc[C_QMAX]
    if resume:
        rotating, k1_valid, protection = sc[0] != 0.0, sc[1] != 0.0, sc[2] != 0.0
        n, n_rec = int(sc[3]), int(sc[4])
    else:
        law_reset(ls)
        for k in range(1, K):
            law_reset(st_a[i + k, ST_LS:ST_LS + n_ls])
        flags[:] = 0.0
        lst[:] = 0.0
        lst[0] = math.nan
        for j in range(N_U):
            ur[j] = u[j]
        if env:     # Environment.reset(sim): its first update, at the rest state
            _env_update(0.0, xs, y, P, ep, es, xi)
        rotating = False
        k1_valid = False
        protection = False
        n = 0
        n_rec = 0
        sc[6] = math.nan
    shared = K > 1
    skip = resume
    reason = 0
    while True:
        t = 0.0 + n * dt
        if not skip:
            # the command of the step before (Environment._last_cmd; none at the first)
            es[ES_PREV] = u[_DA] if n > 0 else math.nan
            es[ES_PREV + 1] = u[_DR] if n > 0 else math.nan
            _detect(t, xs, y, v_r, half_width, screen, ev, ex, flags)
            # the FBW stick pilot (FbwStickPilot.act)
            if math.isnan(sc[6]) and y[_V_CAL] >= v_r:
                sc[6] = t
            if not rotating and not math.isnan(sc[6]) and t >= sc[6] + delay:
                rotating = True
            stick = fbw_stick(xs[_THETA], rate, target, q_max, full_aft != 0.0) if rotating \
                else 0.0
            if lat[0] != 0.0:
                _lateral(t, xs, ur, lat, lst)
            if n % law_steps == 0:
                main_load = 0.5 * (y[_L_LEFT] + y[_L_RIGHT])
                wow_n = y[_W_NOSE] > _WOW
                wow_m = y[_W_LEFT] > _WOW or y[_W_RIGHT] > _WOW
                stroke = 0.5 * (y[_S_LEFT] + y[_S_RIGHT])
                if env:
                    _measure(xs, y, ep, es, meas)
                else:
                    meas[0] = xs[_THETA]
                    meas[1] = xs[_Q]
                    meas[2] = y[_H_GEAR]
                law_step(lc, ls, stick, meas[1], meas[0], wow_n, wow_m, stroke, main_load,
                         meas[2], lo)
                if shared:
                    shared = False
                    sc[0] = 1.0 if rotating else 0.0
                    sc[1] = 1.0 if k1_valid else 0.0
                    sc[2] = 1.0 if protection else 0.0
                    sc[3], sc[4] = float(n), float(n_rec)
                    for k in range(1, K):
                        j = i + k
                        sk = st_a[j]
                        if sk[ST_SC + 5] >= 0.0:
                            continue            # forked earlier
                        law_step(lc_a[j], sk[ST_LS:ST_LS + n_ls], stick, meas[1], meas[0],
                                 wow_n, wow_m, stroke, main_load, meas[2],
                                 sk[ST_LO:ST_LO + n_lo])
                        if _same(sk[ST_LS:ST_LO + n_lo], st[ST_LS:ST_LO + n_lo]):
                            shared = True       # still the same flight
                            continue
                        # fork: from here row j on its own, with its law's command
                        _copy_row(i, j, n_rec, xs_a, y_a, wr_a, u_a, P_a, ev_a, ex_a, rec_a,
                                  es_a, st_a)
                        sk[ST_UR + _DE] = sk[ST_LO]
                        if sk[ST_LO + 5] != 0.0:
                            sk[ST_SC + 2] = 1.0
                        sk[ST_SC + 5] = float(n)
                ur[_DE] = lo[0]
                if lo[5] != 0.0:
                    protection = True
        skip = False
        if env:
            if _env_update(t, xs, y, P, ep, es, xi):
                k1_valid = False
            if _env_command(t, ur, u, y, P, ep, es):
                k1_valid = False
        else:
            for j in range(N_U):
                u[j] = ur[j]
        if record_every > 0 and n % record_every == 0 and n_rec < rec.shape[0]:
            _record(rec[n_rec], t, xs, y, u)
            n_rec += 1
        if not math.isnan(ev[3, 0]):
            reason = 1
            break
        if not math.isnan(ev[4, 0]):
            reason = 5      # stopped (a rejected takeoff)
            break
        if t >= t_max:
            reason = 2
            break
        # one RK4 step (rk4_steps with n = 1), the first stage reused when u is unchanged
        for j in range(N_XS):
            before[j] = xs[j]
        same = k1_valid
        if same:
            for j in range(N_U):
                if u[j] != u_eval[j]:
                    same = False
                    break
        if not same:
            model_work(xs, u, P, G, khb, kval, atab, dcl, dcm, k1, y, wr, c, fm, True)
        if not rk4_advance(xs, u, dt, P, G, khb, kval, atab, dcl, dcm, k1, k2, k3, k4, tmp, y,
                           wr, c, fm):
            for j in range(N_XS):
                xs[j] = before[j]
            for j in range(N_OUT):
                y[j] = 0.0
            wr[:, :] = 0.0
            model_work(xs, u, P, G, khb, kval, atab, dcl, dcm, k1, y, wr, c, fm, True)
            k1_valid = False
            reason = 3
            break
        model_work(xs, u, P, G, khb, kval, atab, dcl, dcm, k1, y, wr, c, fm, True)
        for j in range(N_U):
            u_eval[j] = u[j]
        k1_valid = True
        n += 1
        if abs(xs[_Y_E]) > half_width:
            reason = 4
            break
    if reason == 3 or reason == 4:  # terminated: the harness detects and records the end too
        _detect(0.0 + n * dt, xs, y, v_r, half_width, screen, ev, ex, flags)
        if record_every > 0 and n_rec < rec.shape[0]:
            _record(rec[n_rec], 0.0 + n * dt, xs, y, u)
            n_rec += 1
    status[0] = reason
    status[1] = n
    status[2] = 1.0 if protection else 0.0
    status[3] = n_rec
    for k in range(1, K):   # the variants never forked flew this very flight
        if st_a[i + k, ST_SC + 5] < 0.0:
            _copy_row(i, i + k, n_rec, xs_a, y_a, wr_a, u_a, P_a, ev_a, ex_a, rec_a, es_a,
                      st_a)
            status_a[i + k, :] = status[:]


@numba.njit(cache=True, nogil=True, parallel=True)
def _fly_batch(first, size, xs, y, wr, u, P, G, khb, kval, atab, dcl, dcm, pilot, lc, dt,
               t_max, law_steps, screen, ev, ex, status, rec, record_every, ep, es, xi, lat,
               st):
    for g in numba.prange(first.shape[0]):
        i = first[g]
        work = np.empty(N_RUN_WORK)     # held here while _run borrows it
        _run(i, size[g], False, xs, y, wr, u, P, G, khb, kval, atab, dcl, dcm, pilot, lc, dt,
             t_max, law_steps, screen, ev, ex, status, rec, record_every, ep, es, xi, lat, st,
             work)
        for k in range(1, size[g]):
            if st[i + k, ST_SC + 5] >= 0.0:
                _run(i + k, 1, True, xs, y, wr, u, P, G, khb, kval, atab, dcl, dcm, pilot, lc,
                     dt, t_max, law_steps, screen, ev, ex, status, rec, record_every, ep, es,
                     xi, lat, st, work)


# ------------------------------------------------------------------------------ Python side
class BatchResult:
    """
    What :func:`fly_batch` returns (arrays over the N aircraft).

    Attributes
    ----------
    events : ndarray, shape (N, 7, 5)
        :data:`EVENTS` x (t [s], x_e [m], v_true [m/s], v_cal [kt], theta [rad]); NaN when
        it did not happen.
    extremes : ndarray, shape (N, 7)
        :data:`EXTREMES` [rad, m, m, rad, rad, m/s, m]; the first two NaN before V_R.
    reason : list of str
        :data:`REASONS` (``screen_35ft``, ``time limit``, ...).
    steps : ndarray of int, shape (N,)
        Physics steps flown.
    protection_was_active : ndarray of bool, shape (N,)
    xs, y : ndarray
        Final integrated states (N, 18) and outputs (N, N_Y).
    record : ndarray, shape (N, rows, len(RECORD))
        Channels :data:`RECORD` every ``record_every`` steps (NaN past the end).
    wall_s : float
        Wall time of the compiled call [s].
    row_flown_steps : ndarray of int, shape (N,)
        Physics steps each row integrated itself: all of a group's first row, a forked row's
        steps after its fork, none for a row that never forked (its group's first flew it).
    flown_steps : int
        ``row_flown_steps.sum()``: the steps actually integrated (``steps.sum()`` less what
        ``share`` groups flew once for several rows).
    forked_at : ndarray, shape (N,)
        The step where a shared row forked from its group's first row (NaN: the first row,
        not shared, or never forked).

    """

    def __init__(self, **kw):
        self.__dict__.update(kw)

    def event_dict(self, i):
        """Row ``i``'s events as EventDetector.events (``{'t_s', 'x_m', ...}``)."""
        out = {}
        for k, name in enumerate(EVENTS):
            e = self.events[i, k]
            if not math.isnan(e[0]):
                out[name] = {'t_s': float(e[0]), 'x_m': float(e[1]),
                             'v_true_mps': float(e[2]), 'v_cal_kt': float(e[3])}
        return out


_BUILD_CACHE = {}


def environment_problems(scenario):
    """
    What of a scenario's environment the batch engine cannot fly: ``(key path, why)`` pairs.

    The batch engine flies the wind (mean, shear, turbulence, up to :data:`MAX_GUSTS`
    discrete gusts), the runway condition, the airport and up to :data:`MAX_EVENTS` events
    of every action (:data:`EVENT_ACTIONS`: engine cuts with the pilot's recognition time,
    actuator jams, runaways and slow actuators, sensor biases and freezes of the law's
    inputs, brake failures, rejects with the RTO autobrake and spoilers, set inputs) on every
    trigger (a quantity, a delay, ``after`` another event). The pilot is the FBW stick pilot
    of :func:`ground_sim.flight.harness.run_takeoff`, not the scenario's profile (a campaign
    on a direct-law profile needs ``engine: harness``).

    """
    w = scenario.wind
    if len(w.gusts) > MAX_GUSTS:
        yield 'scenario.wind.gusts', f'the batch engine flies at most {MAX_GUSTS} gusts'
    if len(scenario.events) > MAX_EVENTS:
        yield 'scenario.events', f'the batch engine flies at most {MAX_EVENTS} events'
    for i, ev in enumerate(scenario.events):
        if ev.action.kind not in EVENT_ACTIONS:
            yield f'scenario.events[{i}].action.kind', (
                f'{ev.action.kind!r}: the batch engine flies {", ".join(EVENT_ACTIONS)}')


def env_array(scenario, span):
    """
    A scenario's environment for the batch engine: (:data:`ENV` array, turbulence or None).

    The numbers are those of :class:`ground_sim.flight.environment.Environment` (its air
    directions, W20 and filters). ``span`` [m] the wing span (gust rates).

    Raises
    ------
    ValueError
        The scenario has what :func:`environment_problems` lists.

    """
    from ground_sim.flight.environment import Environment
    problems = list(environment_problems(scenario))
    if problems:
        raise ValueError('; '.join(f'{k}: {m}' for k, m in problems))
    env = Environment(scenario, span)
    w = scenario.wind
    ep = np.zeros(N_ENV)
    ep[E_ON] = 1.0
    ep[E_WIND] = w.speed_kt * KT
    ep[E_SHEAR] = 1.0 if w.shear else 0.0
    ep[E_Z0] = w.z0_ft * FT
    ep[E_DIR:E_DIR + 3] = env.wind_direction
    turb = env.turbulence_model
    if turb is not None:
        ep[E_TURB] = 1.0
        ep[E_W20] = turb.w20
        ep[E_SPAN] = turb.span
        ep[E_TAU:E_TAU + 9] = turb.taus.ravel()
        ep[E_WEIGHT:E_WEIGHT + 9] = turb.weights.ravel()
    names = [ev.name for ev in scenario.events]
    ep[E_NEV] = len(scenario.events)
    ep[E_REC] = scenario.pilot.recognition_s
    for k, ev in enumerate(scenario.events):
        tr, a = ev.trigger, ev.action
        v = E_EVENT + k * len(EVENT)
        ep[v + V_TRIG] = TRIGGER_KINDS.index(tr.kind)
        ep[v + V_VALUE] = tr.value
        ep[v + V_SRC] = names.index(tr.event) if tr.kind == 'after' else -1.0
        # Environment._triggers: a reject waits for the pilot's reaction delay too
        ep[v + V_DELAY] = tr.delay_s + (scenario.pilot.reaction_delay_s if a.kind == 'reject'
                                        else 0.0)
        ep[v + V_ACTION] = EVENT_ACTIONS.index(a.kind)
        ep[v + V_P5] = math.nan
        if a.kind == 'engine_cut':
            ep[v + V_TARGET] = 1.0 if a.engine == 'left' else 0.0
            ep[v + V_AMOUNT] = a.thrust_loss
        elif a.kind in ('sensor_bias', 'sensor_freeze'):
            j = SENSOR_NAMES.index(a.sensor)
            ep[v + V_TARGET] = j
            ep[v + V_AMOUNT] = (a.bias * SENSOR_SCALE[a.sensor] if a.kind == 'sensor_bias'
                                else 0.0)
        elif a.kind.startswith('actuator_'):
            iu, il = SURFACE_INDEX[a.surface]
            ep[v + V_TARGET], ep[v + V_P4] = int(iu), int(il)
            # the rate as Environment.command multiplies it: rate_deg_s * DEG (slow: |rate|)
            ep[v + V_AMOUNT] = (abs(a.rate_deg_s) if a.kind == 'actuator_slow'
                                else a.rate_deg_s) * DEG
            if a.kind == 'actuator_runaway' and a.value_deg is not None:
                ep[v + V_P5] = a.value_deg * DEG
        elif a.kind == 'brake_failure':
            ep[v + V_TARGET] = int(U.BRAKE_L if a.side == 'left' else U.BRAKE_R)
        elif a.kind == 'reject':
            ep[v + V_AMOUNT], ep[v + V_P4] = a.reaction_s, a.transition_s
            ep[v + V_P5] = 1.0 if a.spoilers else 0.0
        else:       # set_input
            ep[v + V_TARGET] = INPUT_NAMES.index(a.input)
            ep[v + V_AMOUNT] = a.value
    ep[E_AUTOBRAKE] = 1.0 if scenario.aircraft.autobrake_rto else 0.0
    ep[E_SPL] = math.nan        # set by fly_batch from the aircraft (spoilers data)
    ep[E_NGUST] = len(w.gusts)
    for i, (g, d) in enumerate(zip(w.gusts, env.gust_directions)):
        o = E_GUST + i * len(GUST)
        ep[o:o + 5] = (g.start_s, g.length_m, g.amplitude_kt * KT,
                       1.0 if g.shape == 'ramp' else 0.0, 1.0 if d is None else 0.0)
        if d is not None:
            ep[o + 5:o + 8] = d
    return ep, turb


def _start(aircraft, dt, options=None):
    """(xs, y, wr, args, u) of a rest simulator of ``aircraft`` (cached per object)."""
    from ground_sim.flight.harness import takeoff_command
    from ground_sim.flight.start import rest_simulator
    options = options or {}
    key = (id(aircraft), dt, tuple(sorted(options.items())))
    hit = _BUILD_CACHE.get(key)
    if hit is not None and hit[0] is aircraft:
        return hit[1]
    sim = rest_simulator(aircraft, dt=dt, **options)
    sim.reset()
    built = (sim._xs.copy(), sim._y.copy(), sim._wr.copy(), sim.md.args,
             takeoff_command(sim.aircraft), sim.runway_half_width)
    if len(_BUILD_CACHE) > 256:
        _BUILD_CACHE.clear()
    _BUILD_CACHE[key] = (aircraft, built)
    return built


def fly_batch(aircraft, rotation_rate, target_pitch, law_config, vr=None, full_aft=False,
              dt=1e-3, t_max=90.0, record_every=0, threads=None, environment=None,
              lateral=None, share=None, rotation_delay=0.0):
    """
    Fly N offline FBW takeoffs at once (:func:`run_takeoff` with ``law=`` for each).

    Parameters
    ----------
    aircraft : Aircraft or sequence of N Aircraft
        One aircraft for all, or one per row (same data layout: one aircraft file).
    rotation_rate, target_pitch : float or array_like (N,)
        Pilot technique [rad/s, rad].
    law_config : PitchLawConfig or sequence of N
        The law of each row (protection and SAS switches, gains).
    vr : float or array_like (N,), optional
        Rotation speed [m/s] (calibrated airspeed); ``speeds.VR`` of the aircraft when None.
    full_aft : bool or array_like (N,)
        Full aft stick from V_R.
    dt : float
        Physics step [s].
    t_max : float
        Time limit [s].
    record_every : int
        Record :data:`RECORD` every this many steps (0: none).
    threads : int, optional
        numba threads for the call (default: numba's).
    environment : Scenario or sequence of N (None entries: calm), optional
        Fly each row in its scenario's environment, as :func:`run_takeoff` with
        ``environment=Environment(scenario, span)`` and the simulator packed with the
        scenario's airport (:func:`ground_sim.flight.environment.pack_options`): its runway,
        wind, shear, turbulence, gusts and events (every action: engine cuts, actuator and
        sensor faults, brake failures, rejects, set inputs; :func:`environment_problems`
        lists what it cannot fly). A row ends at 35 ft, stopped (after a reject), at
        ``t_max``, on a non-finite state or off the runway's side (:data:`REASONS`). The
        aircraft stays the ``aircraft`` argument.
    lateral : LateralGains or sequence of N (None entries: none), optional
        The pilot's wheel and pedals (:class:`ground_sim.flight.harness.FbwStickPilot`
        ``lateral``).
    rotation_delay : float or array_like (N,)
        The rotation starts this long after V_R [s].
    share : sequence of int, optional
        Group sizes (summing to N) of consecutive rows that are the same flight with other
        laws (a campaign run's law variants: the same aircraft, technique, environment and
        full-stick rate): each group flies once while all its laws agree, bit for bit, and
        forks where they first differ (the rows equal flying each alone; ValueError when
        the rows of a group differ in anything but the law).

    Returns
    -------
    BatchResult

    """
    import time
    from ground_sim.fcs.control_laws import TailGeometry
    from ground_sim.flight.events import SCREEN_HEIGHT
    from ground_sim.linear.cases import rotation_speed
    n = None
    from ground_sim.flight.environment import pack_options
    from ground_sim.flight.environment import runway_setting
    from ground_sim.sim import pack_runway
    for v in (aircraft, rotation_rate, target_pitch, law_config, vr, full_aft, environment,
              lateral, rotation_delay):
        if isinstance(v, (list, tuple, np.ndarray)):
            n = len(v) if n is None else n
            if len(v) != n:
                raise ValueError(f'fly_batch: sequences of different lengths ({n}, {len(v)})')
    n = 1 if n is None else n
    if n < 1:
        raise ValueError('fly_batch: need at least one aircraft')

    def each(v):
        return list(v) if isinstance(v, (list, tuple, np.ndarray)) else [v] * n
    acs, rates, targets, laws = each(aircraft), each(rotation_rate), each(target_pitch), \
        each(law_config)
    vrs, fulls, scs, lats = each(vr), each(full_aft), each(environment), each(lateral)
    delays = each(rotation_delay)
    starts = [_start(a, dt, None if sc is None else pack_options(sc)) for a, sc in zip(acs, scs)]
    xs = np.array([s[0] for s in starts])
    y = np.array([s[1] for s in starts])
    wr = np.array([s[2] for s in starts])
    if not all(s[3][k].shape == starts[0][3][k].shape for s in starts
               for k in range(len(starts[0][3]))):
        raise ValueError('fly_batch: the aircraft of a batch must share one data layout '
                         '(the same aircraft file)')
    args = [np.ascontiguousarray(np.array([s[3][k] for s in starts]))
            for k in range(len(starts[0][3]))]
    u = np.array([s[4] for s in starts])
    geo = {}
    lc = np.empty((n, len(LAW_CONFIG)))
    pilot = np.empty((n, 6))
    for i in range(n):
        g = geo.get(id(acs[i]))
        if g is None:
            g = geo[id(acs[i])] = TailGeometry.from_aircraft(acs[i])
        lc[i] = law_config_array(laws[i], g)
        v_r = rotation_speed(acs[i]) if vrs[i] is None else float(vrs[i])
        pilot[i] = (v_r, float(rates[i]), float(targets[i]), float(bool(fulls[i])),
                    starts[i][5], float(delays[i]))
    rates_hz = {float(c.rate_hz) for c in laws}
    if len(rates_hz) != 1:
        raise ValueError(f'fly_batch: one law rate for the batch, got {sorted(rates_hz)} Hz')
    from ground_sim.flight.harness import steps_per
    law_steps = steps_per(1.0 / rates_hz.pop(), dt, 'pitch law')
    ev = np.full((n, len(EVENTS), 5), math.nan)
    ex = np.full((n, len(EXTREMES)), math.nan)
    ex[:, 2:6] = 0.0
    ex[:, 6] = -math.inf
    status = np.zeros((n, 4))
    rows = int(t_max / dt) // record_every + 2 if record_every > 0 else 1
    rec = np.full((n, rows, len(RECORD)), math.nan)
    lat = np.zeros((n, len(LATERAL)))
    for i, g in enumerate(lats):
        if g is not None and g.enabled:
            act = acs[i].actuators
            lat[i] = (1.0,) + lateral_gains(g) + tuple(act.aileron_limits) \
                + tuple(act.rudder_limits)
    ep = np.zeros((n, N_ENV))
    es = np.zeros((n, N_ENV_STATE))
    es[:, ES_TLAST] = math.nan
    es[:, ES_GUST:ES_GUST + MAX_GUSTS] = math.nan
    for k in range(MAX_EVENTS):
        f = ES_EVENT + k * len(EVENT_STATE)
        es[:, f + F_HELD:f + F_HELD_R + 1] = math.nan
        es[:, f + F_CMD:f + F_TCMD + 1] = math.nan
    turbs = [None] * n
    for i, sc in enumerate(scs):
        if sc is not None:
            ep[i], turbs[i] = env_array(sc, acs[i].geometry.b)
            spl = acs[i].spoilers
            if spl is not None:
                ep[i, E_SPL] = spl.deploy_time
            pack_runway(args[0][i], *runway_setting(sc))
    # the turbulence noise of each seed, drawn as its Turbulence draws it (4 per update;
    # the numbers depend on the seed only, so the rows of one seed share them)
    n_noise = int(t_max / dt) + 3 if any(t is not None for t in turbs) else 1
    seeds = {}
    for i, turb in enumerate(turbs):
        if turb is not None:
            ep[i, E_NOISE] = seeds.setdefault(repr(turb.seed), len(seeds))
    xi = np.zeros((max(len(seeds), 1), n_noise, 4))
    done = set()
    for i, turb in enumerate(turbs):
        k = int(ep[i, E_NOISE])
        if turb is not None and k not in done:
            turb.reset()
            xi[k] = turb.rng.standard_normal((n_noise, 4))
            done.add(k)
    sizes = np.ones(n, dtype=np.int64) if share is None else np.asarray(share, dtype=np.int64)
    if sizes.ndim != 1 or np.any(sizes < 1) or int(sizes.sum()) != n:
        raise ValueError(f'fly_batch: share must be group sizes >= 1 summing to {n}')
    first = np.concatenate(([0], np.cumsum(sizes)[:-1])).astype(np.int64)
    for i, k in zip(first, sizes):
        for j in range(i + 1, i + k):
            differ = [name for name, a in (('state', xs), ('aircraft', args[0]),
                                           ('gear', args[1]), ('pilot', pilot), ('command', u),
                                           ('environment', ep), ('lateral pilot', lat))
                      if not np.array_equal(a[i], a[j], equal_nan=True)]
            if lc[i, C_QMAX] != lc[j, C_QMAX]:
                differ.append('law q_max (the stick scale)')
            if differ:
                raise ValueError(f'fly_batch: rows {i} and {j} share a group but differ in '
                                 f'{", ".join(differ)}')
    st = np.zeros((n, N_ST))
    st[:, ST_SC + 5] = -1.0
    old = numba.get_num_threads()
    if threads is not None:
        numba.set_num_threads(int(threads))
    try:
        t0 = time.perf_counter()
        _fly_batch(first, sizes, xs, y, wr, u, *args, pilot, lc, float(dt), float(t_max),
                   int(law_steps), float(SCREEN_HEIGHT), ev, ex, status, rec,
                   int(record_every), ep, es, xi, lat, st)
        wall = time.perf_counter() - t0
    finally:
        numba.set_num_threads(old)
    steps = status[:, 1].astype(np.int64)
    forked = st[:, ST_SC + 5]
    late = forked >= 0.0
    row_flown = np.zeros(n, dtype=np.int64)
    row_flown[first] = steps[first]
    row_flown[late] = steps[late] - forked[late].astype(np.int64)
    return BatchResult(events=ev, extremes=ex, reason=[REASONS[int(r)] for r in status[:, 0]],
                       steps=steps, protection_was_active=status[:, 2] != 0.0, xs=xs, y=y,
                       record=rec, wall_s=wall, n=n, dt=dt, row_flown_steps=row_flown,
                       flown_steps=int(row_flown.sum()),
                       forked_at=np.where(forked >= 0.0, forked, np.nan))
