"""
Run every benchmark under bench/ in turn (``make bench``): each writes bench/results/<name>.json.

``bench_soak.py`` (10 minutes) is left out: ``make soak`` runs it. ``--provisional`` is passed
on to every benchmark (a short or busy-machine run). First ``ground-sim warmup``
compiles the physics; then each benchmark; then ``bench/readme_tables.py`` regenerates
doc/benchmarks.md from the result files.
"""

import glob
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SEPARATE = ('bench_soak.py',)
#: further runs of a benchmark with other arguments (each writes its own result file)
EXTRA_RUNS = {'bench_fbw.py': (('--rate', '500', '--trigger', 'event'),)}


def main(argv=None):
    """
    Run bench_*.py one after the other (never in parallel: 2 cores), then the tables.

    Parameters
    ----------
    argv : list of str, optional
        Extra arguments for every benchmark (``--provisional``).

    Returns
    -------
    int
        0 when every benchmark met its goals (or the miss is known), else 1.

    """
    argv = sys.argv[1:] if argv is None else argv
    # compile the physics first (with its progress line), so that no benchmark times it
    rc = subprocess.call([sys.executable, '-m', 'ground_sim.cli', 'warmup'])
    for path in sorted(glob.glob(os.path.join(HERE, 'bench_*.py'))):
        if os.path.basename(path) in SEPARATE:
            continue
        name = os.path.basename(path)
        for extra in ((),) + EXTRA_RUNS.get(name, ()):
            print(f'\n## {name} {" ".join(extra)}\n', flush=True)
            code = subprocess.call([sys.executable, path, *extra, *argv])
            if code:
                print(f'{name} {" ".join(extra)}: exit status {code}', flush=True)
            rc |= 1 if code else 0
    rc |= subprocess.call([sys.executable, os.path.join(HERE, 'readme_tables.py')])
    return rc


if __name__ == '__main__':
    sys.exit(main())
