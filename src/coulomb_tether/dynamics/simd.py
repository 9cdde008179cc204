"""Vectors of :data:`WIDTH` doubles for numba: runs side by side in vector lanes.

numba compiles scalar loops; its loop vectorizer leaves alone a loop whose
accumulators live across an outer loop (a Cauchy sum over the orders of a series,
lanes innermost), and its SLP vectorizer is off. So the series of several runs side
by side (:func:`~.taylor.jet_lanes`) is written on an explicit vector type:
:class:`Vec`, an LLVM ``<WIDTH x double>`` held in registers, with the IEEE operations
``+ - * /``, negation and ``math.sqrt``, lane by lane.

The accessors :func:`ld`, :func:`st` and :func:`zero` are generic over the array's
rank: on a 2-D array ``(orders, columns)`` (one run) they are plain indexing on
doubles; on a C-contiguous 3-D array ``(orders, columns, WIDTH)`` (one run per lane)
they load, store and make :class:`Vec` values. A recurrence written with them compiles
to scalar code for one run and to vector code for :data:`WIDTH` runs, from one source.

The vector operations are the scalar ones lane by lane: each lane of ``a * b + c`` is
the product and sum of its own doubles, with the enclosing function's floating-point
flags (``contract`` lets the compiler fuse a multiply-add, in both forms alike). So a
lane gets the bits of the scalar compilation of the same source;
``tests/test_simd.py`` checks it for every operation and ``tests/test_lanes.py`` for
whole runs.
"""

import math
import operator

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic, models, overload, register_model

#: doubles per vector: 8 (one AVX-512 register, two AVX2 ones)
WIDTH = 8

_VT = ir.VectorType(ir.DoubleType(), WIDTH)


class Vec(types.Type):
    """The numba type of a vector of :data:`WIDTH` doubles."""

    def __init__(self):
        super().__init__(name=f"Vec{WIDTH}")


vec = Vec()


@register_model(Vec)
class _VecModel(models.PrimitiveModel):
    def __init__(self, dmm, fe_type):
        super().__init__(dmm, fe_type, _VT)


def _binary(opname):
    @intrinsic
    def op(typingctx, a, b):
        if a == vec and b == vec:
            def codegen(context, builder, sig, args):
                return getattr(builder, opname)(args[0], args[1])
            return vec(vec, vec), codegen
        return None
    return op


_add, _sub, _mul, _div = (_binary(name) for name in ("fadd", "fsub", "fmul", "fdiv"))


def _splat_value(context, builder, v, t):
    v = context.cast(builder, v, t, types.float64)
    u = ir.Constant(_VT, ir.Undefined)
    for lane in range(WIDTH):
        u = builder.insert_element(u, v, ir.Constant(ir.IntType(32), lane))
    return u


@intrinsic
def splat(typingctx, x):
    """A vector with ``x`` (a double, or an integer converted as numba converts it) in
    every lane."""
    if isinstance(x, (types.Float, types.Integer)):
        def codegen(context, builder, sig, args):
            return _splat_value(context, builder, args[0], sig.args[0])
        return vec(x), codegen
    return None


@intrinsic
def _neg(typingctx, a):
    if a == vec:
        def codegen(context, builder, sig, args):
            return builder.fneg(args[0])
        return vec(vec), codegen
    return None


@intrinsic
def _sqrt(typingctx, a):
    if a == vec:
        def codegen(context, builder, sig, args):
            fn = cgutils.get_or_insert_function(
                builder.module, ir.FunctionType(_VT, [_VT]), f"llvm.sqrt.v{WIDTH}f64")
            return builder.call(fn, [args[0]])
        return vec(vec), codegen
    return None


def _address(context, builder, aryty, ary, i, c):
    """Pointer to entry (i, c, 0) of a C-contiguous (rows, cols, WIDTH) array."""
    a = context.make_array(aryty)(context, builder, ary)
    cols = cgutils.unpack_tuple(builder, a.shape, 3)[1]
    flat = builder.mul(builder.add(builder.mul(i, cols), c),
                       ir.Constant(i.type, WIDTH))
    return builder.bitcast(builder.gep(a.data, [flat]), _VT.as_pointer())


def _lane_array(arr):
    return (isinstance(arr, types.Array) and arr.ndim == 3 and arr.layout == "C"
            and arr.dtype == types.float64)


@intrinsic
def _load(typingctx, arr, i, c):
    if _lane_array(arr) and isinstance(i, types.Integer) and isinstance(c, types.Integer):
        def codegen(context, builder, sig, args):
            ii = context.cast(builder, args[1], sig.args[1], types.intp)
            cc = context.cast(builder, args[2], sig.args[2], types.intp)
            return builder.load(_address(context, builder, sig.args[0], args[0], ii, cc),
                                align=8)
        return vec(arr, i, c), codegen
    return None


