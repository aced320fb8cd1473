#!/usr/bin/env python3
"""Independent solutions of a batch of QPs with cvxopt (used by tests/control/qp_solver_test.cpp).

    qp_cvxopt_check.py PROBLEMS RESULTS     solve every problem of PROBLEMS, write RESULTS
    qp_cvxopt_check.py --probe              exit 0 when numpy and cvxopt import, 3 otherwise

Each problem is   minimise 1/2 x'Hx + g'x   subject to   C x <= b   (rows with b = +inf ignored).
Files are flat little-endian float64 arrays.
  PROBLEMS: count, then per problem: n, m, H (n x n, row-major), g (n), C (m x n, row-major), b (m)
  RESULTS:  count, then per problem: status, qp iterations, qp tolerance used, primal objective,
            phase-1 value t*, Farkas certificate residual, x (n), z (m, multipliers, 0 for
            ignored rows), active (m, 1.0 or 0.0)
  status: 0 optimal             cvxopt.solvers.qp converged ('optimal')
          1 infeasible          qp did not converge and the phase-1 LP below has t* > 0
          3 converged 'unknown' qp stopped 'unknown' at the 1e-12 tolerances, but with primal
                                and dual residuals and gap <= 1e-9 (its last iterate is used)
          4 qp failed           qp broke down or stalled at every tolerance while the phase-1
                                LP finds the problem feasible (x, z are NaN, 0)
          5 failed              qp did not converge and the phase-1 LP failed too

qp runs on unit rows with abstol = feastol = 1e-12 and reltol = 0 (up to 40 iterations;
converged problems take 10-20): the absolute gap s'z <= 1e-12 decides. A relative 1e-12 would
not do: the contact objectives are ~1e5, so it would stop at s'z ~ 1e-7, which in the
regulariser's directions (curvature ~1e-6) leaves x off by ~0.1 N and rows with a small
multiplier at a visible slack, so that no slack threshold identifies the active set.

cvxopt's qp has no infeasibility detection (its status is 'optimal' or 'unknown'); on an
infeasible problem its iterates diverge. When qp has not converged, infeasibility is decided by
cvxopt.solvers.lp on the phase-1 problem with unit rows c_i = C_i / |C_i|, d_i = b_i / |C_i|:
    minimise t   subject to   c_i x - t <= d_i,   -t <= 1
which is always feasible and bounded; t* is the smallest uniform violation any x can reach, in
the units of x (solved at 1e-9, then 1e-7 and 1e-6 when cvxopt stops 'unknown': on infeasible
problems it often stalls near 1e-7, and t* is only compared with a threshold). Infeasible iff
t* > PHASE1_TOL * (1 + max |d_i|). Its multipliers y (all but the last) are a Farkas
certificate: y >= 0, sum y = 1, c^T y = 0 and d^T y = -t* < 0; the
residual max |c^T y| is written back. A problem the LP finds feasible is solved again with
cvxopt's LDL^T KKT solver and a refinement step (slower, but it breaks down, with a ValueError
'domain error' in the scaling update, or stalls far less often than the default one), at
1e-12, then 1e-10, then 1e-8.

Active set of an optimal (or converged 'unknown') solution: the usable rows whose slack, scaled
to a unit row, is at most ACTIVE_SLACK_TOL * max(1, |x|_inf). Slacks of active rows then come out
~1e-10 or far below, and a row with a relative slack of 1e-7 is inactive for any practical
purpose; a weakly active row (slack and multiplier both ~0) may land on either side, which does
not change the optimum. The C++ test does not trust this set blindly: it solves the KKT system
on it exactly and checks that the point is feasible.
"""

import sys

ACTIVE_SLACK_TOL = 1e-7
PHASE1_TOL = 1e-6
PHASE1_LP_TOLERANCES = (1e-9, 1e-7, 1e-6)
CONVERGED_RESIDUAL = 1e-9
QP_TOLERANCES = (1e-12, 1e-10, 1e-8)
QP_MAX_ITERATIONS = 40


def probe():
    try:
        import numpy  # noqa: F401
        import cvxopt  # noqa: F401
    except ImportError as e:
        print("qp_cvxopt_check: %s" % e, file=sys.stderr)
        return 3
    return 0


