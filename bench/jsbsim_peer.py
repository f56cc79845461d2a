"""
JSBSim's 737 as the benchmark peer, measured in the same process as our benchmarks.

This module is bench-only: nothing in ``ground_sim`` imports it, and it is the only
place that imports ``jsbsim`` (``requirements-bench.txt``).  Run it as a script to print
one JSON object with every figure::

    .venv/bin/python bench/jsbsim_peer.py

What exactly is measured
------------------------
Data tree
    ``jsbsim.get_default_root_dir()``'s ``aircraft``, ``engine`` and ``systems`` folders
    are copied once per process to a temporary directory (removed at exit).  In the copy,
    ``aircraft/737/737.xml`` loses its two ``<input port=...>`` elements (the telnet
    property server on TCP 5137 and the UDP input on 5139): nothing listens on a port,
    and the step rate is not charged for polling sockets.  A payload point mass is added
    at the empty-weight CG so that the gross weight can be set (see Loading).
    ``JSBSIM_DEBUG=0`` is set before any ``FGFDMExec`` is built (no banner), and JSBSim's
    log records are collected by a Python ``FGLogger`` instead of being printed, so
    stdout carries only the JSON.  ``port_check()`` lists the sockets this process holds
    open after loading the model (read from ``/proc``; Linux only).
Loading (all measurements)
    JSBSim's 737 weighs 83 000 lb empty and carries at most 35 400 lb of fuel.  Tanks
    are filled and the payload point mass brings the gross weight to ``GROSS_WEIGHT_LBS``
    = 174 200 lb (79 016 kg, the 737-800 MTOW).  Flaps 5 (``fcs/flap-cmd-norm`` 0.375),
    gear down.  On the ground: latitude 47 deg, heading 0 (north), terrain at sea level.
``step_rate(seconds_sim, dt)``
    After ``run_ic()`` at rest on the runway, ``propulsion/set-running = -1``, both
    throttles 1, brakes 0, flaps 5 and one untimed ground trim, the takeoff roll is run
    for ``seconds_sim`` of simulated time at ``dt`` (nobody rotates: the 737 keeps
    rolling).  Wall time of the ``fdm.run()`` calls is taken with ``perf_counter`` over
    the whole roll and per simulated second (median and best second are reported
    too, the machine being noisy).  Then the same roll is run again from the start with
    the I/O a coupled simulator does each step, through cached ``FGPropertyNode`` objects:
    4 writes (throttles, brakes) before and 12 reads (body velocities and rates, Euler
    angles, latitude, longitude, height) after each ``run()``: the ``io_`` figures.
``ground_trim_time(n)``
    Time of ``fdm['simulation/do_simple_trim'] = 2`` (JSBSim's ground trim: altitude,
    pitch and roll only) on the runway at rest, engines running, ``n`` times; the
    initial conditions are applied again and ``run_ic()`` is called, untimed, before
    each trim so that every trim starts from the same point.
``air_trim_time(n, speeds_kt, altitude_ft)``
    Time of ``fdm['simulation/do_simple_trim'] = 1`` (full trim, straight and level, gear
    down, flaps 5) at ``altitude_ft`` above the runway.  The calibrated speeds are tried
    in order, starting at 160 kt; an attempt that raises ``jsbsim.TrimFailureError`` is
    reported (its time and JSBSim's message) and the next speed is tried.  The first
    speed that converges is then trimmed ``n`` times, each from freshly applied initial
    conditions.  At 174 200 lb, JSBSim's 737 cannot hold 160 kt level at flaps 5 (its
    trim reports ``wdot`` not trimmable below about 200 kt).
``linearization_time(n, speeds_kt, altitude_ft)``
    Time of ``jsbsim.FGLinearization(fdm)`` plus reading its ``state_space`` (A, B, C, D:
    12 states Vt, alpha, theta, q, beta, phi, p, psi, r, lat, lon, alt; 4 inputs throttle,
    aileron, elevator, rudder), ``n`` times, each around a freshly trimmed in-air point
    (the first converging speed of ``air_trim_time``); the trims are not timed.

Trims and linearizations run with JSBSim's default step of 1/120 s.  Each public
function returns a dict; any exception inside it is reported as
``{'error': '<Type>: <message>'}`` instead of propagating, so one failed measurement does
not lose the others.  Times are wall-clock, on whatever else the machine is doing.

"""

