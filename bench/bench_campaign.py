"""
Throughput of the batched compiled engine and of a Dask campaign, against JSBSim's 737.

Run as a script (``.venv/bin/python bench/bench_campaign.py [--small] [--provisional]``);
it prints a Markdown table and one JSON object, and writes ``bench/results/campaign.json``.
What is measured, in one process, side by side:

Batch engine (``ground_sim.campaign.batch.fly_batch``)
    N = ``N_BATCH`` (1000) default aircraft released at take-off thrust with the FBW law in
    the loop, dt = 1 ms, for ``T_ROLL`` s of simulated time each (the takeoff roll: the law
    runs in its ground mode), on 1 and on 2 numba threads: aircraft-steps per second of
    wall time of the compiled call (median and range over ``REPEATS``). Then
    ``N_TAKEOFF`` whole takeoffs (V_R, rotation, lift-off, 35 ft) on 2 threads: takeoffs
    per second. The first, compiling call is not timed.
JSBSim
    ``bench/jsbsim_peer.py``'s ``step_rate()``: JSBSim 1.3.3's 737 on a full-throttle roll
    at dt = 1 ms, bare ``run()`` steps per second (``JSBSIM_REPEATS`` calls).
Campaign on Dask
    ``config/campaigns/tail_strike.yaml`` (engine batch) cut to ``CAMPAIGN_RUNS`` runs x 2
    variants on a LocalCluster of 1 and of 2 workers (one thread each): wall time of
    :func:`ground_sim.campaign.runner.run_campaign` (cluster start included) and its
    aircraft-steps per second (integrated) and takeoff-steps per second (each takeoff's
    steps, a run's two variants sharing the steps they fly together: ``fly_batch`` share).
    Then the whole 10 000-takeoff campaign (``BIG_RUNS`` runs x 2 variants) on 2 workers,
    timed from the command's start to its summary (trim card, cluster, chunks, Parquet),
    with ``--small`` projected from the 2-worker figure instead.
Same engine, different weather
    ``config/campaigns/tail_strike_gusty.yaml`` (wind, shear, gusts, wet runways) cut to
    ``CAMPAIGN_RUNS`` runs on 2 workers.

Campaign timings are the median of ``CAMPAIGN_REPEATS`` (3) runs; the 10 000-takeoff campaign
(five minutes) runs once. Goals (JSBSim ratios on the medians): the batch >= 5x JSBSim bare
per thread and >= 10x on 2 threads; the shipped campaign end to end (2 workers) >= 8x; the
10 000-takeoff campaign <= 300 s; 2 workers >= 1.6x 1 worker. The machine has 2 cores shared
with other work: the load average is in the machine facts.
"""

import sys
import tempfile
import time

from _common import goal
from _common import load_peer
from _common import machine_facts
from _common import provisional_flag
from _common import REPO
from _common import spread
from _common import write_result

sys.path.insert(0, REPO)

DT = 1e-3              # [s]
N_BATCH = 1000         # aircraft of the throughput batch
T_ROLL = 8.0           # [s] simulated time of each aircraft of the throughput batch
N_TAKEOFF = 100        # whole takeoffs of the takeoff batch
REPEATS = 3
CAMPAIGN_REPEATS = 3   # campaign timings: the median of 3
JSBSIM_REPEATS = 3
JSBSIM_SECONDS = 20.0  # [s] simulated roll per JSBSim call
CAMPAIGN_RUNS = 60     # runs (x 2 variants) of the Dask campaign
BIG_CAMPAIGN = 10000   # takeoffs of the big campaign
BIG_RUNS = BIG_CAMPAIGN // 2   # its runs (2 variants each)


def bench_batch(threads):
    """Aircraft-steps/s of N_BATCH rolls of T_ROLL s on ``threads`` numba threads."""
    from ground_sim.aircraft import load_aircraft
    from ground_sim.campaign.batch import fly_batch
    from ground_sim.fcs.control_laws import load_pitch_law_config
    from ground_sim.units import DEG
    ac = load_aircraft()
    law = load_pitch_law_config()
    fly_batch(ac, 2.5 * DEG, 8 * DEG, law, dt=DT, t_max=0.1, threads=threads)   # compile
    rates = []
    for _ in range(REPEATS):
        b = fly_batch([ac] * N_BATCH, 2.5 * DEG, 8 * DEG, law, dt=DT, t_max=T_ROLL,
                      threads=threads)
        rates.append(float(b.steps.sum()) / b.wall_s)
    return {'threads': threads, 'aircraft': N_BATCH, 'sim_s_each': T_ROLL,
            'aircraft_steps_per_s': spread(rates)}


