"""
Wall time of ``ground-sim cert all``: each search of issue 12 on the 2-core machine.

Run as a script (``.venv/bin/python bench/bench_cert.py [--repeats N] [--provisional]``); it
prints a Markdown table and writes ``bench/results/cert.json``. What is measured, per part
(``vmcg``, ``vmu``, ``field``, ``abuse``), over ``--repeats`` runs of
:func:`ground_sim.cert.report.certify` with every part (the shipped scenarios ``normal`` and,
for V_MCG, ``oei_continued``; worker processes = the CPU count): the wall time [s] and the
number of harness runs (a take-off of about 0.7 s each), median and range; plus the report
writing (:func:`ground_sim.cert.report.write_report`, 4 PNGs). The first repeat includes the
start of the worker processes and numba's load of the compiled model in each.

Goal (issue 12): ``cert all`` in at most 180 s (median).

"""

import argparse
import sys
import tempfile
import time

from ground_sim.cert.report import certify
from ground_sim.cert.report import PARTS
from ground_sim.cert.report import write_report

from _common import goal
from _common import machine_facts
from _common import spread
from _common import write_result

GOAL_S = 180.0


def main(argv=None):
    """Time ``cert all``; print the table; write the result file. Returns the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--repeats', type=int, default=3, help='runs of cert all')
    parser.add_argument('--provisional', action='store_true',
                        help='mark the result as a short run on a busy machine')
    args = parser.parse_args(argv)
    machine = machine_facts()
    walls = {p: [] for p in PARTS}
    runs = {}
    totals, reports = [], []
    key = {}
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        res = certify(PARTS)
        t1 = time.perf_counter()
        write_report(res, tempfile.mkdtemp(prefix='bench_cert_'))
        reports.append(time.perf_counter() - t1)
        totals.append(time.perf_counter() - t0)
        for p in PARTS:
            walls[p].append(res['timing'][p]['wall_s'])
            runs[p] = res['timing'][p]['runs']
        workers = res['workers']
        key = {'v_mcg_kcas': res['vmcg']['v_mcg_kcas'], 'v1_kcas': res['field']['v1_kcas'],
               'balanced_field_length_m': res['field']['balanced_field_length_m'],
               'v_mu_kcas': res['vmu']['v_mu_kcas'],
               'vmcg_critical_point': res['vmcg']['critical_point'],
               'vmcg_critical_engine': res['vmcg']['critical_engine'],
               'vmcg_engines_max_deviation_m': res['vmcg']['engines_max_deviation_m'],
               'abuse_strikes_without_protection': res['abuse']['strikes_without_protection'],
               'abuse_strikes_with_protection': res['abuse']['strikes_with_protection']}
    figures = {'parts': {p: {'wall_s': spread(walls[p]), 'runs': runs[p],
                             's_per_run': spread([w / runs[p] for w in walls[p]])}
                         for p in PARTS},
               'report_s': spread(reports), 'total_s': spread(totals), 'workers': workers,
               'results': key}
    print('| part | wall time [s], median (range) | runs |\n|---|---|---|')
    for p in PARTS:
        s = figures['parts'][p]['wall_s']
        print(f'| {p} | {s["median"]:.1f} ({s["min"]:.1f}-{s["max"]:.1f}) | {runs[p]} |')
    t = figures['total_s']
    print(f'| total with the report | {t["median"]:.1f} ({t["min"]:.1f}-{t["max"]:.1f}) | |')
    goals = [goal('cert_all_s', t['median'] <= GOAL_S, round(t['median'], 1),
                  f'<= {GOAL_S:.0f} s', 's')]
    return write_result('cert', '.venv/bin/python bench/bench_cert.py'
                        + ''.join(f' {a}' for a in (argv if argv is not None else sys.argv[1:])),
                        figures, goals, {'cert_all': args.repeats}, machine,
                        provisional=args.provisional, settings={'workers': workers})


if __name__ == '__main__':
    sys.exit(main())
