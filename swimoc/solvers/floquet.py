"""Floquet multipliers of a periodic orbit under the drive used.

The drive is a prescribed function of time (angle or torque), so the system is
non-autonomous with period 1: time is not a free phase and there is no phase
multiplier.  The stability of the periodic regime is that of the *periodic
states* (tail modes, and the angle that is a state under a torque drive); the
drift states (cargo position Q, and the internal swimmer's cargo angle phi) do
not enter any right-hand side and are excluded (their multipliers are 1 by
translation and rotation invariance).

A periodic state that no equation depends on is *free* (the cargo angle phi of
the external torque drive: only its cycle mean is fixed, by an anchor); its
multiplier is exactly 1 and is reported as neutral, named ``mean_angle``.

Two computations:

* **linear core** (external swimmer): the tail/cargo core is time-invariant,
  ``xc' = A xc + B u``, so the monodromy is ``exp(A)`` and the multipliers are
  ``exp(eig A)``;
* **collocation** (any swimmer): the monodromy of the periodic Radau
  collocation scheme around the computed orbit, the product of the interval
  maps ``dx_{k+1}/dx_k`` given by the implicit function theorem on each
  interval's collocation equations.  It converges to the exact monodromy with
  the scheme's order for the slow modes; the stiff tail modes, whose exact
  multipliers ``exp(-lam/eps)`` underflow, come out near 0 (Radau IIA is
  L-stable).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from swimoc.solvers.collocation import CollocationScheme, collocation_residuals, dae_callables

__all__ = ["Floquet", "periodic_state_split", "floquet_linear_core", "floquet_collocation", "floquet_from_monodromy",
           "STABILITY_MARGIN"]

#: ``stable`` means every non-neutral multiplier has modulus below ``1 - STABILITY_MARGIN``.
STABILITY_MARGIN = 1e-9


class Floquet(tuple):
    """``(multipliers, neutral, stable)``: complex multipliers sorted by decreasing modulus
    (neutral ones first), ``{name: multiplier}`` of the neutral ones, and the stability flag."""

    __slots__ = ()

    def __new__(cls, multipliers: np.ndarray, neutral: dict, stable: bool):
        return super().__new__(cls, (multipliers, neutral, stable))


def periodic_state_split(dae) -> tuple[list[int], list[int]]:
    """Indices of the periodic states that matter (``active``) and of the free ones (``free``).

    A periodic state is free when neither the periodic states' equations nor the
    algebraic equations depend on it.
    """
    cache = dae.__dict__.setdefault("_fcache", {})
    if "floquet_split" not in cache:
        per = [i for i, p in enumerate(dae.periodic) if p]
        rhs = ca.vertcat(*[dae.ode[i] for i in per], dae.alg)
        free = [i for i in per if not ca.depends_on(rhs, dae.x[i])]
        cache["floquet_split"] = ([i for i in per if i not in free], free)
    return cache["floquet_split"]


def _neutral_name(dae, i: int) -> str:
    name = dae.x_names[i]
    return f"mean_angle ({name})" if name in ("phi", "alpha") else f"free ({name})"


def _assemble(dae, mult: np.ndarray, free: list[int]) -> Floquet:
    mult = np.asarray(mult, dtype=complex)
    mult = mult[np.argsort(-np.abs(mult), kind="stable")]
    neutral = {_neutral_name(dae, i): complex(1.0) for i in free}
    stable = bool(mult.size == 0 or np.max(np.abs(mult)) < 1.0 - STABILITY_MARGIN)
    allm = np.concatenate([np.ones(len(free), dtype=complex), mult])
    return Floquet(allm, neutral, stable)


def floquet_linear_core(model) -> Floquet:
    """Multipliers ``exp(eig A)`` of a linear time-invariant core (cached per model)."""
    cache = model.__dict__.setdefault("_spectral_cache", {})
    if "floquet" not in cache:
        dae = model.dae
        active, free = periodic_state_split(dae)
        if sorted(active) != sorted(dae.core.ix):
            raise ValueError(f"{dae.name}: the linear core does not hold all periodic states")
        A = cache["reduced"][0] if "reduced" in cache else dae.core.reduced()[0]
        with np.errstate(under="ignore"):
            mult = np.exp(np.linalg.eigvals(A))
        cache["floquet"] = _assemble(dae, mult, free)
    return cache["floquet"]


#: Interval Jacobian functions shared by all parameter values: (class, drive, modes, d, scheme, K) -> Function.
_SHARED: dict = {}


def _jacobian_function(dae, scheme: CollocationScheme, psym=None) -> ca.Function:
    """``(x0, V, U, h[, p]) -> dx_end/dx0``: one interval's map, by the implicit function theorem."""
    d = scheme.degree
    ode, alg = dae_callables(dae, psym)
    f = {"ode": ode, "alg": alg}
    nx, nz, nu = dae.nx, dae.nz, dae.nu
    x0 = ca.SX.sym("x0", nx)
    X = [ca.SX.sym(f"X{j}", nx) for j in range(d)]
    Z = [ca.SX.sym(f"Z{j}", nz) for j in range(d)]
    U = ca.SX.sym("U", nu, d)
    h = ca.SX.sym("h")
    res, _ = collocation_residuals(f["ode"], f["alg"], scheme, h, x0, X, Z, [U[:, j] for j in range(d)])
    R = ca.vertcat(*res)
    V = ca.vertcat(*X, *Z)
    ins = [x0, V, U, h] + ([] if psym is None else [psym])
    jac = ca.Function("colloc_jac", ins, [ca.jacobian(R, V), ca.jacobian(R, x0)])
    # the interval map dx_end/dx0 = D0 I - Ev Jv^-1 Jx, with one sparse QR per interval (MX)
    mins = [ca.MX.sym(f"a{i}", a.sparsity()) for i, a in enumerate(ins)]
    Jv, Jx = jac(*mins)
    nx, nv = dae.nx, V.numel()
    Ev = np.zeros((nx, nv))
    for j in range(d):
        Ev[:, j * nx:(j + 1) * nx] = scheme.D[j + 1] * np.eye(nx)
    Phi = scheme.D[0] * ca.DM.eye(nx) - ca.mtimes(ca.DM(Ev), ca.solve(Jv, Jx, "qr"))
    return ca.Function("interval_map", mins, [Phi])


