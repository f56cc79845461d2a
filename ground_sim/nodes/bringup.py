"""
``ground-sim up``: start the simulator, the control-law node, a pilot and the recorder together.

Each executable runs in its own process (a crash or a slow callback in one does not stall
the others' executors), exactly as a launch file would start them, so a full-ROS user can
reproduce it with their own launch file. This process is itself a small ROS node
(``bringup``): it waits until every node is up, then starts the simulation clock (the
simulator starts ``paused`` and is switched to ``realtime`` or ``fast`` through its
``clock_mode`` parameter), prints a progress line, follows the run on the sim's topics
(:class:`ground_sim.flight.log.FlightLog`), and ends when the pilot's profile is done (the
scripted pilot exits), a child exits, the time limit passes, or on Ctrl-C. With
``foxglove`` it also starts the live-view node (``ground_sim.nodes.foxglove_node``, a
Foxglove WebSocket server on 127.0.0.1) and prints where to connect. The progress line is
rewritten in place on a terminal, one line per update otherwise (CI logs, pipes), and
shows ``-`` for a value not received yet.
Children are stopped with SIGINT (the recorder last, so that it closes its file cleanly),
then SIGKILL after a timeout. At the end it prints a one-screen summary of the takeoff and
writes the plots.
"""

import math
import os
import signal
import subprocess
import sys
import time

from rcl_interfaces.msg import Parameter
from rcl_interfaces.msg import ParameterType
from rcl_interfaces.msg import ParameterValue
from rcl_interfaces.srv import ListParameters
from rcl_interfaces.srv import SetParameters
import rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from ground_sim.aircraft import config_path
from ground_sim.flight.log import FlightLog
from ground_sim.flight.log import TOPICS
from ground_sim.nodes._run import make_executor
from ground_sim.runtime.progress import ProgressLine
from ground_sim.units import DEG
from ground_sim.units import KT

STOP_TIMEOUT = 8.0   # [s] wall time a child gets to exit after SIGINT


def ros_environment():
    """The environment for the children: DDS on this machine, a domain of its own if unset."""
    env = dict(os.environ)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    env.setdefault('ROS_DOMAIN_ID', str(100 + os.getpid() % 100))
    return env


def node_commands(clock, pilot, profile, record, fbw, aircraft=None, foxglove=None,
                  fbw_trigger=None, scenario=None, fbw_params=()):
    """
    The child processes to start: list of (name, argv).

    Parameters
    ----------
    clock : str
        'realtime' or 'fast'.
    pilot : str
        'scripted' or 'joystick'.
    profile : str
        Scripted-pilot profile (``config/pilots/<name>.yaml`` or a path).
    record : str or None
        MCAP path for the recorder (no recorder when None).
    fbw : bool
        Start the control-law node.
    aircraft : str, optional
        Aircraft YAML for the sim and the pilot.
    foxglove : int, optional
        Start the live-view node (``foxglove_node``) with its WebSocket server on this
        port (0: any free port); None: no live view.
    fbw_trigger : str, optional
        The control-law node's ``trigger`` parameter ('timer' or 'event'); None: its
        default.
    scenario : str, optional
        The sim node's ``scenario`` (a config/scenarios name or a YAML path).
    fbw_params : sequence of str
        More ``name:=value`` parameters of the control-law node (a scenario's switches).

    """
    py = sys.executable
    sim_time = ['-p', 'use_sim_time:=true'] if clock == 'fast' else []
    ac = ['-p', f'aircraft:={aircraft}'] if aircraft else []
    cmds = []
    if record:
        cmds.append(('recorder', [py, '-m', 'ground_sim.nodes.recorder_node', '-o', record]))
    lockstep = ['-p', 'fast_lockstep:=0.5'] if (clock == 'fast' and fbw) else []
    scen = ['-p', f'scenario:={scenario}'] if scenario else []
    cmds.append(('sim_node', [py, '-m', 'ground_sim.nodes.sim_node', '--ros-args',
                              '--params-file', config_path('sim.yaml'),
                              '-p', 'clock_mode:=paused'] + lockstep + ac + scen))
    if fbw:
        trigger = ['-p', f'trigger:={fbw_trigger}'] if fbw_trigger else []
        cmds.append(('fbw_node', [py, '-m', 'ground_sim.nodes.fbw_node', '--ros-args']
                     + sim_time + trigger + [a for p in fbw_params for a in ('-p', p)]))
    if pilot == 'scripted':
        cmds.append(('scripted_pilot', [py, '-m', 'ground_sim.nodes.scripted_pilot_node',
                                        '--ros-args', '-p', f'profile:={profile}'] + ac))
    else:
        cmds.append(('joystick', [py, '-m', 'ground_sim.nodes.joystick_node']))
    if foxglove is not None:
        cmds.append(('foxglove', [py, '-m', 'ground_sim.nodes.foxglove_node', '--ros-args',
                                  '-p', f'port:={int(foxglove)}'] + ac))
    return cmds


