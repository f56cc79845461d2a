"""
Soak test of the real-time bring-up: takeoff after takeoff for ``--minutes`` (default 10).

Run ``.venv/bin/python bench/bench_soak.py [--minutes 10]`` (``make soak``). It starts the
processes of ``ground-sim up --record`` through :mod:`ground_sim.nodes.bringup` (its
``node_commands`` and ``Children``): ``recorder`` (every topic to one MCAP file),
``sim_node`` (``config/sim.yaml``: 1 kHz physics, 100 Hz loop and publishing, real time),
``fbw_node`` (wall clock, 100 Hz) and ``scripted_pilot`` flying ``normal_takeoff_fbw``,
each in its own process, as the bring-up does. This process is a small ROS node that
starts the sim clock, then loops: when the pilot's profile is done (the pilot exits 0 at
35 ft) it calls the sim's ``~/reset`` (at rest on the runway) and the fbw node's
``~/reset``, and starts a new pilot process; until the time is up. Then it stops the
children as the bring-up does (pilot, fbw, sim, recorder last, each SIGINT then SIGKILL).

Measured
--------
Loop overruns and slips
    ``overruns_total`` and ``slips_total`` of the sim's ``/diagnostics`` (cumulative over
    the node's life; resets do not clear them), the last value received, and the worst
    ``tick_work_max_ms`` and ``lateness_max_ms`` of the 1 s windows.
Lost messages
    Every state publication of the sim (its 12 state topics, ``/clock`` included) is
    stamped ``k / publish_rate_hz`` of simulation time since the last reset, k = 0, 1, 2,
    ... with no hole (an overrun is caught up, not skipped), on every topic. From the MCAP
    (header stamps read from the CDR): per run between resets, the sim published k = 0 ..
    k_max on each topic, k_max the largest stamp seen on any of them (in the first run
    from each topic's first message: the recorder subscribes to a topic when it discovers
    it, after the sim's first publications); ``published`` = those, ``recorded`` = those in
    the file, ``lost`` = the difference. The fbw node publishes ``/fbw/status`` every period
    and ``/ground_sim/cmd/surfaces`` with the same stamp when the status says
    ``commanding``: each is expected at the stamps the other (or the flag) proves. A
    publication lost on every topic at once, or the sim's very last one, goes uncounted.
Memory
    RSS (``/proc/<pid>/status`` VmRSS) of each process every ``SAMPLE_PERIOD`` s; the slope
    of a least-squares line [MiB/min] after the warm-up (the first ``WARMUP_FRACTION`` of
    the run, at most 60 s), and the growth over that part. The pilot restarts each takeoff:
    its peak RSS only.
CPU
    (utime + stime) of each process over its life in the run, % of one core.
The control
    A bare rclpy timer node (``bench_sim_node.py --bare-timer``: no work, the same executor)
    at the sim's 100 Hz in the same window: its period errors and the ticks it was late by
    more than a period say how much of the sim's lateness the machine itself caused.

Goals: 0 overruns, 0 slips, 0 lost, every takeoff completed (pilot exit 0, at least one),
and flat memory (each long-lived process's slope below ``MEMORY_SLOPE_GOAL`` MiB/min).
Writes ``bench/results/soak.json`` (exit 1 on a missed goal); ``--provisional`` marks a
short run on a busy machine. ``--keep DIR`` keeps the MCAP and the node logs.

"""

import argparse
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import time

from _common import goal
from _common import HERE
from _common import machine_facts
from _common import REPO
from _common import write_result

CLK_TCK = os.sysconf('SC_CLK_TCK')
SAMPLE_PERIOD = 2.0           # [s] RSS and CPU sampling
WARMUP_FRACTION = 0.2         # [-] of the run left out of the memory slope (at most 60 s)
MEMORY_SLOPE_GOAL = 0.5       # [MiB/min] "flat": largest slope of a long-lived process
PROFILE = 'normal_takeoff_fbw'
BARE_RATE_HZ = 100            # [Hz] the bare-timer control (the sim's loop rate)
BARE_DELAY = 2.0              # [s] from the clock start to the control's window
LONG_LIVED = ('sim_node', 'fbw_node', 'recorder')
FBW_TOPICS = ('/ground_sim/cmd/surfaces', '/fbw/status')
#: latched topics, published once per scenario load, not on the publication grid
LATCHED_TOPICS = ('/ground_sim/scenario',)


