"""Vectors of :data:`WIDTH` doubles for numba: runs side by side in vector lanes.

numba compiles scalar loops; its loop vectorizer leaves alone a loop whose
accumulators live across an outer loop (a Cauchy sum over the orders of a series,
lanes innermost), and its SLP vectorizer is off. So the series of several runs side
by side (:func:`~.taylor.jet_lanes`) is written on an explicit vector type:
:class:`Vec`, an LLVM ``<WIDTH x double>`` held in registers, with the IEEE operations
``+ - * /``, negation and ``math.sqrt``, lane by lane, and :func:`fma`.

The accessors :func:`ld`, :func:`st` and :func:`zero` are generic over the array's
rank: on a 2-D array ``(orders, columns)`` (one run) they load and store doubles; on a
C-contiguous 3-D array ``(orders, columns, WIDTH)`` (one run per lane) they load, store
and make :class:`Vec` values. A recurrence written with them compiles to scalar code
for one run and to vector code for :data:`WIDTH` runs, from one source.

The vector operations are the scalar ones lane by lane: each lane of ``a * b`` is the
product of its own doubles, rounded once, and :func:`fma` rounds ``a * b + c`` once,
in both forms. The code that uses them leaves contraction off (numba's ``fastmath``
``contract`` lets the compiler choose which products to fuse, and it may choose
differently in the scalar and the vector form), so a lane gets the bits of the scalar
compilation of the same source; ``tests/test_simd.py`` checks it for every operation
and ``tests/test_lanes.py`` for whole runs.

Everything here is typed and lowered directly (typing templates, LLVM code), with no
inlining at the level of numba's IR, which would cost compile time at every one of the
series' hundreds of accesses.
"""

import math
import operator

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.core.imputils import lower_builtin
from numba.core.typing.templates import AbstractTemplate, infer_global, signature
from numba.extending import intrinsic, models, register_model

#: doubles per vector: 8 (one AVX-512 register, two AVX2 ones)
WIDTH = 8

_VT = ir.VectorType(ir.DoubleType(), WIDTH)
_D = ir.DoubleType()


class Vec(types.Type):
    """The numba type of a vector of :data:`WIDTH` doubles."""

    def __init__(self):
        super().__init__(name=f"Vec{WIDTH}")


vec = Vec()


@register_model(Vec)
class _VecModel(models.PrimitiveModel):
    def __init__(self, dmm, fe_type):
        super().__init__(dmm, fe_type, _VT)


def _scalar(t):
    return isinstance(t, (types.Float, types.Integer))


def _splat_value(context, builder, v, t):
    """The vector of ``v`` (of numba type ``t``, converted to a double as numba
    converts it) in every lane."""
    v = context.cast(builder, v, t, types.float64)
    u = ir.Constant(_VT, ir.Undefined)
    for lane in range(WIDTH):
        u = builder.insert_element(u, v, ir.Constant(ir.IntType(32), lane))
    return u


def _as_vector(context, builder, v, t):
    return v if t == vec else _splat_value(context, builder, v, t)


# ------------------------------------------------------------------ arithmetic

def _register_binary(op, opname):
    @infer_global(op)
    class _Typing(AbstractTemplate):
        def generic(self, args, kws):
            if len(args) == 2 and vec in args and all(a == vec or _scalar(a) for a in args):
                return signature(vec, *args)
            return None

    def lower(context, builder, sig, args):
        a, b = (_as_vector(context, builder, v, t) for v, t in zip(args, sig.args))
        return getattr(builder, opname)(a, b)

    for left, right in ((Vec, Vec), (Vec, types.Number), (types.Number, Vec)):
        lower_builtin(op, left, right)(lower)


for _op, _name in ((operator.add, "fadd"), (operator.sub, "fsub"), (operator.mul, "fmul"),
                   (operator.truediv, "fdiv"), (operator.iadd, "fadd"),
                   (operator.isub, "fsub"), (operator.imul, "fmul"),
                   (operator.itruediv, "fdiv")):
    _register_binary(_op, _name)


@infer_global(operator.neg)
class _NegTyping(AbstractTemplate):
    def generic(self, args, kws):
        if len(args) == 1 and args[0] == vec:
            return signature(vec, vec)
        return None


@lower_builtin(operator.neg, Vec)
def _neg(context, builder, sig, args):
    return builder.fneg(args[0])


@infer_global(math.sqrt)
class _SqrtTyping(AbstractTemplate):
    def generic(self, args, kws):
        if len(args) == 1 and args[0] == vec:
            return signature(vec, vec)
        return None


@lower_builtin(math.sqrt, Vec)
def _sqrt(context, builder, sig, args):
    fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(_VT, [_VT]),
                                        f"llvm.sqrt.v{WIDTH}f64")
    return builder.call(fn, [args[0]])


@intrinsic
def splat(typingctx, x):
    """A vector with ``x`` (a double, or an integer converted as numba converts it) in
    every lane."""
    if _scalar(x):
        def codegen(context, builder, sig, args):
            return _splat_value(context, builder, args[0], sig.args[0])
        return vec(x), codegen
    return None


