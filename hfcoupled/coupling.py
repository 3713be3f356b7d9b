"""Staggering of the (u, p_m) solve with the damage field within a time step.

Alternate minimisation (Bourdin, Francfort & Marigo 2000): with d fixed, solve the poroelastic
step (Newton); with u fixed, minimise the energy in d subject to d_prev ≤ d ≤ 1; repeat until the
largest damage change of an iteration falls below ``tolerance``, then solve (u, p_m) once more so
that the step ends in equilibrium with its damage. The damage of the step then becomes the
irreversibility bound of the next one. Iteration counts go into the step report.

The iteration is a fixed point d ← G(d) (mechanics, then damage) that converges linearly, slowly
where a crack tip's process zone is evolving. With ``acceleration_depth`` m > 0 it is Anderson-
accelerated (Walker & Ni 2011; for phase-field fracture Storvik, Both, Sargado, Nordbotten &
Radu 2021): the next iterate combines the last m + 1 values of G so as to minimise the
linearised residual G(d) − d in the l2 norm, and is projected back onto d_prev ≤ d ≤ 1. The
convergence test is unchanged, max |G(d) − d| < tolerance, so the accelerated and the plain
iterations stop at the same kind of point. Safeguard: when an accelerated iterate does not
reduce the residual below the best so far, the history is dropped and the next iteration is a
plain one (the projection onto the bounds can otherwise stall the mixing, e.g. while a crack
runs); after :data:`RESTARTS` such restarts the step goes on with plain iterations, which
converge, if slowly.
"""

from __future__ import annotations

import numpy as np
from mpi4py import MPI

from .damage import DamageField
from .poroelasticity import Poroelasticity, StepReport


RESTARTS = 3


class CrackGrowthExceeded(RuntimeError):
    """The crack grew more in one step than allowed (the step is to be cut back)."""


def staggered(problem: Poroelasticity, field: DamageField | None, solve, tolerance: float,
              max_iterations: int, stop_crack_length: float = 0.0,
              max_growth: float = 0.0, acceleration_depth: int = 0) -> StepReport:
    """Run ``solve()`` (one of problem.apply_load / problem.step(dt)) and the damage loop.

    With ``stop_crack_length`` > 0 the loop also ends, unconverged and with
    ``report.stopped`` set, as soon as the crack length exceeds it. With ``max_growth`` > 0
    (m) it raises :class:`CrackGrowthExceeded` as soon as the crack has grown more than that
    in this step.
    """
    report = solve()
    if field is None:
        return report
    start = field.crack_length() if max_growth > 0 else 0.0
    anderson = _Anderson(field, acceleration_depth) if acceleration_depth > 0 else None
    for iteration in range(1, max_iterations + 1):
        previous = field.d.x.array.copy()
        report.damage_iterations += field.solve()
        report.staggered_iterations = iteration
        change = field.max_change(previous)
        if change <= tolerance:
            if change > 0:
                _add(report, problem.resolve())
            field.commit()
            return report
        if anderson is not None:
            anderson.update(previous, field.d.x.array, change)
            if anderson.restarts > RESTARTS:
                anderson = None
        _add(report, problem.resolve())
        if stop_crack_length > 0 or max_growth > 0:
            length = field.crack_length()
            if max_growth > 0 and length - start > max_growth:
                raise CrackGrowthExceeded(f"the crack grew by {length - start:.4g} m > "
                                          f"damage.max_crack_growth = {max_growth:g} m")
            if stop_crack_length > 0 and length > stop_crack_length:
                field.commit()
                report.stopped = True
                return report
    raise RuntimeError(f"staggered (u, p_m) ↔ d iterations did not converge in {max_iterations} "
                       f"iterations (last max |Δd| = {change:.3e} > damage.tolerance = "
                       f"{tolerance:.3e})")


class _Anderson:
    """Anderson mixing of the damage iterates, in place in ``field.d``.

    Arrays include ghost entries; the mixing coefficients come from owned entries only (global
    inner products), so ghosts stay equal to their owners' values.
    """

    def __init__(self, field: DamageField, depth: int):
        self.field, self.depth = field, depth
        self.owned = field.space.dofmap.index_map.size_local
        self.comm = field.space.mesh.comm
        self.values: list[np.ndarray] = []     # G(d_k)
        self.residuals: list[np.ndarray] = []  # G(d_k) − d_k
        self.best = np.inf
        self.restarts = 0

    def update(self, iterate: np.ndarray, value: np.ndarray, change: float) -> None:
        """``iterate`` d_k went in, ``value`` G(d_k) came out, ``change`` = max |G(d_k) − d_k|;
        field.d becomes d_{k+1} (G(d_k) itself after a restart)."""
        if change >= self.best:  # no progress: restart from the plain iterate
            self.values.clear()
            self.residuals.clear()
            self.best = np.inf
            self.restarts += 1
            return
        self.best = change
        self.values.append(value.copy())
        self.residuals.append(value - iterate)
        if len(self.values) > self.depth + 1:
            self.values.pop(0)
            self.residuals.pop(0)
        if len(self.values) < 2:
            return
        n = self.owned
        dF = np.array([b - a for a, b in zip(self.residuals, self.residuals[1:])])
        dG = np.array([b - a for a, b in zip(self.values, self.values[1:])])
        gram = self.comm.allreduce(dF[:, :n] @ dF[:, :n].T, op=MPI.SUM)
        rhs = self.comm.allreduce(dF[:, :n] @ self.residuals[-1][:n], op=MPI.SUM)
        gamma = np.linalg.lstsq(gram, rhs, rcond=1e-10)[0]
        mixed = self.values[-1] - gamma @ dG
        self.field.d.x.array[:] = np.clip(mixed, self.field.lower.x.array, 1.0)


def _add(report: StepReport, more: StepReport) -> None:
    report.linear_iterations += more.linear_iterations
    report.solves += more.solves
    report.newton_iterations += more.newton_iterations