def proc_sample(pid):
    """
    RSS and CPU time of a process.

    Parameters
    ----------
    pid : int

    Returns
    -------
    tuple or None
        (RSS [MiB], user + system CPU time [s]); None once the process is gone.

    """
    try:
        with open(f'/proc/{pid}/status', encoding='ascii') as fh:
            rss = next(int(line.split()[1]) for line in fh if line.startswith('VmRSS:'))
        with open(f'/proc/{pid}/stat', encoding='ascii') as fh:
            fields = fh.read().rsplit(')', 1)[1].split()
    except (OSError, StopIteration):
        return None
    return rss / 1024.0, (int(fields[11]) + int(fields[12])) / CLK_TCK


def slope_per_min(samples, t_from):
    """
    Least-squares slope of RSS against time.

    Parameters
    ----------
    samples : list of (float, float)
        (time [s], RSS [MiB]).
    t_from : float
        Samples before this time [s] are left out (warm-up).

    Returns
    -------
    dict
        ``slope_mib_per_min``, ``growth_mib`` (line over the window), ``first_mib``,
        ``last_mib``, ``peak_mib``, ``n``; NaN slope with fewer than 3 samples.

    """
    pts = [(t, r) for t, r in samples if t >= t_from]
    out = {'n': len(pts), 'peak_mib': max((r for _, r in samples), default=float('nan')),
           'first_mib': pts[0][1] if pts else float('nan'),
           'last_mib': pts[-1][1] if pts else float('nan')}
    if len(pts) < 3:
        return dict(out, slope_mib_per_min=float('nan'), growth_mib=float('nan'))
    n = len(pts)
    mt = sum(t for t, _ in pts) / n
    mr = sum(r for _, r in pts) / n
    stt = sum((t - mt) ** 2 for t, _ in pts)
    slope = sum((t - mt) * (r - mr) for t, r in pts) / stt     # [MiB/s]
    return dict(out, slope_mib_per_min=60.0 * slope,
                growth_mib=slope * (pts[-1][0] - pts[0][0]))


def _stamp_ns(data):
    """Header stamp of a CDR message whose first field is a builtin_interfaces/Time [ns]."""
    sec, nanosec = struct.unpack_from('<iI', data, 4)
    return sec * 1_000_000_000 + nanosec


