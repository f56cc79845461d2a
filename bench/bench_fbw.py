"""
Cost of the pitch law and of the fbw loop, and the stick-to-state latency over ROS.

Run as a script (``.venv/bin/python bench/bench_fbw.py [--steps N]``); it prints a
Markdown table and one JSON object. What is measured:

Step cost (in this process, no DDS)
    ``PitchLaw.step`` with a new ``LawInputs`` per call; the fbw assembly
    (``FbwLoop.on_state`` + ``on_outputs`` with the full 12-state and outputs vectors that
    sim_node publishes, + ``law_inputs``); a whole ``FbwLoop`` period (assembly + freshness
    + law + status); and one period of the node, ``FbwNode._tick`` (the loop plus filling
    and publishing the command and the status, no subscriber). Median of ``REPEATS`` runs.
Latency (three processes: sim_node in ``realtime`` at rest, fbw_node on wall time, and
this bench's node)
    The bench publishes a ``/joy`` stick step (0 <-> 0.5 aft, deadman held, brakes on, idle)
    at a random instant (spacing uniform in 60-100 ms, so that the steps fall at every
    phase of the 100 Hz loops), at ``t0`` on the system clock, and records, on the same
    clock and in the same process (no clock offset to trust):

    - ``t_cmd``: arrival of the first ``/ground_sim/cmd/surfaces`` whose elevator crossed
      half-way to its new value, and that message's stamp ``t_tick``, the fbw period that
      computed it (fbw_node's ROS time is the system clock without ``use_sim_time``; same
      host, same clock);
    - ``t_state``: arrival of the first ``/ground_sim/command`` (the input in force, published
      with the state of the same tick) with the new elevator: the state integrated with it.

    Reported: ``t_tick - t0`` (the wait for the fbw period: sampling, 0 to 10 ms at
    100 Hz, plus the /joy transport), ``t_cmd - t_tick`` (law, publish, DDS, delivery: the
    pipeline proper), ``t_cmd - t0``, ``t_state - t_cmd`` (the wait for the sim tick, 0 to
    10 ms, plus integration and publication) and ``t_state - t0`` (stick to state), p50 and
    p99. Both fbw_node triggers are measured, the event trigger first (``latency``, the
    goals; what ``ground-sim up`` starts), then the timer (``latency_timer``).

    - ``timer``: the stick waits for the fbw period (uniform over 0-10 ms at 100 Hz, the
      steps being at random instants) and the command for the sim tick; the fbw timer and
      the sim loop run at the same rate on the same wall clock, so their phase offset stays
      about constant during a run: ``t_state - t_cmd`` is narrow, centred anywhere in
      0-10 ms depending on how the two processes started. Two sampling waits.
    - ``event``: the stick sample itself computes the period again
      (``FbwLoop.retick``), so ``t_tick - t0`` is only the /joy transport and the command
      leaves at once; one sampling wait remains, the sim tick's (uniform over 0-10 ms at
      100 Hz): a p99 of 5 ms needs the sim loop at 200 Hz or more (issue 14: 500 Hz).

    A step whose state did not arrive within ``STEP_TIMEOUT`` (a missed step) stays in the
    percentiles: each stage it did not complete counts as its lower bound, the time from
    the stage's start to the end of the window (the whole timeout for a stage that starts at
    ``t0``); ``missed`` counts them. Goals: no missed step, and stick to state p99 within
    :func:`latency_goal_ms` (one loop period + 2 ms below 500 Hz, 5 ms from 500 Hz on).

Step costs are the median and range of ``REPEATS`` repeats. Writes
``bench/results/fbw.json``; ``--provisional`` marks a short run on a busy machine.

"""

import argparse
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import time
import timeit

from _common import goal
from _common import machine_facts
from _common import REPO
from _common import ros_helpers
from _common import spread
from _common import write_result

REPEATS = 5
N_STEP = 20_000
N_TICK = 2_000
STICK = 0.5                   # [-] aft stick of the step
STEP_TIMEOUT = 0.2            # [s] wall time a step may take to show up
LATENCY_GOAL_MS = 5.0         # [ms] goal: stick to sim state, p99, at 500 Hz and above
LATENCY_MARGIN_MS = 2.0       # [ms] goal below 500 Hz: one sim loop period plus this