import atexit
import functools
import json
import os
import shutil
import statistics
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

try:
    import jsbsim
except ImportError as _exc:  # pragma: no cover - bench without requirements-bench.txt
    jsbsim = None
    _IMPORT_ERROR = _exc
else:
    _IMPORT_ERROR = None

AIRCRAFT = '737'
EMPTY_WEIGHT_LBS = 83000.0
TANK_CAPACITY_LBS = (10200.0, 10200.0, 15000.0)
GROSS_WEIGHT_LBS = 174200.0
FLAPS_5 = 0.375
EMPTY_CG_IN = (639.0, 0.0, -40.0)
LATITUDE_DEG = 47.0
LONGITUDE_DEG = -122.3
AIR_SPEEDS_KT = (160.0, 170.0, 180.0, 190.0, 200.0, 220.0, 250.0)
AIR_ALTITUDE_FT = 1000.0

# Read after each step in the I/O variant of step_rate (what a coupled simulator needs).
STATE_PROPERTIES = (
    'velocities/u-fps', 'velocities/v-fps', 'velocities/w-fps',
    'velocities/p-rad_sec', 'velocities/q-rad_sec', 'velocities/r-rad_sec',
    'attitude/phi-rad', 'attitude/theta-rad', 'attitude/psi-rad',
    'position/lat-geod-rad', 'position/long-gc-rad', 'position/h-agl-ft',
)
INPUT_PROPERTIES = (
    'fcs/throttle-cmd-norm[0]', 'fcs/throttle-cmd-norm[1]',
    'fcs/left-brake-cmd-norm', 'fcs/right-brake-cmd-norm',
)

_root_dir = None
_logger = None


def _error(exc):
    """
    Format an exception as the error string of a measurement.

    Parameters
    ----------
    exc : BaseException
        The exception caught.

    Returns
    -------
    dict
        ``{'error': '<Type>: <message>'}``.

    """
    return {'error': '{}: {}'.format(type(exc).__name__, exc)}


def _guarded(func):
    """
    Wrap a measurement so that any exception becomes ``{'error': ...}``.

    Parameters
    ----------
    func : callable
        Measurement returning a dict.

    Returns
    -------
    callable
        The same measurement, never raising ``Exception``.

    """
    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            if jsbsim is None:
                raise ImportError('jsbsim is not installed: {}'.format(_IMPORT_ERROR))
            return func(*args, **kwargs)
        except Exception as exc:  # noqa: B902 - a bench reports, it does not crash
            return _error(exc)
    return wrapper


def _make_logger():
    """
    Build an ``FGLogger`` that keeps JSBSim's log records instead of printing them.

    Returns
    -------
    jsbsim.FGLogger
        Logger with a ``records`` list of ``(level_name, text)`` and a ``take()`` method
        returning and clearing the records.

    """
    class CollectingLogger(jsbsim.FGLogger):
        def __init__(self):
            super().__init__()
            self.records = []
            self._level = None
            self._parts = []

        def set_level(self, level):
            self._level = level
            self._parts = []

        def file_location(self, filename, line):
            self._parts.append('{}:{}: '.format(filename, line))

        def message(self, message):
            self._parts.append(message)

        def format(self, fmt):
            pass

        def flush(self):
            text = ''.join(self._parts).strip()
            if text:
                try:
                    name = jsbsim.LogLevel(int(self._level)).name
                except (TypeError, ValueError):
                    name = str(self._level)
                self.records.append((name, text))
            self._parts = []

        def take(self):
            records, self.records = self.records, []
            return records

    return CollectingLogger()


def _take_log():
    """
    Return and clear the JSBSim log records collected so far.

    Returns
    -------
    list of str
        ``'LEVEL: text'`` for each record.

    """
    if _logger is None:
        return []
    return ['{}: {}'.format(level, text) for level, text in _logger.take()]


