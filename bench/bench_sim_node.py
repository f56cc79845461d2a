"""
Timing of the simulator node in real time, against a bare rclpy timer node, and in fast mode.

Run as a script::

    .venv/bin/python bench/bench_sim_node.py [--seconds 60] [--loop-rate 100]
        [--executor events|single_threaded]

It starts, as separate processes, the sim node (real time, 1 kHz physics, 100 Hz
publishing, ``--loop-rate`` ticks per second) and a bare rclpy node whose only work is a
steady-clock timer at the same rate on the same executor type, both on a private domain
(LOCALHOST discovery, inside ``unshare -rn`` when the machine allows it is up to the
caller). Measured over the same wall-clock window of ``--seconds``:

Sim node
    From its own ``/diagnostics``, whose window is made to be exactly the measurement
    (``~/reset`` restarts the statistics, then ``diagnostics_period`` is set to the window
    length): achieved loop rate, period error ``|interval - period|`` p50/p99/max,
    lateness after the absolute deadline, time per tick, overruns, slips. Arrival rate of
    ``/ground_sim/odom`` in this process.
Bare timer node
    Its callback times (``time.perf_counter``): rate and the same period error figures.
Both
    CPU from ``/proc/<pid>/stat`` (utime + stime over the window, % of one core).
Fast mode
    After the real-time window: ``~/pause``, ``~/reset``, full throttle, brakes off and a
    fixed elevator sent while paused (commands that never expire), then ``clock_mode``
    fast until the calibrated airspeed passes V_R; the real-time factor of that run, and
    the time to V_R against the pure :class:`ground_sim.sim.Simulator` with the same
    input (interpolated between the 100 Hz samples).

The output is a Markdown table, then one JSON object with every figure; the result goes
to ``bench/results/sim_node.json`` (``--provisional`` marks a short run on a busy
machine). One window (``repeats`` 1): the percentiles are over its ticks. Goals: physics
steps per wall second within ``RATE_TOLERANCE`` of ``physics_rate_hz`` (the loop's wake-up
rate is reported: a caught-up overrun integrates several ticks in one wake-up), no
overrun, no slip, and the node's time to V_R in fast mode within ``VR_TOLERANCE_MS`` of
the pure simulator's.

"""

import argparse
import json
import math
import os
import random
import subprocess
import sys
import time

import numpy as np

from _common import goal
from _common import machine_facts
from _common import REPO
from _common import ros_helpers
from _common import write_result

CLK_TCK = os.sysconf('SC_CLK_TCK')
RATE_TOLERANCE = 1e-3        # [-] relative loop-rate error allowed
VR_TOLERANCE_MS = 1.0        # [ms] time to V_R, node (fast mode) vs pure simulator


def cpu_seconds(pid):
    """
    Return the CPU time (user + system) of a process so far.

    Parameters
    ----------
    pid : int
        Process id.

    Returns
    -------
    float
        [s]

    """
    with open(f'/proc/{pid}/stat', encoding='ascii') as fh:
        fields = fh.read().rsplit(')', 1)[1].split()
    # fields[0] is the state (field 3 of stat); utime and stime are fields 14 and 15
    return (int(fields[11]) + int(fields[12])) / CLK_TCK


def period_stats(times, period):
    """
    Return rate and period-error figures of callback times.

    Parameters
    ----------
    times : array_like
        Callback times [s].
    period : float
        Nominal period [s].

    Returns
    -------
    dict
        ``rate_hz``, ``ticks``, ``period_error_ms`` (p50, p99, max) and ``late_ticks`` (the
        intervals longer than two periods: a tick late by more than a period).

    """
    t = np.asarray(times, dtype=float)
    if t.size < 3:
        return {'rate_hz': math.nan, 'period_error_ms': [math.nan] * 3, 'ticks': int(t.size)}
    err = np.abs(np.diff(t) - period) * 1e3
    return {'rate_hz': (t.size - 1) / (t[-1] - t[0]), 'ticks': int(t.size),
            'period_error_ms': [float(np.percentile(err, 50)), float(np.percentile(err, 99)),
                                float(err.max())],
            'late_ticks': int((err > period * 1e3).sum())}