def latency_goal_ms(rate_hz):
    """
    The stick-to-state p99 goal [ms] at a sim loop of ``rate_hz`` [Hz].

    The state that carries a command leaves at the next sim tick, 0 to one period later,
    so no loop can do better than one period: below 500 Hz the goal is one period plus
    ``LATENCY_MARGIN_MS`` (12 ms at 100 Hz); from 500 Hz on it is ``LATENCY_GOAL_MS``.

    """
    return LATENCY_GOAL_MS if rate_hz >= 500 else 1e3 / rate_hz + LATENCY_MARGIN_MS


def _median_us(fn, number):
    """Median and range over ``REPEATS`` of ``fn``'s time per call [us]."""
    runs = timeit.repeat(fn, number=number, repeat=REPEATS)
    return spread(r / number * 1e6 for r in runs)


def bench_step_cost():
    """
    Time the law and the fbw loop in this process.

    Returns
    -------
    dict
        Microseconds per call (median and range): ``law_step``, ``fbw_assembly``,
        ``fbw_period``.

    """
    from ground_sim.aircraft import load_aircraft
    from ground_sim.fcs.control_laws import LawInputs
    from ground_sim.fcs.control_laws import load_pitch_law_config
    from ground_sim.fcs.control_laws import PitchLaw
    from ground_sim.fcs.control_laws import TailGeometry
    from ground_sim.runtime.fbw_loop import FbwLoop
    from ground_sim.flight.start import rest_simulator
    from ground_sim.pilots.mapping import load_mapping
    from ground_sim.state import OUTPUT_NAMES
    from ground_sim.state import STATE_NAMES

    cfg = load_pitch_law_config()
    ac = load_aircraft()
    geom = TailGeometry.from_aircraft(ac)
    law = PitchLaw(cfg, geom)

    def law_step():
        law.step(LawInputs(stick=0.3, q=0.02, theta=0.05, wow_nose=False, wow_main=True,
                           main_stroke=0.25, h_gear=0.0))

    sim = rest_simulator(ac)
    sim.reset()
    sn, sv = list(STATE_NAMES), list(sim.x[:12])
    on, ov = list(OUTPUT_NAMES), list(sim.y)
    loop = FbwLoop(PitchLaw(cfg, geom), 1e9, 1e9, load_mapping())
    loop.on_joy([0.0, -0.3, 0.0, 0.0, 0.0, 1.0], [0, 0, 0, 0, 1], 0.0)

    def assembly():
        loop.on_state(sn, sv, 0.0)
        loop.on_outputs(on, ov, 0.0)
        loop.law_inputs(loop.stick)

    def period():
        loop.on_state(sn, sv, 0.0)
        loop.on_outputs(on, ov, 0.0)
        loop.tick(0.0, 0.0)

    return {'law_step': _median_us(law_step, N_STEP),
            'fbw_assembly': _median_us(assembly, N_STEP),
            'fbw_period': _median_us(period, N_STEP)}


def bench_node_tick():
    """
    Time one period of the node (``FbwNode._tick``, two publications) in this process.

    Returns
    -------
    dict
        Microseconds per call (median and range): ``node_tick``, ``node_input_callbacks``.

    """
    import rclpy
    from sensor_msgs.msg import JointState

    from ground_sim.flight.start import rest_simulator
    from ground_sim.nodes.fbw_node import FbwNode
    from ground_sim.state import OUTPUT_NAMES
    from ground_sim.state import STATE_NAMES

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        node = FbwNode(context=ctx)
        node.loop.stale_timeout = 1e9
        sim = rest_simulator()
        sim.reset()
        state = JointState(name=list(STATE_NAMES), position=list(sim.x[:12]))
        outputs = JointState(name=list(OUTPUT_NAMES), position=list(sim.y))
        node._on_state(state)
        node._on_outputs(outputs)

        def callbacks():
            node._on_state(state)
            node._on_outputs(outputs)

        out = {'node_tick': _median_us(node._tick, N_TICK),
               'node_input_callbacks': _median_us(callbacks, N_TICK)}
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)
    return out


def _start(module, params, log):
    return ros_helpers.start_node(module, '--ros-args', *ros_helpers.param_args(params),
                                  stdout=log, stderr=subprocess.STDOUT, cwd=REPO)