def bench_takeoffs():
    """Whole takeoffs per second (N_TAKEOFF, 2 threads, mixed techniques)."""
    import numpy as np
    from ground_sim.aircraft import load_aircraft
    from ground_sim.campaign.batch import fly_batch
    from ground_sim.fcs.control_laws import load_pitch_law_config
    from ground_sim.units import DEG
    ac = load_aircraft()
    law = load_pitch_law_config()
    rates = np.linspace(2.0, 6.0, N_TAKEOFF) * DEG
    b = fly_batch([ac] * N_TAKEOFF, rates, 15 * DEG, law, dt=DT, threads=2)
    done = sum(r == 'screen_35ft' for r in b.reason)
    return {'takeoffs': N_TAKEOFF, 'completed': done, 'wall_s': b.wall_s,
            'takeoffs_per_s': N_TAKEOFF / b.wall_s,
            'mean_steps_per_takeoff': float(b.steps.mean()),
            'aircraft_steps_per_s': float(b.steps.sum()) / b.wall_s}


def bench_campaign(workers, name='tail_strike', runs=CAMPAIGN_RUNS, chunk_runs=10,
                   repeats=CAMPAIGN_REPEATS):
    """
    A shipped batch campaign cut to ``runs`` runs on ``workers`` Dask workers, ``repeats``
    times: the figures of the first run, the timings as spreads over the repeats.

    """
    runs_ = [_campaign_once(workers, name, runs, chunk_runs) for _ in range(repeats)]
    out = dict(runs_[0])
    for key in ('wall_s', 'aircraft_steps_per_s', 'takeoff_steps_per_s'):
        out[key] = spread(r[key] for r in runs_)
    out['repeats'] = repeats
    return out


def _campaign_once(workers, name, runs, chunk_runs):
    """One run of :func:`bench_campaign` (its figures, timings as plain numbers)."""
    from ground_sim.campaign.runner import run_campaign
    from ground_sim.campaign.spec import load_campaign
    t0 = time.perf_counter()
    camp = load_campaign(name, runs=runs)
    object.__setattr__(camp, 'chunk_runs', chunk_runs)
    with tempfile.TemporaryDirectory() as out:
        table, info = run_campaign(camp, out, workers=workers, progress=False)
        wall = time.perf_counter() - t0
    steps = sum(table.column('steps').to_pylist())
    flown = sum(table.column('flown_steps').to_pylist())
    strikes = {v: sum(1 for r in table.to_pylist() if r['variant'] == v and r['tail_strike'])
               for v in ('protection_on', 'protection_off')}
    return {'campaign': name, 'workers': workers, 'runs': runs, 'takeoffs': table.num_rows,
            'wall_s': wall, 'aircraft_steps': flown, 'aircraft_steps_per_s': flown / wall,
            'takeoff_steps': steps, 'takeoff_steps_per_s': steps / wall,
            'shared_fraction': 1.0 - flown / steps, 'mean_steps_per_takeoff': steps
            / table.num_rows, 'tail_strikes': strikes}


def bench_cluster_start():
    """Wall time of starting and closing a 2-worker LocalCluster [s]."""
    from ground_sim.campaign.runner import start_client
    t0 = time.perf_counter()
    client, cluster = start_client(2)
    client.close()
    cluster.close()
    return time.perf_counter() - t0


def bench_jsbsim(peer):
    """JSBSim's bare steps/s (spread over JSBSIM_REPEATS calls), or {'error': ...}."""
    calls = [peer.step_rate(seconds_sim=JSBSIM_SECONDS, dt=DT) for _ in range(JSBSIM_REPEATS)]
    bad = [c for c in calls if 'error' in c]
    if bad:
        return bad[0]
    return {'aircraft': calls[0]['aircraft'], 'seconds_sim': JSBSIM_SECONDS,
            'steps_per_s': spread(c['steps_per_s'] for c in calls)}


LIMITS = ('the kernel: 4 evaluations of equations_of_motion.model per RK4 step (the first '
          'reused while the command and the air are unchanged), about 0.5 us each, scalar per '
          'aircraft: about 30 % of it in libm (tanh of the tire and seal forces, sincos, the '
          'ISA pow, atan2 of the slip angles), the rest arithmetic with few loops to '
          'vectorise; the pilot, law, environment and detector are a few % of a step. A '
          'campaign adds the sampling and scenario building per run (Python) and the cluster '
          'start; 2 cores shared with other processes')
TRIED = ('numba refcounting of array arguments took half of a step (perf: NRT_incref/decref '
         'atomics): borrowed views without it (model._jit.borrow) gave 1.6x; work arrays '
         'instead of per-call allocations and no air-data outputs in the inner RK4 stages '
         '1.1x; skipping pow for isothermal struts 1.1x; inline="always" everywhere 1.1x '
         'more but 3.5 min of compilation (rejected); fastmath without nnan/ninf 1.1x more '
         'but the batch could no longer equal the harness bit for bit (rejected); SVML '
         'vector transcendentals need an SVML-patched llvmlite (the wheel is not). Campaigns: '
         'a run\'s variants share their flight until their laws differ (fly_batch share=)')