def bare_timer_main(rate, executor, start_at, seconds):
    """
    Run the bare timer node; print its figures as JSON when the window is over.

    Parameters
    ----------
    rate : float
        Timer rate [Hz].
    executor : str
        'events' or 'single_threaded'.
    start_at : float
        ``time.time()`` at which the measured window starts [s].
    seconds : float
        Window length [s].

    """
    import rclpy
    from rclpy.clock import Clock
    from rclpy.clock_type import ClockType

    from ground_sim.nodes._run import make_executor
    rclpy.init()
    node = rclpy.create_node('bare_timer')
    times = np.zeros(int(rate * (seconds + 30)) + 16)
    count = [0]

    def tick():
        if count[0] < times.size:
            times[count[0]] = time.perf_counter()
            count[0] += 1

    node.create_timer(1.0 / rate, tick, clock=Clock(clock_type=ClockType.STEADY_TIME))
    ex = make_executor(executor)
    ex.add_node(node)
    offset = time.perf_counter() - time.time()
    t0 = start_at + offset
    t1 = t0 + seconds
    cpu0 = None
    while time.perf_counter() < t1 and rclpy.ok():
        if cpu0 is None and time.perf_counter() >= t0:
            cpu0 = cpu_seconds(os.getpid())
        ex.spin_once(timeout_sec=0.05)
    cpu = cpu_seconds(os.getpid()) - (cpu0 or 0.0)
    t = times[:count[0]]
    t = t[(t >= t0) & (t <= t1)]
    out = period_stats(t, 1.0 / rate)
    out['cpu_percent'] = 100.0 * cpu / seconds
    print(json.dumps(out), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()


class Client:
    """A client node in this process, spun with spin_once loops."""

    def __init__(self):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        self.node = rclpy.create_node(f'bench_client_{random.randint(0, 1 << 30)}')
        self.ex = SingleThreadedExecutor()
        self.ex.add_node(self.node)

    def spin_until(self, cond, timeout):
        """Spin until ``cond()``; raise TimeoutError after ``timeout`` s."""
        end = time.monotonic() + timeout
        while not cond():
            if time.monotonic() > end:
                raise TimeoutError
            self.ex.spin_once(timeout_sec=0.01)

    def call(self, srv_type, name, request=None, timeout=30.0):
        """Call a service, return the response."""
        cli = self.node.create_client(srv_type, name)
        self.spin_until(cli.service_is_ready, timeout)
        fut = cli.call_async(request or srv_type.Request())
        self.spin_until(fut.done, timeout)
        self.node.destroy_client(cli)
        return fut.result()

    def set_params(self, **values):
        """Set parameters of /ground_sim; return the results."""
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter
        req = SetParameters.Request(parameters=[
            Parameter(k.replace('__', '.'), value=v).to_parameter_msg()
            for k, v in values.items()])
        return self.call(SetParameters, '/ground_sim/set_parameters', req).results


def pure_time_to_vr(u, v_r):
    """Return the time [s] of the first physics step with v_cal >= v_r (pure simulator)."""
    from ground_sim.flight.start import rest_simulator
    from ground_sim.state import Y
    sim = rest_simulator()
    sim.reset()
    t0 = time.perf_counter()
    while True:
        r = sim.step(u)
        if r.y[Y.V_CAL] >= v_r:
            return r.t, time.perf_counter() - t0


def fast_run(client, v_r, elevator):
    """Measure the time to V_R and the real-time factor of the node in fast mode."""
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray
    from std_srvs.srv import SetBool
    from std_srvs.srv import Trigger

    from ground_sim.aircraft import load_aircraft
    from ground_sim.state import OUTPUT_NAMES
    from ground_sim.state import U
    aircraft = load_aircraft()
    u = np.zeros(8)
    u[U.THROTTLE_L] = u[U.THROTTLE_R] = 1.0
    u[U.DELTA_E] = elevator
    u[U.DELTA_IH] = aircraft.actuators.stabilizer_takeoff
    node = client.node
    outputs = []
    command = []
    node.create_subscription(JointState, '/ground_sim/outputs', outputs.append, 1000)
    node.create_subscription(JointState, '/ground_sim/command', command.append, 10)
    pubs = [node.create_publisher(Float64MultiArray, f'/ground_sim/cmd/{n}', 10)
            for n in ('throttle', 'brakes')]
    srf = node.create_publisher(JointState, '/ground_sim/cmd/surfaces', 10)
    client.call(SetBool, '/ground_sim/pause', SetBool.Request(data=True))
    client.set_params(commands__throttle_timeout=0.0, commands__brakes_timeout=0.0,
                      commands__surfaces_timeout=0.0)
    client.call(Trigger, '/ground_sim/reset')
    client.spin_until(lambda: all(p.get_subscription_count() for p in pubs + [srf]), 20.0)
    end = time.monotonic() + 10.0
    while not (command and np.array_equal(np.array(command[-1].position), u)):
        pubs[0].publish(Float64MultiArray(data=[1.0, 1.0]))
        pubs[1].publish(Float64MultiArray(data=[0.0, 0.0]))
        srf.publish(JointState(name=['elevator'], position=[elevator]))
        t = time.monotonic() + 0.2
        while time.monotonic() < t:
            client.ex.spin_once(timeout_sec=0.02)
        if time.monotonic() > end:
            raise TimeoutError('command not taken by the node')
    outputs.clear()
    vcal = OUTPUT_NAMES.index('v_cal')
    t_wall = time.perf_counter()
    client.set_params(clock_mode='fast')
    client.spin_until(lambda: outputs and outputs[-1].position[vcal] >= v_r, 120.0)
    wall = time.perf_counter() - t_wall
    client.call(SetBool, '/ground_sim/pause', SetBool.Request(data=True))
    samples = [(m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec, m.position[vcal])
               for m in outputs]
    k = next(i for i, (_, v) in enumerate(samples) if v >= v_r)
    (t0, v0), (t1, v1) = samples[k - 1], samples[k]
    t_node = t0 + (v_r - v0) / (v1 - v0) * (t1 - t0)
    t_pure, pure_wall = pure_time_to_vr(u, v_r)
    return {'t_vr_node_s': t_node, 't_vr_pure_s': t_pure,
            'difference_ms': (t_node - t_pure) * 1e3,
            'sample_interval_s': t1 - t0, 'received_samples': len(samples),
            'wall_s': wall, 'real_time_factor': t1 / wall,
            'pure_simulator_rtf': t_pure / pure_wall}


def run(args):
    """Run the benchmark; return the figures."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from nav_msgs.msg import Odometry
    from std_srvs.srv import Trigger

    from ground_sim.aircraft import load_aircraft
    from ground_sim.linear.cases import rotation_speed
    env = ros_helpers.ros_env(log_dir=os.path.join('/tmp', f'bench_sim_node_{os.getpid()}'))
    os.environ.update({k: env[k] for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE',
                                           'ROS_LOG_DIR')})
    rclpy.init()
    client = Client()
    odom = []
    diags = []
    client.node.create_subscription(Odometry, '/ground_sim/odom',
                                    lambda m: odom.append(time.perf_counter()), 100)
    client.node.create_subscription(DiagnosticArray, '/diagnostics', diags.append, 10)
    sim = subprocess.Popen(
        [sys.executable, '-m', 'ground_sim.nodes.sim_node', '--ros-args',
         '-p', f'loop_rate_hz:={args.loop_rate}', '-p', f'executor:={args.executor}',
         '-p', 'physics_rate_hz:=1000', '-p', 'publish_rate_hz:=100',
         '-p', f'output_dir:={env["ROS_LOG_DIR"]}'],
        env=env, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    bare = None
    try:
        client.spin_until(lambda: len(odom) > 50, 60.0)
        start_at = time.time() + 3.0
        bare = subprocess.Popen(
            [sys.executable, os.path.abspath(__file__), '--bare-timer', str(args.loop_rate),
             '--executor', args.executor, '--start-at', repr(start_at),
             '--seconds', repr(args.seconds)],
            env=env, cwd=REPO, stdout=subprocess.PIPE, text=True)
        while time.time() < start_at:
            client.ex.spin_once(timeout_sec=0.01)
        client.call(Trigger, '/ground_sim/reset')
        client.set_params(diagnostics_period=float(args.seconds))
        diags.clear()
        cpu0 = cpu_seconds(sim.pid)
        n0 = len(odom)
        t0 = time.perf_counter()
        end = t0 + args.seconds
        while time.perf_counter() < end:
            client.ex.spin_once(timeout_sec=0.01)
        cpu_sim = cpu_seconds(sim.pid) - cpu0
        odom_rate = (len(odom) - n0) / (time.perf_counter() - t0)
        client.spin_until(lambda: diags, 10.0)
        loop = {kv.key: kv.value for kv in diags[0].status[0].values}
        bare_out, _ = bare.communicate(timeout=60.0)
        bare_fig = json.loads(bare_out.strip().splitlines()[-1])
        client.set_params(diagnostics_period=1.0)
        v_r = rotation_speed(load_aircraft())
        fast = fast_run(client, v_r, -2.0 * math.pi / 180.0)
    finally:
        ros_helpers.stop_node(sim)
        if bare is not None:
            ros_helpers.stop_node(bare)
        client.node.destroy_node()
        rclpy.try_shutdown()
    f = float
    return {
        'seconds': args.seconds, 'executor': args.executor, 'loop_rate_hz': args.loop_rate,
        'physics_rate_hz': 1000, 'publish_rate_hz': 100,
        'sim_node': {
            'loop_rate_hz': f(loop['loop_rate_hz']),
            'physics_steps_per_s': f(loop['physics_steps_per_s']),
            'publish_rate_hz': f(loop['publish_rate_hz']),
            'odom_arrival_rate_hz': odom_rate,
            'period_error_ms': [f(loop['period_error_p50_ms']), f(loop['period_error_p99_ms']),
                                f(loop['period_error_max_ms'])],
            'lateness_ms': [f(loop['lateness_p50_ms']), f(loop['lateness_p99_ms']),
                            f(loop['lateness_max_ms'])],
            'tick_work_ms': [f(loop['tick_work_p50_ms']), f(loop['tick_work_p99_ms']),
                             f(loop['tick_work_max_ms'])],
            'overruns': int(loop['overruns_total']), 'slips': int(loop['slips_total']),
            'real_time_factor': f(loop['real_time_factor']),
            'cpu_percent': 100.0 * cpu_sim / args.seconds,
        },
        'bare_timer': bare_fig,
        'fast': fast,
    }


def table(res):
    """Format the figures as a Markdown table."""
    s, b, fa = res['sim_node'], res['bare_timer'], res['fast']

    def trio(v):
        return ' / '.join(f'{x:.3f}' for x in v)

    lines = [
        f'Real time, {res["seconds"]:g} s, executor {res["executor"]}, loop '
        f'{res["loop_rate_hz"]} Hz, physics 1000 Hz, publishing 100 Hz',
        '',
        '| | rate [Hz] | period error p50 / p99 / max [ms] | overruns | CPU [% core] |',
        '|---|---|---|---|---|',
        f'| sim node loop | {s["loop_rate_hz"]:.2f} | {trio(s["period_error_ms"])} | '
        f'{s["overruns"]} (slips {s["slips"]}) | {s["cpu_percent"]:.1f} |',
        f'| bare rclpy timer | {b["rate_hz"]:.2f} | {trio(b["period_error_ms"])} | - | '
        f'{b["cpu_percent"]:.1f} |',
        '',
        f'Sim node: physics {s["physics_steps_per_s"]:.1f} steps/s, published '
        f'{s["publish_rate_hz"]:.2f} Hz, odometry received {s["odom_arrival_rate_hz"]:.2f} Hz, '
        f'lateness p50/p99/max {trio(s["lateness_ms"])} ms, work per tick '
        f'{trio(s["tick_work_ms"])} ms, RTF {s["real_time_factor"]:.4f}.',
        f'Fast mode: RTF {fa["real_time_factor"]:.1f} (pure simulator '
        f'{fa["pure_simulator_rtf"]:.0f}); time to V_R node {fa["t_vr_node_s"]:.4f} s, pure '
        f'{fa["t_vr_pure_s"]:.4f} s, difference {fa["difference_ms"]:.3f} ms.',
    ]
    return '\n'.join(lines)


def goals_of(res):
    """
    The goal checks of a run.

    Parameters
    ----------
    res : dict
        The figures of :func:`run`.

    Returns
    -------
    list of dict

    """
    s, fa = res['sim_node'], res['fast']
    rate_err = abs(s['physics_steps_per_s'] / res['physics_rate_hz'] - 1.0)
    return [
        goal('physics_rate', rate_err <= RATE_TOLERANCE, round(s['physics_steps_per_s'], 2),
             f'{res["physics_rate_hz"]} within {RATE_TOLERANCE:.1%}', 'steps/s'),
        goal('no_overruns', s['overruns'] == 0, s['overruns'], '0', 'ticks'),
        goal('no_slips', s['slips'] == 0, s['slips'], '0', 'slips'),
        goal('fast_time_to_vr', abs(fa['difference_ms']) < VR_TOLERANCE_MS,
             round(fa['difference_ms'], 3), f'|node - pure| < {VR_TOLERANCE_MS:g}', 'ms'),
    ]


def main(argv=None):
    """Parse the arguments and run (or run the bare timer node); write the result file."""
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    p.add_argument('--seconds', type=float, default=60.0, help='measured window [s]')
    p.add_argument('--loop-rate', type=int, default=100, help='sim node loop rate [Hz]')
    p.add_argument('--executor', default='events', choices=('events', 'single_threaded'))
    p.add_argument('--provisional', action='store_true',
                   help='mark the result as a short run on a busy machine')
    p.add_argument('--bare-timer', type=float, default=None, help=argparse.SUPPRESS)
    p.add_argument('--start-at', type=float, default=None, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.bare_timer:
        bare_timer_main(args.bare_timer, args.executor, args.start_at, args.seconds)
        return 0
    machine = machine_facts()
    res = run(args)
    print(table(res))
    print(json.dumps(res))
    command = f'.venv/bin/python bench/bench_sim_node.py --seconds {args.seconds:g}'
    if args.loop_rate != 100:
        command += f' --loop-rate {args.loop_rate}'
    if args.executor != 'events':
        command += f' --executor {args.executor}'
    return write_result('sim_node', command, res, goals_of(res), 1, machine,
                        provisional=args.provisional,
                        settings={'seconds': args.seconds, 'loop_rate_hz': args.loop_rate,
                                  'executor': args.executor})


if __name__ == '__main__':
    sys.exit(main())