@intrinsic
def fma(typingctx, a, b, c):
    """``a * b + c`` rounded once (a fused multiply-add): on doubles, or on vectors lane
    by lane (a double or an integer among vectors goes to every lane)."""
    if not all(t == vec or _scalar(t) for t in (a, b, c)):
        return None
    if vec in (a, b, c):
        def codegen(context, builder, sig, args):
            vals = [_as_vector(context, builder, v, t) for v, t in zip(args, sig.args)]
            fn = cgutils.get_or_insert_function(
                builder.module, ir.FunctionType(_VT, [_VT] * 3), f"llvm.fma.v{WIDTH}f64")
            return builder.call(fn, vals)
        return vec(a, b, c), codegen

    def codegen(context, builder, sig, args):
        vals = [context.cast(builder, v, t, types.float64) for v, t in zip(args, sig.args)]
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(_D, [_D] * 3),
                                            "llvm.fma.f64")
        return builder.call(fn, vals)
    return types.float64(a, b, c), codegen


# ------------------------------------------------------------------- accessors

def _lanes(arr, ndim):
    """True for a C-contiguous float64 array of ``ndim`` dimensions, the last of which
    holds the lanes."""
    return (isinstance(arr, types.Array) and arr.ndim == ndim and arr.layout == "C"
            and arr.dtype == types.float64)


def _runs(arr):
    """True for a 2-D float64 array (one run: doubles), of any layout."""
    return isinstance(arr, types.Array) and arr.ndim == 2 and arr.dtype == types.float64


def _pointer(context, builder, sig, args):
    """The address of entry (i, c) of a 2-D array, or of (i, c, 0) of a lanes array
    (as a pointer to a vector); indices are not wrapped (they are never negative)."""
    aryty = sig.args[0]
    a = context.make_array(aryty)(context, builder, args[0])
    i = context.cast(builder, args[1], sig.args[1], types.intp)
    c = context.cast(builder, args[2], sig.args[2], types.intp)
    if aryty.ndim == 2:
        return cgutils.get_item_pointer(context, builder, aryty, a, [i, c])
    cols = cgutils.unpack_tuple(builder, a.shape, 3)[1]
    flat = builder.mul(builder.add(builder.mul(i, cols), c), ir.Constant(i.type, WIDTH))
    return builder.bitcast(builder.gep(a.data, [flat]), _VT.as_pointer())


@intrinsic
def ld(typingctx, A, i, c):
    """``A[i, c]``: a double of a 2-D array, the :class:`Vec` of lanes of a
    C-contiguous 3-D one ``(rows, cols, WIDTH)``. The last dimension of a lanes array
    must be :data:`WIDTH` (not checked here: the kernels that take lanes arrays check
    it once), and indices are not checked or wrapped."""
    if not (isinstance(i, types.Integer) and isinstance(c, types.Integer)):
        return None
    if _runs(A) or _lanes(A, 3):
        def codegen(context, builder, sig, args):
            ptr = _pointer(context, builder, sig, args)
            return builder.load(ptr, align=8)
        return (types.float64 if A.ndim == 2 else vec)(A, i, c), codegen
    return None


@intrinsic
def st(typingctx, A, i, c, v):
    """``A[i, c] = v`` (see :func:`ld`; a double for a 2-D array, a :class:`Vec` for a
    lanes array)."""
    if not (isinstance(i, types.Integer) and isinstance(c, types.Integer)):
        return None
    if (_runs(A) and _scalar(v)) or (_lanes(A, 3) and v == vec):
        def codegen(context, builder, sig, args):
            ptr = _pointer(context, builder, sig, args)
            value = args[3]
            if sig.args[0].ndim == 2:
                value = context.cast(builder, value, sig.args[3], types.float64)
            builder.store(value, ptr, align=8)
            return context.get_dummy_value()
        return types.none(A, i, c, v), codegen
    return None


@intrinsic
def zero(typingctx, A):
    """0.0 for a 2-D array, the zero :class:`Vec` for a lanes array (the accumulator of
    a sum over its entries)."""
    if _runs(A):
        def codegen(context, builder, sig, args):
            return ir.Constant(_D, 0.0)
        return types.float64(A), codegen
    if _lanes(A, 3):
        def codegen(context, builder, sig, args):
            return ir.Constant(_VT, [0.0] * WIDTH)
        return vec(A), codegen
    return None


@intrinsic
def row(typingctx, P, r):
    """Row ``r`` of a C-contiguous ``(rows, WIDTH)`` array as a :class:`Vec` (the
    lanes' values of one parameter, or ``WIDTH`` consecutive samples)."""
    if _lanes(P, 2) and isinstance(r, types.Integer):
        def codegen(context, builder, sig, args):
            a = context.make_array(sig.args[0])(context, builder, args[0])
            rr = context.cast(builder, args[1], sig.args[1], types.intp)
            flat = builder.mul(rr, ir.Constant(rr.type, WIDTH))
            ptr = builder.bitcast(builder.gep(a.data, [flat]), _VT.as_pointer())
            return builder.load(ptr, align=8)
        return vec(P, r), codegen
    return None
