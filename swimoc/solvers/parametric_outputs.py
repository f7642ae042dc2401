"""A model's outputs and algebraic solution as functions shared by every parameter value (compiled to C).

:meth:`swimoc.physics.dae.SwimmerDAE.evaluate_outputs` and
:class:`~swimoc.physics.dae.AlgebraicSolution` evaluate the model's own DAE,
whose parameters are numbers baked in: per model, in CasADi's virtual
machine.  For a model with a parametric DAE
(:meth:`~swimoc.physics.base.SwimmerModel.parametric_dae`) the same expressions
with the parameters as inputs are built once per (model class, drive, modes)
and compiled when possible (:mod:`swimoc.solvers.jit`); the orbit solvers'
post-processing (stage outputs, trajectory) then costs a few microseconds.
The numbers are those of the model's own functions up to round-off
(``tests/test_solvers_newton.py`` compares them).
"""

from __future__ import annotations

import threading

import casadi as ca
import numpy as np

from swimoc.solvers.newton_stage import buffers

__all__ = ["ParametricOutputs", "parametric_outputs"]


class ParametricOutputs:
    """``outputs(x, z, u, p)`` and ``z(x, u, p)`` of a parametric DAE, evaluated on sample columns.

    Parameters
    ----------
    dae : SwimmerDAE
        The parametric DAE (symbolic parameters ``psym``).
    psym : casadi.SX
    """

    def __init__(self, dae, psym) -> None:
        if not ca.is_linear(dae.alg, dae.z):
            raise ValueError(f"{dae.name}: algebraic equations are not affine in z")
        self.names = list(dae.outputs)
        self.nx, self.nz, self.nu, self.np = dae.nx, dae.nz, dae.nu, psym.numel()
        outs = [ca.densify(dae.outputs[k]) for k in self.names]
        self._dims = [o.numel() for o in outs]
        J = ca.jacobian(dae.alg, dae.z)  # as AlgebraicSolution: z = -J^-1 g(x, 0, u)
        z_expr = -ca.solve(J, ca.substitute(dae.alg, dae.z, ca.DM.zeros(dae.nz)))
        fo = ca.Function("outputs_p", [dae.x, dae.z, dae.u, psym], [ca.vertcat(*[ca.vec(o) for o in outs])])
        fz = ca.Function("z_of_xu_p", [dae.x, dae.u, psym], [ca.densify(z_expr)])
        from swimoc.solvers.jit import compiled

        fns = compiled([fo, fz], "swimoc_outputs")
        self.compiled = fns is not None
        self._fo, self._fz = fns if fns is not None else (fo, fz)
        self._maps: dict = {}
        self._lock = threading.Lock()

    def _eval(self, which: str, cols: list, p) -> np.ndarray:
        """Evaluate ``which`` ('o' or 'z') at the sample columns ``cols`` (arrays (n_i, nt)); (nt, n_out)."""
        nt = int(np.shape(cols[0])[1])
        key = (which, nt)
        with self._lock:
            entry = self._maps.get(key)
            if entry is None:
                if len(self._maps) >= 16:
                    self._maps.pop(next(iter(self._maps)))
                fn = (self._fo if which == "o" else self._fz).map(nt)
                entry = self._maps[key] = (fn, buffers(fn))
            fn, buf = entry
            p = np.asarray(p, dtype=float).ravel()
            if buf is None:
                out = fn(*cols, np.tile(p[:, None], (1, nt)))
                return np.array(out, dtype=float).T
            fb, ev, args, res = buf
            for b, a in zip(args, cols):
                b[:] = np.asarray(a, dtype=float).T.ravel()
            args[-1].reshape(nt, p.size)[:] = p
            ev()
            if fb.ret() != 0:
                raise RuntimeError(f"evaluation of {fn.name()} failed")
            return res[0].reshape(nt, -1).copy()

    def outputs(self, x: np.ndarray, z: np.ndarray, u: np.ndarray, p) -> dict[str, np.ndarray]:
        """Every output at sample columns ``x (nx, nt)``, ``z``, ``u`` with parameter values ``p``.

        As :meth:`SwimmerDAE.evaluate_outputs`: ``{name: (dim, nt)}``, dim-1 outputs as ``(nt,)``.
        """
        flat = self._eval("o", [x, z, u], p)
        out, i = {}, 0
        for name, n in zip(self.names, self._dims):
            a = flat[:, i:i + n].T
            out[name] = a[0].copy() if n == 1 else a.copy()
            i += n
        return out

    def algebraic(self, x: np.ndarray, u: np.ndarray, p) -> np.ndarray:
        """``z (nz, nt)`` solving the algebraic equations at sample columns ``x``, ``u`` (as AlgebraicSolution)."""
        return self._eval("z", [x, u], p).T.copy()


def parametric_outputs(model) -> ParametricOutputs | None:
    """The :class:`ParametricOutputs` of ``model``'s parametric DAE (cached on it), or None without one."""
    par = model.parametric_dae()
    if par is None:
        return None
    dae, psym = par
    cache = dae.__dict__.setdefault("_fcache", {})
    hit = cache.get("parametric_outputs")
    if hit is None or hit[0] is not psym:
        hit = cache["parametric_outputs"] = (psym, ParametricOutputs(dae, psym))
    return hit[1]
