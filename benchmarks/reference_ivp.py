"""A plain NumPy/SciPy reference for the paper's case: the same discretised equations as
``vsi``, integrated with :func:`scipy.integrate.solve_ivp`.

The mesh is ``vsi.fem.assembly.assemble(guideway, n_el)`` (quintic Hermite bending, cubic
Hermite axial elements), the contact vectors are evaluated here from the shape tables of
``vsi.fem.shape``, and every call of the right-hand side solves the formulation note's

    M(x) xdd = Q(x, xd),   x = (Y, q),
    M = M J1^T J1 + M J2^T J2 + diag(I_w/R^2, M_b),
    Q = J1^T (F1 - M k1) + J2^T (F2 - M k2) + [T/R ; -K q],
    J1 = [1 + c1'.q, c1],  J2 = [c2'.q, c2],  k_i = Yd^2 (c_i''.q) + 2 Yd (c_i'.qd),

with ``c1 = a_u1 - Rbar b'`` and ``c2 = b`` (the linear ``wheel`` model). The solve is a
rank-two Sherman-Morrison-Woodbury update of ``diag(I_w/R^2, M_b)``, whose inverse is formed
once, so one call costs a few small dense products. Only one span is supported (the paper's
case): there is no change of span, and an event stops the integration at ``Y = L``.

Run as a script to validate it against ``vsi`` and to scan the integrators and tolerances::

    python benchmarks/reference_ivp.py
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.integrate import solve_ivp

from vsi.fem.assembly import assemble
from vsi.fem.shape import CUBIC_SCALE, CUBIC_TABLE, QUINTIC_SCALE, QUINTIC_TABLE


class Reference:
    """The right-hand side ``z' = f(t, z)``, ``z = (Y, q, Yd, qd)``, of one span."""

    def __init__(self, guideway, vehicle, n_el: int = 16):
        if guideway.n_spans != 1:
            raise ValueError("the reference integrates a single span only")
        if vehicle.model != "wheel" or vehicle.force_x != 0.0:
            raise ValueError("the reference implements the linear 'wheel' model with F1 = 0")
        self.mesh = mesh = assemble(guideway, n_el)
        self.n = mesh.n_dofs
        self.L = float(mesh.span_end[0])
        self.x0 = float(mesh.span_start[0])
        self.h = float(mesh.h[0])
        self.n_el = mesh.n_el
        Mb = mesh.dense(mesh.M_band)
        self.K = mesh.dense(mesh.K_band)
        self.Mb_inv = np.linalg.inv(Mb)
        self.M = vehicle.mass
        self.Iy = vehicle.rotary_inertia / vehicle.wheel_radius**2
        self.TR = vehicle.torque / vehicle.wheel_radius
        self.Rbar = vehicle.offset
        self.F1, self.F2 = vehicle.force_x, vehicle.force_y
        self._tables()
        self.n_calls = 0

    # -- right-hand side -------------------------------------------------------------------
    def _local(self, Y):
        """Element ``j`` at ``Y``: global indices ``g`` of its free DOFs and ``V`` (6, m), the
        values on them of the rows ``(c1, c1', c1'', c2, c2', c2'')``."""
        r = (Y - self.x0) / self.h
        j = min(max(int(math.floor(r)), 0), self.n_el - 1)
        return j, self._T[j] @ ((r - j) ** self._pow6)

    def rhs(self, t, z):
        self.n_calls += 1
        n = self.n
        Y = z[0]
        if not math.isfinite(Y):  # a diverging trial step: let the error control reject it
            return np.full_like(z, np.nan)
        q, Yd, qd = z[1:n + 1], z[n + 1], z[n + 2:]
        j, V = self._local(Y)
        g = self._g[j]
        Cq = V @ q[g]  # (c1, c1', c1'', c2, c2', c2'') . q
        Cqd = V @ qd[g]
        k1 = Yd * Yd * Cq[2] + 2.0 * Yd * Cqd[1]
        k2 = Yd * Yd * Cq[5] + 2.0 * Yd * Cqd[4]
        f1 = self.F1 - self.M * k1
        f2 = self.F2 - self.M * k2
        J1Y = 1.0 + Cq[1]
        J2Y = Cq[4]
        Uq = V[0::3]  # the q-parts of J1, J2 on the element's DOFs: c1, c2, shape (2, m)
        # Q = J1^T f1 + J2^T f2 + [T/R ; -K q]
        QY = J1Y * f1 + J2Y * f2 + self.TR
        Qq = -(self.K @ q)
        Qq[g] += f1 * Uq[0] + f2 * Uq[1]
        # M(x) = D + M U U^T, U = [J1^T, J2^T], D = diag(Iy, M_b): Woodbury, D^{-1} formed once
        iy = 1.0 / self.Iy
        DQq = self.Mb_inv @ Qq
        DU = self._Minv_cols[j] @ Uq.T  # (n, 2): M_b^{-1} c1, M_b^{-1} c2
        S = Uq @ DU[g]
        S[0, 0] += 1.0 / self.M + J1Y * J1Y * iy
        S[0, 1] += J1Y * J2Y * iy
        S[1, 1] += 1.0 / self.M + J2Y * J2Y * iy
        DQY = QY * iy
        r = Uq @ DQq[g]
        r1 = r[0] + J1Y * DQY
        r2 = r[1] + J2Y * DQY
        s11, s12, s22 = S[0, 0], S[0, 1], S[1, 1]
        det = s11 * s22 - s12 * s12
        w1 = (s22 * r1 - s12 * r2) / det
        w2 = (s11 * r2 - s12 * r1) / det
        out = np.empty_like(z)
        out[: n + 1] = z[n + 1:]
        out[n + 1] = DQY - (J1Y * w1 + J2Y * w2) * iy
        out[n + 2:] = DQq - DU[:, 0] * w1 - DU[:, 1] * w2
        return out

    def _tables(self):
        """Per element: free global DOFs ``g``, polynomial tables ``T[row, col, power]`` of the
        six contact rows in ``xi`` (h-scaled, ``-Rbar`` included), and ``M_b^{-1}[:, g]``."""
        h, R = self.h, self.Rbar
        qt = np.stack([QUINTIC_TABLE[d] * (h ** (QUINTIC_SCALE - d))[:, None] for d in range(4)])
        ct = np.zeros((3, 4, 6))
        for d in range(3):
            ct[d, :, :4] = CUBIC_TABLE[d] * (h ** (CUBIC_SCALE - d))[:, None]
        full = np.zeros((6, 10, 6))  # rows x local DOFs (w-dofs 0..5, u-dofs 6..9) x powers
        for k in range(3):
            full[k, :6] = -R * qt[k + 1]
            full[k, 6:] = ct[k]
            full[3 + k, :6] = qt[k]
        self._g, self._T, self._Minv_cols = [], [], []
        for dofs in self.mesh.el_dofs:
            ok = dofs >= 0
            self._g.append(dofs[ok])
            self._T.append(np.ascontiguousarray(full[:, ok]))
            self._Minv_cols.append(np.ascontiguousarray(self.Mb_inv[:, dofs[ok]]))
        self._pow6 = np.arange(6.0)

    def contact_vectors(self, Y):
        """Dense ``(c1, c1', c1'', c2, c2', c2'')`` at ``Y``, shape ``(6, n)``."""
        j, V = self._local(Y)
        C = np.zeros((6, self.n))
        C[:, self._g[j]] = V
        return C

    def rhs_dense(self, t, z):
        """The same right-hand side with a dense solve of ``M(x)`` (a check of ``rhs``)."""
        n = self.n
        Y, q, Yd, qd = z[0], z[1:n + 1], z[n + 1], z[n + 2:]
        C = self.contact_vectors(Y)
        J1 = np.concatenate(([1.0 + C[1] @ q], C[0]))
        J2 = np.concatenate(([C[4] @ q], C[3]))
        k1 = Yd**2 * (C[2] @ q) + 2.0 * Yd * (C[1] @ qd)
        k2 = Yd**2 * (C[5] @ q) + 2.0 * Yd * (C[4] @ qd)
        Mx = self.M * (np.outer(J1, J1) + np.outer(J2, J2))
        Mx[0, 0] += self.Iy
        Mx[1:, 1:] += np.linalg.inv(self.Mb_inv)
        Q = J1 * (self.F1 - self.M * k1) + J2 * (self.F2 - self.M * k2)
        Q[0] += self.TR
        Q[1:] -= self.K @ q
        return np.concatenate((z[n + 1:], np.linalg.solve(Mx, Q)))

    def linear_jacobian(self):
        """A constant approximate Jacobian ``[[0, I], [-M0^{-1} K0, 0]]`` at rest at mid-span.

        Only for the implicit methods' Newton iterations: it changes their convergence rate,
        never the solution they converge to.
        """
        n = self.n
        C = self.contact_vectors(0.5 * (self.x0 + self.L))
        J1 = np.concatenate(([1.0], C[0]))
        J2 = np.concatenate(([0.0], C[3]))
        Mx = self.M * (np.outer(J1, J1) + np.outer(J2, J2))
        Mx[0, 0] += self.Iy
        Mx[1:, 1:] += np.linalg.inv(self.Mb_inv)
        Kx = np.zeros((n + 1, n + 1))
        Kx[1:, 1:] = self.K
        Jac = np.zeros((2 * n + 2, 2 * n + 2))
        Jac[: n + 1, n + 1:] = np.eye(n + 1)
        Jac[n + 1:, : n + 1] = -np.linalg.solve(Mx, Kx)
        return Jac

    # -- one crossing ----------------------------------------------------------------------
    def solve(self, v0: float, method: str = "DOP853", rtol: float = 1e-8,
              atol: float | None = None, jac=None):
        """Integrate from ``Y = 0`` at rest until ``Y = L``; returns a dict of results.

        ``atol`` defaults to ``rtol`` times the state's scales (deflection ~ 0.2 m, speed
        ~ 100 m/s: ``atol = rtol * [L, 0.2 m ..., v0, v0 ...]`` scaled per component).
        """
        n = self.n
        z0 = np.zeros(2 * n + 2)
        z0[n + 1] = v0
        if atol is None:  # per-component: positions ~ 0.1 m, speeds ~ 10 m/s
            atol = np.full(2 * n + 2, 0.1 * rtol)
            atol[n + 1:] = 10.0 * rtol
            atol[0] = self.L * rtol
            atol[n + 1] = v0 * rtol
        L = self.L

        def arrive(t, z):
            return z[0] - L
        arrive.terminal = True
        arrive.direction = 1.0

        kw = {}
        if jac is not None and method in ("Radau", "BDF", "LSODA"):
            kw["jac"] = (lambda t, z: jac) if method == "LSODA" else jac
        self.n_calls = 0
        t_end = 20.0 * L / v0
        with np.errstate(all="ignore"):  # trial steps that diverge are rejected anyway
            sol = solve_ivp(self.rhs, (0.0, t_end), z0, method=method, rtol=rtol, atol=atol,
                            events=arrive, **kw)
        if sol.status != 1 or len(sol.t_events[0]) == 0:
            raise RuntimeError(f"solve_ivp did not reach Y = L: {sol.message}")
        ze = sol.y_events[0][0]
        return {"exit_speed": float(ze[n + 1]), "traverse_time": float(sol.t_events[0][0]),
                "velocity_drop_pct": 100.0 * (1.0 - ze[n + 1] / v0), "nfev": int(sol.nfev),
                "njev": int(sol.njev), "n_steps": int(len(sol.t) - 1)}


