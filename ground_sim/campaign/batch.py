"""
The batched compiled engine: N offline FBW takeoffs advanced together in one numba call.

Structure of arrays, one row per aircraft, ``numba.prange`` over the aircraft; each row runs
the loop of :func:`ground_sim.flight.harness.run_takeoff` with a pitch law (``law=``): at
every physics step (one tick per step)

1. the event detector (:func:`ground_sim.flight.events.detect`, the one that
   :class:`~ground_sim.flight.events.EventDetector` runs: V_R, nose-wheel and main-gear
   lift-off, 35 ft, stop, tail strike, runway exit; max pitch and min tail clearance from
   V_R on, the other extremes) on the state the aircraft is in;
2. the FBW stick pilot (:class:`ground_sim.flight.harness.FbwStickPilot`: neutral until the
   calibrated airspeed reaches V_R, then :func:`ground_sim.pilots.scripted.fbw_stick`);
3. the pitch law (:meth:`ground_sim.fcs.control_laws.PitchLaw.step`: pitch-rate command,
   SAS, tail-strike protection, weight-on-wheels modes with debounce, anti-windup) at its
   own rate, on its inputs after the sensor faults, its elevator held between periods;
4. with a scenario (``environment=``) the environment's compiled update and command
   (:func:`ground_sim.flight.environment.env_update`, ``env_command``, ``env_measure``, the
   ones :class:`~ground_sim.flight.environment.Environment` runs): the events (every
   trigger and action: engine cuts and the pilot's recognition time, actuator and sensor
   faults, brake failures, rejects with the RTO autobrake and spoilers, set inputs) and the
   air (wind, shear, turbulence, gusts);
5. the end tests (35 ft, stopped after a reject, time limit), then one RK4 step of the
   compiled kernel (:func:`ground_sim.model.equations_of_motion.model`, with the actuators,
   engines and gear) and the simulator's termination rules (non-finite state: the step is
   undone; runway excursion).

The law, the detector and the environment are the very functions the single-aircraft
harness runs, called in the harness's order, so a batch row equals the harness bit for bit
(test_campaign_batch); what this module adds is the loop over aircraft, the sharing of a
run's variants, chunking and the results. One saving that keeps
that: the kernel evaluation at the end of a step (the outputs the next tick reads) is the
next step's first RK4 stage whenever the command did not change, and is then reused
(9 of 10 steps at a 100 Hz law and a 1 ms step).

The pitch law is :func:`ground_sim.fcs.control_laws.law_step` (its configuration and state
as float arrays, :data:`~ground_sim.fcs.control_laws.LAW_CONFIG` and
:data:`~ground_sim.fcs.control_laws.LAW_STATE`), the one law that
:class:`~ground_sim.fcs.control_laws.PitchLaw` also runs. :func:`fbw_stick` is the compiled
pilot on its own, tested step by step against the Python version.
"""

import math

import numba
import numpy as np

from ground_sim.fcs.control_laws import C_QMAX
from ground_sim.fcs.control_laws import LAW_CONFIG
from ground_sim.fcs.control_laws import law_config_array
from ground_sim.fcs.control_laws import LAW_OUT
from ground_sim.fcs.control_laws import law_reset
from ground_sim.fcs.control_laws import LAW_STATE
from ground_sim.fcs.control_laws import law_step
from ground_sim.fcs.control_laws import WOW_THRESHOLD
from ground_sim.flight.environment import E_NOISE
from ground_sim.flight.environment import E_ON
from ground_sim.flight.environment import env_array
from ground_sim.flight.environment import env_command
from ground_sim.flight.environment import env_measure
from ground_sim.flight.environment import env_state
from ground_sim.flight.environment import env_update
from ground_sim.flight.environment import N_ENV
from ground_sim.flight.events import detect
from ground_sim.flight.events import detector_reset
from ground_sim.flight.events import EVENT_FIELDS
from ground_sim.flight.events import EVENTS
from ground_sim.flight.events import EXTREMES
from ground_sim.flight.events import MOVING_SPEED
from ground_sim.flight.events import STOP_SPEED
from ground_sim.model._jit import borrow
from ground_sim.model._jit import jit
from ground_sim.pilots.mapping import surface_deflection
from ground_sim.pilots.scripted import fbw_stick as scripted_fbw_stick
from ground_sim.pilots.scripted import lateral_demand
from ground_sim.pilots.scripted import lateral_gains
from ground_sim.pilots.scripted import lateral_rates
from ground_sim.model.equations_of_motion import model_work
from ground_sim.model.equations_of_motion import N_OUT
from ground_sim.model.equations_of_motion import N_XS
from ground_sim.model.equations_of_motion import rk4_advance
from ground_sim.state import N_U
from ground_sim.state import U
from ground_sim.state import X
from ground_sim.state import Y

