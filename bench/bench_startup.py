"""
Start-up of the bring-up: the first run on an empty compile cache, then many in a row.

Run as a script (``.venv/bin/python bench/bench_startup.py [--runs 20] [--provisional]``),
inside ``bench/isolated.sh`` (``make bench`` does): it writes ``bench/results/startup.json``.

First run
    ``ground-sim up --clock fast --record`` with ``GROUND_SIM_CACHE_DIR`` pointing at an empty
    folder, as on a fresh clone: wall time of the whole command and of its compile step
    (``ground-sim warmup``'s line), then the same command again on that now warm cache.
Many in a row
    ``--runs`` (20) bring-ups of ``ground-sim up --clock fast --record`` on the warm cache,
    one after the other, each with its recorder starting beside the sim as ``make demo``
    has it: a start-up failure is any run that does not exit 0 with its four takeoff events
    (the error that a 5 s wait for the sim's parameter service used to give).

Goals: the first run exits 0 with its takeoff; 0 start-up failures in the runs in a row.
"""

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

from _common import goal
from _common import machine_facts
from _common import REPO
from _common import spread
from _common import write_result

EVENTS = ['v_r', 'nose_wheel_liftoff', 'main_gear_liftoff', 'screen_35ft']
T_LIMIT = 300.0      # [s] wall-clock limit of one bring-up


def bring_up(work, name, cache):
    """One ``up --clock fast --record`` in ``work/name`` with the compile cache ``cache``."""
    out = os.path.join(work, name)
    env = dict(os.environ, GROUND_SIM_CACHE_DIR=cache)
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, '-m', 'ground_sim.cli', 'up', '--clock', 'fast',
                        '--record', os.path.join(out, 'run.mcap'), '--out', out, '--json'],
                       env=env, cwd=REPO, capture_output=True, text=True, timeout=T_LIMIT)
    wall = time.perf_counter() - t0
    events = []
    if r.returncode == 0:
        try:
            events = list(json.loads(r.stdout)['events'])
        except (ValueError, KeyError):
            pass
    m = re.search(r'compiled flight in (\d+) s', r.stderr)
    ok = r.returncode == 0 and events == EVENTS
    return {'ok': ok, 'exit_code': r.returncode, 'wall_s': wall,
            'compile_s': float(m.group(1)) if m else 0.0,
            'error': '' if ok else r.stderr.strip().splitlines()[-1:] or ['(no output)']}


def main(argv=None):
    """Run the benchmark, print its figures, write the result; return 0/1."""
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    p.add_argument('--runs', type=int, default=20, help='bring-ups in a row (default 20)')
    p.add_argument('--provisional', action='store_true',
                   help='mark the result as a short run on a busy machine')
    args = p.parse_args(argv)
    machine = machine_facts()
    work = tempfile.mkdtemp(prefix='bench_startup_')
    try:
        cold_cache = os.path.join(work, 'cache')
        first = bring_up(work, 'first', cold_cache)
        again = bring_up(work, 'again', cold_cache)
        print(f'first run (empty cache): {first["wall_s"]:.1f} s, of which compiling '
              f'{first["compile_s"]:.0f} s: {"ok" if first["ok"] else first["error"]}; '
              f'again: {again["wall_s"]:.1f} s', flush=True)
        rows = []
        for k in range(args.runs):
            rows.append(bring_up(work, f'run_{k}', cold_cache))
            print(f'run {k + 1}/{args.runs}: {rows[-1]["wall_s"]:.1f} s '
                  + ('ok' if rows[-1]['ok'] else f'FAILED: {rows[-1]["error"]}'), flush=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    failures = [r for r in rows if not r['ok']]
    figures = {'first_run': first, 'second_run': again, 'runs': rows,
               'runs_wall_s': spread(r['wall_s'] for r in rows),
               'startup_failures': len(failures)}
    goals = [goal('first_run_flies', first['ok'], round(first['wall_s'], 1),
                  'exit 0 with the four takeoff events, empty cache', 's'),
             goal('no_startup_failures', not failures, len(failures),
                  f'0 of {args.runs} bring-ups in a row', 'runs')]
    command = '.venv/bin/python bench/bench_startup.py' + (
        f' --runs {args.runs}' if args.runs != 20 else '')
    return write_result('startup', command, figures, goals, {'runs': args.runs}, machine,
                        provisional=args.provisional, settings={'runs': args.runs})


if __name__ == '__main__':
    sys.exit(main())
