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