def count_losses(path):
    """
    Published against recorded messages of the sim and the fbw node, from the MCAP.

    Parameters
    ----------
    path : str
        The recording (read with mcap's indexed reader, so it must be complete).

    Returns
    -------
    dict
        ``sim`` and ``fbw``: ``topics``, ``published`` (the publications the stamps
        prove), ``recorded`` (of those, in the file), ``lost`` (the difference),
        ``extra`` (messages outside that series, e.g. ``/ground_sim/command`` republished
        while paused) and ``lost_by_topic``; ``sim`` also ``runs`` (between resets) and
        ``publications``; ``recorded_by_topic``.

    """
    from mcap.reader import make_reader
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState
    stamps = {}
    commanding = set()
    with open(path, 'rb') as fh:
        # mcap's indexed reader: it also checks that the recorder closed the file properly
        for _, channel, message in make_reader(fh).iter_messages(log_time_order=True):
            topic = channel.topic
            if topic in LATCHED_TOPICS:
                continue
            if topic == '/clock' or (topic.startswith('/ground_sim/')
                                     and not topic.startswith('/ground_sim/cmd/')) \
                    or topic in FBW_TOPICS:
                stamp = _stamp_ns(message.data)
                stamps.setdefault(topic, []).append(stamp)
                if topic == '/fbw/status':
                    status = deserialize_message(message.data, JointState)
                    if status.position[list(status.name).index('commanding')] > 0.5:
                        commanding.add(stamp)
    result = {'recorded_by_topic': {t: len(v) for t, v in stamps.items()}}
    sim_topics = sorted(t for t in stamps if t not in FBW_TOPICS)
    # sim: publication index k = stamp / period, restarting at 0 at each reset
    state = stamps.get('/ground_sim/state', [])
    diffs = sorted(b - a for a, b in zip(state, state[1:]) if b > a)
    period = diffs[len(diffs) // 2] if diffs else 10_000_000
    runs = {}
    for topic in sim_topics:
        run, prev = 0, None
        for s in stamps[topic]:
            k = int(round(s / period))
            if prev is not None and k < prev - 1:
                run += 1
            runs.setdefault(run, {}).setdefault(topic, []).append(k)
            prev = k
    publications = 0
    lost_by_topic = dict.fromkeys(sim_topics, 0)
    present = extra = 0
    for run, by_topic in runs.items():
        k_max = max(max(ks) for ks in by_topic.values())
        publications += k_max + 1
        for topic in sim_topics:
            ks = by_topic.get(topic, [])
            # the first run from the topic's first message: the recorder subscribes to each
            # topic when it discovers it, after the sim's first publications
            k0 = min(ks, default=k_max + 1) if run == 0 else 0
            expected = set(range(k0, k_max + 1))
            seen = set(ks) & expected
            lost_by_topic[topic] += len(expected) - len(seen)
            present += len(seen)
            extra += len(ks) - len(seen)
    lost = sum(lost_by_topic.values())
    result['sim'] = {'topics': len(sim_topics), 'runs': len(runs),
                     'publication_period_s': period * 1e-9, 'publications': publications,
                     'published': present + lost, 'recorded': present, 'lost': lost,
                     'extra': extra, 'lost_by_topic': lost_by_topic}
    # fbw: a status every period (with 'commanding' = 1 when a command went out, same stamp)
    cmd = set(stamps.get('/ground_sim/cmd/surfaces', []))
    status = set(stamps.get('/fbw/status', []))
    expected = {'/ground_sim/cmd/surfaces': commanding | cmd, '/fbw/status': status | cmd}
    got = {'/ground_sim/cmd/surfaces': cmd, '/fbw/status': status}
    lost_fbw = {t: len(expected[t] - got[t]) for t in FBW_TOPICS}
    recorded = sum(len(got[t]) for t in FBW_TOPICS)
    result['fbw'] = {'topics': len(FBW_TOPICS), 'published': recorded + sum(lost_fbw.values()),
                     'recorded': recorded, 'lost': sum(lost_fbw.values()),
                     'extra': sum(len(stamps.get(t, [])) - len(got[t]) for t in FBW_TOPICS),
                     'lost_by_topic': lost_fbw}
    return result


class Watcher:
    """This process's ROS node: diagnostics, the sim clock, the resets."""

    def __init__(self):
        from diagnostic_msgs.msg import DiagnosticArray
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from std_srvs.srv import Trigger
        self.node = rclpy.create_node('soak')
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.diag = {}
        self.worst = {'tick_work_max_ms': 0.0, 'lateness_max_ms': 0.0}
        self.diag_count = 0
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diag, 50)
        # readiness and the clock: the bring-up's own (nodes.bringup.StartUp)
        from ground_sim.nodes.bringup import StartUp
        self.startup = StartUp(self.node)
        self.reset_sim = self.node.create_client(Trigger, '/ground_sim/reset')
        self.reset_fbw = self.node.create_client(Trigger, '/fbw/reset')

    def _on_diag(self, msg):
        for status in msg.status:
            if status.name != 'ground_sim: loop':
                continue
            values = {kv.key: kv.value for kv in status.values}
            if values.get('clock_mode') != 'realtime':
                continue
            self.diag = values
            self.diag_count += 1
            for key in self.worst:
                try:
                    self.worst[key] = max(self.worst[key], float(values[key]))
                except (KeyError, ValueError):
                    pass

    def spin_for(self, seconds):
        """Serve callbacks for ``seconds`` [s] of wall time."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=min(0.05, max(end - time.monotonic(), 0.0)))

    def call(self, client, request, timeout=10.0):
        """Call a service; return the response (None on timeout)."""
        end = time.monotonic() + timeout
        while not client.service_is_ready():
            if time.monotonic() > end:
                return None
            self.executor.spin_once(timeout_sec=0.05)
        future = client.call_async(request)
        while not future.done():
            if time.monotonic() > end:
                return None
            self.executor.spin_once(timeout_sec=0.05)
        return future.result()

    def ready(self, names):
        """True when every node in ``names`` answers (:meth:`StartUp.waiting_for`) and the
        reset services are up."""
        return (not self.startup.waiting_for(names) and self.reset_sim.service_is_ready()
                and self.reset_fbw.service_is_ready())

    def start_clock(self):
        """Switch the sim to ``clock_mode`` realtime; return (ok, reason)."""
        return self.startup.set_clock_mode(self.executor, 'realtime')

    def reset(self):
        """Reset the sim (at rest) and the fbw law; return (ok, message)."""
        from std_srvs.srv import Trigger
        sim = self.call(self.reset_sim, Trigger.Request())
        fbw = self.call(self.reset_fbw, Trigger.Request())
        ok = bool(sim and sim.success and fbw and fbw.success)
        return ok, f'sim: {sim.message if sim else "no answer"}; fbw: ' \
                   f'{fbw.message if fbw else "no answer"}'


class Sampler:
    """RSS and CPU samples of the children (and of this process)."""

    def __init__(self, t0):
        self.t0 = t0
        self.rss = {}          # name -> [(t, MiB)]
        self.cpu = {}          # name -> {pid: (first cpu s, last cpu s, first t, last t)}

    def sample(self, procs):
        """Sample every running process of ``procs`` (name -> Popen) and this one."""
        t = time.monotonic() - self.t0
        pids = {n: p.pid for n, p in procs.items() if p.poll() is None}
        pids['soak'] = os.getpid()
        for name, pid in pids.items():
            s = proc_sample(pid)
            if s is None:
                continue
            rss, cpu = s
            self.rss.setdefault(name, []).append((t, rss))
            per = self.cpu.setdefault(name, {})
            first = per.get(pid, (cpu, cpu, t, t))
            per[pid] = (first[0], cpu, first[2], t)

    def cpu_percent(self, name, wall):
        """CPU of ``name`` over its processes [% of one core], per ``wall`` [s]."""
        per = self.cpu.get(name, {})
        used = sum(last - first for first, last, _, _ in per.values())
        return 100.0 * used / wall if wall > 0 else float('nan')


def run(args, work):
    """Run the soak; return the figures."""
    import rclpy

    from ground_sim.nodes import bringup
    env = bringup.ros_environment()
    env['ROS_LOG_DIR'] = os.path.join(work, 'ros_log')
    os.environ.update({k: env[k] for k in ('ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_DOMAIN_ID',
                                           'ROS_LOG_DIR')})
    record = os.path.join(work, 'soak.mcap')
    cmds = dict(bringup.node_commands('realtime', 'scripted', PROFILE, record, True))
    children = bringup.Children(env, os.path.join(work, 'logs'))
    rclpy.init()
    watcher = Watcher()
    takeoffs, pilot_codes, resets_failed = 0, [], []
    reason = ''
    t_run = None
    bare = None
    try:
        for name, argv in cmds.items():
            children.start(name, argv)
        expected = [bringup.NODE_NAMES[n] for n in cmds]
        end = time.monotonic() + 90.0
        while not watcher.ready(expected):
            watcher.spin_for(0.2)
            dead = children.exited()
            if dead or time.monotonic() > end:
                raise RuntimeError(f'bring-up did not come up (exited: {dead}); logs in '
                                   f'{children.log_dir}')
        watcher.spin_for(1.0)
        ok, why = watcher.start_clock()
        if not ok:
            raise RuntimeError(f'cannot start the sim clock: {why}')
        t_run = time.monotonic()
        sampler = Sampler(t_run)
        t_end = t_run + 60.0 * args.minutes
        # the control: a bare rclpy timer (no work) at the sim's loop rate in this window
        bare = bare_timer(env, BARE_DELAY, 60.0 * args.minutes - BARE_DELAY - 1.0)
        next_sample = 0.0
        pilot_runs = 0
        while time.monotonic() < t_end:
            watcher.spin_for(0.1)
            if time.monotonic() >= next_sample:
                sampler.sample(children.procs)
                next_sample = time.monotonic() + SAMPLE_PERIOD
            dead = children.exited()
            others = {n: c for n, c in dead.items() if n != 'scripted_pilot'}
            if others:
                reason = f'{others} exited: {children.tail(next(iter(others)), 3)}'
                break
            if 'scripted_pilot' in dead:
                code = dead['scripted_pilot']
                pilot_codes.append(code)
                if code != 0:
                    reason = f'scripted_pilot exited with code {code}'
                    break
                takeoffs += 1
                ok, message = watcher.reset()
                if not ok:
                    resets_failed.append(message)
                    reason = f'reset failed: {message}'
                    break
                pilot_runs += 1
                children.start('scripted_pilot', cmds['scripted_pilot'])
                if args.progress:
                    print(f'{time.monotonic() - t_run:6.0f} s: takeoff {takeoffs} done, '
                          f'overruns {watcher.diag.get("overruns_total", "?")}', flush=True)
        reason = reason or f'time up ({args.minutes:g} min)'
        wall = time.monotonic() - t_run
        bare_fig = bare_result(bare)
        sampler.sample(children.procs)
        watcher.spin_for(1.5)       # the last /diagnostics window
    finally:
        if bare is not None and bare.poll() is None:
            bare.kill()
        codes = children.stop(['scripted_pilot', 'fbw_node', 'sim_node', 'recorder'])
        watcher.node.destroy_node()
        rclpy.try_shutdown()
    losses = count_losses(record)
    warmup = min(60.0, WARMUP_FRACTION * wall)
    memory = {n: slope_per_min(v, warmup) for n, v in sampler.rss.items()}
    cpu = {n: sampler.cpu_percent(n, wall) for n in sampler.rss}
    diag = watcher.diag
    f = float
    return {
        'minutes': args.minutes, 'wall_s': wall, 'end_reason': reason, 'profile': PROFILE,
        'takeoffs': takeoffs, 'pilot_exit_codes': pilot_codes, 'resets_failed': resets_failed,
        'stop_exit_codes': codes,
        'loop': {'overruns_total': int(diag.get('overruns_total', -1)),
                 'slips_total': int(diag.get('slips_total', -1)),
                 'slipped_s_total': f(diag.get('slipped_s_total', 'nan')),
                 'lockstep_timeouts_total': int(diag.get('lockstep_timeouts_total', 0)),
                 'worst_tick_work_max_ms': watcher.worst['tick_work_max_ms'],
                 'worst_lateness_max_ms': watcher.worst['lateness_max_ms'],
                 'diagnostics_received': watcher.diag_count},
        'bare_timer': bare_fig,
        'messages': losses,
        'memory_warmup_s': warmup, 'memory': memory, 'cpu_percent': cpu,
        'mcap_bytes': os.path.getsize(record),
    }


def bare_timer(env, delay, seconds):
    """
    Start the control: ``bench_sim_node.py``'s bare rclpy timer node (no work) at the sim's
    100 Hz loop rate, measuring from ``delay`` [s] from now for ``seconds`` [s].

    """
    return subprocess.Popen(
        [sys.executable, os.path.join(HERE, 'bench_sim_node.py'), '--bare-timer',
         str(BARE_RATE_HZ), '--executor', 'events', '--start-at',
         repr(time.time() + delay), '--seconds', repr(seconds)],
        env=env, cwd=REPO, stdout=subprocess.PIPE, text=True)


def bare_result(proc, timeout=90.0):
    """The bare timer's figures (its last JSON line), or {'error': ...}."""
    import json
    try:
        out, _ = proc.communicate(timeout=timeout)
        return json.loads(out.strip().splitlines()[-1])
    except (subprocess.TimeoutExpired, ValueError, IndexError) as exc:
        return {'error': f'{type(exc).__name__}: {exc}'}


