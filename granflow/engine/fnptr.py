"""Calls between compiled cycle functions through function addresses, so that each big function
is compiled once.

Why: when one numba function calls another directly, numba links the callee's LLVM module into
the caller's and optimises and generates machine code for the whole subtree again, at every
level of the call tree. The cycle's tree is four levels deep (run_chunk -> pass -> parallel
loop -> chunk) and run_chunk also calls the neighbour rebuild, so a cold compile of one plugin
combination generated the pair-chunk code four times and the (combination-independent) rebuild
once per combination. Calling through an address instead keeps each function's machine code in
its own library, compiled (or loaded from numba's cache) once.

How: ``caller(index, restype)`` makes an intrinsic ``call(fp, *args)`` that loads the address
``fp[index]`` (an int64 array, ``Tables.link``) and calls it with numba's own calling convention,
propagating exceptions. The address is a run-time value, so the calling function stays
cacheable. The price is that the callee's signature must match the types at the call site
exactly: ``address(dispatcher, args)`` compiles the callee for ``numba.typeof`` of the very
values the caller will pass, and every intrinsic records the types it was typed with
(``SEEN``), which ``check`` compares on a cold compile. A call through an address is not
inlined: use it only for calls made a few times per step, never per contact.
"""
from __future__ import annotations

import numba
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

SEEN: dict[int, set] = {}  # slot index -> argument type tuples an intrinsic was typed with


def caller(index: int, restype):
    """An intrinsic ``call(fp, *args) -> restype`` calling the function at ``fp[index]``."""

    @intrinsic
    def call(typingctx, fp, *args):
        argtys = tuple(types.unliteral(a) for a in args)
        SEEN.setdefault(index, set()).add(argtys)
        sig = restype(fp, types.StarArgTuple.from_types(argtys))

        def codegen(context, builder, signature, llargs):
            arr = context.make_array(signature.args[0])(context, builder, llargs[0])
            addr = builder.load(cgutils.gep(builder, arr.data, index))
            vals = cgutils.unpack_tuple(builder, llargs[1], len(argtys))
            fnty = context.call_conv.get_function_type(restype, argtys)
            fn = builder.inttoptr(addr, fnty.as_pointer())
            status, res = context.call_conv.call_function(builder, fn, restype, argtys, vals)
            with cgutils.if_unlikely(builder, status.is_error):
                context.call_conv.return_status_propagate(builder, status)
            return res

        return sig, codegen

    return call


def signature(args: tuple) -> tuple:
    return tuple(types.unliteral(numba.typeof(a)) for a in args)


def address(dispatcher, args: tuple) -> int:
    """Compile (or load from cache) ``dispatcher`` for the types of ``args``; its address."""
    sig = signature(args)
    dispatcher.compile(sig)
    cres = dispatcher.overloads[sig]
    return int(cres.library.get_pointer_to_function(cres.fndesc.llvm_func_name))


def check(index: int, name: str, args: tuple) -> None:
    """Raise if the intrinsic for ``index`` was typed (this process) with other types."""
    seen = SEEN.get(index)
    if seen and signature(args) not in seen:
        raise RuntimeError(
            f"internal error: the cycle calls {name} (address slot {index}) with argument types "
            f"{sorted(map(str, seen))}, but its table entry was compiled for "
            f"{list(map(str, signature(args)))}; engine/cycle.py's callees() and its call "
            "sites disagree")