#: end reason codes
REASONS = ('', 'screen_35ft', 'time limit', 'non-finite state', 'runway excursion', 'stop')
#: channels recorded every ``record_every`` steps (harness names)
RECORD = ('t', 'x_e', 'theta', 'q', 'v_cal', 'h_gear', 'tail_clearance', 'delta_e_cmd')

#: the lateral pilot of a row (:func:`ground_sim.pilots.scripted.lateral_demand`'s gains,
#: then the aileron and rudder limits [rad]); ``on`` 0: no wheel and pedals
LATERAL = ('on', 'k_psi', 'k_r', 'k_i', 'k_y', 'k_vy', 'psi_lim', 'k_phi', 'k_p', 'a_lo',
           'a_hi', 'r_lo', 'r_hi')

_Q, _THETA, _X_E, _Y_E, _PSI, _PHI = int(X.Q), int(X.THETA), int(X.X_E), int(X.Y_E), \
    int(X.PSI), int(X.PHI)
_V_CAL = int(Y.V_CAL)
_L_LEFT, _L_RIGHT = int(Y.LOAD_LEFT), int(Y.LOAD_RIGHT)
_S_LEFT, _S_RIGHT = int(Y.STROKE_LEFT), int(Y.STROKE_RIGHT)
_W_NOSE, _W_LEFT, _W_RIGHT = int(Y.WOW_NOSE), int(Y.WOW_LEFT), int(Y.WOW_RIGHT)
_H_GEAR, _TAIL = int(Y.H_GEAR), int(Y.TAIL_CLEARANCE)
_DE, _DA, _DR = int(U.DELTA_E), int(U.DELTA_A), int(U.DELTA_R)
_BL, _BR, _TL, _TR = int(U.BRAKE_L), int(U.BRAKE_R), int(U.THROTTLE_L), int(U.THROTTLE_R)
_P, _R = int(X.P), int(X.R)
_WOW = WOW_THRESHOLD
_STOP, _MOVING = STOP_SPEED, MOVING_SPEED       # [m/s]

_njit = jit


# ------------------------------------------------------------------------------ pilot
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
        detector_reset(ev, ex, flags)
        lst[:] = 0.0
        lst[0] = math.nan
        for j in range(N_U):
            ur[j] = u[j]
        if env:     # Environment.reset(sim): its first update, at the rest state
            env_update(0.0, xs, y, P, ep, es, xi)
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
            detect(t, xs, y, v_r, half_width, math.nan, _STOP, _MOVING, screen, ev, ex, flags)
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
                    env_measure(xs, y, ep, es, meas)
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
            if env_update(t, xs, y, P, ep, es, xi):
                k1_valid = False
            if env_command(t, ur, u, y, P, ep, es):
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
        detect(0.0 + n * dt, xs, y, v_r, half_width, math.nan, _STOP, _MOVING, screen, ev, ex,
               flags)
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
    # each flight's detector arrays: reset by the row that flies it, copied to its variants
    ev = np.empty((n, len(EVENTS), len(EVENT_FIELDS)))
    ex = np.empty((n, len(EXTREMES)))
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
    es = env_state(n)
    turbs = [None] * n
    for i, sc in enumerate(scs):
        if sc is not None:
            ep[i], turbs[i] = env_array(sc, acs[i].geometry.b, acs[i].spoilers)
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
