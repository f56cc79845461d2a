"""
The one switch between compiled and plain-Python physics.

The physics is written once, in plain float Python that numba can compile. ``jit`` compiles
it with ``numba.njit(cache=True)``; ``NUMBA_DISABLE_JIT=1`` in the environment runs the very
same source as plain Python (slow, but handy in a debugger).

numba's on-disk cache does not notice when a function *called* by a cached function changes
in another file, nor a module constant that compiled code froze, so the cache folder is
named after a hash of every source file of the package (compiled code reads functions and
constants from model/, the batch engine, the pilots, state, units, the environment, the
events and the control laws): editing any of them gives a fresh cache.
"""

import glob
import hashlib
import os

import numba

_HERE = os.path.dirname(os.path.abspath(__file__))


def _source_hash():
    """First 12 hex digits of the SHA-1 over every ``*.py`` of the package (sorted paths)."""
    h = hashlib.sha1()
    pkg = os.path.dirname(_HERE)
    for path in sorted(glob.glob(os.path.join(pkg, '**', '*.py'), recursive=True)):
        h.update(os.path.relpath(path, pkg).encode())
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