def _pct(values, q):
    if not values:
        return math.nan
    s = sorted(values)
    return s[min(len(s) - 1, int(math.ceil(q * len(s))) - 1)]


def bench_latency(n_steps, log_dir, rate_hz=100, trigger='event'):
    """
    Measure the stick-to-command and stick-to-state latencies (see the module docstring).

    Parameters
    ----------
    n_steps : int
        Stick steps to time.
    log_dir : str
        Folder of the node logs.
    rate_hz : int
        fbw_node ``rate_hz`` and sim_node ``loop_rate_hz`` = ``publish_rate_hz`` [Hz] (a
        divisor of the 1000 Hz physics rate).
    trigger : str
        fbw_node ``trigger``: 'event' (a period on each state sample, computed again on
        each stick sample) or 'timer' (its own timer at ``rate_hz``).

    Returns
    -------
    dict
        Per stage ``{'p50_ms', 'p99_ms', 'min_ms', 'max_ms', 'n'}`` (missed steps
        included at their lower bound), and ``missed`` steps.

    """
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.experimental import EventsExecutor
    from sensor_msgs.msg import JointState
    from sensor_msgs.msg import Joy

    from ground_sim.fcs.control_laws import load_pitch_law_config
    from ground_sim.pilots.mapping import load_mapping

    mapping = load_mapping()
    logs = [open(os.path.join(log_dir, f'{n}.log'), 'w') for n in ('sim_node', 'fbw_node')]
    # the controller's inputs at the loop rate; above 100 Hz the other topics at 100 Hz
    aux = 100 if rate_hz > 100 and rate_hz % 100 == 0 else 0
    sim = _start('ground_sim.nodes.sim_node', {'clock_mode': 'realtime',
                                               'loop_rate_hz': int(rate_hz),
                                               'publish_rate_hz': int(rate_hz),
                                               'aux_publish_rate_hz': aux}, logs[0])
    fbw = _start('ground_sim.nodes.fbw_node', {'rate_hz': float(rate_hz), 'trigger': trigger},
                 logs[1])
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node('bench_fbw', context=ctx)
    clock = node.get_clock()
    cfg = load_pitch_law_config()
    # at rest (q = 0, on the ground): elevator 0 for a neutral stick, this for STICK
    e_step = -(cfg.k_ff + cfg.k_q) * STICK * cfg.q_max
    rec = {'cmd': None, 'state': None, 'target': 0.0, 'thr': 0.5 * e_step}

    def now_ns():
        return clock.now().nanoseconds

    def crossed(value):
        # the elevator for STICK is strongly negative, for 0 about 0: half-way test
        return value < rec['thr'] if rec['target'] > 0.0 else value > rec['thr']

    def on_cmd(msg):
        t = now_ns()
        if rec['cmd'] is None and rec.get('t0') and crossed(msg.position[0]):
            s = msg.header.stamp
            rec['cmd'] = (t, s.sec * 1_000_000_000 + s.nanosec)

    i_e = None

    def on_command(msg):
        nonlocal i_e
        t = now_ns()
        if i_e is None:
            i_e = list(msg.name).index('delta_e')
        if rec['state'] is None and rec.get('t0') and rec['cmd'] is not None \
                and crossed(msg.position[i_e]):
            rec['state'] = t

    diag = {}

    def on_diag(msg):
        for st in msg.status:
            vals = {kv.key: kv.value for kv in st.values}
            if 'overruns_total' in vals:
                diag['overruns'] = int(vals['overruns_total'])
                diag['slips'] = int(vals.get('slips_total', 0))

    pub = node.create_publisher(Joy, '/joy', 10)
    node.create_subscription(DiagnosticArray, '/diagnostics', on_diag, 10)
    node.create_subscription(JointState, '/ground_sim/cmd/surfaces', on_cmd, 10)
    node.create_subscription(JointState, '/ground_sim/command', on_command, 10)
    ex = EventsExecutor(context=ctx)
    ex.add_node(node)

    def joy(stick):
        axes = [0.0] * 6
        axes[mapping.pitch.axis] = -(mapping.pitch.deadband
                                     + stick * (1.0 - mapping.pitch.deadband))
        axes[mapping.throttle.axis] = 1.0       # idle
        axes[mapping.brake_left.axis] = -1.0    # full brakes: stay at rest
        buttons = [0] * 8
        for b in mapping.deadman_buttons:
            buttons[b] = 1
        msg = Joy(axes=axes, buttons=buttons)
        t0 = now_ns()
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(t0, 1_000_000_000)
        pub.publish(msg)
        return t0

    def spin(seconds, until=None):
        return ros_helpers.spin_for(ex, seconds, until, period=0.001)

    stages = {k: [] for k in ('fbw_wait', 'fbw_pipeline', 'stick_to_command',
                              'command_to_state', 'stick_to_state')}
    missed = 0
    try:
        ok = spin(30.0, lambda: node.count_subscribers('/joy') >= 2
                  and node.count_publishers('/ground_sim/cmd/surfaces') >= 1
                  and node.count_publishers('/ground_sim/command') >= 1)
        if not ok:
            raise RuntimeError(f'nodes did not come up; logs in {log_dir}')
        # settle: neutral stick until fbw commands from fresh inputs
        end = time.monotonic() + 2.0
        while time.monotonic() < end:
            joy(0.0)
            spin(0.02)
        rng = random.Random(1)
        over0, slip0 = diag.get('overruns', 0), diag.get('slips', 0)
        cpu0 = {p: _cpu_seconds(p) for p in (sim.pid, fbw.pid)}
        wall0 = time.monotonic()
        for k in range(n_steps + 1):
            target = STICK if k % 2 == 0 else 0.0
            rec.update(cmd=None, state=None, target=target, t0=None)
            rec['t0'] = t0 = joy(target)
            got = spin(STEP_TIMEOUT, lambda: rec['state'] is not None)
            # keep the joystick alive while waiting for the next step
            wait = rng.uniform(0.06, 0.10)
            end = time.monotonic() + wait
            while time.monotonic() < end:
                spin(min(0.02, max(end - time.monotonic(), 0.0)))
                joy(target)
            if k == 0:
                continue             # warm-up step
            ms = 1e-6
            t_end = t0 + int(STEP_TIMEOUT * 1e9)     # a stage not done: at least this
            if not got:
                missed += 1
            if rec['cmd'] is None:
                t_cmd = t_tick = t_end
            else:
                t_cmd, t_tick = rec['cmd']
            t_state = rec['state'] if got else max(t_end, t_cmd)
            stages['fbw_wait'].append((t_tick - t0) * ms)
            stages['fbw_pipeline'].append((t_cmd - t_tick) * ms if rec['cmd'] is not None
                                          else STEP_TIMEOUT * 1e3)
            stages['stick_to_command'].append((t_cmd - t0) * ms)
            stages['command_to_state'].append((t_state - t_cmd) * ms if rec['cmd'] is not None
                                              else STEP_TIMEOUT * 1e3)
            stages['stick_to_state'].append((t_state - t0) * ms)
        spin(1.2)                    # one more /diagnostics after the last step
        wall = time.monotonic() - wall0
        load = {name: (_cpu_seconds(p.pid) - cpu0[p.pid]) / wall
                for name, p in (('sim_node', sim), ('fbw_node', fbw))}
        window = {'overruns': diag.get('overruns', 0) - over0,
                  'slips': diag.get('slips', 0) - slip0, 'wall_s': wall,
                  'cpu_fraction': load}
    finally:
        ex.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
        ros_helpers.stop_node(fbw)
        ros_helpers.stop_node(sim)
        for f in logs:
            f.close()
    out = {k: {'p50_ms': _pct(v, 0.50), 'p99_ms': _pct(v, 0.99),
               'min_ms': min(v, default=math.nan), 'max_ms': max(v, default=math.nan),
               'n': len(v)} for k, v in stages.items()}
    out['missed'] = missed
    out['sim_loop'] = window
    return out