def prepare_root_dir():
    """
    Copy JSBSim's data tree to a temporary directory, without network inputs.

    The copy is made once per process and removed at exit.  In ``aircraft/737/737.xml``
    every ``<input>`` element with a ``port`` attribute is removed and a ``payload`` point
    mass (0 lb, at the empty-weight CG) is added to ``<mass_balance>``.

    Returns
    -------
    str
        Root directory to pass to ``jsbsim.FGFDMExec``.

    """
    global _root_dir, _logger
    os.environ['JSBSIM_DEBUG'] = '0'
    if _logger is None:
        _logger = _make_logger()
        jsbsim.set_logger(_logger)
    if _root_dir is not None:
        return _root_dir
    source = jsbsim.get_default_root_dir()
    root = tempfile.mkdtemp(prefix='jsbsim_peer_')
    atexit.register(shutil.rmtree, root, True)
    for sub in ('aircraft', 'engine', 'systems'):
        shutil.copytree(os.path.join(source, sub), os.path.join(root, sub))
    path = os.path.join(root, 'aircraft', AIRCRAFT, AIRCRAFT + '.xml')
    tree = ET.parse(path)
    fdm_config = tree.getroot()
    for element in list(fdm_config.iter()):
        for child in list(element):
            if child.tag == 'input' and 'port' in child.attrib:
                element.remove(child)
    mass_balance = fdm_config.find('mass_balance')
    payload = ET.SubElement(mass_balance, 'pointmass', name='payload')
    ET.SubElement(payload, 'weight', unit='LBS').text = '0'
    location = ET.SubElement(payload, 'location', name='POINTMASS', unit='IN')
    for axis, value in zip(('x', 'y', 'z'), EMPTY_CG_IN):
        ET.SubElement(location, axis).text = repr(value)
    tree.write(path, encoding='utf-8', xml_declaration=True)
    with open(path, encoding='utf-8') as stream:
        if '<input port' in stream.read():
            raise RuntimeError('an <input port=...> element is left in ' + path)
    _root_dir = root
    return root


def _new_fdm(dt):
    """
    Load the 737 from the prepared data tree.

    Parameters
    ----------
    dt : float
        Integration step [s].

    Returns
    -------
    jsbsim.FGFDMExec
        Model loaded, initial conditions not yet run.

    """
    root = prepare_root_dir()
    fdm = jsbsim.FGFDMExec(root)
    fdm.set_debug_level(0)
    if not fdm.load_model(AIRCRAFT):
        raise RuntimeError('JSBSim could not load {}: {}'.format(AIRCRAFT, _take_log()))
    fdm.disable_output()
    fdm.set_dt(dt)
    return fdm


def _apply_ic(fdm, gross_weight_lbs, vc_kts=0.0, h_agl_ft=0.0):
    """
    Set loading, configuration and initial conditions, run them, start the engines.

    Parameters
    ----------
    fdm : jsbsim.FGFDMExec
        Loaded model.
    gross_weight_lbs : float
        Gross weight [lb], reached with full tanks and the payload point mass.
    vc_kts : float
        Calibrated airspeed [kt]; 0 for at rest on the runway.
    h_agl_ft : float
        Height of the CG above the runway [ft]; 0 on the ground (trim raises it).

    """
    payload = gross_weight_lbs - EMPTY_WEIGHT_LBS - sum(TANK_CAPACITY_LBS)
    if payload < 0.0:
        raise ValueError('gross weight below empty weight plus full tanks')
    for i, capacity in enumerate(TANK_CAPACITY_LBS):
        fdm['propulsion/tank[{}]/contents-lbs'.format(i)] = capacity
    fdm['inertia/pointmass-weight-lbs[0]'] = payload
    fdm['ic/terrain-elevation-ft'] = 0.0
    fdm['ic/lat-geod-deg'] = LATITUDE_DEG
    fdm['ic/long-gc-deg'] = LONGITUDE_DEG
    fdm['ic/psi-true-deg'] = 0.0
    fdm['ic/phi-deg'] = 0.0
    fdm['ic/h-agl-ft'] = h_agl_ft
    if vc_kts > 0.0:
        fdm['ic/vc-kts'] = vc_kts
        fdm['ic/gamma-deg'] = 0.0
        fdm['ic/beta-deg'] = 0.0
    else:
        fdm['ic/u-fps'] = 0.0
        fdm['ic/v-fps'] = 0.0
        fdm['ic/w-fps'] = 0.0
        fdm['ic/theta-deg'] = 0.0
    fdm['ic/p-rad_sec'] = 0.0
    fdm['ic/q-rad_sec'] = 0.0
    fdm['ic/r-rad_sec'] = 0.0
    fdm['fcs/flap-cmd-norm'] = FLAPS_5
    fdm['gear/gear-cmd-norm'] = 1.0
    fdm['fcs/left-brake-cmd-norm'] = 0.0
    fdm['fcs/right-brake-cmd-norm'] = 0.0
    if not fdm.run_ic():
        raise RuntimeError('run_ic() failed: {}'.format(_take_log()))
    fdm['propulsion/set-running'] = -1