class Children:
    """Start and stop a group of child processes (SIGINT, then SIGKILL)."""

    def __init__(self, env, log_dir):
        self.env = env
        self.log_dir = log_dir
        self.procs = {}

    def start(self, name, argv):
        """Start ``argv`` with its output in ``<log_dir>/<name>.log``."""
        os.makedirs(self.log_dir, exist_ok=True)
        log = open(os.path.join(self.log_dir, f'{name}.log'), 'w', encoding='utf-8')
        self.procs[name] = subprocess.Popen(argv, env=self.env, stdout=log,
                                            stderr=subprocess.STDOUT,
                                            stdin=subprocess.DEVNULL)
        log.close()

    def exited(self):
        """{name: return code} of the children that have ended."""
        return {n: p.returncode for n, p in self.procs.items() if p.poll() is not None}

    def stop(self, order):
        """Stop the children in ``order`` (the rest after), each SIGINT then SIGKILL."""
        names = [n for n in order if n in self.procs] + [n for n in self.procs
                                                         if n not in order]
        codes = {}
        for n in names:
            p = self.procs[n]
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
                try:
                    p.wait(STOP_TIMEOUT)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
            codes[n] = p.returncode
        return codes

    def tail(self, name, lines=5):
        """Last lines of a child's log (for error messages)."""
        try:
            with open(os.path.join(self.log_dir, f'{name}.log'), encoding='utf-8') as fh:
                return ''.join(fh.readlines()[-lines:])
        except OSError:
            return ''


class StartUp:
    """
    The start of a bring-up, for the node that watches it: which nodes are ready, and the
    simulator's clock switched on (the bring-up's and the soak benchmark's watcher).

    Parameters
    ----------
    node : rclpy.node.Node
        The watching node (its clients are created on it).

    """

    def __init__(self, node):
        self.node = node
        self.set_params = node.create_client(SetParameters, '/ground_sim/set_parameters')
        self._pings = {}     # node name -> (client, pending future or None)
        self.answered = set()

    def waiting_for(self, expected_nodes):
        """
        The expected nodes that have not yet declared themselves ready, sorted.

        A node is ready once it answers its ``~/list_parameters`` service: rclpy creates that
        service in the node's constructor, but a node answers only when its constructor has
        returned and its executor spins, i.e. after its start-up work (the simulator's trim
        and the loading of its compiled physics). Each call is sent once the service is seen
        and left pending until answered (DDS keeps the request), so a slow start-up only
        takes longer; nothing is dropped.

        """
        for name in expected_nodes:
            if name in self.answered:
                continue
            if name not in self._pings:
                self._pings[name] = (self.node.create_client(ListParameters,
                                                             f'/{name}/list_parameters'), None)
            client, future = self._pings[name]
            if future is None and client.service_is_ready():
                self._pings[name] = (client, client.call_async(ListParameters.Request()))
            elif future is not None and future.done():
                self.answered.add(name)
        return sorted(set(expected_nodes) - self.answered)

    def set_clock_mode(self, executor, mode, timeout=30.0):
        """
        Set the simulator's ``clock_mode`` parameter; returns (ok, reason).

        The request is sent again every 5 s without an answer, until ``timeout`` [s].

        """
        req = SetParameters.Request()
        req.parameters = [Parameter(name='clock_mode', value=ParameterValue(
            type=ParameterType.PARAMETER_STRING, string_value=mode))]
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            future = self.set_params.call_async(req)
            retry = min(time.monotonic() + 5.0, end)
            while not future.done() and time.monotonic() < retry:
                executor.spin_once(timeout_sec=0.05)
            if future.done():
                res = future.result().results[0]
                return bool(res.successful), res.reason
        return False, (f'no answer from /ground_sim/set_parameters (node ground_sim of '
                       f'sim_node) in {timeout:.0f} s')