def paper_case():
    import vsi
    g = vsi.Guideway(spans=[24.0], EI=1e9, EA=5e9, mass_per_length=1250.0,
                     layout="simply_supported")
    v = vsi.Vehicle(model="wheel", mass=3000.0, rotary_inertia=135.0, wheel_radius=0.3,
                    offset=0.9, force_y=-600e3)
    return g, v


def check_contact_vectors(ref, n_points: int = 97) -> float:
    """Largest relative difference between this module's contact rows and those built from
    ``vsi.fem.evaluate.basis_rows`` (fields u1, u1_S, u2, u2_S, u2_SS) on the span."""
    from vsi.fem.evaluate import basis_rows
    S = np.linspace(ref.x0, ref.L, n_points)
    mine = np.stack([ref.contact_vectors(Y) for Y in S])  # (m, 6, n)
    R = ref.Rbar
    theirs = {
        0: basis_rows(ref.mesh, S, 0, "u1") - R * basis_rows(ref.mesh, S, 0, "u2_S"),
        1: basis_rows(ref.mesh, S, 0, "u1_S") - R * basis_rows(ref.mesh, S, 0, "u2_SS"),
        3: basis_rows(ref.mesh, S, 0, "u2"),
        4: basis_rows(ref.mesh, S, 0, "u2_S"),
        5: basis_rows(ref.mesh, S, 0, "u2_SS"),
    }
    worst = 0.0
    for row, B in theirs.items():
        worst = max(worst, np.abs(mine[:, row] - B).max() / np.abs(B).max())
    return worst