def _full_throttle(fdm):
    """
    Set both throttles to 1 and the brakes to 0.

    Parameters
    ----------
    fdm : jsbsim.FGFDMExec
        Loaded model.

    """
    fdm['fcs/throttle-cmd-norm[0]'] = 1.0
    fdm['fcs/throttle-cmd-norm[1]'] = 1.0
    fdm['fcs/left-brake-cmd-norm'] = 0.0
    fdm['fcs/right-brake-cmd-norm'] = 0.0


def _summary_ms(samples_s):
    """
    Summarize wall times.

    Parameters
    ----------
    samples_s : list of float
        Durations [s].

    Returns
    -------
    dict
        ``ms_median``, ``ms_min``, ``ms_mean``, ``ms_max`` [ms] and ``n``.

    """
    ms = [1e3 * s for s in samples_s]
    return {
        'ms_median': statistics.median(ms),
        'ms_min': min(ms),
        'ms_mean': statistics.fmean(ms),
        'ms_max': max(ms),
        'n': len(ms),
    }


def _roll(fdm, steps, chunk, with_io):
    """
    Run ``steps`` JSBSim steps and time them.

    Parameters
    ----------
    fdm : jsbsim.FGFDMExec
        Model at the start of the roll.
    steps : int
        Number of ``run()`` calls.
    chunk : int
        Steps per timed chunk (one simulated second).
    with_io : bool
        Also write the 4 inputs before and read the 12 states after each step, through
        cached ``FGPropertyNode`` objects.

    Returns
    -------
    tuple
        ``(wall_s, per_step_s, steps_done, state)``: total wall time [s], list of mean
        time per step of each chunk [s], the number of steps run (fewer if ``run()``
        stopped), and the last 12 values read (empty without I/O).

    """
    manager = fdm.get_property_manager()
    setters = [manager.get_node(name).set_double_value for name in INPUT_PROPERTIES]
    getters = [manager.get_node(name).get_double_value for name in STATE_PROPERTIES]
    values = (1.0, 1.0, 0.0, 0.0)
    run = fdm.run
    perf = time.perf_counter
    per_step = []
    state = []
    done = 0
    ok = True
    t_start = perf()
    while done < steps and ok:
        k = min(chunk, steps - done)
        t0 = perf()
        if with_io:
            for _ in range(k):
                for setter, value in zip(setters, values):
                    setter(value)
                ok = run()
                state = [get() for get in getters]
                if not ok:
                    break
        else:
            for _ in range(k):
                if not run():
                    ok = False
                    break
        per_step.append((perf() - t0) / k)
        done += k
    wall = perf() - t_start
    return wall, per_step, done, state


