"""CasADi functions compiled to C (CasADi's code generator and the system C compiler), when possible.

CasADi evaluates an SX function in its virtual machine at about 2 ns per
instruction; the same function compiled by a C compiler runs several times
faster (the condensed Newton's stage function at 96 points: 36 us against
262 us, benchmarks/run.py internal.orbit_ms_per_gait).  It is meant for
functions built once per process and shared by every parameter value
(:meth:`swimoc.physics.base.SwimmerModel.parametric_dae`).

Compiling costs about 0.3 s, once per machine: the shared library is kept in
an on-disk cache keyed by the SHA-256 of the generated C source, the compiler
and the flags (``$SWIMOC_JIT_CACHE``, default ``$XDG_CACHE_HOME/swimoc/jit`` or
``~/.cache/swimoc/jit``; ``SWIMOC_JIT_CACHE=0`` keeps no cache).  A library is
written under a temporary name and renamed into place, so concurrent processes
never load a partial file.  Later processes generate the C source (a few
milliseconds), find the library and load it.

Numbers: the code is compiled with ``-O1 -ffp-contract=off`` (no fused
multiply-adds, no fast math), which evaluates the same operations in the same
order as the virtual machine; ``tests/test_solvers_newton.py`` compares both.

Without a C compiler (or when :data:`ENABLED` is False, or the environment
variable ``SWIMOC_JIT=0``), or if compiling fails, :func:`compiled` returns
None and the caller keeps CasADi's virtual machine: the numbers stay, only the
speed differs.  :data:`STATUS` records what happened last (for benchmarks).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile

import casadi as ca

__all__ = ["compiled", "cache_dir", "ENABLED", "FLAGS", "STATUS"]

#: Compile when possible (also switched off by the environment variable ``SWIMOC_JIT=0``).
ENABLED = os.environ.get("SWIMOC_JIT", "1") != "0"
#: C compiler flags: optimised, but the same floating-point operations as CasADi's virtual machine.
FLAGS = ("-O1", "-ffp-contract=off", "-fno-fast-math")
#: What the last :func:`compiled` call did: 'compiled', 'cached', 'disabled', 'no compiler' or 'failed: ...'.
STATUS = "not used"


def _compiler() -> str | None:
    for name in (os.environ.get("CC"), "gcc", "cc", "clang"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def cache_dir() -> str | None:
    """The directory of compiled libraries (created if needed), or None without a usable one."""
    d = os.environ.get("SWIMOC_JIT_CACHE")
    if d is not None and d.strip() in ("", "0"):
        return None
    if d is None:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        d = os.path.join(base, "swimoc", "jit")
    try:
        os.makedirs(d, exist_ok=True)
    except OSError:
        return None
    return d if os.access(d, os.W_OK) else None


def _key(source: bytes, cc: str) -> str:
    st = os.stat(cc)
    ident = f"{cc}|{st.st_size}|{st.st_mtime_ns}|{' '.join(FLAGS)}|casadi {ca.__version__}".encode()
    return hashlib.sha256(ident + b"\0" + source).hexdigest()[:24]


def compiled(functions: list[ca.Function], name: str) -> list[ca.Function] | None:
    """The ``functions`` compiled together into one shared library, or None (see module docs).

    Parameters
    ----------
    functions : list of casadi.Function
        SX or MX functions with distinct names.
    name : str
        Stem of the generated C file and of the cached library.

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
        with open(path, "rb") as fh:
            key = _key(fh.read(), cc)
        cache = cache_dir()
        lib = os.path.join(cache, f"{name}-{key}.so") if cache else os.path.join(tmp, name + ".so")
        status = "cached"
        if not os.path.exists(lib):
            built = os.path.join(tmp, name + ".so")
            r = subprocess.run([cc, *FLAGS, "-fPIC", "-shared", path, "-o", built, "-lm"], capture_output=True,
                               text=True)
            if r.returncode != 0:
                raise RuntimeError((r.stderr or r.stdout or f"{cc} exit {r.returncode}").strip())
            status = "compiled"
            try:  # atomically into the cache (a concurrent process may do the same: either copy is whole)
                if not cache:
                    raise OSError("no cache")
                part = os.path.join(cache, f".{name}-{key}-{os.getpid()}.part")
                shutil.copyfile(built, part)
                os.replace(part, lib)
            except OSError:
                lib = built
        out = [ca.external(f.name(), lib) for f in functions]
    except Exception as exc:  # noqa: BLE001 (any failure: keep the virtual machine)
        msg = str(exc).strip()
        STATUS = f"failed: {msg.splitlines()[-1][:200] if msg else type(exc).__name__}"
        return None
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)  # a loaded library stays mapped
    STATUS = status
    return out