def floquet_from_monodromy(dae, monodromy: np.ndarray) -> Floquet:
    """Multipliers from the collocation scheme's monodromy (product of the interval maps, all states).

    The matrix :func:`floquet_collocation` forms; :mod:`swimoc.solvers.periodic_newton` has it at
    the solution already.
    """
    active, free = periodic_state_split(dae)
    M = np.asarray(monodromy, dtype=float)
    mult = np.linalg.eigvals(M[np.ix_(active, active)]) if active else np.zeros(0)
    return _assemble(dae, mult, free)


def floquet_collocation(model, scheme: CollocationScheme, xs: np.ndarray, Xst: np.ndarray, Zst: np.ndarray,
                        U: np.ndarray, *, h: np.ndarray | None = None) -> Floquet:
    """Multipliers of the periodic collocation scheme around a computed orbit.

    Parameters
    ----------
    model : swimmer model
    scheme : CollocationScheme
    xs : (nx, K) interval-start states
    Xst, Zst : (nx, K d), (nz, K d) stage states and algebraics (column ``k d + j``)
    U : (nu, K d) stage inputs
    h : (K,) array, optional
        Interval lengths of a non-uniform mesh (default: ``K`` uniform intervals of ``1/K``).
    """
    dae = model.dae
    d, K = scheme.degree, xs.shape[1]
    nx, nz = dae.nx, dae.nz
    par = model.parametric_dae()
    if par is not None:
        cache, pre = _SHARED, (type(model), model.drive, model.modes)
        pdae, psym = par
    else:
        cache, pre = model.__dict__.setdefault("_floquet_cache", {}), ()
        pdae, psym = dae, None
    key = pre + (d, scheme.scheme, K)
    if key not in cache:
        base = cache.get(pre + ("jac", d, scheme.scheme))
        if base is None:
            base = cache[pre + ("jac", d, scheme.scheme)] = _jacobian_function(pdae, scheme, psym)
        cache[key] = base.map(K)
    jac = cache[key]
    # V of interval k: X_1..X_d then Z_1..Z_d
    Xk = Xst.reshape(nx, K, d).transpose(1, 2, 0).reshape(K, d * nx)
    Zk = Zst.reshape(nz, K, d).transpose(1, 2, 0).reshape(K, d * nz)
    V = np.hstack([Xk, Zk]).T
    extra = [] if psym is None else [model.param_values()]
    hk = 1.0 / K if h is None else np.asarray(h, dtype=float).reshape(1, K)
    Phi = np.asarray(jac(xs, V, U, hk, *extra).full(), dtype=float)  # (nx, K nx)
    Phi = Phi.reshape(nx, K, nx).transpose(1, 0, 2)
    M = np.eye(nx)
    for k in range(K):
        M = Phi[k] @ M
    active, free = periodic_state_split(dae)
    mult = np.linalg.eigvals(M[np.ix_(active, active)]) if active else np.zeros(0)
    return _assemble(dae, mult, free)