@_guarded
def step_rate(seconds_sim=60.0, dt=1.0 / 1000.0, gross_weight_lbs=GROSS_WEIGHT_LBS):
    """
    Measure JSBSim's step rate on a full-throttle takeoff roll of the 737.

    Parameters
    ----------
    seconds_sim : float
        Simulated time of each timed roll [s].
    dt : float
        Integration step [s].
    gross_weight_lbs : float
        Gross weight [lb].

    Returns
    -------
    dict
        ``us_per_step`` [µs], ``steps_per_s`` [1/s] and ``sim_s_per_wall_s`` [-] over the
        whole roll with bare ``run()`` calls, ``us_per_step_median_1s`` and
        ``us_per_step_min_1s`` over simulated seconds, the same with an ``io_`` prefix
        for the roll with cached-node I/O, and what was simulated (weight, end speed,
        height, weight on wheels).  ``{'error': ...}`` on failure.

    """
    steps = int(round(seconds_sim / dt))
    chunk = max(1, int(round(1.0 / dt)))
    result = {'aircraft': AIRCRAFT, 'dt_s': dt, 'seconds_sim': seconds_sim, 'steps': steps}
    for prefix, with_io in (('', False), ('io_', True)):
        fdm = _new_fdm(dt)
        _apply_ic(fdm, gross_weight_lbs)
        _full_throttle(fdm)
        fdm['simulation/do_simple_trim'] = 2
        t_sim0 = fdm.get_sim_time()
        wall, per_step, done, _ = _roll(fdm, steps, chunk, with_io)
        result[prefix + 'us_per_step'] = 1e6 * wall / done
        result[prefix + 'steps_per_s'] = done / wall
        result[prefix + 'sim_s_per_wall_s'] = (fdm.get_sim_time() - t_sim0) / wall
        result[prefix + 'us_per_step_median_1s'] = 1e6 * statistics.median(per_step)
        result[prefix + 'us_per_step_min_1s'] = 1e6 * min(per_step)
        result[prefix + 'wall_s'] = wall
        if done != steps:
            result[prefix + 'stopped_after_steps'] = done
        if not with_io:
            result['weight_lbs'] = fdm['inertia/weight-lbs']
            result['end_vc_kts'] = fdm['velocities/vc-kts']
            result['end_h_agl_ft'] = fdm['position/h-agl-ft']
            result['end_distance_m'] = fdm['position/distance-from-start-mag-mt']
            result['end_main_gear_wow'] = fdm['gear/unit[1]/WOW'] + fdm['gear/unit[2]/WOW']
            result['end_flap_pos_norm'] = fdm['fcs/flap-pos-norm']
    result['jsbsim_log'] = _take_log()
    return result


@_guarded
def ground_trim_time(n=20, gross_weight_lbs=GROSS_WEIGHT_LBS):
    """
    Time JSBSim's ground trim (``simulation/do_simple_trim = 2``) at rest on the runway.

    Parameters
    ----------
    n : int
        Number of timed trims.
    gross_weight_lbs : float
        Gross weight [lb].

    Returns
    -------
    dict
        ``ms_median``, ``ms_min``, ``ms_mean``, ``ms_max`` [ms], ``n``, failures, and the
        trimmed CG height [ft] and pitch [deg].  ``{'error': ...}`` on failure.

    """
    fdm = _new_fdm(1.0 / 120.0)
    samples = []
    failures = []
    for _ in range(n):
        _apply_ic(fdm, gross_weight_lbs)
        t0 = time.perf_counter()
        try:
            fdm['simulation/do_simple_trim'] = 2
        except jsbsim.TrimFailureError as exc:
            failures.append(str(exc))
            continue
        finally:
            samples.append(time.perf_counter() - t0)
    result = _summary_ms(samples)
    result['failures'] = failures
    result['h_agl_ft'] = fdm['position/h-agl-ft']
    result['theta_deg'] = fdm['attitude/theta-deg']
    result['weight_lbs'] = fdm['inertia/weight-lbs']
    result['jsbsim_log'] = _take_log()
    return result


def _air_trim(fdm, vc_kts, altitude_ft, gross_weight_lbs):
    """
    Apply in-air initial conditions and trim (untimed helper).

    Parameters
    ----------
    fdm : jsbsim.FGFDMExec
        Loaded model.
    vc_kts : float
        Calibrated airspeed [kt].
    altitude_ft : float
        Height above the runway [ft].
    gross_weight_lbs : float
        Gross weight [lb].

    Returns
    -------
    float
        Wall time of the trim alone [s].

    Raises
    ------
    jsbsim.TrimFailureError
        If the trim does not converge.

    """
    _apply_ic(fdm, gross_weight_lbs, vc_kts=vc_kts, h_agl_ft=altitude_ft)
    fdm.run()
    t0 = time.perf_counter()
    fdm['simulation/do_simple_trim'] = 1
    return time.perf_counter() - t0