def main(argv=None):
    """Run the benchmark, print the table and the JSON, write the result; return 0/1."""
    import json
    args = list(sys.argv[1:] if argv is None else argv)
    small = '--small' in args
    provisional, _ = provisional_flag([a for a in args if a != '--small'])
    machine = machine_facts()
    b1 = bench_batch(1)
    b2 = bench_batch(2)
    jsb = bench_jsbsim(load_peer())
    tk = bench_takeoffs()
    c1 = bench_campaign(1)
    c2 = bench_campaign(2)
    gusty = bench_campaign(2, 'tail_strike_gusty')
    start = bench_cluster_start()
    jsb_rate = jsb.get('steps_per_s', {}).get('median', float('nan'))
    r1 = b1['aircraft_steps_per_s']['median'] / jsb_rate
    r2 = b2['aircraft_steps_per_s']['median'] / jsb_rate
    if small:
        big_run = None
        big = (BIG_CAMPAIGN * c2['mean_steps_per_takeoff']
               / c2['takeoff_steps_per_s']['median'] + start)
    else:
        # one run: five minutes each (the smaller campaigns are the median of 3)
        big_run = bench_campaign(2, runs=BIG_RUNS, chunk_runs=50, repeats=1)
        big = big_run['wall_s']['median']
    scaling = c2['aircraft_steps_per_s']['median'] / c1['aircraft_steps_per_s']['median']
    r_campaign = c2['aircraft_steps_per_s']['median'] / jsb_rate
    thread_scaling = b2['aircraft_steps_per_s']['median'] / b1['aircraft_steps_per_s']['median']
    figures = {'dt_s': DT, 'batch_1_thread': b1, 'batch_2_threads': b2, 'jsbsim': jsb,
               'takeoffs_2_threads': tk, 'campaign_1_worker': c1, 'campaign_2_workers': c2,
               'cluster_start_s': start,
               'ratios': {'batch_1_thread_vs_jsbsim_bare': r1,
                          'batch_2_threads_vs_jsbsim_bare': r2,
                          'campaign_2_workers_vs_jsbsim_bare': r_campaign,
                          'threads_2_vs_1': thread_scaling, 'workers_2_vs_1': scaling},
               'campaign_gusty_2_workers': gusty, 'campaign_10k': big_run,
               'campaign_10k_takeoffs_s': big,
               'campaign_10k_measured': big_run is not None,
               'limits': LIMITS, 'tried': TRIED}
    goals = [
        goal('batch_per_thread_vs_jsbsim', r1 >= 5.0, round(r1, 2),
             '>= 5x JSBSim bare (1 thread each)', 'x'),
        goal('batch_vs_jsbsim', r2 >= 10.0, round(r2, 2), '>= 10x JSBSim bare (2 threads)',
             'x'),
        goal('campaign_vs_jsbsim', r_campaign >= 8.0, round(r_campaign, 2),
             '>= 8x JSBSim bare (the campaign end to end, 2 workers)', 'x'),
        goal('campaign_10k_s', big <= 300.0, round(big, 1), '<= 300 s (2 workers, '
             + ('projected)' if small else 'measured)'), 's'),
        goal('workers_2_vs_1', scaling >= 1.6, round(scaling, 2), '>= 1.6x', 'x'),
    ]
    print('| figure | value |\n|---|---|')
    for name, v in (('batch aircraft-steps/s, 1 thread', b1['aircraft_steps_per_s']['median']),
                    ('batch aircraft-steps/s, 2 threads', b2['aircraft_steps_per_s']['median']),
                    ('JSBSim 737 bare steps/s', jsb_rate),
                    ('batch (2 threads) / JSBSim', r2),
                    ('takeoffs/s, 2 threads', tk['takeoffs_per_s']),
                    ('campaign 1 worker, aircraft-steps/s',
                     c1['aircraft_steps_per_s']['median']),
                    ('campaign 2 workers, aircraft-steps/s',
                     c2['aircraft_steps_per_s']['median']),
                    ('campaign 2 workers, takeoff-steps/s', c2['takeoff_steps_per_s']['median']),
                    ('gusty campaign 2 workers, aircraft-steps/s',
                     gusty['aircraft_steps_per_s']['median']),
                    ('10 000-takeoff campaign [s]', big)):
        print(f'| {name} | {v:.4g} |')
    print(json.dumps(figures, indent=1, default=str))
    return write_result('campaign', '.venv/bin/python bench/bench_campaign.py'
                        + (' --provisional' if provisional else ''), figures, goals,
                        {'batch': REPEATS, 'jsbsim': JSBSIM_REPEATS,
                         'campaign': CAMPAIGN_REPEATS, 'campaign_10k': 1}, machine,
                        provisional=provisional,
                        settings={'dt_s': DT, 'n_batch': N_BATCH, 't_roll_s': T_ROLL,
                                  'n_takeoff': N_TAKEOFF, 'campaign_runs': CAMPAIGN_RUNS})


if __name__ == '__main__':
    sys.exit(main())
