"""Four-lane float64 vectors for Numba kernels: a 3-vector (x, y, z) held with a spare fourth lane.

Numba compiles with LLVM's SLP vectorizer off, so a component-wise update of a 3-tuple stays three
scalar instructions; in the shell's support sums and nodal gather those scalar multiplies and adds are
the cost. A ``Vec4`` is an LLVM ``<4 x double>``: :func:`plus_scaled4` is one vector multiply and one
vector add. Each lane does the IEEE operations the scalar code did, in the same order (no fused
multiply-add, no reassociation), so the results are bitwise those of the scalar code.

The arrays read and written lane-wise are C-contiguous float64 with rows padded to a multiple of 4
(the spare lanes hold zeros, so that they never carry NaNs or denormals through the arithmetic):
``load4(a, i, j)`` reads ``a[i, j:j + 4]`` without bounds checks, like any Numba array access, and
:func:`lane` takes one lane out.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.core.errors import TypingError
from numba.extending import intrinsic, models, register_model

_VECTOR = ir.VectorType(ir.DoubleType(), 4)
_LANE_INDEX = ir.IntType(32)


class Vec4Type(types.Type):
    """Four float64 lanes in one SIMD register."""

    def __init__(self):
        super().__init__(name="Vec4")


vec4 = Vec4Type()


@register_model(Vec4Type)
class _Vec4Model(models.PrimitiveModel):
    def __init__(self, dmm, fe_type):
        super().__init__(dmm, fe_type, _VECTOR)


def _splat(builder, value):
    first = builder.insert_element(ir.Constant(_VECTOR, ir.Undefined), value, ir.Constant(_LANE_INDEX, 0))
    return builder.shuffle_vector(first, ir.Constant(_VECTOR, ir.Undefined),
                                  ir.Constant(ir.VectorType(_LANE_INDEX, 4), [0, 0, 0, 0]))


def _check_rows(array):
    if not (isinstance(array, types.Array) and array.ndim == 2 and array.layout == "C"
            and array.dtype == types.float64):
        raise TypingError(f"lane-wise access needs a C-contiguous 2-D float64 array, got {array}")


def _row_pointer(context, builder, signature, args):
    """Address of a[i, j] (no wraparound, no bounds check), as a pointer to <4 x double>."""
    array_type = signature.args[0]
    array = context.make_array(array_type)(context, builder, args[0])
    index = [context.cast(builder, args[k], signature.args[k], types.intp) for k in (1, 2)]
    pointer = cgutils.get_item_pointer(context, builder, array_type, array, index, wraparound=False)
    return builder.bitcast(pointer, _VECTOR.as_pointer())


@intrinsic
def zero4(typingctx):
    """(0, 0, 0, 0)."""

    def codegen(context, builder, signature, args):
        return ir.Constant(_VECTOR, [0.0, 0.0, 0.0, 0.0])

    return vec4(), codegen


@intrinsic
def load4(typingctx, array, i, j):
    """a[i, j:j + 4]."""
    _check_rows(array)

    def codegen(context, builder, signature, args):
        return builder.load(_row_pointer(context, builder, signature, args), align=8)

    return vec4(array, i, j), codegen


@intrinsic
def from_xyz(typingctx, t):
    """(t[0], t[1], t[2], 0) from a 3-tuple of float64."""
    if not (isinstance(t, types.UniTuple) and t.count == 3 and t.dtype == types.float64):
        raise TypingError(f"from_xyz needs a 3-tuple of float64, got {t}")

    def codegen(context, builder, signature, args):
        v = ir.Constant(_VECTOR, [0.0, 0.0, 0.0, 0.0])
        for k in range(3):
            v = builder.insert_element(v, builder.extract_value(args[0], k), ir.Constant(_LANE_INDEX, k))
        return v

    return vec4(t), codegen


@intrinsic
def store4(typingctx, array, i, j, v):
    """a[i, j:j + 4] = v."""
    _check_rows(array)

    def codegen(context, builder, signature, args):
        builder.store(args[3], _row_pointer(context, builder, signature, args), align=8)
        return context.get_dummy_value()

    return types.none(array, i, j, v), codegen


def _lane_wise(instruction: str, doc: str):
    """The intrinsic (a, b) -> a op b of two vectors, lane by lane, op an llvmlite builder method."""

    def typer(typingctx, a, b):
        def codegen(context, builder, signature, args):
            return getattr(builder, instruction)(args[0], args[1])

        return vec4(a, b), codegen

    typer.__doc__ = doc
    return intrinsic(typer)


def _by_scalar(instruction: str, doc: str):
    """The intrinsic (a, t) -> a op t of a vector and a float64, every lane with the same t."""

    def typer(typingctx, a, t):
        def codegen(context, builder, signature, args):
            return getattr(builder, instruction)(args[0], _splat(builder, args[1]))

        return vec4(a, t), codegen

    typer.__doc__ = doc
    return intrinsic(typer)


add4 = _lane_wise("fadd", "a + b.")
sub4 = _lane_wise("fsub", "a - b.")
mul4 = _lane_wise("fmul", "a b, lane by lane.")
scaled4 = _by_scalar("fmul", "a t, t a float64.")
divided4 = _by_scalar("fdiv", "a / t, t a float64.")


@intrinsic
def plus_scaled4(typingctx, a, t, b):
    """a + t b, t a float64."""

    def codegen(context, builder, signature, args):
        return builder.fadd(args[0], builder.fmul(_splat(builder, args[1]), args[2]))

    return vec4(a, t, b), codegen


@intrinsic
def lane(typingctx, v, k):
    """Lane k of v (a float64)."""

    def codegen(context, builder, signature, args):
        return builder.extract_element(args[0], context.cast(builder, args[1], signature.args[1], types.int32))

    return types.float64(v, k), codegen
