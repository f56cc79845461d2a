"""
Helpers of the tests that run ROS 2 nodes: DDS isolation, node subprocesses, spin loops.

A plain module, imported by the test files (``import ros_helpers`` works because pytest
puts ``test/``, which has no ``__init__.py``, on ``sys.path`` to import the test files)
and loaded by path by ``bench/_common.py``. Isolation: ``os.environ`` is kept (the ROS
wheels' bootstrapper needs it) and ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, a private
``ROS_DOMAIN_ID`` (from the environment, else random in 100-199) and a ``ROS_LOG_DIR``
(from the environment, else a temporary folder) are added; ``test/run_tests.sh`` also
runs the suite in a private network namespace. Node subprocesses are stopped with
SIGINT (rclpy catches SIGTERM), then SIGKILL after a timeout.

"""

import os
import random
import signal
import subprocess
import sys
import tempfile
import time


def ros_env(log_dir=None, log_prefix='ros_log_'):
    """
    Return the environment of the ROS tests: ``os.environ`` plus DDS isolation.

    Parameters
    ----------
    log_dir : str or path-like, optional
        ``ROS_LOG_DIR`` when the environment has none (not created here).
    log_prefix : str
        Without ``log_dir``, the prefix of the temporary folder made for ``ROS_LOG_DIR``
        when the environment has none.

    Returns
    -------
    dict

    """
    env = dict(os.environ)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.setdefault('ROS_DOMAIN_ID', str(random.randint(100, 199)))
    if 'ROS_LOG_DIR' not in env:
        env['ROS_LOG_DIR'] = (str(log_dir) if log_dir is not None
                              else tempfile.mkdtemp(prefix=log_prefix))
    return env


def isolated_env_fixture(log_prefix):
    """
    Make a module-scoped autouse fixture that applies :func:`ros_env` to this process.

    In-process nodes read the environment at init; the environment is restored after the
    module. Use as ``isolated_env = isolated_env_fixture('name_log_')`` in a test module.

    Parameters
    ----------
    log_prefix : str
        Prefix of the temporary ``ROS_LOG_DIR`` (see :func:`ros_env`).

    Returns
    -------
    function
        The fixture; it yields ``os.environ``.

    """
    import pytest   # here, not at the top: the benchmarks load this module too

    @pytest.fixture(scope='module', autouse=True)
    def isolated_env():
        """Apply :func:`ros_env` to this process for the module (nodes read it at init)."""
        saved = dict(os.environ)
        os.environ.update(ros_env(log_prefix=log_prefix))
        yield os.environ
        os.environ.clear()
        os.environ.update(saved)

    return isolated_env


def param_args(params):
    """
    Return ``-p name:=value`` arguments for parameter overrides (booleans in lower case).

    Parameters
    ----------
    params : dict
        Parameter name -> value.

    Returns
    -------
    list of str

    """
    args = []
    for k, v in params.items():
        args += ['-p', f'{k}:={str(v).lower() if isinstance(v, bool) else v}']
    return args


def start_node(module, *args, env=None, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
               cwd=None):
    """
    Start ``python -m <module> <args>`` as a subprocess (text mode).

    Parameters
    ----------
    module : str
        Module of the node.
    *args
        Its arguments (``--ros-args`` and the ROS arguments included), passed through str.
    env : dict, optional
        Environment; default a copy of ``os.environ``.
    stdout, stderr : int or file, optional
        As for ``subprocess.Popen``; default pipes.
    cwd : str or path-like, optional
        Working directory.

    Returns
    -------
    subprocess.Popen

    """
    return subprocess.Popen([sys.executable, '-m', module, *map(str, args)],
                            env=dict(os.environ) if env is None else env, stdout=stdout,
                            stderr=stderr, text=True, cwd=cwd)


def stop_node(proc, timeout=5.0):
    """
    Stop a subprocess: SIGINT, then SIGKILL after ``timeout``; collect its output.

    Parameters
    ----------
    proc : subprocess.Popen
        The process (it may have exited already).
    timeout : float
        Wall time it gets to exit after SIGINT [s].

    Returns
    -------
    tuple
        ``(returncode, stdout, stderr)``, the outputs as ``communicate`` gives them (None
        where not piped).

    """
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
    return proc.returncode, out, err


def spin_until(executor, condition, timeout, period=0.01):
    """
    Spin in a ``spin_once`` loop until ``condition()`` or the timeout; return ``condition()``.

    Parameters
    ----------
    executor : rclpy.executors.Executor
    condition : callable
        No arguments; checked before each ``spin_once``.
    timeout : float
        [s] of wall time.
    period : float
        ``timeout_sec`` of each ``spin_once`` [s].

    Returns
    -------
    bool

    """
    deadline = time.monotonic() + timeout
    while not condition() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=period)
    return condition()


def spin_for(executor, seconds, until=None, period=0.01):
    """
    Spin in a ``spin_once`` loop for ``seconds`` of wall time, or until ``until()`` is true.

    Parameters
    ----------
    executor : rclpy.executors.Executor
    seconds : float
        [s] of wall time.
    until : callable, optional
        No arguments; checked after each ``spin_once``.
    period : float
        ``timeout_sec`` of each ``spin_once`` [s].

    Returns
    -------
    bool
        True when ``until()`` became true, or without ``until``; else False.

    """
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=period)
        if until is not None and until():
            return True
    return until is None
