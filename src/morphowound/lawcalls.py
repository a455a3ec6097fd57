"""Calls of compiled law hooks by address, from compiled code.

A law's hooks (:mod:`morphowound.lawgen`) are compiled on their own, as C callbacks
(``numba.cfunc``) of the signature ``void(int64 n, double *a0, double *a1, ...)``: ``n``
node values in each array. The kernel (:mod:`morphowound.kernels`) is compiled once for
every law: it receives the hooks' addresses at run time, in an int64 array, and calls them
through the intrinsics here. A new law therefore compiles its hooks (about a second), never
the integrator; and the kernel's machine code in numba's cache stays valid for every law.

Every array passed must be C-contiguous float64 (checked when the caller compiles);
the address must be that of a live hook of the same arity (the caller's duty: the law's
module is kept for the life of the process).
"""

from __future__ import annotations

from typing import Any

from llvmlite import ir
from numba import types
from numba.core.errors import TypingError
from numba.extending import intrinsic

__all__ = ["call_hook5", "call_hook6", "call_hook7"]


def _signature(addr: Any, n: Any, arrays: tuple[Any, ...]) -> Any:
    for i, a in enumerate(arrays):
        if not (isinstance(a, types.Array) and a.dtype == types.float64 and a.ndim == 1
                and a.layout == "C"):
            raise TypingError(f"law hook argument {i}: a C-contiguous float64 vector is "
                              f"needed, not {a}")
    return types.void(addr, n, *arrays)


def _codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
    dptr = ir.PointerType(ir.DoubleType())
    k = len(args) - 2
    fnty = ir.FunctionType(ir.VoidType(), [ir.IntType(64)] + [dptr] * k)
    fn = builder.inttoptr(args[0], fnty.as_pointer())
    n = context.cast(builder, args[1], signature.args[1], types.int64)
    data = [context.make_array(ty)(context, builder, val).data
            for ty, val in zip(signature.args[2:], args[2:], strict=True)]
    builder.call(fn, [n, *data])
    return context.get_dummy_value()


@intrinsic
def call_hook5(typingctx, addr, n, a0, a1, a2, a3, a4):  # type: ignore[no-untyped-def]
    """Call the hook at ``addr`` with n and five vectors."""
    return _signature(addr, n, (a0, a1, a2, a3, a4)), _codegen


@intrinsic
def call_hook6(typingctx, addr, n, a0, a1, a2, a3, a4, a5):  # type: ignore[no-untyped-def]
    """Call the hook at ``addr`` with n and six vectors."""
    return _signature(addr, n, (a0, a1, a2, a3, a4, a5)), _codegen


@intrinsic
def call_hook7(typingctx, addr, n, a0, a1, a2, a3, a4, a5, a6):  # type: ignore[no-untyped-def]
    """Call the hook at ``addr`` with n and seven vectors."""
    return _signature(addr, n, (a0, a1, a2, a3, a4, a5, a6)), _codegen