@intrinsic
def _store(typingctx, arr, i, c, v):
    if (_lane_array(arr) and isinstance(i, types.Integer) and isinstance(c, types.Integer)
            and v == vec):
        def codegen(context, builder, sig, args):
            ii = context.cast(builder, args[1], sig.args[1], types.intp)
            cc = context.cast(builder, args[2], sig.args[2], types.intp)
            builder.store(args[3], _address(context, builder, sig.args[0], args[0], ii, cc),
                          align=8)
            return context.get_dummy_value()
        return types.none(arr, i, c, v), codegen
    return None


def _scalar(t):
    return isinstance(t, (types.Float, types.Integer))


def _arithmetic(op, vop):
    @overload(op, inline="always")
    def impl(a, b):
        if a == vec and b == vec:
            return lambda a, b: vop(a, b)
        if a == vec and _scalar(b):
            return lambda a, b: vop(a, splat(b))
        if b == vec and _scalar(a):
            return lambda a, b: vop(splat(a), b)
        return None


for _op, _vop in ((operator.add, _add), (operator.sub, _sub), (operator.mul, _mul),
                  (operator.truediv, _div), (operator.iadd, _add), (operator.isub, _sub),
                  (operator.imul, _mul), (operator.itruediv, _div)):
    _arithmetic(_op, _vop)


@overload(operator.neg, inline="always")
def _neg_impl(a):
    if a == vec:
        return lambda a: _neg(a)
    return None


@overload(math.sqrt, inline="always")
def _sqrt_impl(a):
    if a == vec:
        return lambda a: _sqrt(a)
    return None


def ld(A, i, c):
    """``A[i, c]``: a double of a 2-D array, the :class:`Vec` of lanes of a 3-D one."""
    raise NotImplementedError("compiled only (numba)")


def st(A, i, c, v):
    """``A[i, c] = v`` (see :func:`ld`)."""
    raise NotImplementedError("compiled only (numba)")


def zero(A):
    """0.0 for a 2-D array, the zero :class:`Vec` for a 3-D one."""
    raise NotImplementedError("compiled only (numba)")


def row(P, r):
    """Row ``r`` of a C-contiguous (rows, :data:`WIDTH`) array as a :class:`Vec` (the
    lanes' values of one parameter)."""
    raise NotImplementedError("compiled only (numba)")


@overload(ld, inline="always")
def _ld(A, i, c):
    if isinstance(A, types.Array) and A.ndim == 2:
        return lambda A, i, c: A[i, c]
    return lambda A, i, c: _load(A, i, c)


@overload(st, inline="always")
def _st(A, i, c, v):
    if isinstance(A, types.Array) and A.ndim == 2:
        def impl(A, i, c, v):
            A[i, c] = v
        return impl
    return lambda A, i, c, v: _store(A, i, c, v)


@overload(zero, inline="always")
def _zero(A):
    if isinstance(A, types.Array) and A.ndim == 2:
        return lambda A: 0.0
    return lambda A: splat(0.0)


@intrinsic
def _load_row(typingctx, arr, r):
    if (isinstance(arr, types.Array) and arr.ndim == 2 and arr.layout == "C"
            and arr.dtype == types.float64 and isinstance(r, types.Integer)):
        def codegen(context, builder, sig, args):
            a = context.make_array(sig.args[0])(context, builder, args[0])
            rr = context.cast(builder, args[1], sig.args[1], types.intp)
            flat = builder.mul(rr, ir.Constant(rr.type, WIDTH))
            ptr = builder.bitcast(builder.gep(a.data, [flat]), _VT.as_pointer())
            return builder.load(ptr, align=8)
        return vec(arr, r), codegen
    return None


@overload(row, inline="always")
def _row(P, r):
    return lambda P, r: _load_row(P, r)


def fma(a, b, c):
    """``a * b + c`` rounded once (a fused multiply-add), on doubles or :class:`Vec`."""
    raise NotImplementedError("compiled only (numba)")


@intrinsic
def _fma(typingctx, a, b, c):
    ok = all(t == vec or isinstance(t, types.Float) for t in (a, b, c))
    if ok and any(t == vec for t in (a, b, c)):
        def codegen(context, builder, sig, args):
            vals = [v if t == vec else _splat_value(context, builder, v, t)
                    for v, t in zip(args, sig.args)]
            fn = cgutils.get_or_insert_function(
                builder.module, ir.FunctionType(_VT, [_VT] * 3), f"llvm.fma.v{WIDTH}f64")
            return builder.call(fn, vals)
        return vec(a, b, c), codegen
    if ok:
        def codegen(context, builder, sig, args):
            d = ir.DoubleType()
            vals = [context.cast(builder, v, t, types.float64)
                    for v, t in zip(args, sig.args)]
            fn = cgutils.get_or_insert_function(
                builder.module, ir.FunctionType(d, [d] * 3), "llvm.fma.f64")
            return builder.call(fn, vals)
        return types.float64(a, b, c), codegen
    return None


@overload(fma, inline="always")
def _fma_impl(a, b, c):
    return lambda a, b, c: _fma(a, b, c)
