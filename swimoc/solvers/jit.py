"""CasADi functions compiled to C (CasADi's code generator and the system C compiler), when possible.

CasADi evaluates an SX function in its virtual machine at about 2 ns per
instruction; the same function compiled by a C compiler runs several times
faster (the condensed Newton's stage function at 96 points: 36 us against
262 us, benchmarks/run.py internal.orbit_ms_per_gait).  Compiling costs about
0.1-0.3 s, so it is meant for functions built once per process and shared by
every parameter value (:meth:`swimoc.physics.base.SwimmerModel.parametric_dae`).

Numbers: the code is compiled with ``-O1 -ffp-contract=off`` (no fused
multiply-adds, no fast math), which evaluates the same operations in the same
order as the virtual machine; ``tests/test_solvers_newton.py`` compares both.

Without a C compiler (or when :data:`ENABLED` is False, or the environment
variable ``SWIMOC_JIT=0``), or if compiling fails, :func:`compiled` returns
None and the caller keeps CasADi's virtual machine: the numbers stay, only the
speed differs.  :data:`STATUS` records what happened last (for benchmarks).
"""

from __future__ import annotations

import os
import shutil
import tempfile

import casadi as ca

__all__ = ["compiled", "ENABLED", "FLAGS", "STATUS"]

#: Compile when possible (also switched off by the environment variable ``SWIMOC_JIT=0``).
ENABLED = os.environ.get("SWIMOC_JIT", "1") != "0"
#: C compiler flags: optimised, but the same floating-point operations as CasADi's virtual machine.
FLAGS = ("-O1", "-ffp-contract=off", "-fno-fast-math")
#: What the last :func:`compiled` call did: 'compiled', 'disabled', 'no compiler' or 'failed: ...'.
STATUS = "not used"


def _compiler() -> str | None:
    for name in (os.environ.get("CC"), "gcc", "cc", "clang"):
        if name and shutil.which(name):
            return name
    return None


def compiled(functions: list[ca.Function], name: str) -> list[ca.Function] | None:
    """The ``functions`` compiled together into one shared library, or None (see module docs).

    Parameters
    ----------
    functions : list of casadi.Function
        SX or MX functions with distinct names.
    name : str
        Stem of the generated C file (a temporary directory is used and removed).

    Returns
    -------
    list of casadi.Function or None
        External functions with the same names, inputs and outputs.
    """
    global STATUS
    if not ENABLED:
        STATUS = "disabled"
        return None
    cc = _compiler()
    if cc is None:
        STATUS = "no compiler"
        return None
    tmp = None
    try:
        tmp = tempfile.mkdtemp(prefix="swimoc-jit-")
        gen = ca.CodeGenerator(name + ".c")
        for f in functions:
            gen.add(f)
        path = gen.generate(tmp + os.sep)
        imp = ca.Importer(path, "shell", {"compiler": cc, "flags": list(FLAGS), "directory": tmp + os.sep,
                                          "cleanup": False})
        out = [ca.external(f.name(), imp) for f in functions]
    except Exception as exc:  # noqa: BLE001 (any failure: keep the virtual machine)
        STATUS = f"failed: {str(exc).strip().splitlines()[-1][:200] if str(exc).strip() else type(exc).__name__}"
        return None
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)  # the loaded library stays mapped
    STATUS = "compiled"
    return out
