"""Moving-load model: a train's static axle loads crossing the structure at constant speed.

The study's comparison model (§2.3, §4): each axle load Q_k moves at speed v, split
equally between the two rails as vertical point forces −Q_k/2; the structure responds
through its modal basis (:mod:`railbridge.structure.reduction`):

    q̈ + D q̇ + Ω² q = Σ_k Σ_rails Φ_z(rail, x_k(t))ᵀ (−Q_k / 2),
    x_k(t) = x_front0 + v t − p_k,

with p_k the axle's distance behind the train front [m]. Integration is Newmark's
average-acceleration rule (β = ¼, γ = ½; unconditionally stable, no numerical damping),
on each mode separately when D is diagonal (modal damping 2ζω) or with the full modal
damping matrix. Responses are recovered at every midspan; the dynamic amplification of
each span is max|u_z| / max|u_z,static| with the static response Φ Ω⁻² Φᵀ F(t) of the same
modes. With the basis' residual flexibility (``static_correction``, the default) the
midspan displacement is recovered by the mode-acceleration method (Craig & Kurdila 2006,
§14.5): u_z = Φ_mid q + r(x)ᵀ F, where r holds the static flexibility of the truncated
modes; u_z,static is then the exact static deflection K⁻¹ F.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from railbridge.structure.reduction import ModalBasis, hermite_weights

__all__ = ["MovingLoadResult", "load_matrix", "moving_load_response", "newmark_modal", "rail_deflection_under_loads"]


@dataclass
class MovingLoadResult:
    """Time histories of a moving-load run.

    Attributes
    ----------
    time
        ``(n_t,)`` [s].
    midspan_x
        ``(n_spans,)`` [m].
    uz, uy
        ``(n_t, n_spans)`` vertical and lateral midspan displacement of the deck axis [m].
    az, ay
        ``(n_t, n_spans)`` vertical and lateral midspan acceleration [m/s²].
    uz_static
        ``(n_t, n_spans)`` static vertical midspan displacement under the instantaneous
        loads [m] (retained modes, plus the residual flexibility when corrected).
    speed
        [m/s].
    """

    time: np.ndarray
    midspan_x: np.ndarray
    uz: np.ndarray
    uy: np.ndarray
    az: np.ndarray
    ay: np.ndarray
    uz_static: np.ndarray
    speed: float
    info: dict = field(default_factory=dict)

    @property
    def dynamic_amplification(self) -> np.ndarray:
        """``(n_spans,)`` max|u_z| / max|u_z,static| per span [-]."""
        return np.max(np.abs(self.uz), axis=0) / np.max(np.abs(self.uz_static), axis=0)

    def to_xarray(self):
        import xarray as xr

        coords = {
            "time": ("time", self.time, {"units": "s"}),
            "midspan_x": ("span", self.midspan_x, {"units": "m"}),
            "span": np.arange(self.midspan_x.size),
        }
        data = {
            "uz": (("time", "span"), self.uz, {"units": "m", "long_name": "vertical midspan displacement"}),
            "uy": (("time", "span"), self.uy, {"units": "m", "long_name": "lateral midspan displacement"}),
            "az": (("time", "span"), self.az, {"units": "m/s^2", "long_name": "vertical midspan acceleration"}),
            "ay": (("time", "span"), self.ay, {"units": "m/s^2", "long_name": "lateral midspan acceleration"}),
            "uz_static": (
                ("time", "span"),
                self.uz_static,
                {"units": "m", "long_name": "static vertical midspan displacement"},
            ),
            "dynamic_amplification": (("span",), self.dynamic_amplification, {"units": "1"}),
        }
        attrs = {"speed_m_per_s": self.speed, **{k: str(v) for k, v in self.info.items()}}
        return xr.Dataset(data, coords=coords, attrs=attrs)


def load_matrix(basis: ModalBasis, line: int, x: np.ndarray, fz: np.ndarray) -> sp.csr_matrix:
    """Sparse map from the nodal channel values of one rail to the vertical load.

    For ``n_t`` time steps and ``n_axles`` loads at positions ``x`` ``(n_t, n_axles)`` [m]
    with forces ``fz`` (broadcastable) [N], returns ``P`` ``(n_t, 2 n_x)`` such that the
    generalised force is ``P @ [shape[line, :, 2, :]; shape[line, :, 5, :]]`` (Hermite
    interpolation of u_z values and slopes; zero off the rail).
    """
    n_t, n_ax = x.shape
    e, xi, h, on = basis.locate(line, x.ravel())
    n1, n2, n3, n4, *_ = hermite_weights(xi, h)
    f = np.broadcast_to(fz, x.shape).ravel() * on
    nx = basis.x.shape[1]
    rows = np.repeat(np.arange(n_t), n_ax)
    r = np.concatenate([rows] * 4)
    c = np.concatenate([e, e + 1, nx + e, nx + e + 1])
    v = np.concatenate([n1 * f, n3 * f, n2 * f, n4 * f])
    return sp.csr_matrix((v, (r, c)), shape=(n_t, 2 * nx))


def newmark_modal(
    omega: np.ndarray, damping: np.ndarray, force: np.ndarray, dt: float, *, beta: float = 0.25, gamma: float = 0.5
) -> tuple[np.ndarray, np.ndarray]:
    """Newmark integration of q̈ + D q̇ + Ω² q = f from rest.

    Parameters
    ----------
    omega
        ``(n,)`` circular frequencies [rad/s].
    damping
        ``(n,)`` diagonal of D [1/s] (2 ζ ω) or the full ``(n, n)`` matrix.
    force
        ``(n_t, n)`` modal force at every step.
    dt
        Time step [s].

    Returns
    -------
    q, a : ``(n_t, n)`` modal displacements and accelerations.
    """
    n_t, n = force.shape
    K = omega**2
    q = np.zeros((n_t, n))
    acc = np.zeros((n_t, n))
    full = damping.ndim == 2
    qi, vi = np.zeros(n), np.zeros(n)
    ai = force[0].copy()
    acc[0] = ai
    a0 = 1 / (beta * dt * dt)
    a1 = gamma / (beta * dt)
    if full:
        Keff = np.diag(K + a0) + a1 * damping
        lu = np.linalg.inv(Keff)
    else:
        keff = K + a0 + a1 * damping
    for j in range(1, n_t):
        pred_q = a0 * qi + vi / (beta * dt) + (1 / (2 * beta) - 1) * ai
        pred_v = a1 * qi + (gamma / beta - 1) * vi + dt * (gamma / (2 * beta) - 1) * ai
        if full:
            rhs = force[j] + pred_q + damping @ pred_v
            qn = lu @ rhs
        else:
            rhs = force[j] + pred_q + damping * pred_v
            qn = rhs / keff
        an = a0 * (qn - qi) - vi / (beta * dt) - (1 / (2 * beta) - 1) * ai
        vi = vi + dt * ((1 - gamma) * ai + gamma * an)
        qi, ai = qn, an
        q[j], acc[j] = qn, an
    return q, acc


def moving_load_response(
    basis: ModalBasis,
    axle_positions: Sequence[float],
    axle_loads: Sequence[float],
    speed: float,
    *,
    x_front0: float | None = None,
    x_end: float | None = None,
    dt: float | None = None,
    full_damping: bool = False,
    rails: Sequence[int] = (0, 1),
    chunk: int = 4000,
    static_correction: bool = True,
) -> MovingLoadResult:
    """Response of the structure to constant axle loads moving at constant speed.

    Parameters
    ----------
    basis
        The modal basis (its rail table and midspan shapes).
    axle_positions
        ``(n_axles,)`` distance of each axle behind the train front [m] (≥ 0).
    axle_loads
        ``(n_axles,)`` static axle load [N] (downward positive), split equally on ``rails``.
    speed
        Train speed [m/s] (> 0).
    x_front0
        Front position at t = 0 [m]; default: the start of the rails (the whole train is
        then off the modelled track and enters it).
    x_end
        The run ends when the last axle passes this x [m]; default: the end of the rails.
    dt
        Time step [s]; default 1/(20 f_max) of the basis, at most 5 ms.
    full_damping
        Use the full modal damping matrix (pad/ballast dampers projected) instead of its
        diagonal.
    rails
        Rail lines that carry the load; for a single beam model use ``(0,)``.
    chunk
        Time steps per block when assembling the modal forces (memory bound).
    static_correction
        Add the truncated modes' static deflection to the midspan vertical displacement
        (mode-acceleration recovery, when the basis has ``midspan_residual``). The
        dynamics, the accelerations and ``uz_static`` stay those of the retained modes.
    """
    p = np.asarray(axle_positions, float).ravel()
    Q = np.asarray(axle_loads, float).ravel()
    if p.size != Q.size or p.size == 0:
        raise ValueError(
            f"axle_positions and axle_loads must have the same, non-zero length; got {p.size} and {Q.size}"
        )
    if np.any(p < 0):
        raise ValueError("axle positions are distances behind the train front and must be ≥ 0 [m]")
    if not speed > 0:
        raise ValueError(f"speed must be > 0 [m/s], got {speed}")
    if basis.n_modes == 0:
        raise ValueError("the modal basis has no modes")
    x0 = float(basis.x[0, 0]) if x_front0 is None else float(x_front0)
    xe = float(basis.x[0, -1]) if x_end is None else float(x_end)
    f_max = float(basis.frequencies_Hz.max())
    if dt is None:
        dt = min(1.0 / (20.0 * f_max), 5e-3)
    t_end = (xe - x0 + p.max()) / speed
    n_t = int(np.ceil(t_end / dt)) + 1
    time = np.arange(n_t) * dt
    share = -1.0 / len(rails)
    modal_f = np.zeros((n_t, basis.n_modes))
    use_res = static_correction and basis.midspan_residual is not None
    uz_res = np.zeros((n_t, basis.midspan.shape[0])) if use_res else None
    for j0 in range(0, n_t, chunk):
        j1 = min(n_t, j0 + chunk)
        xs = x0 + speed * time[j0:j1, None] - p[None, :]
        for r in rails:
            P = load_matrix(basis, r, xs, share * Q[None, :])
            S = np.concatenate([basis.shape[r, :, 2, :], basis.shape[r, :, 5, :]], axis=0)
            modal_f[j0:j1] += P @ S
            if use_res:
                R = basis.midspan_residual
                uz_res[j0:j1] += P @ np.concatenate([R[r, :, 2, :], R[r, :, 5, :]], axis=0)
    omega = basis.omega
    use_full = full_damping and basis.damping_matrix is not None
    D = basis.damping_matrix if use_full else 2 * basis.damping_ratio * omega
    q, a = newmark_modal(omega, D, modal_f, dt)
    mid = basis.midspan
    q_static = modal_f / omega**2
    return MovingLoadResult(
        time=time,
        midspan_x=basis.midspan_x.copy(),
        uz=q @ mid[:, 2, :].T + (uz_res if use_res else 0.0),
        uy=q @ mid[:, 1, :].T,
        az=a @ mid[:, 2, :].T,
        ay=a @ mid[:, 1, :].T,
        uz_static=q_static @ mid[:, 2, :].T + (uz_res if use_res else 0.0),
        speed=float(speed),
        info={
            "dt_s": dt,
            "n_modes": basis.n_modes,
            "f_max_Hz": f_max,
            "n_axles": p.size,
            "integrator": "Newmark average acceleration",
            "full_damping": bool(full_damping),
        },
    )


def rail_deflection_under_loads(basis: ModalBasis, x_loads: np.ndarray, loads: np.ndarray, dt: float, *,
                                rails: Sequence[int] = (0, 1)) -> np.ndarray:
    """The moving-load model's rail deflection under its own loads.

    Vertical loads ``loads`` ``(n_loads,)`` [N, downward positive], each split equally on
    the ``rails``, at positions ``x_loads`` ``(n_t, n_loads)`` [m] sampled every ``dt``
    [s]; the structure starts at rest and responds through the retained modes (Newmark
    average acceleration, diagonal modal damping). Returns the mean vertical displacement
    of the rails under each load ``(n_t, n_loads)`` [m] (upward positive; the
    truncated modes' static flexibility, nearly the same under every load, is left out).
    """
    x_loads = np.asarray(x_loads, float)
    loads = np.asarray(loads, float).ravel()
    if x_loads.ndim != 2 or x_loads.shape[1] != loads.size:
        raise ValueError(f"x_loads must be (n_t, {loads.size}), got {x_loads.shape}")
    share = 1.0 / len(rails)
    shapes = {r: np.concatenate([basis.shape[r, :, 2, :], basis.shape[r, :, 5, :]], axis=0) for r in rails}
    force = np.zeros((x_loads.shape[0], basis.n_modes))
    for r, S in shapes.items():
        force += load_matrix(basis, r, x_loads, -share * loads[None, :]) @ S
    q, _ = newmark_modal(basis.omega, 2 * basis.damping_ratio * basis.omega, force, dt)
    w = np.zeros_like(x_loads)
    for k in range(loads.size):
        for r, S in shapes.items():
            w[:, k] += share * np.sum((load_matrix(basis, r, x_loads[:, [k]], 1.0) @ S) * q, axis=1)
    return w