def _cpu_seconds(pid):
    """User + system CPU time [s] of a process so far (/proc/PID/stat)."""
    with open(f'/proc/{pid}/stat', encoding='ascii') as fh:
        fields = fh.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def main(argv=None):
    """
    Run the benchmarks, print the Markdown table and the JSON, write the result file.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (``--steps``, ``--rate``, ``--no-latency``,
        ``--provisional``).

    Returns
    -------
    int
        0, or 1 when a goal is missed (and is not a known miss): steps missed, p99.

    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--steps', type=int, default=150, help='stick steps to time')
    parser.add_argument('--rate', type=int, default=100,
                        help='fbw and sim loop rate of the latency run [Hz]')
    parser.add_argument('--trigger', choices=('both', 'event', 'timer'), default='both',
                        help='fbw_node trigger(s) of the latency runs (both: event, the '
                             'goal, then timer for comparison)')
    parser.add_argument('--no-latency', action='store_true', help='step costs only')
    parser.add_argument('--result', default=None,
                        help='result name (bench/results/NAME.json); default fbw, or fbw_<rate> '
                             'for another --rate')
    parser.add_argument('--provisional', action='store_true',
                        help='mark the result as a short run on a busy machine')
    args = parser.parse_args(argv)
    machine = machine_facts()
    os.environ.update(ros_helpers.ros_env(log_prefix='bench_fbw_log_'))
    cost = bench_step_cost()
    cost.update(bench_node_tick())
    print('| step cost | µs per call, median (range) |\n|---|---|')
    for k, v in cost.items():
        print(f'| {k} | {v["median"]:.2f} ({v["min"]:.2f}-{v["max"]:.2f}) |')
    result = {'step_cost_us': cost}
    goals = []
    if not args.no_latency:
        triggers = ('event', 'timer') if args.trigger == 'both' else (args.trigger,)
        for trigger in triggers:
            log_dir = tempfile.mkdtemp(prefix=f'bench_fbw_{trigger}_')
            lat = bench_latency(args.steps, log_dir, args.rate, trigger)
            print(f'\n| latency (realtime, {args.rate} Hz sim loop, fbw {trigger}) | p50 [ms] | '
                  'p99 [ms] | min [ms] | max [ms] | n |\n|---|---|---|---|---|---|')
            for k, v in lat.items():
                if isinstance(v, dict) and 'p50_ms' in v:
                    print(f'| {k} | {v["p50_ms"]:.2f} | {v["p99_ms"]:.2f} | '
                          f'{v["min_ms"]:.2f} | {v["max_ms"]:.2f} | {v["n"]} |')
            print(f'\nmissed steps: {lat["missed"]} (counted at >= {STEP_TIMEOUT * 1e3:g} ms; '
                  f'logs in {log_dir}); sim loop: {lat["sim_loop"]}')
            # the first trigger is the one of the goals ('latency'; event unless told)
            key = 'latency' if trigger == triggers[0] else f'latency_{trigger}'
            result[key] = dict(lat, rate_hz=args.rate, trigger=trigger,
                               step_timeout_ms=STEP_TIMEOUT * 1e3)
        lat = result['latency']
        p99 = lat['stick_to_state']['p99_ms']
        goals = [goal('no_missed_steps', lat['missed'] == 0, lat['missed'], '0', 'steps'),
                 goal('no_sim_overruns', lat['sim_loop']['overruns'] == 0,
                      lat['sim_loop']['overruns'], '0', 'overruns'),
                 goal('stick_to_state_p99', p99 <= latency_goal_ms(args.rate), round(p99, 2),
                      f'<= {latency_goal_ms(args.rate):g}' + (
                          ' (one loop period + 2)' if args.rate < 500 else ''), 'ms')]
    print(json.dumps(result))
    command = '.venv/bin/python bench/bench_fbw.py' + (
        f' --steps {args.steps}' if args.steps != 150 else '') + (
        f' --rate {args.rate}' if args.rate != 100 else '') + (
        f' --trigger {args.trigger}' if args.trigger != 'both' else '') + (
        ' --no-latency' if args.no_latency else '')
    name = args.result or ('fbw' if args.rate == 100 else f'fbw_{args.rate}')
    if name != 'fbw':
        command += f' --result {name}' if args.result else ''
    return write_result(name, command, result, goals,
                        {'step_cost': REPEATS, 'latency_steps': args.steps}, machine,
                        provisional=args.provisional,
                        settings={'steps': args.steps, 'rate_hz': args.rate,
                                  'trigger': args.trigger, 'latency': not args.no_latency})


if __name__ == '__main__':
    sys.exit(main())
