"""
The one switch between compiled and plain-Python physics.

The physics is written once, in plain float Python that numba can compile. ``jit`` compiles
it with ``numba.njit(cache=True)``; ``NUMBA_DISABLE_JIT=1`` in the environment runs the very
same source as plain Python (slow, but handy in a debugger).

numba's on-disk cache does not notice when a function *called* by a cached function changes
in another file, so the cache folder is named after a hash of every source file that
compiled code comes from (this package, the batch engine and the pilot functions it
compiles): editing any of them gives a fresh cache.
"""

import glob
import hashlib
import os

import numba

_HERE = os.path.dirname(os.path.abspath(__file__))


#: compiled code outside model/: the batch engine and the pilot functions it compiles
_COMPILED_ELSEWHERE = ('campaign/batch.py', 'pilots/scripted.py', 'pilots/mapping.py')


def _source_hash():
    h = hashlib.sha1()
    pkg = os.path.dirname(_HERE)
    for path in sorted(glob.glob(os.path.join(_HERE, '*.py'))) + [
            os.path.join(pkg, f) for f in _COMPILED_ELSEWHERE]:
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


def _make_borrow():
    """Build :func:`borrow` (an identity under ``NUMBA_DISABLE_JIT``)."""
    if numba.config.DISABLE_JIT:
        return lambda a: a
    from numba.core import cgutils
    from numba.extending import intrinsic

    @intrinsic
    def borrow(typingctx, arr):
        def codegen(context, builder, signature, args):
            out = cgutils.create_struct_proxy(signature.return_type)(context, builder,
                                                                     value=args[0])
            out.meminfo = cgutils.get_null_value(out.meminfo.type)
            out.parent = cgutils.get_null_value(out.parent.type)
            return out._getvalue()
        return arr(arr), codegen
    return borrow


#: ``borrow(a)``: a view of array ``a`` without its reference count, for compiled code only.
#: numba increments and decrements (atomically) the count of every array argument of every
#: compiled call; in the inner loops of the RK4 kernel those atomic operations took about
#: half the time. A borrowed view skips them (its meminfo is NULL), so it must not outlive
#: ``a``: take it at the top of a compiled function whose caller holds ``a``.
borrow = _make_borrow()
