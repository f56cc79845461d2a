"""
Which source a result was computed from: the git commit of the package's checkout.

A committed result records the commit it was made at and whether the tree had uncommitted
changes, so that it can be re-derived (the tests re-run a slice of each). Pure Python; git
is asked about the folder the package lives in, and an installed copy (no checkout) has
neither.
"""

import os
import subprocess

_PACKAGE = os.path.dirname(os.path.abspath(__file__))
#: what a result depends on: the code and the data files (not the docs nor the results)
SOURCES = ('ground_sim', 'config', 'setup.py')


def _git(*args):
    """git's output in the package's checkout, or None (no git, not a checkout)."""
    try:
        r = subprocess.run(['git', '-C', _PACKAGE, *args], capture_output=True, text=True,
                           timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return r.stdout.strip() if r.returncode == 0 else None


def source_version():
    """
    The commit of the package's checkout and whether its sources differ from it.

    Returns
    -------
    dict
        ``git_commit`` (40 hex digits, or None outside a checkout) and ``git_dirty`` (True
        when ``ground_sim/``, ``config/`` or ``setup.py`` have uncommitted changes; None
        outside a checkout).

    """
    top = _git('rev-parse', '--show-toplevel')
    if top is None or not os.path.samefile(os.path.join(top, 'ground_sim'), _PACKAGE):
        return {'git_commit': None, 'git_dirty': None}
    status = _git('status', '--porcelain', '--', *(os.path.join(top, s) for s in SOURCES))
    return {'git_commit': _git('rev-parse', 'HEAD'),
            'git_dirty': None if status is None else bool(status)}