def goals_of(res):
    """
    The goal checks of a soak.

    Parameters
    ----------
    res : dict
        Figures of :func:`run`.

    Returns
    -------
    list of dict

    """
    loop, msgs = res['loop'], res['messages']
    lost = msgs['sim']['lost'] + msgs['fbw']['lost']
    slopes = {n: res['memory'][n]['slope_mib_per_min'] for n in LONG_LIVED
              if n in res['memory']}
    worst = max(slopes.values(), default=float('nan'))
    flat = len(slopes) == len(LONG_LIVED) and all(s < MEMORY_SLOPE_GOAL
                                                  for s in slopes.values())
    return [
        goal('no_overruns', loop['overruns_total'] == 0, loop['overruns_total'], '0', 'ticks'),
        goal('no_slips', loop['slips_total'] == 0, loop['slips_total'], '0', 'slips'),
        goal('no_lost_messages', lost == 0 and msgs['sim']['recorded'] > 0, lost, '0',
             'messages'),
        goal('takeoffs_completed', res['takeoffs'] >= 1
             and all(c == 0 for c in res['pilot_exit_codes'])
             and res['end_reason'].startswith('time up'), res['takeoffs'],
             '>= 1, every pilot exit 0, no child died', 'takeoffs'),
        goal('flat_memory', flat, round(worst, 3),
             f'< {MEMORY_SLOPE_GOAL:g} for {", ".join(LONG_LIVED)}', 'MiB/min'),
    ]


