"""
Fly-by-wire node: the pitch law between the pilot's stick and the simulator's elevator.

A thin shell around :class:`ground_sim.runtime.fbw_loop.FbwLoop` (the inputs, freshness, hold
and status logic live there, without ROS). Run ``fbw_node`` (or
``python -m ground_sim.nodes.fbw_node``), node name ``fbw``.

Topics
------
========================== ========================= ========== ===========================
topic                      type                      direction  QoS
========================== ========================= ========== ===========================
``/joy``                   sensor_msgs/Joy           in         sensor data (best effort, 5)
``/ground_sim/state``      sensor_msgs/JointState    in         best effort, depth 1
``/ground_sim/outputs``    sensor_msgs/JointState    in         best effort, depth 1
``/ground_sim/cmd/surfaces`` sensor_msgs/JointState  out        reliable, depth 1
``/fbw/status``            sensor_msgs/JointState    out        reliable, depth 10
========================== ========================= ========== ===========================

The state and outputs are named vectors (``name`` = ``state.STATE_NAMES`` /
``state.OUTPUT_NAMES``, ``position`` = value, SI): the newest sample is all the law needs,
hence best effort and depth 1 (a best-effort subscription matches a reliable publisher).
Each period the node publishes ``name = ['elevator']``, ``position = [rad]`` (positive
trailing edge down), stamped with the node's time of the period, and ``/fbw/status``.

``/fbw/status`` is a ``JointState`` named vector
(``ground_sim.runtime.fbw_loop.STATUS_NAMES``, units in ``STATUS_UNITS``; booleans are 0/1,
``mode`` indexes ``control_laws.MODES``) with the same stamp as the command. A named vector
rather than ``diagnostic_msgs/DiagnosticStatus``: every
field is a number to plot against the state (q_cmd against q), it carries a stamp
(DiagnosticStatus has none) and it is the same form as the simulator's state and outputs,
so the recorder, replay and analysis code read it unchanged. The text that a
DiagnosticStatus would carry (why the inputs are stale, which entries were rejected) goes
to the log, throttled.

Timing
------
``trigger`` (read-only) chooses what runs a control period:

``event`` (what ``ground-sim up`` starts)
    Each new ``/ground_sim/outputs`` sample (the simulator publishes it right after the
    state of the same tick) runs a period at once, and each valid ``/joy`` sample between
    two of them computes that period again with the new stick
    (:meth:`ground_sim.runtime.fbw_loop.FbwLoop.retick`: one law step per state sample, so
    ``rate_hz`` must be the simulator's ``publish_rate_hz``). The surface command then
    leaves as soon as its inputs arrive, with no sampling wait of its own. A watchdog
    timer at ``rate_hz`` runs a period at each of its ticks while no sample came for
    ``stale_timeout_s``, so a silent simulator is still reported stale (and the held
    command re-sent) each period, as with the timer.
``timer`` (the node's default)
    A timer of the node's clock at ``rate_hz`` runs each period.

Either way the node's clock is ROS time: with ``use_sim_time:=true`` it
follows ``/clock`` (the simulator's fast mode), else wall time (its real-time mode). Input
ages are measured on the same clock; the joystick's age on the wall clock (a person moves
it). Stale or missing inputs: the last command is held and ``stale = 1`` is reported (see
:mod:`ground_sim.runtime.fbw_loop`); nothing non-finite is ever published.

Parameters
----------
``gains_file``, ``aircraft``, ``rate_hz``, ``mapping_file``, ``stick_axis``, ``stick_sign``,
``trigger`` and ``executor`` are read-only; ``sas_enabled``, ``protection_enabled``,
``stale_timeout_s`` and ``joy_timeout_s`` can change at run time (the law's integrator and
mode are kept).
Service ``~/reset`` (std_srvs/Trigger) resets the law and forgets the inputs.

"""

from dataclasses import replace
import math
import sys
import time

from rcl_interfaces.msg import FloatingPointRange
from rcl_interfaces.msg import IntegerRange
from rcl_interfaces.msg import ParameterDescriptor
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
from sensor_msgs.msg import JointState
from sensor_msgs.msg import Joy
from std_srvs.srv import Trigger

from ground_sim.aircraft import load_aircraft
from ground_sim.fcs.control_laws import load_pitch_law_config
from ground_sim.fcs.control_laws import PitchLaw
from ground_sim.fcs.control_laws import TailGeometry
from ground_sim.runtime.fbw_loop import fallback_mapping
from ground_sim.runtime.fbw_loop import FbwLoop
from ground_sim.runtime.fbw_loop import STATUS_NAMES
from ground_sim.nodes._run import make_executor
from ground_sim.nodes._run import run_node
from ground_sim.pilots.mapping import load_mapping

EXECUTORS = ('events', 'single_threaded')
TRIGGERS = ('event', 'timer')
SURFACES_TOPIC = '/ground_sim/cmd/surfaces'
STATUS_TOPIC = '/fbw/status'