class BringUp(Node):
    """The watcher node: readiness and clock start (:class:`StartUp`), progress and the
    flight log."""

    def __init__(self):
        super().__init__('bringup')
        self.log = FlightLog()
        self.phase = ''
        self.t_sim = 0.0
        qos = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
        for topic in TOPICS:
            self.create_subscription(JointState, topic,
                                     lambda m, t=topic: self._on_vector(t, m), qos)
        self.create_subscription(String, '/pilot/phase', self._on_phase, 10)
        self.startup = StartUp(self)

    def _on_vector(self, topic, msg):
        t = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        self.log.on_vector(topic, t, msg.name, msg.position)
        if topic == '/ground_sim/outputs':
            self.t_sim = t

    def _on_phase(self, msg):
        self.phase = msg.data

    def spin_for(self, executor, seconds):
        """Serve callbacks for ``seconds`` [s] of wall time."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=min(0.05, max(end - time.monotonic(), 0.0)))


NODE_NAMES = {'sim_node': 'ground_sim', 'fbw_node': 'fbw', 'scripted_pilot': 'scripted_pilot',
              'joystick': 'joystick', 'recorder': 'recorder', 'foxglove': 'foxglove'}


def _stopped(rows):
    """True when the flight log's ground speed came back below 0.5 m/s after 10 m/s."""
    if len(rows) < 2 or rows[-1]['ground_speed'] >= 0.5:
        return False
    return any(r['ground_speed'] >= 10.0 for r in rows[-6000:])


def run_bringup(clock='realtime', pilot='scripted', profile='normal_takeoff_fbw', record=None,
                fbw=True, aircraft=None, t_max=180.0, log_dir='out/up/logs', progress=True,
                ready_timeout=60.0, foxglove=None, fbw_trigger=None, stream=None,
                scenario=None, fbw_params=()):
    """
    Run the bring-up; return (history, info) with the flight log's time histories.

    ``info`` has the children's exit codes, the pilot's last phase, why the run ended and
    the recording path. Raises RuntimeError when a node does not come up.

    In ``fast`` mode with the FBW the simulator runs in lockstep with the control-law node
    (``fast_lockstep``): it waits after each publication for the node's command, so the
    law stays in the loop (alone it cannot hold its period at 20x real time on 2 cores).

    ``foxglove`` (a port) adds the live-view node; ``fbw_trigger`` sets the control-law
    node's ``trigger``. The progress line goes to ``stream`` (default ``sys.stderr``),
    rewritten in place with carriage returns on a terminal, one line per update otherwise
    (CI logs, pipes).

    """
    env = ros_environment()
    os.environ.update({k: env[k] for k in ('ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_DOMAIN_ID')})
    children = Children(env, log_dir)
    cmds = node_commands(clock, pilot, profile, record, fbw, aircraft, foxglove, fbw_trigger,
                         scenario, fbw_params)
    line = ProgressLine(stream if stream is not None else sys.stderr)
    # SIGINT and SIGTERM only set a flag that the loops below look at (rclpy's handler would
    # shut the context down first, and the clean stop could no longer spin; a
    # KeyboardInterrupt raised inside an executor call can surface as pybind11's
    # RuntimeError instead, which a clean stop must not depend on)
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    stop = []
    handlers = _catch_signals(stop)
    node = BringUp()
    executor = make_executor('single_threaded')
    executor.add_node(node)
    info = {'record': record, 'clock': clock, 'domain_id': env['ROS_DOMAIN_ID'],
            'log_dir': log_dir}
    reason = ''
    try:
        for name, argv in cmds:
            children.start(name, argv)
        expected = [NODE_NAMES[n] for n, _ in cmds]
        process = {NODE_NAMES[n]: n for n, _ in cmds}
        t_start = time.monotonic()
        last = 0.0
        while True:
            waiting = node.startup.waiting_for(expected)
            if not waiting:
                break
            if progress and time.monotonic() - last > 2.0:
                last = time.monotonic()
                line.write('  waiting for ' + ', '.join(f'{w} ({process[w]})' for w in waiting)
                           + f' to start ... {last - t_start:.0f} s')
            node.spin_for(executor, 0.2)
            _interrupted(stop)
            dead = children.exited()
            if dead:
                n, code = next(iter(dead.items()))
                raise RuntimeError(f'{n} exited with code {code} during start-up:\n'
                                   f'{children.tail(n)}')
            if time.monotonic() - t_start > ready_timeout:
                raise RuntimeError(
                    f'not ready after {ready_timeout:.0f} s (no answer to ~/list_parameters): '
                    + ', '.join(f'{w} ({process[w]}; log {children.log_dir}/{process[w]}.log)'
                                for w in waiting))
        node.spin_for(executor, 1.0)   # let the subscriptions match before the clock starts
        if foxglove is not None and progress:
            line.stream.write(f'  live view: Foxglove -> open connection -> '
                              f'ws://localhost:{foxglove} (layout '
                              f'{config_path("foxglove", "takeoff.json")})\n')
        ok, why = node.startup.set_clock_mode(executor, clock)
        if not ok:
            raise RuntimeError(f'cannot start the sim clock: {why}')
        t0 = time.monotonic()
        last = 0.0
        pilot_name = 'scripted_pilot' if pilot == 'scripted' else 'joystick'
        while True:
            node.spin_for(executor, 0.1)
            _interrupted(stop)
            dead = children.exited()
            if pilot_name in dead:
                reason = (f'pilot profile done ({node.phase or "?"})' if dead[pilot_name] == 0
                          else f'{pilot_name} exited with code {dead[pilot_name]}')
                break
            others = {n: c for n, c in dead.items() if n != pilot_name}
            if others:
                n, code = next(iter(others.items()))
                reason = f'{n} exited with code {code}: {children.tail(n, 3)}'
                break
            if time.monotonic() - t0 > t_max:
                reason = f'time limit {t_max:.0f} s'
                break
            if scenario and _stopped(node.log.rows):
                reason = 'stopped on the runway (rejected takeoff)'
                break
            if progress and time.monotonic() - last > 0.5:
                last = time.monotonic()
                line.write(progress_text(node.log.rows, node.phase))
    except KeyboardInterrupt:
        reason = 'interrupted (Ctrl-C)'
    finally:
        if progress:
            line.end()
        node.spin_for(executor, 0.3)
        order = ['foxglove', 'scripted_pilot', 'joystick', 'fbw_node', 'sim_node', 'recorder']
        info['exit_codes'] = children.stop(order)
        node.destroy_node()
        rclpy.try_shutdown()
        for sig, old in handlers.items():
            signal.signal(sig, old)
    info['reason'] = reason
    info['phase'] = node.phase
    return node.log.history(), info