def _find_air_trim(fdm, speeds_kt, altitude_ft, gross_weight_lbs):
    """
    Try the speeds in order until a full trim converges.

    Parameters
    ----------
    fdm : jsbsim.FGFDMExec
        Loaded model.
    speeds_kt : sequence of float
        Calibrated airspeeds to try [kt].
    altitude_ft : float
        Height above the runway [ft].
    gross_weight_lbs : float
        Gross weight [lb].

    Returns
    -------
    tuple
        ``(speed_kt or None, attempts)``, where each attempt is a dict with ``vc_kts``,
        ``converged``, ``ms`` and JSBSim's ``message``.

    """
    attempts = []
    for vc_kts in speeds_kt:
        _take_log()
        try:
            elapsed = _air_trim(fdm, vc_kts, altitude_ft, gross_weight_lbs)
        except jsbsim.TrimFailureError as exc:
            attempts.append({'vc_kts': vc_kts, 'converged': False,
                             'message': '{}; {}'.format(exc, '; '.join(_take_log()))})
            continue
        attempts.append({'vc_kts': vc_kts, 'converged': True, 'ms': 1e3 * elapsed})
        return vc_kts, attempts
    return None, attempts


@_guarded
def air_trim_time(n=20, speeds_kt=AIR_SPEEDS_KT, altitude_ft=AIR_ALTITUDE_FT,
                  gross_weight_lbs=GROSS_WEIGHT_LBS):
    """
    Time JSBSim's full trim (``simulation/do_simple_trim = 1``), straight and level.

    Parameters
    ----------
    n : int
        Number of timed trims at the first converging speed.
    speeds_kt : sequence of float
        Calibrated airspeeds tried in order [kt].
    altitude_ft : float
        Height above the runway [ft].
    gross_weight_lbs : float
        Gross weight [lb].

    Returns
    -------
    dict
        ``vc_kts`` trimmed (None if no speed converged), ``attempts`` (one per speed
        tried, failures with JSBSim's message), and at the converged speed the
        ``ms_*`` summary, alpha [deg], throttle and elevator commands.  ``{'error': ...}``
        on failure.

    """
    fdm = _new_fdm(1.0 / 120.0)
    vc_kts, attempts = _find_air_trim(fdm, speeds_kt, altitude_ft, gross_weight_lbs)
    result = {'altitude_ft': altitude_ft, 'vc_kts': vc_kts, 'attempts': attempts}
    if vc_kts is None:
        result['converged'] = False
        return result
    samples = [_air_trim(fdm, vc_kts, altitude_ft, gross_weight_lbs) for _ in range(n)]
    result.update(_summary_ms(samples))
    result['converged'] = True
    result['alpha_deg'] = fdm['aero/alpha-deg']
    result['throttle_cmd_norm'] = fdm['fcs/throttle-cmd-norm[0]']
    result['elevator_cmd_norm'] = fdm['fcs/elevator-cmd-norm']
    result['pitch_trim_cmd_norm'] = fdm['fcs/pitch-trim-cmd-norm']
    result['weight_lbs'] = fdm['inertia/weight-lbs']
    result['jsbsim_log'] = _take_log()
    return result


@_guarded
def linearization_time(n=5, speeds_kt=AIR_SPEEDS_KT, altitude_ft=AIR_ALTITUDE_FT,
                       gross_weight_lbs=GROSS_WEIGHT_LBS):
    """
    Time ``jsbsim.FGLinearization(fdm)`` (A, B, C, D) around an in-air trimmed point.

    Parameters
    ----------
    n : int
        Number of timed linearizations, each after a fresh (untimed) trim.
    speeds_kt : sequence of float
        Calibrated airspeeds tried in order for the trim [kt].
    altitude_ft : float
        Height above the runway [ft].
    gross_weight_lbs : float
        Gross weight [lb].

    Returns
    -------
    dict
        ``ms_*`` summary, ``vc_kts`` of the point, matrix shapes and the state, input
        and output names.  ``{'error': ...}`` on failure or if no speed trims.

    """
    fdm = _new_fdm(1.0 / 120.0)
    vc_kts, attempts = _find_air_trim(fdm, speeds_kt, altitude_ft, gross_weight_lbs)
    if vc_kts is None:
        return {'error': 'no in-air trim converged', 'attempts': attempts}
    samples = []
    lin = None
    for i in range(n):
        if i > 0:
            _air_trim(fdm, vc_kts, altitude_ft, gross_weight_lbs)
        t0 = time.perf_counter()
        lin = jsbsim.FGLinearization(fdm)
        a, b, c, d = lin.state_space
        samples.append(time.perf_counter() - t0)
    result = _summary_ms(samples)
    result['vc_kts'] = vc_kts
    result['altitude_ft'] = altitude_ft
    result['shapes'] = {'A': list(a.shape), 'B': list(b.shape),
                        'C': list(c.shape), 'D': list(d.shape)}
    result['x_names'] = list(lin.x_names)
    result['u_names'] = list(lin.u_names)
    result['y_names'] = list(lin.y_names)
    result['jsbsim_log'] = _take_log()
    return result