def _float_range(lo, hi):
    return [FloatingPointRange(from_value=float(lo), to_value=float(hi), step=0.0)]


class FbwNode(Node):
    """
    The ``fbw`` node (see the module docstring).

    Parameters
    ----------
    **kwargs
        Passed to :class:`rclpy.node.Node` (``parameter_overrides``, ``context``, ...).

    """

    def __init__(self, **kwargs):
        super().__init__('fbw', **kwargs)
        ro = {'read_only': True}
        gains_file = self._declare('gains_file', '', 'Pitch-law YAML (key pitch_law); empty = '
                                   'config/control_laws.yaml', **ro)
        aircraft = self._declare('aircraft', '', 'Aircraft YAML (tail-strike geometry, '
                                 'elevator limits); empty = the default aircraft', **ro)
        ac = load_aircraft(aircraft or None)
        config = load_pitch_law_config(gains_file or None, aircraft=ac)
        rate = self._declare('rate_hz', float(config.rate_hz), 'Control rate; default from '
                             'the gains file [Hz]', float_range=(1.0, 1000.0), **ro)
        config = replace(config, rate_hz=rate)
        sas = self._declare('sas_enabled', config.sas_enabled,
                            'Pitch-rate feedback (false: stick to elevator direct)')
        prot = self._declare('protection_enabled', config.protection_enabled,
                             'Tail-strike protection')
        config = replace(config, sas_enabled=sas, protection_enabled=prot)
        stale = self._declare('stale_timeout_s', 3.0 / rate, 'Largest age of the state and '
                              'outputs the law may use; older: hold the last command; '
                              'default 3 control periods [s]', float_range=(1e-4, 10.0))
        joy_timeout = self._declare('joy_timeout_s', 0.5, 'Wall-clock time without a valid '
                                    '/joy after which the stick reads neutral [s]',
                                    float_range=(0.01, 60.0))
        mapping_file = self._declare('mapping_file', '', 'Joystick mapping YAML (pitch '
                                     'channel, deadman); empty = config/joystick.yaml, '
                                     '"none" = stick_axis and stick_sign', **ro)
        axis = self._declare('stick_axis', 1, 'Joy axis of the pitch stick when there is no '
                             'mapping file', int_range=(0, 63), **ro)
        sign = self._declare('stick_sign', -1.0, 'Sign of that axis for aft stick (-1: '
                             'joy_node reports stick pushed as +1)', float_range=(-1.0, 1.0),
                             **ro)
        self.executor_kind = self._declare('executor', 'events', 'rclpy executor: events or '
                                           'single_threaded', **ro)
        if self.executor_kind not in EXECUTORS:
            raise ValueError(f'executor must be one of {", ".join(EXECUTORS)}')
        self.trigger = self._declare('trigger', 'timer', 'What runs a control period: event '
                                     '(each new state sample, again on each stick sample) '
                                     'or timer (rate_hz)', **ro)
        if self.trigger not in TRIGGERS:
            raise ValueError(f'trigger must be one of {", ".join(TRIGGERS)}, got '
                             f'{self.trigger!r}')
        mapping = self._mapping(mapping_file, axis, sign)
        geometry = TailGeometry.from_aircraft(ac)
        self.loop = FbwLoop(PitchLaw(config, geometry), stale, joy_timeout, mapping)
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

        self._cmd = JointState(name=['elevator'], position=[0.0])
        self._status = JointState(name=list(STATUS_NAMES), position=[0.0] * len(STATUS_NAMES))
        self._was_stale = True
        self._last_sample = None      # node time of the last outputs sample (event trigger)
        cmd_qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)
        in_qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
        self.pub_cmd = self.create_publisher(JointState, SURFACES_TOPIC, cmd_qos)
        self.pub_status = self.create_publisher(JointState, STATUS_TOPIC, 10)
        self.create_subscription(JointState, '/ground_sim/state', self._on_state, in_qos)
        self.create_subscription(JointState, '/ground_sim/outputs', self._on_outputs, in_qos)
        self.create_subscription(Joy, '/joy', self._on_joy, qos_profile_sensor_data)
        self.create_service(Trigger, '~/reset', self._on_reset)
        self.timer = self.create_timer(1.0 / rate, self._tick if self.trigger == 'timer'
                                       else self._watchdog)
        self.get_logger().info(
            f'pitch law at {rate:g} Hz ({self.trigger}), SAS {"on" if sas else "off"}, protection '
            f'{"on" if prot else "off"}, stale timeout {stale * 1e3:.0f} ms, '
            f'{"sim" if self.get_parameter("use_sim_time").value else "wall"} time')

    def _declare(self, name, default, doc, read_only=False, float_range=None, int_range=None):
        d = ParameterDescriptor(description=doc, read_only=read_only)
        if float_range is not None:
            d.floating_point_range = _float_range(*float_range)
        if int_range is not None:
            d.integer_range = [IntegerRange(from_value=int_range[0], to_value=int_range[1],
                                            step=1)]
        return self.declare_parameter(name, default, d).value

    def _mapping(self, path, axis, sign):
        if path != 'none':
            try:
                return load_mapping(path or None)
            except FileNotFoundError:
                if path:
                    raise
                self.get_logger().warning(
                    f'config/joystick.yaml not found: pitch stick on axis {axis}, sign '
                    f'{sign:+g}, no deadman')
        return fallback_mapping(axis, sign)

    def _now(self):
        return self.get_clock().now().nanoseconds * 1e-9

    # -- parameters --------------------------------------------------------------------

    def _check_parameters(self, params):
        for p in params:
            if p.name in ('stale_timeout_s', 'joy_timeout_s') and not math.isfinite(p.value):
                return SetParametersResult(successful=False, reason=f'{p.name} must be finite')
        return SetParametersResult(successful=True)

    def _apply_parameters(self, params):
        switches = {}
        for p in params:
            if p.name in ('sas_enabled', 'protection_enabled'):
                switches[p.name] = bool(p.value)
            elif p.name == 'stale_timeout_s':
                self.loop.stale_timeout = float(p.value)
            elif p.name == 'joy_timeout_s':
                self.loop.joy_timeout = float(p.value)
        if switches:
            self.loop.update_switches(**switches)
            self.get_logger().info('law: ' + ', '.join(
                f'{k} = {str(v).lower()}' for k, v in switches.items()))

    # -- inputs -------------------------------------------------------------------------

    def _on_state(self, msg):
        bad = self.loop.on_state(msg.name, msg.position, self._now())
        if bad:
            self.get_logger().warning(
                f'/ground_sim/state: non-finite {", ".join(bad)} ignored',
                throttle_duration_sec=1.0)

    def _on_outputs(self, msg):
        bad = self.loop.on_outputs(msg.name, msg.position, self._now())
        if bad:
            self.get_logger().warning(
                f'/ground_sim/outputs: non-finite {", ".join(bad)} ignored',
                throttle_duration_sec=1.0)
        if self.trigger == 'event':
            self._last_sample = self._now()
            self._tick()

    def _on_joy(self, msg):
        if not self.loop.on_joy(msg.axes, msg.buttons, time.monotonic()):
            self.get_logger().warning(
                '/joy: sample cannot be mapped (axis missing or not finite): ignored',
                throttle_duration_sec=1.0)
        elif self.trigger == 'event':
            tick = self.loop.retick(time.monotonic())
            if tick is not None:
                self._publish(self.get_clock().now(), tick)

    def _on_reset(self, request, response):
        self.loop.reset()
        self._was_stale = True
        response.success = True
        response.message = 'pitch law reset; waiting for fresh inputs'
        return response

    # -- the control period ---------------------------------------------------------------

    def _watchdog(self):
        # event trigger: a period at each timer tick while no state sample came for
        # stale_timeout_s (reports stale, re-sends the held command)
        last = self._last_sample
        if last is None or self._now() - last > self.loop.stale_timeout:
            self._tick()

    def _tick(self):
        stamp = self.get_clock().now()
        jumps = self.loop.clock_jumps
        tick = self.loop.tick(stamp.nanoseconds * 1e-9, time.monotonic())
        if self.loop.clock_jumps != jumps:
            self.get_logger().warning('clock went back (simulator reset?): pitch law reset')
        self._publish(stamp, tick)

    def _publish(self, stamp, tick):
        stamp_msg = stamp.to_msg()
        if tick.elevator is not None:
            self._cmd.header.stamp = stamp_msg
            self._cmd.position[0] = tick.elevator
            self.pub_cmd.publish(self._cmd)
        self._status.header.stamp = stamp_msg
        self._status.position = tick.status
        self.pub_status.publish(self._status)
        log = self.get_logger()
        if tick.stale:
            held = ('no command yet' if tick.elevator is None
                    else f'holding elevator {tick.elevator:+.4f} rad')
            if not self._was_stale:
                log.warning(f'inputs stale ({tick.reason}): {held}')
            else:
                log.warning(f'inputs stale ({tick.reason}): {held}', throttle_duration_sec=2.0)
        elif self._was_stale:
            log.info('inputs fresh: pitch law running')
        self._was_stale = tick.stale


def _spin(node, executor):
    # spin_once with a timeout, not spin(): EventsExecutor.spin() holds the GIL, burns a
    # core and ignores SIGINT in this rclpy
    while node.context.ok():
        executor.spin_once(timeout_sec=0.1)
    return 0


def main(args=None):
    """
    Run the ``fbw`` node until SIGINT.

    Parameters
    ----------
    args : list of str, optional
        Command-line arguments for ``rclpy.init`` (``--ros-args ...``).

    """
    return run_node(FbwNode, lambda node: make_executor(node.executor_kind), _spin, args)


if __name__ == '__main__':
    sys.exit(main())