def _catch_signals(stop):
    """SIGINT and SIGTERM append to ``stop``; return the previous handlers (main thread)."""
    old = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        try:
            old[sig] = signal.signal(sig, lambda signum, frame: stop.append(signum))
        except ValueError:      # not the main thread: keep the default behaviour
            break
    return old


def _interrupted(stop):
    """Raise KeyboardInterrupt (in plain Python) once a signal asked to stop."""
    if stop:
        raise KeyboardInterrupt


def progress_text(rows, phase=''):
    """
    Return the progress line for the flight-log rows so far (no line break).

    Parameters
    ----------
    rows : list of dict
        :attr:`ground_sim.flight.log.FlightLog.rows` (SI).
    phase : str
        The pilot's phase.

    Returns
    -------
    str
        'waiting for the simulator ...' before the first state; then time [s], CAS [kt],
        pitch [deg], wheel height [m], tail clearance [m] and phase, a value not received
        yet shown as '-' (never 'nan').

    """
    if not rows:
        return '  waiting for the simulator ...'
    r = rows[-1]

    def fmt(value, scale, spec, width):
        if value is None or not math.isfinite(value):
            return '-'.rjust(width)
        return format(value / scale, spec).rjust(width)

    return (f'  t {fmt(r.get("t"), 1.0, ".1f", 6)} s  CAS {fmt(r.get("v_cal"), KT, ".1f", 6)} kt'
            f'  pitch {fmt(r.get("theta"), DEG, ".1f", 5)} deg  wheels '
            f'{fmt(r.get("h_gear"), 1.0, ".1f", 6)} m  tail '
            f'{fmt(r.get("tail_clearance"), 1.0, ".2f", 5)} m  phase {phase:12s}').rstrip()
