"""numba intrinsics of the ray tracer's parallel kernels: ``borrow`` (an array without its
reference count) and ``claim`` (the next work item, atomically), and the compile-time
specialisation of a filter test on its filters' type. With ``NUMBA_DISABLE_JIT=1`` they are
plain Python with the same results."""

from __future__ import annotations

import numba
from numba.core import cgutils, types
from numba.extending import intrinsic, overload

__all__ = ["borrow", "claim", "true_without_filters"]


@intrinsic
def _borrow(typingctx, arr):
    """The same array without its reference count (a null meminfo)."""
    if not isinstance(arr, types.Array):
        return None

    def codegen(context, builder, signature, args):
        src = context.make_array(arr)(context, builder, value=args[0])
        out = context.make_array(arr)(context, builder)
        cgutils.copy_struct(out, src)
        out.meminfo = cgutils.get_null_value(out.meminfo.type)
        out.parent = cgutils.get_null_value(out.parent.type)
        return out._getvalue()

    return arr(arr), codegen


# borrow(arr): a view of arr that numba does not reference-count, for use inside a kernel.
# Every call that passes an array to a helper numba did not inline costs an atomic increment
# and decrement of the array's reference count, and two threads doing so contend for one cache
# line: in a per-ray loop that dominates. A borrowed view skips both (its meminfo is null). It
# must not outlive the array it was taken from, so kernels borrow their own arguments on entry
# and never return or store the views. Without the JIT it is the identity.
if numba.config.DISABLE_JIT:
    def borrow(arr):
        return arr
else:
    borrow = _borrow


@intrinsic
def _claim(typingctx, counter):
    """counter[0] += 1, atomically; returns the value before."""
    if not (isinstance(counter, types.Array) and counter.dtype == types.int64):
        return None

    def codegen(context, builder, signature, args):
        ary = context.make_array(counter)(context, builder, value=args[0])
        one = context.get_constant(types.int64, 1)
        return builder.atomic_rmw("add", ary.data, one, "monotonic")

    return types.int64(counter), codegen


# claim(counter): the next work item of a parallel loop, counter (1,) int64 shared by its
# threads. The batched kernels run one loop iteration per thread and each thread claims chunks
# of rays in image order until none is left: both threads stay busy to the end (a static split
# gives one thread the middle of the screen, where rays cost ten times more) and work on
# neighbouring rays, which touch the same nodes (a scattered order costs 20 % on one thread).
if numba.config.DISABLE_JIT:
    def claim(counter):
        counter[0] += 1
        return counter[0] - 1
else:
    claim = _claim


def true_without_filters(test):
    """Compile ``test(filters, tri, k, dx, dy, dz)`` for its filters' type: the constant True
    when filters is omitted or an empty tuple (no test at all), else test itself, inlined.
    Returns test, which plain Python calls as it is."""

    @overload(test, inline="always")
    def _specialised(filters, tri, k, dx, dy, dz):
        if isinstance(filters, types.Omitted) or (isinstance(filters, types.BaseTuple)
                                                  and len(filters) == 0):
            return lambda filters, tri, k, dx, dy, dz: True
        return test

    return test