def main(argv):
    if len(argv) == 2 and argv[1] == "--probe":
        return probe()
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    if probe() != 0:
        return 3
    import numpy as np
    from cvxopt import matrix, solvers

    def qp(H, g, C, b, tol, robust):
        # Unit rows for cvxopt (the multipliers are mapped back). First cvxopt's default KKT
        # solver; robust: the LDL^T one with a refinement step, slower but of the settings
        # tried the one that breaks down or stalls least often on these problems.
        norms = np.linalg.norm(C, axis=1)
        solvers.options.update({"show_progress": False, "abstol": tol, "reltol": 0.0,
                                "feastol": tol, "maxiters": QP_MAX_ITERATIONS,
                                "refinement": 1 if robust else 0})
        try:
            sol = solvers.qp(matrix(H), matrix(g), matrix(C / norms[:, None]), matrix(b / norms),
                             kktsolver="ldl" if robust else "chol2")
        except (ValueError, ArithmeticError):
            return None
        sol = dict(sol)
        sol["z"] = np.array(sol["z"]).ravel() / norms
        return sol

    def converged(sol, tol):
        return sol is not None and (sol["status"] == "optimal" or (
            sol["primal infeasibility"] <= CONVERGED_RESIDUAL and
            sol["dual infeasibility"] <= CONVERGED_RESIDUAL and
            sol["gap"] <= CONVERGED_RESIDUAL and tol == QP_TOLERANCES[0]))

    def phase1(C, b):
        norms = np.linalg.norm(C, axis=1)
        c, d = C / norms[:, None], b / norms
        m, n = c.shape
        G = np.zeros((m + 1, n + 1))
        G[:m, :n] = c
        G[:m, n] = -1.0
        G[m, n] = -1.0
        h = np.append(d, 1.0)
        obj = np.zeros(n + 1)
        obj[n] = 1.0
        for tol in PHASE1_LP_TOLERANCES:
            solvers.options.update({"show_progress": False, "abstol": tol, "reltol": tol,
                                    "feastol": tol, "maxiters": 100, "refinement": 1})
            try:
                sol = solvers.lp(matrix(obj), matrix(G), matrix(h))
            except (ValueError, ArithmeticError):
                continue
            if sol["status"] == "optimal":
                break
        else:
            return float("nan"), False, float("nan")
        t = float(sol["x"][n])
        y = np.array(sol["z"]).ravel()[:m]
        cert = float(np.max(np.abs(c.T @ y))) if y.size else 0.0
        return t, t > PHASE1_TOL * (1.0 + float(np.max(np.abs(d)))), cert

    data = np.fromfile(argv[1], dtype="<f8")
    count = int(data[0])
    pos = 1
    out = [float(count)]
    for _ in range(count):
        n, m = int(data[pos]), int(data[pos + 1])
        pos += 2
        H = data[pos:pos + n * n].reshape(n, n)
        pos += n * n
        g = data[pos:pos + n].copy()
        pos += n
        C = data[pos:pos + m * n].reshape(m, n)
        pos += m * n
        b = data[pos:pos + m].copy()
        pos += m

        use = np.isfinite(b)
        Cu, bu = C[use], b[use]
        status, iterations, tol_used, x, zu = 4, 0, float("nan"), None, None
        t_star, cert = float("nan"), float("nan")
        if Cu.shape[0] == 0:
            status, tol_used, x, zu = 0, 0.0, np.linalg.solve(H, -g), np.zeros(0)
        else:
            tol_used = QP_TOLERANCES[0]
            sol = qp(H, g, Cu, bu, tol_used, False)
            if not converged(sol, tol_used):
                t_star, infeasible, cert = phase1(Cu, bu)
                if not np.isfinite(t_star):
                    status, sol = 5, None
                elif infeasible:
                    status, sol = 1, None
                else:
                    for tol_used in QP_TOLERANCES:
                        sol = qp(H, g, Cu, bu, tol_used, True)
                        if converged(sol, tol_used):
                            break
                    else:
                        sol = None
            if sol is not None:
                status = 0 if sol["status"] == "optimal" else 3
                iterations = sol["iterations"]
                x = np.array(sol["x"]).ravel()
                zu = np.array(sol["z"]).ravel()

        z = np.zeros(m)
        active = np.zeros(m)
        objective = float("nan")
        if x is None:
            x = np.full(n, np.nan)
        else:
            objective = float(0.5 * x @ H @ x + g @ x)
            z[use] = zu
            if Cu.shape[0]:
                norms = np.linalg.norm(Cu, axis=1)
                slack_unit = (bu - Cu @ x) / np.where(norms > 0, norms, 1.0)
                tol = ACTIVE_SLACK_TOL * max(1.0, float(np.max(np.abs(x))))
                active[np.flatnonzero(use)[slack_unit <= tol]] = 1.0
        out += [float(status), float(iterations), tol_used, objective, t_star, cert]
        out += list(x) + list(z) + list(active)
    np.asarray(out, dtype="<f8").tofile(argv[2])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