def _socket_inodes():
    """
    Return the inodes of the sockets this process holds open.

    Returns
    -------
    set of str
        Socket inode numbers, from ``/proc/self/fd``.

    """
    inodes = set()
    fd_dir = '/proc/self/fd'
    for name in os.listdir(fd_dir):
        try:
            target = os.readlink(os.path.join(fd_dir, name))
        except OSError:
            continue
        if target.startswith('socket:['):
            inodes.add(target[8:-1])
    return inodes


@_guarded
def port_check():
    """
    List the TCP/UDP ports this process has bound, with the 737 loaded.

    Returns
    -------
    dict
        ``bound_ports``: list of ``'proto:port'`` bound by this process (empty is the
        expected answer), ``input_port_elements``: ``<input port=`` left in the copied
        ``737.xml``.  ``{'error': ...}`` where ``/proc`` is not available.

    """
    fdm = _new_fdm(1.0 / 120.0)
    _apply_ic(fdm, GROSS_WEIGHT_LBS)
    fdm.run()
    inodes = _socket_inodes()
    bound = []
    for proto in ('tcp', 'tcp6', 'udp', 'udp6'):
        path = os.path.join('/proc/net', proto)
        if not os.path.exists(path):
            continue
        with open(path, encoding='ascii') as stream:
            next(stream)
            for line in stream:
                fields = line.split()
                local, state, inode = fields[1], fields[3], fields[9]
                listening = state == '0A' if proto.startswith('tcp') else True
                if inode in inodes and listening:
                    bound.append('{}:{}'.format(proto, int(local.rsplit(':', 1)[1], 16)))
    path = os.path.join(prepare_root_dir(), 'aircraft', AIRCRAFT, AIRCRAFT + '.xml')
    with open(path, encoding='utf-8') as stream:
        left = stream.read().count('<input port')
    del fdm
    return {'bound_ports': sorted(bound), 'input_port_elements': left}


def measure_all(seconds_sim=60.0, dt=1.0 / 1000.0, n_trim=20, n_lin=5):
    """
    Run every measurement.

    Parameters
    ----------
    seconds_sim : float
        Simulated time of each timed roll in ``step_rate`` [s].
    dt : float
        Integration step of ``step_rate`` [s].
    n_trim : int
        Trims timed in ``ground_trim_time`` and ``air_trim_time``.
    n_lin : int
        Linearizations timed.

    Returns
    -------
    dict
        One entry per measurement (each a dict, ``{'error': ...}`` where it failed), plus
        ``jsbsim_version``, ``python`` and ``gross_weight_lbs``.

    """
    result = {
        'jsbsim_version': getattr(jsbsim, '__version__', None),
        'python': sys.version.split()[0],
        'aircraft': AIRCRAFT,
        'gross_weight_lbs': GROSS_WEIGHT_LBS,
        'flap_cmd_norm': FLAPS_5,
    }
    result['port_check'] = port_check()
    result['step_rate'] = step_rate(seconds_sim=seconds_sim, dt=dt)
    result['ground_trim_time'] = ground_trim_time(n=n_trim)
    result['air_trim_time'] = air_trim_time(n=n_trim)
    result['linearization_time'] = linearization_time(n=n_lin)
    return result


def main():
    """
    Print the JSON of ``measure_all()`` to stdout.

    Returns
    -------
    int
        Exit status: 0, or 1 if some measurement reported an error.

    """
    result = measure_all()
    sys.stdout.flush()
    json.dump(result, sys.stdout, indent=2, sort_keys=False)
    sys.stdout.write('\n')
    failed = [k for k, v in result.items() if isinstance(v, dict) and 'error' in v]
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
