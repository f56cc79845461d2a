"""
The one switch between compiled and plain-Python physics.

The physics is written once, in plain float Python that numba can compile. ``jit`` compiles
it with ``numba.njit(cache=True)``; ``NUMBA_DISABLE_JIT=1`` in the environment runs the very
same source as plain Python (slow, but handy in a debugger).

numba's on-disk cache does not notice when a function *called* by a cached function changes
in another file, so the cache folder is named after a hash of every source file of this
package: editing any model file gives a fresh cache.
"""

import glob
import hashlib
import os

import numba

_HERE = os.path.dirname(os.path.abspath(__file__))


def _source_hash():
    h = hashlib.sha1()
    for path in sorted(glob.glob(os.path.join(_HERE, '*.py'))):
        with open(path, 'rb') as fh:
            h.update(fh.read())
    return h.hexdigest()[:12]


if not os.environ.get('NUMBA_CACHE_DIR'):
    numba.config.CACHE_DIR = os.path.join(
        os.environ.get('XDG_CACHE_HOME', os.path.join(os.path.expanduser('~'), '.cache')),
        'ground_sim', 'numba-' + _source_hash())


def jit(func):
    """Compile ``func`` with numba (no fastmath: results are bit-for-bit repeatable)."""
    return numba.njit(cache=True, nogil=True)(func)