def table(res):
    """Format the figures as text."""
    loop, msgs = res['loop'], res['messages']
    lines = [f'Soak: {res["wall_s"] / 60:.1f} min, {res["takeoffs"]} takeoffs ({res["profile"]}),'
             f' ended: {res["end_reason"]}',
             f'loop: overruns {loop["overruns_total"]}, slips {loop["slips_total"]}, worst tick '
             f'{loop["worst_tick_work_max_ms"]:.2f} ms, worst lateness '
             f'{loop["worst_lateness_max_ms"]:.2f} ms']
    bare = res.get('bare_timer', {})
    if 'period_error_ms' in bare:
        lines.append(f'bare rclpy timer, same window: {bare["rate_hz"]:.2f} Hz, period error '
                     'p50 / p99 / max ' + ' / '.join(f'{v:.3f}' for v in bare['period_error_ms'])
                     + f' ms, {bare["late_ticks"]} ticks late by more than a period')
    for who in ('sim', 'fbw'):
        m = msgs[who]
        lines.append(f'{who} messages: published {m["published"]}, recorded {m["recorded"]}, '
                     f'lost {m["lost"]}')
    lines.append(f'{"process":>15} {"CPU [%]":>8} {"RSS start":>10} {"RSS end":>8} '
                 f'{"slope [MiB/min]":>16}')
    for name, mem in res['memory'].items():
        lines.append(f'{name:>15} {res["cpu_percent"][name]:8.1f} {mem["first_mib"]:10.1f} '
                     f'{mem["last_mib"]:8.1f} {mem["slope_mib_per_min"]:16.3f}')
    return '\n'.join(lines)


def main(argv=None):
    """Parse the arguments, run the soak, print and write the result."""
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    p.add_argument('--minutes', type=float, default=10.0, help='soak length [min]')
    p.add_argument('--keep', metavar='DIR', help='keep the MCAP and the node logs here')
    p.add_argument('--progress', action='store_true', help='a line per takeoff')
    p.add_argument('--provisional', action='store_true',
                   help='mark the result as a short run on a busy machine')
    args = p.parse_args(argv)
    machine = machine_facts()
    work = args.keep or tempfile.mkdtemp(prefix='bench_soak_')
    os.makedirs(work, exist_ok=True)
    try:
        res = run(args, work)
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)
    print(table(res))
    command = f'.venv/bin/python bench/bench_soak.py --minutes {args.minutes:g}'
    return write_result('soak', command, res, goals_of(res), 1, machine,
                        provisional=args.provisional,
                        settings={'minutes': args.minutes, 'sample_period_s': SAMPLE_PERIOD,
                                  'profile': PROFILE})


if __name__ == '__main__':
    sys.exit(main())
