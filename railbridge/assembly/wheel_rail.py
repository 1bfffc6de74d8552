"""The wheel–rail element: one Exudyn ``ObjectGenericODE2`` over every wheelset node
and the structure's modal node, with a numba kernel as its force user function.

At every evaluation of the residual (so the contact stays inside the solver's step and
Newton iteration) the kernel, for every wheel of the train:

1. reads the wheelset pose and velocity from its Lie-group rigid-body node
   (displacement, rotation vector; velocity, local angular velocity);
2. evaluates the state of the rail under the wheel at x = x_wheelset: the track
   irregularity of that rail (study Eq. 3's r(x); lateral and vertical, with slopes for
   the rates and the rail yaw) plus the structure's deflection there through its mode
   shapes, Φ(x) q, with the rates Φ(x) q̇ + ẋ Φ'(x) q (the contact point moves);
3. forms the wheel's pose relative to its rail in the contact side frame
   (:mod:`railbridge.contact.kernel` docstring: u, w, roll, yaw and their rates), from
   the wheelset lateral shift y, height h and roll φ relative to that rail
   (``Wheelset.side_pose``: u = s·y + e_w cos φ + s·r0 sin φ − e_r,
   w = −(h + r0(1 − cos φ) + s·e_w sin φ), roll = −s·φ);
4. calls the contact kernel (contact tables, Hertz normal force per contact point,
   zero on separation, creepages and creep forces) for all wheels at once;
5. applies the resultant force and moment of each wheel to its wheelset (moments about
   the wheelset centre, mapped to the local rotation rows as Rᵀ M) and the opposite
   forces to the structure as generalised modal forces Φ(x)ᵀ(−F).

The structure receives the three force components at the rail axis; the rail's
torsional moment from the offset of the contact point is not transmitted (the modal
rail roll θ_x does enter the wheel's relative roll). Without a structure
(``basis=None``) the rails are rigid and only the irregularity moves them.

Coordinates: x forward, y left, z up; z = 0 at the rail reference points of the
straight, undeformed track; line 0 is the left rail, line 1 the right rail.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import exudyn as exu
import numpy as np
from exudyn.itemInterface import ObjectGenericODE2, VObjectGenericODE2

from railbridge.contact.geometry import N_SLOTS
from railbridge.contact.kernel import (
    LAW_CODES,
    NORMAL_MODES,
    POINT_FIELDS,
    KernelParams,
    KernelTables,
    compiled_kernel_given,
    creep_axes,
)
from railbridge.structure.reduction import rail_residual_size

__all__ = ["RailInput", "WheelRailElement", "add_wheel_rail_element"]

_COMPILED: dict[str, Any] = {}


@dataclass(frozen=True)
class RailInput:
    """Rail deviations along the track, sampled regularly (from an IrregularityProfile).

    ``x0`` first sample [m], ``dx`` step [m], ``values`` (4, n) lateral-left,
    lateral-right, vertical-left, vertical-right [m] (study Eq. 10); zero outside.
    """

    x0: float
    dx: float
    values: np.ndarray

    @classmethod
    def smooth(cls) -> RailInput:
        return cls(0.0, 1.0, np.zeros((4, 2)))

    @classmethod
    def from_profile(cls, profile) -> RailInput:
        x = np.asarray(profile.x)
        dx = float(np.median(np.diff(x)))
        if np.max(np.abs(np.diff(x) - dx)) > 1e-6 * dx:
            raise ValueError("the irregularity profile must be sampled at a constant step for the contact element")
        vals = np.stack([profile.lateral_left, profile.lateral_right, profile.vertical_left, profile.vertical_right])
        return cls(float(x[0]), dx, np.ascontiguousarray(vals, dtype=float))

    def slopes(self) -> np.ndarray:
        """d/dx of each deviation by central differences, (4, n) [-]."""
        return np.ascontiguousarray(np.gradient(self.values, self.dx, axis=1))


def _build_element_kernel():
    import math

    from railbridge.jit import njit

    contact = compiled_kernel_given()
    pts_slots = N_SLOTS
    pts_fields = len(POINT_FIELDS)

    @njit
    def sample(x0, dx, vals, slopes, row, x):
        f = (x - x0) / dx
        n = vals.shape[1]
        if f < 0.0 or f > n - 1.0:
            return 0.0, 0.0
        i = min(int(math.floor(f)), n - 2)
        t = f - i
        return (1 - t) * vals[row, i] + t * vals[row, i + 1], (1 - t) * slopes[row, i] + t * slopes[row, i + 1]

    @njit
    def hermite(xi, h):
        """Cubic Hermite shape functions on an interval of length h at ξ, and their
        x-derivatives (railbridge.structure.reduction.hermite_weights, scalar form)."""
        n1 = 1 - 3 * xi * xi + 2 * xi**3
        n2 = h * (xi - 2 * xi * xi + xi**3)
        n3 = 3 * xi * xi - 2 * xi**3
        n4 = h * (xi**3 - xi * xi)
        d1 = (-6 * xi + 6 * xi * xi) / h
        d2 = 1 - 4 * xi + 3 * xi * xi
        d3 = (6 * xi - 6 * xi * xi) / h
        d4 = 3 * xi * xi - 2 * xi
        return n1, n2, n3, n4, d1, d2, d3, d4

    @njit
    def rail_shapes(rail_x, rail_shape, line, x, phi):
        """phi[0:4] = (u_x, u_y, u_z, θ_x) and phi[4:8] = their x-derivatives, per mode."""
        nm = phi.shape[1]
        xs = rail_x[line]
        n = xs.size
        for c in range(8):
            for m in range(nm):
                phi[c, m] = 0.0
        if n < 2 or x < xs[0] or x > xs[n - 1]:
            return
        e = np.searchsorted(xs, x, side="right") - 1
        e = min(max(e, 0), n - 2)
        h = xs[e + 1] - xs[e]
        xi = (x - xs[e]) / h
        n1, n2, n3, n4, d1, d2, d3, d4 = hermite(xi, h)
        for m in range(nm):
            a0 = rail_shape[line, e, 0, m]
            b0 = rail_shape[line, e + 1, 0, m]
            a3 = rail_shape[line, e, 3, m]
            b3 = rail_shape[line, e + 1, 3, m]
            phi[0, m] = (1 - xi) * a0 + xi * b0
            phi[3, m] = (1 - xi) * a3 + xi * b3
            phi[4, m] = (b0 - a0) / h
            phi[7, m] = (b3 - a3) / h
            ay, az, asy, asz = (rail_shape[line, e, 1, m], rail_shape[line, e, 2, m],
                                rail_shape[line, e, 4, m], rail_shape[line, e, 5, m])
            by, bz, bsy, bsz = (rail_shape[line, e + 1, 1, m], rail_shape[line, e + 1, 2, m],
                                rail_shape[line, e + 1, 4, m], rail_shape[line, e + 1, 5, m])
            phi[1, m] = n1 * ay + n2 * asy + n3 * by + n4 * bsy
            phi[2, m] = n1 * az + n2 * asz + n3 * bz + n4 * bsz
            phi[5, m] = d1 * ay + d2 * asy + d3 * by + d4 * bsy
            phi[6, m] = d1 * az + d2 * asz + d3 * bz + d4 * bsz

    @njit
    def rail_element(rail_x, line, x):
        """(e, ξ, h) of the rail-table interval holding x, or e = −1 outside the table."""
        xs = rail_x[line]
        n = xs.size
        if n < 2 or x < xs[0] or x > xs[n - 1]:
            return -1, 0.0, 1.0
        e = np.searchsorted(xs, x, side="right") - 1
        e = min(max(e, 0), n - 2)
        h = xs[e + 1] - xs[e]
        return e, (x - xs[e]) / h, h

    @njit(fastmath={"reassoc", "contract"})
    def modal_inputs(q, q_t, nb, n_modes, rail_shape, line, e, xi, h, z):
        """z[12:21] (see ``wheel``) from the mode shapes at the two table nodes around
        the wheel: nodal dot products with q and q̇, then the Hermite (u_y, u_z) and
        linear (θ_x) interpolation — the same values as ``rail_shapes`` followed by
        ``local_inputs``, in 20 contiguous dot products instead of 8 interpolated rows."""
        for c in range(12, 21):
            z[c] = 0.0
        if e < 0 or n_modes == 0:
            return
        a1 = a2 = a3 = a4 = a5 = b1 = b2 = b3 = b4 = b5 = 0.0
        c1 = c2 = c3 = c4 = c5 = d1_ = d2_ = d3_ = d4_ = d5_ = 0.0
        for m in range(n_modes):
            qm = q[nb + m]
            vm = q_t[nb + m]
            s1 = rail_shape[line, e, 1, m]
            s2 = rail_shape[line, e, 2, m]
            s3 = rail_shape[line, e, 3, m]
            s4 = rail_shape[line, e, 4, m]
            s5 = rail_shape[line, e, 5, m]
            t1 = rail_shape[line, e + 1, 1, m]
            t2 = rail_shape[line, e + 1, 2, m]
            t3 = rail_shape[line, e + 1, 3, m]
            t4 = rail_shape[line, e + 1, 4, m]
            t5 = rail_shape[line, e + 1, 5, m]
            a1 += s1 * qm
            a2 += s2 * qm
            a3 += s3 * qm
            a4 += s4 * qm
            a5 += s5 * qm
            b1 += t1 * qm
            b2 += t2 * qm
            b3 += t3 * qm
            b4 += t4 * qm
            b5 += t5 * qm
            c1 += s1 * vm
            c2 += s2 * vm
            c3 += s3 * vm
            c4 += s4 * vm
            c5 += s5 * vm
            d1_ += t1 * vm
            d2_ += t2 * vm
            d3_ += t3 * vm
            d4_ += t4 * vm
            d5_ += t5 * vm
        n1, n2, n3, n4, g1, g2, g3, g4 = hermite(xi, h)
        z[12] = n1 * a1 + n2 * a4 + n3 * b1 + n4 * b4
        z[13] = n1 * a2 + n2 * a5 + n3 * b2 + n4 * b5
        z[14] = (1 - xi) * a3 + xi * b3
        z[15] = g1 * a1 + g2 * a4 + g3 * b1 + g4 * b4
        z[16] = g1 * a2 + g2 * a5 + g3 * b2 + g4 * b5
        z[17] = (b3 - a3) / h
        z[18] = n1 * c1 + n2 * c4 + n3 * d1_ + n4 * d4_
        z[19] = n1 * c2 + n2 * c5 + n3 * d2_ + n4 * d5_
        z[20] = (1 - xi) * c3 + xi * d3_

    @njit(fastmath={"reassoc", "contract"})
    def modal_force(Q, nb, n_modes, rail_shape, line, e, xi, h, fx, fy, fz, mx):
        """Q[nb:] −= Φ_xyz(x)ᵀ f + Φ_θ(x)ᵀ M_A,X: the wheel's force and moment on the
        rail (−f, −M) as generalised modal forces, through the same interpolation as
        ``rail_shapes``."""
        if e < 0 or n_modes == 0:
            return
        n1, n2, n3, n4, _, _, _, _ = hermite(xi, h)
        wx0 = (1 - xi) * fx
        wx1 = xi * fx
        wt0 = (1 - xi) * mx
        wt1 = xi * mx
        for m in range(n_modes):
            Q[nb + m] -= (wx0 * rail_shape[line, e, 0, m] + wx1 * rail_shape[line, e + 1, 0, m]
                          + wt0 * rail_shape[line, e, 3, m] + wt1 * rail_shape[line, e + 1, 3, m]
                          + fy * (n1 * rail_shape[line, e, 1, m] + n2 * rail_shape[line, e, 4, m]
                                  + n3 * rail_shape[line, e + 1, 1, m] + n4 * rail_shape[line, e + 1, 4, m])
                          + fz * (n1 * rail_shape[line, e, 2, m] + n2 * rail_shape[line, e, 5, m]
                                  + n3 * rail_shape[line, e + 1, 2, m] + n4 * rail_shape[line, e + 1, 5, m]))

    @njit
    def residual_weights(rail_x, line, x):
        """(e, n1, n2, n3, n4): the rail element under x (clamped to the first or last off
        the table) and the Hermite weights of a point load there."""
        xs = rail_x[line]
        n = xs.size
        e = np.searchsorted(xs, x, side="right") - 1
        e = min(max(e, 0), n - 2)
        h = xs[e + 1] - xs[e]
        xi = min(max((x - xs[e]) / h, 0.0), 1.0)
        n1, n2, n3, n4, _, _, _, _ = hermite(xi, h)
        return e, n1, n2, n3, n4

    @njit
    def own_block(rail_res, line, e, w, n_r, g, off):
        """g[:, off:off+n_r, off:off+n_r] = a wheel's own Ritz blocks K_V, M_V, C_V: its rail
        element's blocks reduced with the load's Hermite weights w (4,)."""
        for j in range(3):
            for A in range(n_r):
                ra = 8 * (A // 2) + 4 * (A % 2)
                for B in range(n_r):
                    rb = 8 * (B // 2) + 4 * (B % 2)
                    acc = 0.0
                    for p in range(4):
                        for r in range(4):
                            acc += w[p] * rail_res[line, e, j, ra + p, rb + r] * w[r]
                    g[j, off + A, off + B] = acc

    @njit
    def group_residual(rail_x, rail_res, pairs, w0, w1, px, out):
        """out[:, :s, :s] (s = n_r (w1 − w0)) = K_ξ, M_ξ, C_ξ of the residual rail model
        shared by wheels w0 … w1−1 at px (w1 − w0,) (ModalBasis.rail_residual_group,
        scalar form; line = wheel index mod 2; clamped to the first or last rail element
        off the table): each wheel's own block from its rail element's Ritz blocks
        reduced with the Hermite weights, the cross blocks from the node-pair blocks
        ``pairs``; K_ξ = K_V⁻¹, M_ξ = K_ξ M_V K_ξ, C_ξ = K_ξ C_V K_ξ. One wheel alone
        is ModalBasis.rail_residual_at's model (``pairs`` not read)."""
        n_r = 2 * (rail_res.shape[3] // 8)
        n = w1 - w0
        size = n * n_r
        n_off = pairs.shape[3]
        es = np.empty(n, np.int64)
        wts = np.empty((n, 4))
        for a in range(n):
            e, n1, n2, n3, n4 = residual_weights(rail_x, (w0 + a) % 2, px[a])
            es[a] = e
            wts[a, 0], wts[a, 1], wts[a, 2], wts[a, 3] = n1, n2, n3, n4
        g = np.zeros((3, size, size))  # K_V, M_V, C_V
        for a in range(n):
            la = (w0 + a) % 2
            for b in range(n):
                lb = (w0 + b) % 2
                if a == b:
                    own_block(rail_res, la, es[a], wts[a], n_r, g, a * n_r)
                    continue
                if b < a:  # the (b, a) block is the transpose of (a, b), filled below
                    continue
                for na in range(2):
                    for nb_ in range(2):
                        n1_ = es[a] + na
                        n2_ = es[b] + nb_
                        o = n2_ - n1_
                        if abs(o) >= n_off:
                            raise ValueError("wheels of a residual group lie farther apart than the basis couples")
                        for j in range(3):
                            for A in range(n_r):
                                ia0 = 4 * (A // 2) + 2 * (A % 2)
                                for B in range(n_r):
                                    ib0 = 4 * (B // 2) + 2 * (B % 2)
                                    acc = 0.0
                                    for p_ in range(2):
                                        for r in range(2):
                                            if o >= 0:
                                                v = pairs[la, lb, n1_, o, j, ia0 + p_, ib0 + r]
                                            else:
                                                v = pairs[lb, la, n2_, -o, j, ib0 + r, ia0 + p_]
                                            acc += wts[a, 2 * na + p_] * v * wts[b, 2 * nb_ + r]
                                    g[j, a * n_r + A, b * n_r + B] += acc
                                    g[j, b * n_r + B, a * n_r + A] += acc
        k = np.linalg.inv(g[0])
        k = 0.5 * (k + k.T)
        for a in range(size):
            for b in range(size):
                out[0, a, b] = k[a, b]
        for j in (1, 2):
            t = k @ g[j] @ k
            for a in range(size):
                for b in range(size):
                    out[j, a, b] = 0.5 * (t[a, b] + t[b, a])

    @njit
    def residual_matrices(rail_x, rail_res, pairs, groups, px, out):
        """out (n_groups, 3, s_max, s_max): K_ξ, M_ξ, C_ξ of every residual group
        (wheels groups[g] … groups[g+1]−1) at the wheel positions px (n_w,)."""
        for gi in range(groups.size - 1):
            w0, w1 = groups[gi], groups[gi + 1]
            group_residual(rail_x, rail_res, pairs, w0, w1, px[w0:w1], out[gi])

    @njit
    def residual_forces(q, q_t, nr, n_r, rail_x, rail_res, pairs, groups, px, mats, Q, recompute):
        """Q[ξ rows] −= K_ξ ξ + C_ξ ξ̇, group by group; with ``recompute`` each group's
        K_ξ, M_ξ, C_ξ at px are first left in mats (n_groups, 3, s_max, s_max), as
        ``residual_matrices`` gives them; otherwise mats' matrices are used as they are."""
        for gi in range(groups.size - 1):
            w0, w1 = groups[gi], groups[gi + 1]
            G = mats[gi]
            if recompute:
                group_residual(rail_x, rail_res, pairs, w0, w1, px[w0:w1], G)
            base = nr + n_r * w0
            size = n_r * (w1 - w0)
            for a in range(size):
                acc = 0.0
                for b in range(size):
                    acc += G[0, a, b] * q[base + b] + G[2, a, b] * q_t[base + b]
                Q[base + a] -= acc

    @njit
    def wheel(z, i, k, px0, ref, e_w, e_r, r0, tid_ws, h_r, roll_on, irr_x0, irr_dx, irr, irr_slope,
              data, u0, du, phi0, dphi, r0s, G, mu, law, damping, v_min, nfs, lr, X, Y, Pp, vals,
              given, mode, state, side, tid, pts, whl, rail, out):
        """One wheel (side k of wheelset i) from its local inputs ``z`` (21,):
        z[0:6] wheelset coordinates, z[6:12] their rates, z[12:21] the modal rail
        projections at x = px0 (Φ_y q, Φ_z q, Φ_θ q, Φ_y' q, Φ_z' q, Φ_θ' q, Φ_y q̇,
        Φ_z q̇, Φ_θ q̇); the modal rail state is shifted to first order when the wheel
        moves away from px0. Writes the kernel state, points, wheel resultant and rail
        state rows (arrays of one row) and ``out`` (10,): the generalised force on the
        wheelset's six coordinates, the wheel force (F_X, F_Y, F_Z) in track axes and its
        moment about the rail axis M_A,X (for the rail's roll θ_x).

        The rail cross-section moves rigidly with its axis node: translation (Y_r, Z_r)
        and roll T_r about the axis A, which lies ``h_r`` below the rail reference point
        (top of rail). The wheel's tape-circle point P (from the wheelset pose, with its
        own roll) is expressed in the rolled rail frame, d = R(−T_r)(P − R_ref), so a
        rail roll turns the profiles about the rail, not about the wheelset centre; the
        kernel's forces, computed in that frame, are turned back by R(T_r). The reaction
        on the structure is −F at the axis and −M_A,X about it, the work-conjugate of the
        same kinematics. With ``roll_on`` = 0 the rail's roll neither turns the rail
        under the wheel nor receives the moment (the rail acts at its axis only)."""
        s = 1.0 if k == 0 else -1.0
        px = ref[i, 0] + z[0]
        py = ref[i, 1] + z[1]
        pz = ref[i, 2] + z[2]
        r_0 = z[3]
        r_1 = z[4]
        r_2 = z[5]
        th2 = r_0 * r_0 + r_1 * r_1 + r_2 * r_2
        if th2 < 1e-24:
            s_ = 1.0
            C = 0.5
        else:
            th = math.sqrt(th2)
            s_ = math.sin(th) / th
            C = (1.0 - math.cos(th)) / th2
        c_ = 1.0 - C * th2
        # rotation matrix R = I cos + s [r]x + C r rᵀ (Rodrigues); column 1 = axle (y) axis
        R00 = c_ + C * r_0 * r_0
        R01 = C * r_0 * r_1 - s_ * r_2
        R02 = C * r_0 * r_2 + s_ * r_1
        R10 = C * r_1 * r_0 + s_ * r_2
        R11 = c_ + C * r_1 * r_1
        R12 = C * r_1 * r_2 - s_ * r_0
        R20 = C * r_2 * r_0 - s_ * r_1
        R21 = C * r_2 * r_1 + s_ * r_0
        R22 = c_ + C * r_2 * r_2
        ax, ay, az = R01, R11, R21
        wl0, wl1, wl2 = z[9], z[10], z[11]
        wx = R00 * wl0 + R01 * wl1 + R02 * wl2
        wy = R10 * wl0 + R11 * wl1 + R12 * wl2
        wz = R20 * wl0 + R21 * wl1 + R22 * wl2
        vx, vy, vz = z[6], z[7], z[8]
        roll = math.asin(max(-1.0, min(1.0, az)))
        yaw = math.atan2(-ax, ay)
        spin = wx * ax + wy * ay + wz * az
        # roll and yaw rates: ω without its spin about the (yawed, rolled) axle
        wx_ns = wx - spin * ax
        wz_ns = wz - spin * az
        # rail under the wheel: irregularity + structure
        ly, ly_x = sample(irr_x0, irr_dx, irr, irr_slope, k, px)
        lz, lz_x = sample(irr_x0, irr_dx, irr, irr_slope, 2 + k, px)
        d = px - px0
        Yr = ly + z[12] + d * z[15]
        Zr = lz + z[13] + d * z[16]
        Tr = roll_on * (z[14] + d * z[17])
        Yr_t = vx * ly_x + z[18] + vx * z[15]
        Zr_t = vx * lz_x + z[19] + vx * z[16]
        Tr_t = roll_on * (z[20] + vx * z[17])
        yaw_r = ly_x + z[15]
        rail[0, 0] = Yr
        rail[0, 1] = Zr
        rail[0, 2] = Tr
        rail[0, 3] = px
        f_rel = roll - Tr
        # tape-circle point P of the wheel and the rail reference point, track axes
        cr = math.cos(roll)
        sr = math.sin(roll)
        P_y = py + s * e_w[i] * ay + r0[i] * sr  # axle lateral component: e_w cos ψ cos φ
        P_z = pz + s * e_w[i] * sr - r0[i] * cr
        ct = math.cos(Tr)
        st_ = math.sin(Tr)
        A_y = s * e_r[i] + Yr
        A_z = Zr - h_r
        dy = P_y - (A_y - h_r * st_)
        dz = P_z - (A_z + h_r * ct)
        # wheel centre velocity: v + ω × (s e_w a); rail reference velocity
        ox, oy, oz = s * e_w[i] * ax, s * e_w[i] * ay, s * e_w[i] * az
        vcx = vx + wy * oz - wz * oy
        vcy = vy + wz * ox - wx * oz
        vcz = vz + wx * oy - wy * ox
        wy_rel = vcy - (Yr_t - h_r * ct * Tr_t)
        wz_rel = vcz - (Zr_t - h_r * st_ * Tr_t)
        side[0] = 1 if k == 0 else -1
        tid[0] = tid_ws[i]
        state[0, 0] = s * (ct * dy + st_ * dz)
        state[0, 1] = -(-st_ * dy + ct * dz)
        state[0, 2] = -s * f_rel
        state[0, 3] = s * (yaw - yaw_r)
        state[0, 4] = vcx
        state[0, 5] = s * (ct * wy_rel + st_ * wz_rel)
        state[0, 6] = -(-st_ * wy_rel + ct * wz_rel)
        state[0, 7] = spin
        state[0, 8] = -s * (wx_ns - Tr_t)
        state[0, 9] = s * wz_ns
        # Hertz at every slot whose imposed normal force is NaN (contact kernel docstring,
        # "Imposed normal forces")
        contact(state, side, tid, data, u0, du, phi0, dphi, r0s, G, mu, law, damping, v_min, nfs,
                lr, X, Y, Pp, vals, given, mode, pts, whl)
        # the kernel's forces and moments are in the rail frame: turn them into track axes
        fx = whl[0, 0]
        fy = ct * whl[0, 1] - st_ * whl[0, 2]
        fz = st_ * whl[0, 1] + ct * whl[0, 2]
        mx = whl[0, 3]
        my = ct * whl[0, 4] - st_ * whl[0, 5]
        mz = st_ * whl[0, 4] + ct * whl[0, 5]
        whl[0, 1] = fy
        whl[0, 2] = fz
        whl[0, 4] = my
        whl[0, 5] = mz
        MX = mx + oy * fz - oz * fy
        MY = my + oz * fx - ox * fz
        MZ = mz + ox * fy - oy * fx
        out[0] = fx
        out[1] = fy
        out[2] = fz
        out[3] = R00 * MX + R10 * MY + R20 * MZ
        out[4] = R01 * MX + R11 * MY + R21 * MZ
        out[5] = R02 * MX + R12 * MY + R22 * MZ
        out[6] = fx
        out[7] = fy
        out[8] = fz
        # moment about the rail axis A of the wheel's contact forces (wheel centre C_w)
        out[9] = roll_on * (mx + (py + oy - A_y) * fz - (pz + oz - A_z) * fy)

    @njit(fastmath={"reassoc", "contract"})
    def local_inputs(q, q_t, o, nb, n_modes, phi, z):
        """The local inputs ``z`` of a wheel (see ``wheel``) from the global coordinates."""
        for c in range(6):
            z[c] = q[o + c]
            z[6 + c] = q_t[o + c]
        for c in range(12, 21):
            z[c] = 0.0
        for m in range(n_modes):
            qm = q[nb + m]
            qm_t = q_t[nb + m]
            z[12] += phi[1, m] * qm
            z[13] += phi[2, m] * qm
            z[14] += phi[3, m] * qm
            z[15] += phi[5, m] * qm
            z[16] += phi[6, m] * qm
            z[17] += phi[7, m] * qm
            z[18] += phi[1, m] * qm_t
            z[19] += phi[2, m] * qm_t
            z[20] += phi[3, m] * qm_t

    @njit
    def element(q, q_t, ref, e_w, e_r, r0, tid_ws, h_r, roll_on, n_modes, rail_x, rail_shape, res_on, rail_res,
                pairs, groups, irr_x0, irr_dx, irr, irr_slope,
                data, u0, du, phi0, dphi, r0s, G, mu, law, damping, v_min, nfs, lr, X, Y, Pp, vals,
                given, mode, state, side, tid, pts, whl, rail, rows, mats, Q, recompute):
        n_ws = ref.shape[0]
        nb = 6 * n_ws
        nr = nb + n_modes
        z = np.zeros(21)
        out = np.zeros(10)
        n_r = 2 * (rail_res.shape[3] // 8)
        for i in range(Q.size):
            Q[i] = 0.0
        for i in range(n_ws):
            o = 6 * i
            px = ref[i, 0] + q[o]
            for k in range(2):
                iw = 2 * i + k
                for c in range(6):
                    z[c] = q[o + c]
                    z[6 + c] = q_t[o + c]
                e, xi, h = rail_element(rail_x, k, px) if n_modes > 0 else (-1, 0.0, 1.0)
                modal_inputs(q, q_t, nb, n_modes, rail_shape, k, e, xi, h, z)
                ir = nr + n_r * iw
                if res_on:  # the residual rail displacement ξ_0:2 adds to the modal rail state
                    z[12] += q[ir]
                    z[13] += q[ir + 1]
                    z[18] += q_t[ir]
                    z[19] += q_t[ir + 1]
                wheel(z, i, k, px, ref, e_w, e_r, r0, tid_ws, h_r, roll_on, irr_x0, irr_dx, irr, irr_slope,
                      data, u0, du, phi0, dphi, r0s, G, mu, law, damping, v_min, nfs, lr, X, Y, Pp, vals,
                      given[iw:iw + 1], mode,
                      state[iw:iw + 1], side[iw:iw + 1], tid[iw:iw + 1], pts[iw:iw + 1], whl[iw:iw + 1],
                      rail[iw:iw + 1], out)
                for c in range(6):
                    Q[o + c] += out[c]
                modal_force(Q, nb, n_modes, rail_shape, k, e, xi, h, out[6], out[7], out[8], out[9])
                if res_on:  # M ξ'' + C ξ' + K ξ = (−f_y, −f_z, 0, …), the wheel's force on the rail
                    Q[ir] = -out[7]
                    Q[ir + 1] = -out[8]
                if rows.shape[0] > iw:  # this wheel's share of Q: wheelset rows, then modes
                    for c in range(rows.shape[1]):
                        rows[iw, c] = 0.0
                    for c in range(6):
                        rows[iw, c] = out[c]
                    modal_force(rows[iw], 6, n_modes, rail_shape, k, e, xi, h, out[6], out[7], out[8], out[9])
        if res_on:  # the residual models' springs and dampers, group by group, at the wheels' x
            residual_forces(q, q_t, nr, n_r, rail_x, rail_res, pairs, groups, rail[:, 3], mats, Q, recompute)

    @njit
    def jacobian(q, q_t, ref, e_w, e_r, r0, tid_ws, h_r, roll_on, n_modes, rail_x, rail_shape, res_on, rail_res,
                 pairs, groups, irr_x0, irr_dx, irr, irr_slope,
                 data, u0, du, phi0, dphi, r0s, G, mu, law, damping, v_min, nfs, lr, X, Y, Pp, vals,
                 given, mode, steps, K, D, U, V, W):
        """∂Q/∂q into K and ∂Q/∂q̇ into D (both (n, n), n = 6 n_ws + n_modes; the
        mode–mode blocks are left to the caller as −U V (K) and −U W (D)).

        Per wheel, the 10 local outputs are differentiated by forward differences over
        the 21 local inputs (steps ``steps``); the chain to the modal coordinates is
        exact: the local inputs 12–20 are Φ rows times q or q̇ (``local_inputs``), the
        wheel force and moment enter the modes as −Φ_xyzθᵀ (f, M), and the shapes' own
        dependence on the wheel position adds −Φ'_xyzθᵀ (f, M) to the wheelset's x column.
        U (n_modes, 4 n_w) holds Φ_xyzθ per wheel, V and W (4 n_w, n_modes) the
        derivatives of (f, M) with respect to the modal coordinates and their rates."""
        n_ws = ref.shape[0]
        nb = 6 * n_ws
        nr = nb + n_modes
        nm = max(n_modes, 1)
        n_r = 2 * (rail_res.shape[3] // 8)
        z0 = np.zeros(21)
        z = np.zeros(21)
        f0 = np.zeros(10)
        f1 = np.zeros(10)
        J = np.zeros((10, 21))
        phi = np.zeros((8, nm))
        st = np.zeros((1, 10))
        sd = np.zeros(1, np.int64)
        td = np.zeros(1, np.int64)
        pt = np.zeros((1, pts_slots, pts_fields))
        wh = np.zeros((1, 6))
        ra = np.zeros((1, 4))
        for a in range(K.shape[0]):
            for b in range(K.shape[1]):
                K[a, b] = 0.0
                D[a, b] = 0.0
        for i in range(n_ws):
            o = 6 * i
            px = ref[i, 0] + q[o]
            for k in range(2):
                iw = 2 * i + k
                if n_modes > 0:
                    rail_shapes(rail_x, rail_shape, k, px, phi)
                local_inputs(q, q_t, o, nb, n_modes, phi, z0)
                ir = nr + n_r * iw
                if res_on:
                    z0[12] += q[ir]
                    z0[13] += q[ir + 1]
                    z0[18] += q_t[ir]
                    z0[19] += q_t[ir + 1]
                wheel(z0, i, k, px, ref, e_w, e_r, r0, tid_ws, h_r, roll_on, irr_x0, irr_dx, irr, irr_slope,
                      data, u0, du, phi0, dphi, r0s, G, mu, law, damping, v_min, nfs, lr, X, Y, Pp, vals,
                      given[iw:iw + 1], mode, st, sd, td, pt, wh, ra, f0)
                for j in range(21):
                    if j >= 12 and n_modes == 0:
                        for r in range(10):
                            J[r, j] = 0.0
                        continue
                    for c in range(21):
                        z[c] = z0[c]
                    z[j] += steps[j]
                    wheel(z, i, k, px, ref, e_w, e_r, r0, tid_ws, h_r, roll_on, irr_x0, irr_dx, irr, irr_slope,
                          data, u0, du, phi0, dphi, r0s, G, mu, law, damping, v_min, nfs, lr, X, Y, Pp, vals,
                          given[iw:iw + 1], mode, st, sd, td, pt, wh, ra, f1)
                    for r in range(10):
                        J[r, j] = (f1[r] - f0[r]) / steps[j]
                # wheelset rows
                for r in range(6):
                    for c in range(6):
                        K[o + r, o + c] += J[r, c]
                        D[o + r, o + c] += J[r, 6 + c]
                if n_modes == 0:
                    continue
                # wheelset ← modes: Σ_j J[r, 12 + j] Ψ_j
                for r in range(6):
                    a0, a1, a2, a3, a4, a5 = J[r, 12], J[r, 13], J[r, 14], J[r, 15], J[r, 16], J[r, 17]
                    b0, b1, b2 = J[r, 18], J[r, 19], J[r, 20]
                    for m in range(n_modes):
                        K[o + r, nb + m] += (a0 * phi[1, m] + a1 * phi[2, m] + a2 * phi[3, m]
                                             + a3 * phi[5, m] + a4 * phi[6, m] + a5 * phi[7, m])
                        D[o + r, nb + m] += b0 * phi[1, m] + b1 * phi[2, m] + b2 * phi[3, m]
                # modes ← wheelset: −Φ_xyzθᵀ ∂(f, M)/∂z, plus −Φ'_xyzθᵀ (f, M) for the x column
                for c in range(6):
                    g0, g1, g2, g3 = J[6, c], J[7, c], J[8, c], J[9, c]
                    h0, h1, h2, h3 = J[6, 6 + c], J[7, 6 + c], J[8, 6 + c], J[9, 6 + c]
                    for m in range(n_modes):
                        K[nb + m, o + c] -= phi[0, m] * g0 + phi[1, m] * g1 + phi[2, m] * g2 + phi[3, m] * g3
                        D[nb + m, o + c] -= phi[0, m] * h0 + phi[1, m] * h1 + phi[2, m] * h2 + phi[3, m] * h3
                for m in range(n_modes):
                    K[nb + m, o] -= (phi[4, m] * f0[6] + phi[5, m] * f0[7] + phi[6, m] * f0[8]
                                     + phi[7, m] * f0[9])
                # modes ← modes, as the factors of −U V and −U W
                for r in range(4):
                    col = 4 * iw + r
                    a0, a1, a2, a3, a4, a5 = (J[6 + r, 12], J[6 + r, 13], J[6 + r, 14],
                                              J[6 + r, 15], J[6 + r, 16], J[6 + r, 17])
                    b0, b1, b2 = J[6 + r, 18], J[6 + r, 19], J[6 + r, 20]
                    for m in range(n_modes):
                        U[m, col] = phi[r, m]
                        V[col, m] = (a0 * phi[1, m] + a1 * phi[2, m] + a2 * phi[3, m]
                                     + a3 * phi[5, m] + a4 * phi[6, m] + a5 * phi[7, m])
                        W[col, m] = b0 * phi[1, m] + b1 * phi[2, m] + b2 * phi[3, m]
                if not res_on:
                    continue
                # the residual rail model ξ: ξ_0:2 enters the wheel as local inputs 12, 13
                # (and its rates as 18, 19), and its rows carry (−f_y, −f_z, 0, …); the
                # springs and dampers − K_ξ(x) ξ − C_ξ(x) ξ̇ follow, group by group
                for r in range(6):
                    for b in range(2):
                        K[o + r, ir + b] += J[r, 12 + b]
                        D[o + r, ir + b] += J[r, 18 + b]
                for b in range(2):
                    for m in range(n_modes):
                        K[nb + m, ir + b] -= (phi[0, m] * J[6, 12 + b] + phi[1, m] * J[7, 12 + b]
                                              + phi[2, m] * J[8, 12 + b] + phi[3, m] * J[9, 12 + b])
                        D[nb + m, ir + b] -= (phi[0, m] * J[6, 18 + b] + phi[1, m] * J[7, 18 + b]
                                              + phi[2, m] * J[8, 18 + b] + phi[3, m] * J[9, 18 + b])
                for a in range(2):
                    for c in range(6):
                        K[ir + a, o + c] -= J[7 + a, c]
                        D[ir + a, o + c] -= J[7 + a, 6 + c]
                    for b in range(2):
                        K[ir + a, ir + b] -= J[7 + a, 12 + b]
                        D[ir + a, ir + b] -= J[7 + a, 18 + b]
                    for m in range(n_modes):
                        K[ir + a, nb + m] -= V[4 * iw + 1 + a, m]
                        D[ir + a, nb + m] -= W[4 * iw + 1 + a, m]
        if not res_on:
            return
        # the residual models' springs and dampers: −K_ξ, −C_ξ over each group's
        # coordinates, and their dependence on each wheelset's x (forward difference)
        s_max = 0
        for gi in range(groups.size - 1):
            s_max = max(s_max, n_r * (groups[gi + 1] - groups[gi]))
        G0 = np.zeros((3, s_max, s_max))
        G1 = np.zeros((3, s_max, s_max))
        f0 = np.zeros(s_max)
        for gi in range(groups.size - 1):
            w0, w1 = groups[gi], groups[gi + 1]
            base = nr + n_r * w0
            size = n_r * (w1 - w0)
            pxg = np.empty(w1 - w0)
            for w in range(w0, w1):
                pxg[w - w0] = ref[w // 2, 0] + q[6 * (w // 2)]
            group_residual(rail_x, rail_res, pairs, w0, w1, pxg, G0)
            for a in range(size):
                acc = 0.0
                for b in range(size):
                    K[base + a, base + b] -= G0[0, a, b]
                    D[base + a, base + b] -= G0[2, a, b]
                    acc += G0[0, a, b] * q[base + b] + G0[2, a, b] * q_t[base + b]
                f0[a] = acc
            for i in range(w0 // 2, (w1 + 1) // 2):  # the wheelsets with a wheel in the group
                moved = pxg.copy()
                for w in range(max(w0, 2 * i), min(w1, 2 * i + 2)):
                    moved[w - w0] += steps[0]
                group_residual(rail_x, rail_res, pairs, w0, w1, moved, G1)
                for a in range(size):
                    acc = 0.0
                    for b in range(size):
                        acc += G1[0, a, b] * q[base + b] + G1[2, a, b] * q_t[base + b]
                    K[base + a, 6 * i] -= (acc - f0[a]) / steps[0]

    return element, jacobian, residual_matrices


def compiled_element():
    """The numba-compiled element functions ``(residual, jacobian)`` (compiled on first
    use, cached on disk)."""
    if "element" not in _COMPILED:
        _COMPILED["element"] = _build_element_kernel()
    return _COMPILED["element"]


#: Forward-difference steps of the local Jacobian per local input (``wheel`` in the
#: kernel): positions 1e-9 m, rotations 1e-9 rad, velocities 1e-6 m/s, angular rates
#: 1e-6 rad/s, rail projections 1e-9 m or rad, their rates 1e-6 m/s. Small against the
#: Hertz approach (~1e-4 m) and far above round-off of the forces (~1e5 N · 1e-16).
JACOBIAN_STEPS = np.array([1e-9] * 6 + [1e-6] * 6 + [1e-9] * 6 + [1e-6] * 3)


@dataclass
class WheelRailElement:
    """The data and work arrays of the wheel–rail element, and its evaluation.

    Attributes
    ----------
    ref
        (n_ws, 3) reference positions of the wheelset nodes [m].
    e_w, e_r, r0
        (n_ws,) wheelset centre → tape circle, track centre → rail reference, nominal
        rolling radius [m] (from the contact :class:`~railbridge.contact.geometry.Wheelset`).
    table_id
        (n_ws,) index of each wheelset's contact table in ``tables``.
    tables, params
        Contact tables and kernel parameters (:mod:`railbridge.contact.kernel`).
    rail
        The irregularity of both rails.
    rail_x, rail_shape
        The structure's rail table (:meth:`ModalBasis.rail_table`), or empty arrays
        for rigid track.
    rail_head
        Height of the rail reference point (top of rail) above the rail axis of the
        structure model [m]; the rail rolls about that axis (``wheel`` in the kernel).
    rail_roll
        Couple the rail's roll θ_x (rolled rail profile under the wheel, the moment of
        the contact forces about the rail axis back to the structure). Off by default:
        then the rail acts at its axis only, which is also reciprocal.
    rail_residual
        The basis' rail residual blocks (:attr:`ModalBasis.rail_residual`), or None.
        Given, every wheel gets a residual rail model: n_r = 2p more coordinates ξ
        (after the modal ones, wheel by wheel) whose first two, (d_y, d_z), add to the
        modal rail displacement under it, with M_ξ ξ̈ + C_ξ ξ̇ + K_ξ ξ = (−f_y, −f_z, 0, …)
        and the n_r × n_r K_ξ, M_ξ, C_ξ of the wheel's position
        (:meth:`ModalBasis.rail_residual_at`): the truncated modes' share of the rail's
        point receptance (static flexibility exact; p = 1 is one oscillator per wheel,
        each shift frequency of the basis adds two more coordinates per direction that
        match the harmonic response there). The element supplies −K_ξ ξ − C_ξ ξ̇; the
        mass M_ξ(x) is the ``massMatrixUserFunction`` of a separate object on the
        residual node (:func:`add_wheel_rail_element`).
    residual_groups, rail_residual_pairs
        Wheels that share one residual rail model: ``residual_groups`` (n_groups + 1,)
        are the first wheel of each group and the wheel count (groups of consecutive
        wheels, e.g. a bogie's); their model is the Galerkin projection onto all their
        Ritz vectors (:meth:`ModalBasis.rail_residual_group`, from the basis'
        ``rail_residual_pairs``), so the truncated modes' coupling between those wheels
        (neighbouring axle, other rail) is kept. Default: every wheel alone, whose
        model leaves that coupling out.
    residual_hold
        The residual models' matrices depend on the wheels' positions along the track
        and cost most of an evaluation to build (inverses of each group's Gram
        matrices). With ``residual_hold`` = h > 0 [m] :meth:`evaluate` keeps them while
        no wheelset has moved more than h from where they were last computed; within a
        time step's Newton iterations the wheels move by the Newton corrections only.
        0 (default): rebuilt at every evaluation.

    Imposed normal forces (the hook of :mod:`railbridge.assembly.constraint_contact`):
    ``normal_mode`` −1 (default) makes every contact slot Hertzian; a value of
    :data:`railbridge.contact.kernel.NORMAL_MODES` makes the slots whose entry in
    ``normal_forces`` (n_wheels, N_SLOTS) [N] is not NaN use that normal force instead,
    with the resultant in that mode. With ``per_wheel`` True, :meth:`evaluate` also
    writes each wheel's share of the generalised forces into ``wheel_rows``
    (n_wheels, n_coordinates_per_wheel = 6 + n_modes: its wheelset's six rows, then the
    modal rows).
    """

    ref: np.ndarray
    e_w: np.ndarray
    e_r: np.ndarray
    r0: np.ndarray
    table_id: np.ndarray
    tables: KernelTables
    params: KernelParams
    rail: RailInput
    rail_x: np.ndarray
    rail_shape: np.ndarray
    rail_head: float = 0.0
    rail_roll: bool = False
    rail_residual: np.ndarray | None = None
    residual_groups: np.ndarray | None = None
    rail_residual_pairs: np.ndarray | None = None
    residual_hold: float = 0.0
    evaluations: int = 0

    def __post_init__(self) -> None:
        n_ws = self.ref.shape[0]
        n_w = 2 * n_ws
        self.n_modes = int(self.rail_shape.shape[-1]) if self.rail_shape.size else 0
        if self.rail_residual is not None and not self.n_modes:
            raise ValueError("a rail residual needs the structure's modes (rigid track has none)")
        self.n_residual_per_wheel = rail_residual_size(self.rail_residual)
        self.n_residual = self.n_residual_per_wheel * n_w
        self.n_coordinates = 6 * n_ws + self.n_modes + self.n_residual
        rail_res = (np.ascontiguousarray(self.rail_residual, float) if self.rail_residual is not None
                    else np.zeros((2, 1, 3, 8, 8)))
        self._rail_res = rail_res
        groups = (np.arange(n_w + 1) if self.residual_groups is None
                  else np.asarray(self.residual_groups, np.int64))
        if groups[0] != 0 or groups[-1] != n_w or np.any(np.diff(groups) < 1):
            raise ValueError(f"residual_groups must rise from 0 to the {n_w} wheels, got {groups.tolist()}")
        shared = bool(np.any(np.diff(groups) > 1))
        if shared and (self.rail_residual is None or self.rail_residual_pairs is None):
            raise ValueError("wheels that share a residual rail model need the rail residual and its node-pair "
                             "blocks (basis_from_model(..., rail_residual_coupling_m > 0))")
        self._groups = np.ascontiguousarray(groups, np.int64)
        n4p = rail_res.shape[3] // 2
        pairs = self.rail_residual_pairs if shared else np.zeros((2, 2, 1, 1, 3, n4p, n4p))
        if pairs.shape[-1] != n4p:
            raise ValueError(f"rail_residual_pairs ({pairs.shape[-1]} loads per node) do not match the rail "
                             f"residual ({n4p})")
        self._pairs = np.ascontiguousarray(pairs, float)
        code = LAW_CODES[self.params.law]
        creep = creep_axes(self.params, self.tables)
        rail_x = self.rail_x if self.rail_x.size else np.zeros((2, 2))
        rail_shape = self.rail_shape if self.rail_shape.size else np.zeros((2, 2, 6, 1))
        self._rail_x = np.ascontiguousarray(rail_x, float)
        tab = self.tables
        self._args = (
            np.ascontiguousarray(self.ref, float), np.ascontiguousarray(self.e_w, float),
            np.ascontiguousarray(self.e_r, float), np.ascontiguousarray(self.r0, float),
            np.ascontiguousarray(self.table_id, np.int64), float(self.rail_head),
            1.0 if self.rail_roll else 0.0, self.n_modes,
            self._rail_x, np.ascontiguousarray(rail_shape, float),
            1 if self.n_residual else 0, rail_res, self._pairs, self._groups,
            float(self.rail.x0), float(self.rail.dx), np.ascontiguousarray(self.rail.values, float),
            self.rail.slopes(),
            tab.data, tab.u0, tab.du, tab.phi0, tab.dphi, np.ascontiguousarray(tab.r0, float), tab.G,
            float(self.params.mu), code, float(self.params.damping), float(self.params.v_min),
            int(self.params.fastsim_n), *creep,
        )
        self.state = np.zeros((n_w, 10))
        self.side = np.zeros(n_w, np.int64)
        self.tid = np.zeros(n_w, np.int64)
        self.points = np.zeros((n_w, N_SLOTS, len(POINT_FIELDS)))
        self.wheels = np.zeros((n_w, 6))
        self.rail_state = np.zeros((n_w, 4))
        self.rail_state[:, 3] = np.repeat(np.asarray(self.ref, float)[:, 0], 2)  # wheel x before any evaluation
        self.Q = np.zeros(self.n_coordinates)
        self.normal_forces = np.full((n_w, N_SLOTS), np.nan)
        self._all_hertz = np.full((n_w, N_SLOTS), np.nan)
        self.normal_mode = -1
        self.per_wheel = False
        self.wheel_rows = np.zeros((n_w, 6 + self.n_modes))
        self._no_rows = np.zeros((0, 6 + self.n_modes))
        self._element, self._jacobian, self._residual_matrices = compiled_element()
        n_r = max(self.n_residual_per_wheel, 2)
        sizes = n_r * np.diff(self._groups)
        self._osc = np.zeros((sizes.size, 3, sizes.max(), sizes.max()))
        self._evaluated = np.zeros_like(self._osc)  # the same, as the last evaluation that rebuilt them left them
        if not self.residual_hold >= 0.0:
            raise ValueError(f"residual_hold must be a distance >= 0 [m], got {self.residual_hold}")
        self._held_x = np.full(n_ws, np.nan)  # wheelset x where _evaluated was computed (NaN: never)
        self.residual_recomputations = 0
        self._M_res = np.zeros((self.n_residual, self.n_residual))
        # each group's s × s block on the diagonal: its rows, columns and place in _osc
        gi, ga, gb, rows, cols = [], [], [], [], []
        for g, (first, size) in enumerate(zip(n_r * self._groups[:-1], sizes, strict=True)):
            a, b = np.meshgrid(np.arange(size), np.arange(size), indexing="ij")
            gi.append(np.full(a.size, g))
            ga.append(a.ravel())
            gb.append(b.ravel())
            rows.append(first + a.ravel())
            cols.append(first + b.ravel())
        g, a, b = (np.concatenate(v) for v in (gi, ga, gb))
        # their entries' flat index in _osc / _evaluated, per matrix j (0 K, 1 M, 2 C):
        # np.take on a flat index (fancy indexing took 2.5× as long in the mass callback)
        self._block_flat = np.stack([np.ravel_multi_index((g, np.full_like(g, j), a, b), self._osc.shape)
                                     for j in range(3)])
        self._block_rows, self._block_cols = np.concatenate(rows), np.concatenate(cols)
        # the same blocks as (row, column, value) triplets for Exudyn's mass callback
        self._M_triplets = np.zeros((self._block_rows.size, 3))
        self._M_triplets[:, 0] = self._block_rows
        self._M_triplets[:, 1] = self._block_cols
        nm = max(self.n_modes, 1)
        n = self.n_coordinates
        self._K = np.zeros((n, n))
        self._D = np.zeros((n, n))
        self._U = np.zeros((nm, 4 * n_w))
        self._V = np.zeros((4 * n_w, nm))
        self._W = np.zeros((4 * n_w, nm))
        self.jacobian_evaluations = 0
        # wall time [s] and calls inside the user functions Exudyn calls (force, Jacobian,
        # residual mass): the element's in-run cost, read by the benchmarks
        self.solver_seconds = {"force": 0.0, "jacobian": 0.0, "mass": 0.0}
        self.solver_calls = {"force": 0, "jacobian": 0, "mass": 0}

    def _count(self, part: str, t0: float) -> None:
        self.solver_seconds[part] += time.perf_counter() - t0
        self.solver_calls[part] += 1

    def _normal_input(self, normal_mode: int | None) -> tuple[np.ndarray, int]:
        """The kernel's imposed normal forces and mode: mode −1 is every slot Hertzian,
        i.e. nothing imposed."""
        mode = self.normal_mode if normal_mode is None else int(normal_mode)
        if mode < 0:
            return self._all_hertz, NORMAL_MODES["include"]
        return self.normal_forces, mode

    def evaluate(self, q: np.ndarray, q_t: np.ndarray, normal_mode: int | None = None) -> np.ndarray:
        """Generalised forces (n_coordinates,) for coordinates ``q``, velocities ``q_t``;
        also fills ``state``, ``points``, ``wheels`` and ``rail_state`` for output
        (and ``wheel_rows`` when ``per_wheel``). ``normal_mode`` overrides the attribute
        for this call."""
        given, mode = self._normal_input(normal_mode)
        q = np.asarray(q, float)
        recompute = self._residual_outdated(q)
        self._element(q, np.asarray(q_t, float), *self._args, given, mode,
                      self.state, self.side, self.tid, self.points, self.wheels, self.rail_state,
                      self.wheel_rows if self.per_wheel else self._no_rows, self._evaluated, self.Q, recompute)
        self.evaluations += 1
        return self.Q

    def _residual_outdated(self, q: np.ndarray) -> bool:
        """Whether the residual models' matrices must be rebuilt for coordinates ``q``
        (``residual_hold``); if so, the wheelsets' x are noted as where they are built."""
        if not self.n_residual:
            return False
        n_ws = self.ref.shape[0]
        x = self.ref[:, 0] + q[0:6 * n_ws:6]
        held = self._held_x
        if self.residual_hold > 0.0 and np.max(np.abs(x - held)) <= self.residual_hold:  # NaN: False
            return False
        held[:] = x
        self.residual_recomputations += 1
        return True

    def jacobian(self, q: np.ndarray, q_t: np.ndarray,
                 normal_mode: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``(∂Q/∂q, ∂Q/∂q̇)`` at ``q``, ``q_t``, each (n_coordinates, n_coordinates).

        Structured: each wheel's contact is differentiated over its 21 local inputs
        only (its wheelset's coordinates and rates and nine modal rail projections),
        and the chain to the modal coordinates is applied exactly through the mode
        shapes; this costs about 22 single-wheel evaluations per wheel instead of the
        2 n full evaluations of plain numerical differentiation. The returned arrays
        are work arrays, overwritten by the next call. ``normal_mode`` as in
        :meth:`evaluate`; imposed normal forces are held fixed."""
        K, D = self._K, self._D
        given, mode = self._normal_input(normal_mode)
        self._jacobian(np.asarray(q, float), np.asarray(q_t, float), *self._args, given, mode,
                       JACOBIAN_STEPS, K, D,
                       self._U, self._V, self._W)
        if self.n_modes:
            nb = self.n_coordinates - self.n_modes - self.n_residual
            nr = nb + self.n_modes
            K[nb:nr, nb:nr] -= self._U @ self._V
            D[nb:nr, nb:nr] -= self._U @ self._W
        self.jacobian_evaluations += 1
        return K, D

    def residual_matrices(self, px: np.ndarray | None = None) -> np.ndarray:
        """(n_groups, 3, s, s): K_ξ [N/m], M_ξ [kg] and C_ξ [N s/m] of every residual
        group's rail model (s = n_r × the largest group's wheels; a smaller group fills
        the leading block) at wheel positions ``px`` (n_wheels,) [m]; default: the
        positions of the last evaluation (with ``residual_hold``: where it last built
        them). Every wheel alone: (n_wheels, 3, n_r, n_r).
        A work array, overwritten by the next call."""
        if px is None and self.evaluations and self.n_residual:
            return self._evaluated  # the kernel left them there, at the last evaluation's positions
        x = self.rail_state[:, 3] if px is None else np.asarray(px, float)
        self._residual_matrices(self._rail_x, self._rail_res, self._pairs, self._groups, x, self._osc)
        return self._osc

    def _residual_block_values(self, j: int, px: np.ndarray | None = None,
                               out: np.ndarray | None = None) -> np.ndarray:
        """The entries of matrix j (0 K, 1 M, 2 C) of every group's block, in the order of
        ``_block_rows`` / ``_block_cols`` (into ``out`` if given)."""
        mats = self.residual_matrices(px)  # _osc or _evaluated: contiguous, so the flat view is free
        return np.take(mats.reshape(-1), self._block_flat[j], out=out)

    def residual_mass(self, px: np.ndarray | None = None) -> np.ndarray:
        """The residual rail models' mass matrix (n_residual, n_residual) [kg], block
        diagonal by group, at ``px`` as in :meth:`residual_matrices`. A work array."""
        self._M_res[self._block_rows, self._block_cols] = self._residual_block_values(1, px)
        return self._M_res

    def residual_damping_force(self, rates: np.ndarray, px: np.ndarray | None = None) -> np.ndarray:
        """C_ξ ξ̇ (n_residual,) [N] of the residual rail models for their rates ``rates``,
        at ``px`` as in :meth:`residual_matrices`."""
        out = np.zeros(self.n_residual)
        np.add.at(out, self._block_rows, self._residual_block_values(2, px) * np.asarray(rates)[self._block_cols])
        return out

    def force_user_function(self):
        """The ``forceUserFunction`` for the ObjectGenericODE2."""

        def uf(mbs, t, itemNumber, q, q_t):  # noqa: ARG001 - Exudyn's signature
            t0 = time.perf_counter()
            out = self.evaluate(q, q_t).copy()
            self._count("force", t0)
            return out

        return uf

    def jacobian_user_function(self):
        """The ``jacobianUserFunction`` for the ObjectGenericODE2: the derivative of the
        object's left-hand side (−Q) times Exudyn's factors, −(f_q ∂Q/∂q + f_v ∂Q/∂q̇)."""

        def uf(mbs, t, itemNumber, q, q_t, fODE2, fODE2_t):  # noqa: ARG001 - Exudyn's signature
            t0 = time.perf_counter()
            K, D = self.jacobian(q, q_t)
            out = -(fODE2 * K + fODE2_t * D)
            self._count("jacobian", t0)
            return out

        return uf

    def mass_user_function(self):
        """The ``massMatrixUserFunction`` of the residual oscillators' mass object: the
        block-diagonal M_r(x) of :meth:`residual_mass`, as sparse triplets."""
        n, triplets = self.n_residual, self._M_triplets
        values = triplets[:, 2]  # a view: the entries are written in place
        built: dict[str, Any] = {"at": None, "matrix": None}

        def uf(mbs, t, itemNumber, q, q_t):  # noqa: ARG001 - Exudyn's signature
            # the matrices change only where the last evaluation rebuilt them: between
            # rebuilds (residual_hold) the same container serves again
            t0 = time.perf_counter()
            at = self.residual_recomputations if self.evaluations else None
            if at is None or at != built["at"]:
                self._residual_block_values(1, out=values)
                mc = exu.MatrixContainer()
                mc.SetWithSparseMatrixCSR(n, n, triplets)
                built.update(at=at, matrix=mc)
            self._count("mass", t0)
            return built["matrix"]

        return uf


def add_wheel_rail_element(mbs, element: WheelRailElement, wheelset_nodes, structure_node: int | None,
                           *, residual_node: int | None = None, analytic_jacobian: bool = True) -> int:
    """Add the element to ``mbs`` as an ObjectGenericODE2 over the wheelset nodes (and the
    structure node, and the residual node with its own mass object when the element has
    residual rail oscillators); returns the element's object number. ``analytic_jacobian`` gives Exudyn the
    structured Jacobian (:meth:`WheelRailElement.jacobian`); otherwise Exudyn
    differentiates the force function numerically (2 n evaluations per Jacobian)."""
    nodes = [int(n) for n in wheelset_nodes]
    if element.n_modes:
        if structure_node is None:
            raise ValueError("the element has structure modes but no structure node was given")
        nodes.append(int(structure_node))
    if element.n_residual:
        if residual_node is None:
            raise ValueError("the element has residual rail oscillators but no residual node was given")
        nodes.append(int(residual_node))

        mbs.AddObject(ObjectGenericODE2(nodeNumbers=[int(residual_node)],
                                        massMatrixUserFunction=element.mass_user_function(),
                                        visualization=VObjectGenericODE2(show=False)))
    zero = exu.MatrixContainer()
    zero.Initialize(element.n_coordinates, element.n_coordinates, False)
    extra = {"jacobianUserFunction": element.jacobian_user_function()} if analytic_jacobian else {}
    obj = ObjectGenericODE2(nodeNumbers=nodes, massMatrix=zero, forceUserFunction=element.force_user_function(),
                            visualization=VObjectGenericODE2(show=False), **extra)
    return int(mbs.AddObject(obj))
