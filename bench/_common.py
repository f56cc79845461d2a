"""
Code shared by the benchmarks under ``bench/`` (not a benchmark: run_all.py runs bench_*.py).

The benchmarks run as scripts (``.venv/bin/python bench/bench_*.py``), so ``bench/`` is on
``sys.path`` and they ``import _common``. What is here:

- :func:`load_module` and :func:`load_peer`: import a file by path, ``bench/jsbsim_peer.py``
  in particular (bench/ is not a package);
- ``ros_helpers``: ``test/ros_helpers.py``, loaded by path, the same DDS isolation
  (``ros_env``) and node subprocess handling (``start_node``, ``param_args``, SIGINT then
  SIGKILL in ``stop_node``, ``spin_for``) as the tests that start ROS nodes.

"""

import importlib.util
import os

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)


def load_module(name, path):
    """
    Import a Python file by path (without adding it to ``sys.modules``).

    Parameters
    ----------
    name : str
        Module name.
    path : str
        File of the module.

    Returns
    -------
    module

    """
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def load_peer():
    """
    Import ``bench/jsbsim_peer.py`` by path.

    Returns
    -------
    module
        The JSBSim peer module.

    """
    return load_module('jsbsim_peer', os.path.join(HERE, 'jsbsim_peer.py'))


ros_helpers = load_module('ros_helpers', os.path.join(REPO, 'test', 'ros_helpers.py'))


# ---------------------------------------------------------------------------- results

RESULTS_DIR = os.path.join(HERE, 'results')
KNOWN_MISSES_FILE = os.path.join(RESULTS_DIR, 'known_misses.json')
PACKAGES = ('numpy', 'numba', 'llvmlite', 'scipy', 'ros-jazzy-rclpy', 'ros-rmw-fastrtps-cpp',
            'ros-fastrtps', 'mcap', 'jsbsim')
#: keys every ``machine`` entry of a result file has
MACHINE_KEYS = ('cpu_model', 'cores', 'python', 'packages', 'date_utc', 'git_commit',
                'git_dirty', 'platform', 'load_average_1min_start')


def _cpu_model():
    try:
        with open('/proc/cpuinfo', encoding='ascii', errors='replace') as fh:
            for line in fh:
                if line.startswith('model name'):
                    return line.split(':', 1)[1].strip()
    except OSError:
        pass
    import platform
    return platform.processor() or platform.machine()