def _scan(methods=("RK45", "DOP853", "LSODA"), rtols=(1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8)):
    """Validate against vsi and scan methods and tolerances (prints a table)."""
    import vsi
    g, v = paper_case()
    ref = Reference(g, v)
    print(f"contact rows vs vsi.fem.evaluate.basis_rows: max rel diff "
          f"{check_contact_vectors(ref):.1e}")
    z = np.random.default_rng(1).normal(size=2 * ref.n + 2) * 0.01
    z[0], z[ref.n + 1] = 7.3, 100.0
    b = ref.rhs_dense(0.0, z)
    d = np.abs(ref.rhs(0.0, z) - b).max() / np.abs(b).max()
    print(f"Woodbury vs dense solve of M(x): max rel diff = {d:.1e}")
    conv = vsi.simulate(g, v, 100.0, dt=1.25e-5).summary["exit_speed"]
    fine = vsi.simulate(g, v, 100.0, dt=3.125e-6).summary["exit_speed"]
    dflt = vsi.simulate(g, v, 100.0).summary["exit_speed"]
    print(f"vsi exit speed, dt = 1.25e-5: {conv:.9f}; dt = 3.125e-6: {fine:.9f}; "
          f"default: {dflt:.9f} (error {dflt - conv:+.2e} / {dflt - fine:+.2e} m/s)")
    jac = ref.linear_jacobian()
    for method in methods:
        for rtol in rtols:
            t0 = time.perf_counter()
            try:
                r = ref.solve(100.0, method, rtol, jac=jac if method != "RK45" and
                              method != "DOP853" else None)
            except Exception as exc:  # noqa: BLE001 - report and go on
                print(f"{method:7s} rtol={rtol:.0e}: {exc}")
                continue
            el = time.perf_counter() - t0
            print(f"{method:7s} rtol={rtol:.0e}: exit {r['exit_speed']:.9f} "
                  f"err {r['exit_speed'] - conv:+.2e} / {r['exit_speed'] - fine:+.2e}  "
                  f"nfev {r['nfev']:7d} steps {r['n_steps']:6d}  {el:8.3f} s", flush=True)
            if el > 60.0:
                break


if __name__ == "__main__":
    _scan()