def _git(*args):
    import subprocess
    try:
        return subprocess.run(['git', *args], cwd=REPO, capture_output=True, text=True,
                              timeout=10, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None


def machine_facts():
    """
    Facts about the machine and the code a benchmark ran on.

    Returns
    -------
    dict
        ``cpu_model``, ``cores``, ``python``, ``packages`` (version of each of
        ``PACKAGES``, None when not installed), ``date_utc`` (ISO 8601), ``git_commit``,
        ``git_dirty`` (uncommitted changes under ground_sim/, bench/ but its results/, config/
        or in setup.py),
        ``platform`` and ``load_average_1min_start`` (1-minute load average now [-]).

    """
    import datetime
    import importlib.metadata
    import platform
    import sys
    packages = {}
    for name in PACKAGES:
        try:
            packages[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            packages[name] = None
    # the results a benchmark run writes (bench/results/) do not make the code dirty
    status = _git('status', '--porcelain', '--', 'ground_sim', 'bench', 'config', 'setup.py',
                  ':(exclude)bench/results')
    return {
        'cpu_model': _cpu_model(),
        'cores': os.cpu_count(),
        'python': sys.version.split()[0],
        'packages': packages,
        'date_utc': datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds'),
        'git_commit': _git('rev-parse', 'HEAD'),
        'git_dirty': bool(status) if status is not None else None,
        'platform': platform.platform(),
        'load_average_1min_start': os.getloadavg()[0],
    }


def spread(values):
    """
    Median and range of repeated measurements (never best-of-N).

    Parameters
    ----------
    values : sequence of float
        One figure per repeat [any unit].

    Returns
    -------
    dict
        ``median``, ``min``, ``max`` [same unit] and ``n`` (the repeat count).

    """
    import statistics
    vals = [float(v) for v in values]
    return {'median': statistics.median(vals), 'min': min(vals), 'max': max(vals),
            'n': len(vals)}


def goal(name, passed, value, target, unit=''):
    """
    One goal check of a benchmark.

    Parameters
    ----------
    name : str
        Short key (``<bench>:<name>`` in ``known_misses.json``).
    passed : bool
        Whether it is met.
    value : float or int
        The measured figure [``unit``].
    target : str
        The goal in words, e.g. ``'< 20 ms'``.
    unit : str
        Unit of ``value``.

    Returns
    -------
    dict

    """
    return {'name': name, 'passed': bool(passed), 'value': value, 'target': target,
            'unit': unit}


def known_misses():
    """
    The goals known to be missed, with the reason.

    Returns
    -------
    dict
        ``'<bench>:<goal name>'`` -> reason (``bench/results/known_misses.json``).

    """
    import json
    try:
        with open(KNOWN_MISSES_FILE, encoding='utf-8') as fh:
            return json.load(fh)
    except FileNotFoundError:
        return {}


def write_result(bench, command, figures, goals, repeats, machine, provisional=False,
                 settings=None):
    """
    Write ``bench/results/<bench>.json`` and return the exit status of the benchmark.

    Parameters
    ----------
    bench : str
        Benchmark name (``model`` for ``bench_model.py``).
    command : str
        Command line that produced the figures.
    figures : dict
        Every figure (medians and ranges, see :func:`spread`).
    goals : list of dict
        From :func:`goal`.
    repeats : int or dict
        Repeat count(s).
    machine : dict
        From :func:`machine_facts` (taken at the start of the run).
    provisional : bool
        Short run on a busy machine: to be replaced by a full run.
    settings : dict, optional
        Options of the run (durations, rates).

    Returns
    -------
    int
        0 when every goal is met or is a known miss (``known_misses.json``), else 1.

    """
    import json
    import sys
    misses = known_misses()
    failed = [g['name'] for g in goals if not g['passed']]
    unexplained = [n for n in failed if f'{bench}:{n}' not in misses]
    machine = dict(machine, load_average_1min_end=os.getloadavg()[0])
    result = {
        'bench': bench,
        'command': command,
        'provisional': bool(provisional),
        'settings': settings or {},
        'repeats': repeats,
        'machine': machine,
        'goals': goals,
        'passed': not failed,
        'known_misses': {n: misses[f'{bench}:{n}'] for n in failed if f'{bench}:{n}' in misses},
        'figures': figures,
    }
    os.makedirs(RESULTS_DIR, exist_ok=True)
    path = os.path.join(RESULTS_DIR, f'{bench}.json')
    with open(path, 'w', encoding='utf-8') as fh:
        json.dump(result, fh, indent=1, sort_keys=False, default=_jsonable)
        fh.write('\n')
    for g in goals:
        state = 'met' if g['passed'] else (
            'KNOWN MISS' if g['name'] in result['known_misses'] else 'MISSED')
        print(f"goal {g['name']}: {g['value']} {g['unit']} (target {g['target']}): {state}")
    print(f'wrote {os.path.relpath(path, REPO)}', file=sys.stderr)
    return 1 if unexplained else 0


def _jsonable(value):
    try:
        return float(value)
    except (TypeError, ValueError):
        return str(value)


def provisional_flag(argv):
    """
    Remove ``--provisional`` from ``argv``.

    Parameters
    ----------
    argv : list of str

    Returns
    -------
    (bool, list of str)
        Whether it was there, and the other arguments.

    """
    rest = [a for a in argv if a != '--provisional']
    return len(rest) != len(argv), rest
