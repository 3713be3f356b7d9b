"""The coupled solves: staggering of (u, p_m[, p_f]) with the damage field within a time step,
and the monolithic (u, p_m, p_f) Newton of a fluid-driven fracture (:class:`HydraulicFracture`).

Alternate minimisation (Bourdin, Francfort & Marigo 2000): with d fixed, solve the poroelastic
step (Newton); with u fixed, minimise the energy in d subject to d_prev ≤ d ≤ 1; repeat until the
largest damage change of an iteration falls below ``tolerance``, then solve (u, p_m) once more so
that the step ends in equilibrium with its damage. The damage of the step then becomes the
irreversibility bound of the next one. Iteration counts go into the step report.

A fluid-driven fracture (:class:`HydraulicFracture`) rebuilds its lubrication mesh Γ_h when
the converged damage has grown its ridge, and the iterations go on from there until Γ_h stays
the same: the step ends with its fluid in the fracture its damage describes.

With damage.staggering = "one_pass" a step makes one pass instead: the damage solved once from
the step's (u, p_m[, p_f]), Γ_h updated, (u, p_m[, p_f]) solved again (:func:`_one_pass`).

The iteration is a fixed point d ← G(d) (mechanics, then damage) that converges linearly, slowly
where a crack tip's process zone is evolving. With ``acceleration_depth`` m > 0 it is Anderson-
accelerated (Walker & Ni 2011; for phase-field fracture Storvik, Both, Sargado, Nordbotten &
Radu 2021): the next iterate combines the last m + 1 values of G so as to minimise the
linearised residual G(d) − d in the l2 norm, and is projected back onto d_prev ≤ d ≤ 1. The
convergence test is unchanged, max |G(d) − d| < tolerance, so the accelerated and the plain
iterations stop at the same kind of point. Safeguard: when an accelerated iterate does not
reduce the residual below the best so far, the history is dropped and the next iteration is a
plain one (the projection onto the bounds can otherwise stall the mixing, e.g. while a crack
runs); after :data:`RESTARTS` such restarts the iterations go on plain, which converge, if
slowly, until Γ_h is rebuilt: each Γ_h starts with a fresh history.
"""

from __future__ import annotations

import weakref

import numpy as np
import ufl
from mpi4py import MPI
from petsc4py import PETSc

from dolfinx import fem, geometry
from dolfinx.fem import petsc as fem_petsc

from . import fracture
from .damage import DamageField, converged_reason, forget_failed_factorisation, mumps_factor
from .lubrication import Fluid, Leakoff, ReynoldsFlow
from .metrics import PointSampler
from .poroelasticity import Poroelasticity, StepReport
from .wells import Well


RESTARTS = 3
#: relative residual of the (u, p_m, p_f) Newton: the fluid rows are G × volumes, so 1e-6 of
#: the step's injected volume is the most the solve leaves unbalanced (far below the 1e-3 of
#: the mass balance); tighter, the steps where the crack breaks (kinks of the split at the
#: tips) stall at ~1e-6 of their first residual
FRACTURE_RTOL = 1e-6
#: line searches of the (u, p_m, p_f) Newton, tried in turn from the step's start: full steps
#: (fast, quadratic, but they can cycle where the cubic law or the split has a kink: seen with
#: period 3 at a crack's breakdown), then the secant minimisation of ‖R‖² along the step (l2:
#: it converged a water-driven KGD step in 30 iterations where full steps, backtracking and
#: the critical-point search all stalled for 50), then backtracking (slow where the cubic law
#: makes the first full step overshoot, but it decreases ‖R‖ every iteration)
LINE_SEARCHES = ("basic", "l2", "bt")
#: where the fluid's volume and load end at a tip (config fracture.tip_load): at Γ_h's end
#: vertex, or over the band's cap ahead of it too (module fracture, "Caps")
TIP_LOADS = ("faces", "caps")
#: how far (a fraction of ℓ = tip_radius/2) Γ_h's tips must have moved with the damage for
#: Γ_h to be remeasured and the step solved again (fracture.tip_points): d moves by about
#: this much at the tip, |∇d| ~ 1/ℓ there, when the damage iterates change by it
TIP_MOVE = 0.01
#: how close (a fraction of ℓ) a tip's fluid front must come to the damage's d_c point, or its
#: bracket close around it, for the front to stay (HydraulicFracture._front): 5 % of ℓ, about
#: 5 % of a cell at h = ℓ (0.5 % of a KGD crack 0.1 m long at ℓ = 1 cm)
FRONT_TOLERANCE = 0.05
#: the most times Γ_h may be rebuilt or moved within a step (each starts a new count of
#: damage.max_iterations staggered iterations); more is a failed step, cut back. Seen: at
#: most 4 in a step of the water-driven KGD at h = ℓ = 1 cm (a rebuild, then the front's
#: regula falsi)
FRACTURE_UPDATES = 25
#: PETSc options prefix of the (u, p_m, p_f) SNES
SNES_PREFIX = "hydraulic_"
#: ``solver.fracture_linear = "mumps"``: one LU factorisation per Newton iteration
MUMPS = {"ksp_type": "preonly", "pc_type": "lu", "pc_factor_mat_solver_type": "mumps"}
#: MUMPS's INFOG(1) when a factorisation ran out of the workspace its analysis estimated (the
#: pivoting of an ill-conditioned Jacobian can need more: INFOG(1) = −9, 1.2 M entries short,
#: seen in a KGD M-vertex trial with suction at the tip); its manual's remedy: ICNTL(14), the
#: workspace's relaxation in per cent, raised
MUMPS_WORKSPACE_ERRORS = (-8, -9, -14, -17, -20)
#: ICNTL(14) is doubled up to this (per cent) before a step is cut back instead
MUMPS_MAX_RELAXATION = 1000
#: ``solver.fracture_linear = "fieldsplit"``: right-preconditioned GMRES (its tolerance,
#: solver.rtol, then bounds the true residual; not converged in solver.max_iterations, the
#: SNES stops with a linear-solve failure and the step is cut back) with a block upper-
#: triangular Schur fieldsplit of u and p = (p_m, p_f). The Schur complement is
#: preconditioned by A_pp − A_pu diag(A_uu)⁻¹ A_up (selfp): A_pp alone (a11) does not
#: converge in 500 iterations, its p_f block −G² Δt T all but vanishing for a viscous fluid.
#: Both blocks are factorised by MUMPS: 17 GMRES iterations on the first Jacobian of the
#: tests' viscous injection (tests/test_fracture_fieldsplit.py); GAMG on the pressure block
#: took 170–200. For GAMG on the u block see :data:`FIELDSPLIT_AMG`.
FIELDSPLIT = {"ksp_type": "gmres", "ksp_gmres_restart": 200, "ksp_pc_side": "right",
              "ksp_atol": 0.0, "pc_type": "fieldsplit", "pc_fieldsplit_type": "schur",
              "pc_fieldsplit_schur_fact_type": "upper",
              "pc_fieldsplit_schur_precondition": "selfp",
              "fieldsplit_u_ksp_type": "preonly", "fieldsplit_u_pc_type": "lu",
              "fieldsplit_u_pc_factor_mat_solver_type": "mumps",
              "fieldsplit_p_ksp_type": "preonly", "fieldsplit_p_pc_type": "lu",
              "fieldsplit_p_pc_factor_mat_solver_type": "mumps"}
#: ``solver.fracture_linear = "fieldsplit_amg"``: :data:`FIELDSPLIT` with the u block
#: preconditioned by :class:`BandedAMG` (GAMG on A_uu plus MUMPS on the crack band's rows
#: only) instead of its LU; the options of its GAMG and of its band solve carry the prefixes
#: ``fieldsplit_u_amg_`` and ``fieldsplit_u_band_``. The GAMG: node blocks of 2 (the u index
#: set's block size; with scalar aggregates of one dof and three rigid-body modes a coarse
#: diagonal vanished and SOR gave NaN on the KGD case), the rigid-body near-nullspace,
#: threshold 0.05, SOR smoothing (Chebyshev/Jacobi, the default: 30–210 outer iterations on
#: the KGD case's Jacobians, against 17–23). Measured on the KGD demo's case as it was then
#: (a 2 m × 4 m half plane; refinement mesh_size h = ℓ, ℓ/2, ℓ/4: 12k, 30k, 83k dofs; to
#: t = 6, 6, 2.1 s; the same Newton iterations and well pressures to 1e-10 as mumps): GMRES
#: iterations per Newton iteration 17, 20, 47 (fieldsplit, LU on u: 6.6, 6.4, 51); on A_uu alone, GMRES with
#: BandedAMG to 1e-8 took 15, 15, 18 (GAMG alone 400+, 156, 1000+), so the growth at ℓ/4 is
#: the Schur complement's (selfp) approximation, not the u block's. Wall time on one core
#: 21, 197, 104 s against mumps 8.2, 112, 35 s and fieldsplit 12, 154, 140 s: in 2D, MUMPS
#: stays the faster solver at these sizes
FIELDSPLIT_AMG = {**{k: v for k, v in FIELDSPLIT.items()
                     if not k.startswith("fieldsplit_u_")},
                  "fieldsplit_u_ksp_type": "preonly", "fieldsplit_u_pc_type": "none",
                  "fieldsplit_u_amg_pc_type": "gamg", "fieldsplit_u_amg_pc_gamg_threshold": 0.05,
                  "fieldsplit_u_amg_mg_levels_ksp_type": "richardson",
                  "fieldsplit_u_amg_mg_levels_pc_type": "sor",
                  "fieldsplit_u_band_ksp_type": "preonly", "fieldsplit_u_band_pc_type": "lu",
                  "fieldsplit_u_band_pc_factor_mat_solver_type": "mumps"}
#: the PETSc options of each ``solver.fracture_linear``
FRACTURE_LINEAR_SOLVERS = {"mumps": MUMPS, "fieldsplit": FIELDSPLIT,
                           "fieldsplit_amg": FIELDSPLIT_AMG}
#: :class:`BandedAMG`'s band: the displacement dofs where d >= this. Measured (CG/GMRES on
#: A_uu alone to 1e-8, the tests' viscous injection): GAMG alone 440–740 iterations; with the
#: band d >= 0.999 (the broken core) 120, 0.9: 57, 0.5: 18, 0.1: 15 (the band's size 534,
#: 584, 1002, 1894 of 14894 u dofs)
BAND_DAMAGE = 0.5


class BandedAMG:
    """Preconditioner of the displacement block A_uu of a cracked body (a PETSc python PC
    context): GAMG on A_uu, combined symmetric-multiplicatively with an exact (MUMPS) solve
    on the rows of the crack band (the u dofs where d >= :data:`BAND_DAMAGE`),

        y = M r,   y += E A_bb⁻¹ Eᵀ (r − A y),   y += M (r − A y),

    M one GAMG V-cycle, E the injection of the band rows, A_bb = Eᵀ A E.

    GAMG alone does not resolve the band: its broken cells (d = 1, stiffness k_res = 1e-6 of
    the rock's: in the tests' pressurised crack they are in tension, their dofs' diagonal
    1e-6 of the intact one) and the steep stiffness gradient across its flanks make A_uu a
    high-contrast operator, and CG with GAMG took 440–740 iterations on it, 12–21 on the same
    mesh intact (d = 0), 93, 219, 460 with k_res = 1e-2, 1e-3, 1e-4 (default GAMG options, the
    tests' viscous injection). The slow error of the V-cycles sat in the band's dofs. The
    band is a strip of a few cells across the crack, its LU cost growing with its length
    (1002 of the 14894 u dofs of that case; 224, 550, 1558 of the 11k, 26k, 74k of the KGD
    case at h = ℓ, ℓ/2, ℓ/4), and what it leaves, the smooth rock around the crack, is what
    GAMG is good at. An auxiliary operator, GAMG of A_uu with k_res = 1e-2 or 1e-4 in the
    band applied to the true A_uu, did not help (CG 1000+ and 735 iterations).

    ``band()`` gives this rank's band rows as positions among its rows of the u block; it is
    called at every set-up (every Newton iteration: the damage may have changed since the
    last solve). The solve on the band is one MUMPS factorisation of the (distributed) band
    matrix, so the preconditioner does not depend on the partition except through GAMG's
    aggregates.
    """

    def __init__(self, band):
        self.band = band
        self._operator = None
        self._amg = self._band_solver = self._band_matrix = self._band_rows = None
        self._residual = self._correction = self._band_residual = self._band_solution = None

    def setUp(self, pc: PETSc.PC) -> None:
        A, P = pc.getOperators()
        comm = P.getComm()
        if self._amg is None:
            prefix = pc.getOptionsPrefix() or ""
            self._amg = PETSc.PC().create(comm)
            self._amg.setOptionsPrefix(prefix + "amg_")
            self._band_solver = PETSc.KSP().create(comm)
            self._band_solver.setOptionsPrefix(prefix + "band_")
            self._amg.setFromOptions()
            self._band_solver.setFromOptions()
        self._amg.setOperators(A, P)
        self._amg.setUp()
        self._destroy_band()
        rows = (P.getOwnershipRange()[0] + self.band()).astype(PETSc.IntType)
        self._band_rows = PETSc.IS().createGeneral(rows, comm=comm)
        if self._band_rows.getSize() > 0:
            self._band_matrix = P.createSubMatrix(self._band_rows, self._band_rows)
            self._band_solver.reset()  # the band may have grown since the last set-up
            self._band_solver.setOperators(self._band_matrix)
            self._band_solver.setUp()
            self._band_residual, self._band_solution = self._band_matrix.createVecs()
        if self._residual is None or self._residual.getSizes() != A.getSizes()[0]:
            for vec in (self._residual, self._correction):
                if vec is not None:
                    vec.destroy()
            self._residual, self._correction = A.createVecLeft(), A.createVecLeft()
        self._operator = A

    def apply(self, pc: PETSc.PC, x: PETSc.Vec, y: PETSc.Vec) -> None:
        self._amg.apply(x, y)
        if self._band_matrix is None:  # no band (an intact body): GAMG alone
            return
        r, band = self._residual, self._band_rows
        self._operator.mult(y, r)
        r.aypx(-1.0, x)
        part = r.getSubVector(band)
        part.copy(self._band_residual)
        r.restoreSubVector(band, part)
        self._band_solver.solve(self._band_residual, self._band_solution)
        part = y.getSubVector(band)
        part.axpy(1.0, self._band_solution)
        y.restoreSubVector(band, part)
        self._operator.mult(y, r)
        r.aypx(-1.0, x)
        self._amg.apply(r, self._correction)
        y.axpy(1.0, self._correction)

    def _destroy_band(self) -> None:
        for obj in (self._band_rows, self._band_matrix, self._band_residual,
                    self._band_solution):
            if obj is not None:
                obj.destroy()
        self._band_rows = self._band_matrix = None
        self._band_residual = self._band_solution = None

    def destroy(self, pc: PETSc.PC) -> None:
        self._destroy_band()
        for obj in (self._amg, self._band_solver, self._residual, self._correction):
            if obj is not None:
                obj.destroy()
        self._amg = self._band_solver = self._residual = self._correction = None


def _weakly(method):
    """``method`` (a bound method) called through a weak reference to its object
    (``weakref.WeakMethod``), for the callbacks and contexts handed to PETSc: PETSc's own
    reference to a bound method is invisible to Python's garbage collector, and the cycle
    problem → SNES → callback → problem kept every run's problem, its meshes and their MPI
    communicators alive (the 2-rank suite aborted in a late test's mesh creation)."""
    reference = weakref.WeakMethod(method)
    return lambda *args: reference()(*args)


def larger_mumps_workspace(ksp: PETSc.KSP) -> int | None:
    """If the MUMPS LU factorisation of ``ksp`` failed for lack of workspace
    (:data:`MUMPS_WORKSPACE_ERRORS`), the relaxation ICNTL(14) to solve again with (per cent):
    twice the one it had, at most :data:`MUMPS_MAX_RELAXATION`. None for any other outcome,
    another solver, or at the limit. (Solve again with a new factor matrix: PETSc skips the
    numeric factorisation of one whose last failed.)"""
    factor = mumps_factor(ksp)
    if factor is None:
        return None
    relaxation = factor.getMumpsIcntl(14)
    if factor.getMumpsInfog(1) not in MUMPS_WORKSPACE_ERRORS or \
            relaxation >= MUMPS_MAX_RELAXATION:
        return None
    return min(2 * max(relaxation, 20), MUMPS_MAX_RELAXATION)


class CrackGrowthExceeded(RuntimeError):
    """The crack grew more in one step than allowed (the step is to be cut back)."""


def staggered(problem: Poroelasticity, field: DamageField | None, solve, tolerance: float,
              max_iterations: int, stop_crack_length: float = 0.0,
              max_growth: float = 0.0, acceleration_depth: int = 0,
              relaxation: float = 1.0, monitor=None, one_pass: bool = False) -> StepReport:
    """Run ``solve()`` (one of problem.apply_load / problem.step(dt)) and the damage loop.

    With ``one_pass`` (config damage.staggering = "one_pass") the loop is a single pass
    instead (:func:`_one_pass`); ``tolerance``, ``max_iterations``, ``acceleration_depth``
    and ``relaxation`` then play no part.

    ``monitor``: None, or a callable given one line of text (on every rank) per staggered
    iteration: its max |Δd| and whether Γ_h was rebuilt or moved (config solver.monitor).

    With ``relaxation`` ω < 1 (and no acceleration) each damage iterate moves only ω of the
    way to the damage solve's result, d ← d + ω (G(d) − d): a fixed-point map whose slope is
    about −1 (cycling with period 2) or steeper then converges.

    ``max_iterations`` bounds the staggered iterations on one Γ_h: each rebuild or move of
    Γ_h within the step (``problem.update_fracture()``) starts a new count, up to
    :data:`FRACTURE_UPDATES` of them. (A bound on the whole step failed the steps where a
    toughness-dominated KGD crack grows: the damage iterates converge slowly there, max |Δd|
    near 1e-3 for 100 iterations while the tip advances, and the iterations after a rebuild
    of Γ_h ran out of the step's budget; cutting Δt did not change them.)

    With ``stop_crack_length`` > 0 the loop also ends, unconverged and with
    ``report.stopped`` set, as soon as the crack length exceeds it. With ``max_growth`` > 0
    (m) it raises :class:`CrackGrowthExceeded` as soon as the crack has grown more than that
    in this step.
    """
    report = solve()
    if field is None:
        return report
    start = field.crack_length() if max_growth > 0 else 0.0
    if one_pass:
        return _one_pass(problem, field, report, start, stop_crack_length, max_growth, monitor)
    anderson = _Anderson(field, acceleration_depth) if acceleration_depth > 0 else None
    updates, on_this_fracture = 0, 0
    while on_this_fracture < max_iterations:
        on_this_fracture += 1
        previous = field.d.x.array.copy()
        report.damage_iterations += field.solve()
        report.staggered_iterations += 1
        change = field.max_change(previous)
        if monitor is not None:
            rebuilt = f", Γ_h rebuilt or moved {updates} times" if updates else ""
            monitor(f"  staggered {on_this_fracture:3d}: max |Δd| {change:.3e} (tolerance "
                    f"{tolerance:.1e}){rebuilt}")
        if change <= tolerance:
            if change > 0:
                report.add(problem.resolve())
            if problem.update_fracture():  # the damage ridge grew: solve again on the new Γ_h
                updates += 1
                if updates > FRACTURE_UPDATES:
                    raise RuntimeError(f"Γ_h was rebuilt or moved more than {FRACTURE_UPDATES} "
                                       "times within the step without the damage settling")
                field.break_along(problem.broken_segments(), problem.core)
                report.add(problem.resolve())
                # a new Γ_h, a new fixed-point map: fresh history, and its own restarts
                anderson = _Anderson(field, acceleration_depth) if acceleration_depth > 0 else None
                on_this_fracture = 0
                continue
            field.commit()
            return report
        if anderson is not None:
            anderson.update(previous, field.d.x.array, change)
            if anderson.restarts > RESTARTS:
                anderson = None
        elif relaxation < 1.0:  # a convex combination of two admissible fields: admissible
            field.d.x.array[:] = previous + relaxation * (field.d.x.array - previous)
        report.add(problem.resolve())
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
                       f"iterations{' on this Γ_h' if updates else ''} (last max |Δd| = "
                       f"{change:.3e} > damage.tolerance = {tolerance:.3e})")


def _one_pass(problem: Poroelasticity, field: DamageField, report: StepReport, start: float,
              stop_crack_length: float, max_growth: float, monitor) -> StepReport:
    """The one-pass staggered step (Miehe, Hofacker & Welschinger 2010; for fluid-driven
    fractures Heister, Wheeler & Wick 2015, whose u-problem sees an extrapolated d): ``report``
    is the (u, p_m[, p_f]) solve with the damage of the step's start; the damage is solved
    once from it, Γ_h rebuilt or moved if its ridge grew, and (u, p_m[, p_f]) solved again,
    so that the step ends in equilibrium with its damage and with its fluid in the fracture
    that damage describes. The damage so lags the load by up to one step: a splitting error
    of first order in Δt, which the cap on the growth per step (``max_growth``) and the step
    size bound, and no fixed-point iteration is left to fail to converge. (Where the
    iterations do not converge: a viscous fluid's tip vertices hold a volume that is all but
    fixed within the step, so every damage iterate squeezes or pulls that fluid and moves the
    tip's pressure by tens of MPa; seen in the KGD M-vertex trial, 811 staggered solves in
    one step without converging.)"""
    previous = field.d.x.array.copy()
    report.damage_iterations += field.solve()
    report.staggered_iterations += 1
    change = field.max_change(previous)
    if max_growth > 0:
        length = field.crack_length()
        if length - start > max_growth:
            raise CrackGrowthExceeded(f"the crack grew by {length - start:.4g} m > "
                                      f"damage.max_crack_growth = {max_growth:g} m")
    if change > 0:
        report.add(problem.resolve())
    rebuilt = problem.update_fracture()
    if rebuilt:
        field.break_along(problem.broken_segments(), problem.core)
        report.add(problem.resolve())
    if monitor is not None:
        monitor(f"  one pass: max |Δd| {change:.3e}" + (", Γ_h rebuilt or moved" if rebuilt
                                                       else ""))
    field.commit()
    report.stopped = stop_crack_length > 0 and field.crack_length() > stop_crack_length
    return report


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


class HydraulicFracture(Poroelasticity):
    """Biot rock with damage and fluid-filled fractures: (u, p_m, p_f) solved together.

    The fracture pressure p_f lives on Γ_h (:mod:`hfcoupled.fracture`), extracted from the
    damage when the run starts and rebuilt after every step in which the damage ridge grew, p_f
    and the fluid volumes being carried over (V^n: the fluid of t_n, shared out as the opening
    of the step's start state on the new Γ_h). The aperture of the mobility is w = A u and the
    stored volume M_Γ Ã u (for the current d and Γ_h; Ã = A, or with ``tip_load = "caps"`` with
    the band's caps at the tips: module fracture); the crack faces carry p_ext = P̃ (p_f − α
    p_0), p_f − α p_0 carried across the band (a damaged band carries the matrix pore pressure α
    p_m itself, so the total traction on its faces is −p_f when p_m = p_0). With
    ``fixed_pressure`` p_f stays at its initial value and there is no flow (a pressurised crack:
    Sneddon, Griffith).

    One PETSc SNES (Newton, backtracking line search) solves the step residual

        R = [R_biot(u, p_m; p_ext(p_f)),  −G R_lub(w(u), p_f)]

    with its exact Jacobian [[J_biot, −G (M_Γ Ã)ᵀ], [−G (M_Γ Ã + Δt ∂_w T(w) p A), −G² Δt T(w)]]
    (R_lub in m², the pressure unknown (p_f − p_0)/G with G the shear modulus: the blocks then
    all scale like G, and the (u, p_f) coupling blocks are transposes of each other up to the
    flow term). The linear solver (``solver.fracture_linear``) is MUMPS LU or GMRES with a
    Schur fieldsplit of u and (p_m, p_f), LU or :class:`BandedAMG` on the u block
    (:data:`FIELDSPLIT`, :data:`FIELDSPLIT_AMG`). The t = 0+ load step keeps p_f at
    its initial value (no fluid has been injected).

    Coupled leak-off (``leakoff.model = "coupled"``): vertex i of Γ_h loses
    leak_i = Δt λ_L L_i (p_f,i − p̄_m,i) (m², both faces) to the matrix pore pressure next to
    it, read as the band mean of p_m with the weights of the band mean ū_i of the stored
    volume (module fracture): the partition of unity ω_i carried across the band (and, with
    caps, over the cap ahead of a tip) times |∇d|,

        p̄_m,i = ∫ ω_i |∇d| p_m dx / ∫ ω_i |∇d| dx = (C x)_i G,   C = diag(1/m̄) P̃ᵀ B,

    B the (bulk P1 × state) matrix of ∫ ψ_k |∇d| p dx, m̄ = P̃ᵀ ∫ ψ |∇d| dx (x: the state,
    pressure unknown p_m/G). The same volumes enter the Biot mass balance as the source Cᵀ leak:
    pressure dof k receives ∫ ψ_k |∇d| Σ_i ω_i leak_i/m̄_i dx, i.e. vertex i's leak spread over
    its share of the band's flanks (|∇d| is the diffuse crack's surface density: the sharp
    limit puts half on each face). The rows of C sum to one, so Σ_k (Cᵀ leak)_k = Σ_i leak_i:
    what leaves Γ_h enters the matrix, to round-off (less the share of Dirichlet pressure
    rows, a drained side within fracture.reach of Γ_h, which takes it out of the domain). In
    the scheme's mass equation ζ_n − ζ* − θ div(κ ∇p) = θ q (a_0 ζ_n + a_1 ζ_{n−1} +
    a_2 ζ_{n−2} = Δt (div(κ ∇p) + q), θ = Δt/a_0) the source θ q is the scheme's difference
    of the cumulative volume V that went into each dof, (a_0 V_n + a_1 V_{n−1} +
    a_2 V_{n−2})/a_0 = l_n − (a_2/a_0) l_{n−1} with l_n = Cᵀ leak_n (a_0 + a_1 + a_2 = 0):
    l_n itself with backward Euler. So the matrix's fluid content ∫ ζ dx gains exactly what
    Γ_h lost, step by step, with either scheme (no-flow sides). The leak is linear in
    (p_m, p_f), so its Jacobian blocks are exact: with c_i = Δt λ_L L_i,

        J_biot += −G² Cᵀ diag(c) C,   load += G² Cᵀ diag(c),
        lower  += G² diag(c) C,        T_block += −G² diag(c)

    (Dirichlet rows of the Biot blocks zeroed): the two coupling blocks are transposes of
    each other.
    """

    def __init__(self, domain, rock, sides, *, fluid: Fluid, leakoff: Leakoff,
                 wells: list[Well], min_aperture: float, ridge_threshold: float,
                 reach: float, tip_radius: float, smoothing: float = 0.0,
                 tip_load: str = "caps",
                 core: float = 0.0, core_margin: float = 0.0,
                 initial_fracture_pressure: float = 0.0, initial_pressure_profile=(),
                 initial_age: float = 0.0,
                 pressure_stabilization: float = 0.0, fixed_pressure: bool = False, seeds=(),
                 options_prefix: str = "biot_", fracture_linear_solver: str = "mumps",
                 **kwargs):
        if fracture_linear_solver not in FRACTURE_LINEAR_SOLVERS:
            raise ValueError(f"solver.fracture_linear = {fracture_linear_solver!r}: allowed "
                             f"{', '.join(FRACTURE_LINEAR_SOLVERS)}")
        if fixed_pressure and leakoff.model == "coupled":
            raise ValueError("leakoff.model = 'coupled' is not allowed with a fixed fracture "
                             "pressure (fracture.flow = 'pressure'): the leak-off needs the "
                             "fluid balance of fracture.flow = 'lubrication'")
        super().__init__(domain, rock, sides, options_prefix=options_prefix, **kwargs)
        self.fracture_linear_solver = fracture_linear_solver
        shares = fem.functionspace(domain.mesh, ("Lagrange", 1))
        self.face_pressure = fem.Function(shares, name="face_pressure")
        # P (p_f − α p_0) ū_c: the pressure times the band's mean displacement (N/m), so
        # that the damage's load, like the face load, is blind to rigid translations
        self.face_pressure_moment = [fem.Function(shares, name=f"face_pressure_moment_{c}")
                                     for c in range(2)]
        self.shares = shares
        share = ufl.TestFunction(shares)
        u = ufl.split(self.state)[0]
        grad_d = ufl.grad(self.damage)
        weight = ufl.sqrt(ufl.inner(grad_d, grad_d))
        self._band_forms = fracture.BandForms(self.damage, shares, self.W)  # of M_Γ A
        self._band_weight = self._band_forms.mass  # ∫ ψ_k |∇d| dx
        self._band_moments = [fem.form(share * weight * u[c] * ufl.dx) for c in range(2)]
        # B of the coupled leak-off's band mean p̄_m (class docstring); C = diag(1/m̄) Pᵀ B
        self._band_pressure = fem.form(
            share * weight * ufl.split(ufl.TrialFunction(self.W))[1] * ufl.dx
        ) if leakoff.into_matrix else None
        self._matrix_mean = None
        self._previous_leak = np.zeros(self._num_owned)  # l_{n−1} = Cᵀ leak_{n−1} (m²)
        self._fixed_rows = np.zeros(0, dtype=PETSc.IntType)  # global Dirichlet rows of W
        self.fluid, self.leakoff, self.wells = fluid, leakoff, wells
        self.min_aperture, self.ridge_threshold = min_aperture, ridge_threshold
        self.reach, self.tip_radius = reach, tip_radius
        self.smoothing = smoothing  # m, σ of fracture.smoothed_points
        if tip_load not in TIP_LOADS:
            raise ValueError(f"fracture.tip_load = {tip_load!r}: allowed {', '.join(TIP_LOADS)}")
        self.tip_load = tip_load  # faces | caps: the fluid's volume and load at the tips
        self.core, self.core_margin = core, core_margin  # m, see broken_segments
        self.initial_fracture_pressure = initial_fracture_pressure  # Pa, absolute
        # [(distance from the nearest well (m), absolute pressure (Pa))]; () for uniform
        self.initial_pressure_profile = np.array(initial_pressure_profile, dtype=float)
        self.initial_age = initial_age  # s, how long the initial Γ_h has leaked (Carter)
        self.fixed_pressure = fixed_pressure
        self.pressure_stabilization = pressure_stabilization  # β ℓ/E' (m/Pa), lubrication.py
        # Γ_h is grown from the wells and from these points (m), e.g. the initial cracks'
        # midpoints, so that cracks without a well are part of it too
        self.seeds = [tuple(map(float, x)) for x in seeds]
        self.gamma: fracture.LubricationMesh | None = None
        self.flow: ReynoldsFlow | None = None
        self._dt, self._t_old = 0.0, 0.0
        self._within_step = False  # between step() and commit_step(): V^n is of _history[0]
        self.injected_volume = self.leaked_volume = self.initial_volume = 0.0
        self.rebuilds = 0
        self._snes = self._load = self._X = self._F = self._J = None
        self._solver_monitor = self._monitored_pressure = None
        # MUMPS's ICNTL(14) (per cent) once a factorisation lacked workspace, else its default
        self.mumps_relaxation: int | None = None
        self._band_amg = self._damage_at_u = self._damage_at_u_expression = None
        self._bulk_tree = None  # the bulk mesh's bounding-box tree (fracture.tip_points)
        self._smoothed = None   # (network, its smoothed points): fracture.smoothed_points
        self._fronts = []       # the tips' brackets within a step (_front)

    # ------------------------------------------------------------------ Γ_h
    def update_fracture(self, reroute: bool = False) -> bool:
        """Extract Γ_h from the damage; rebuild it (carrying p_f, the vertex volumes and the
        arrival times over) if its edges changed, else move its tips (:meth:`_move_tips`).
        Returns True if Γ_h was rebuilt or moved.

        Within a step Γ_h only grows (``fracture.ridge_network`` with the current Γ_h as
        ``previous``), so that the staggered iterations cannot flip it back and forth, but
        for the vertices past the last one with d >= d_c at a tip (``fracture.pruned``: all
        but one), and its tips go where the fluid's front is consistent with the damage
        (:meth:`_front`), behind the vertex Γ_h grew into if its d has fallen back below d_c.
        (Grown only, and its tips moved on only, a step ended with vertices whose d had
        fallen back, which the next step's fresh extraction dropped: a Carter run did so at
        15 of its first 38 steps, Γ_h's length jumping by a cell.) With
        ``reroute`` (between steps) it is extracted afresh from the step's damage: a path that
        an early, partly grown band sent through a vertex off the ridge would otherwise stay
        in Γ_h for good, and its aperture there, ~0, blocks the flow (seen in a KGD trial: a
        1.3 MPa pressure drop across one such vertex, the fluid held back from the tip)."""
        sources = np.array([w.position for w in self.wells] + self.seeds).reshape(-1, 2)
        previous = self.gamma.network if self.gamma is not None and not reroute else None
        network = fracture.ridge_network(self.damage, sources, self.ridge_threshold,
                                         self.tip_radius, self.tip_radius, previous)
        if previous is not None:  # at most one vertex past d_c at a tip
            values = PointSampler(self.domain.mesh, network.points, tree=self._tree())(
                self.damage)
            network = fracture.pruned(network, values, self.ridge_threshold)
        if self.gamma is not None and network.same_edges(self.gamma.network):
            return self._move_tips(fronts=not reroute)
        if len(network.edges) == 0:
            raise RuntimeError("no fracture: the damage has no ridge with d >= "
                               f"{self.ridge_threshold} within {self.tip_radius:g} m of a well "
                               "or an initial crack (give damage.initial_cracks through each "
                               "well)")
        gamma, flow = self._lubrication(network,
                                        self._vertex_positions(network, fronts=not reroute))
        missing = [w.position for w, dof in zip(self.wells, self._well_dofs(gamma)) if dof < 0]
        if missing:
            raise RuntimeError(f"wells at {missing} are not on the fracture (no damaged ridge "
                               f"within {self.tip_radius:g} m)")
        old_gamma, old_flow = self.gamma, self.flow
        self.gamma, self.flow = gamma, flow
        self._build_operators()
        if old_flow is not None:
            flow.pressure.x.array[:] = gamma.transfer(old_gamma, old_flow.pressure.x.array)
            flow.previous_pressure.x.array[:] = gamma.transfer(
                old_gamma, old_flow.previous_pressure.x.array)
            # t_0 of the nearest old vertex; a vertex the old Γ_h did not reach (ahead of its
            # tips, or off it: a new branch) was reached within the step [t_old, t]: at its
            # middle, on average (at t it would leak nothing in the step that reached it, a
            # lag of one step on every vertex). A vertex new to Γ_h that the old one covered
            # (its path moved to the next row of mesh vertices) keeps the old age: reset, it
            # leaked Carter's early, fast rate again (the leak-off demo at 1 cm: vertices
            # 5.6 and 7.5 s younger than their neighbours by t = 60 s)
            arrival = gamma.transfer(old_gamma, old_flow.arrival)
            new = ~np.isin(gamma.parent_ids, old_gamma.parent_ids) & \
                ~old_gamma.reached(gamma.points)
            arrival[new] = 0.5 * (self._t_old + self.time)
            flow.arrival[:] = arrival
            # The fluid volume V^n of each vertex: its share of the opening at the step's
            # start (t_n) on the new Γ_h, scaled so that the fluid in the fracture is exactly
            # what it was. Not the current iterate's opening: within a step that is the
            # step's end, and V^n shaped like it filled the step's new opening at the tips
            # without a flow there (the KGD demo: l 4.1 %, w(0) 5.8 % off; now 3.6, 4.5 %)
            old_total = fracture.global_sum(self.comm, old_flow.previous_volume[
                : old_gamma.num_owned])
            volume = self._stored_volume(self._state_vector(
                self._history[0] if self._within_step else None))
            total = fracture.global_sum(self.comm, volume)
            flow.previous_volume[: gamma.num_owned] = volume * (
                old_total / total if total != 0 else 0.0)
            if total == 0:
                flow.previous_volume[: gamma.num_owned] = old_total / gamma.length * \
                    flow.lumped
            # the last step's increments (BDF2), moved so that their sum (0: the fluid
            # balance of that step) is kept
            flow.previous_increment[:] = gamma.carried(old_gamma, old_flow.previous_increment)
            self._update_aperture()
            self.rebuilds += 1
        else:
            flow.arrival[:] = self.initial_arrival(gamma.points)
            flow.pressure.x.array[:] = self.initial_pressure(gamma.points) \
                - self.initial_pore_pressure
            flow.previous_pressure.x.array[:] = flow.pressure.x.array
        self._discard(old_gamma, old_flow)
        self._create_snes()
        return True

    @staticmethod
    def _discard(gamma: fracture.LubricationMesh | None, flow: ReynoldsFlow | None) -> None:
        """Destroy the PETSc objects of a replaced Γ_h and its flow (collective)."""
        for replaced in (flow, gamma):
            if replaced is not None:
                replaced.destroy()

    def _lubrication(self, network: fracture.Network, positions: np.ndarray):
        """Γ_h of ``network`` with its vertices at ``positions`` (m), and the flow on it."""
        gamma = fracture.LubricationMesh(network, self.damage.function_space, self.reach,
                                         self.shares, positions, caps=self.tip_load == "caps")
        return gamma, ReynoldsFlow(gamma, self.fluid, self.leakoff, self.min_aperture,
                                   self.pressure_stabilization)

    def initial_pressure(self, points: np.ndarray) -> np.ndarray:
        """p_f (Pa, absolute) at t = 0 at the initial Γ_h's vertices at ``points`` (m): the
        uniform initial pressure, or the profile's at their distance from the nearest well
        (linear in between, its end values beyond)."""
        profile = self.initial_pressure_profile
        if not len(profile):
            return np.full(len(points), self.initial_fracture_pressure)
        return np.interp(self._well_distance(points), profile[:, 0], profile[:, 1])

    def _well_distance(self, points: np.ndarray) -> np.ndarray:
        """The distance (m) of each of ``points`` (m) from the nearest well (there is one)."""
        wells = np.array([w.position for w in self.wells], dtype=float).reshape(-1, 2)
        return np.linalg.norm(points[:, None, :] - wells[None], axis=-1).min(axis=1)

    def initial_arrival(self, points: np.ndarray) -> np.ndarray:
        """t_0 (s) of the initial Γ_h's vertices at ``points`` (m): reached ``initial_age``
        before the run's start as a leak-off-dominated crack is (l ∝ sqrt(t)), so a vertex at
        the distance s from the nearest well at t_0 = t − T (1 − (s/s_max)²), s_max the
        largest such distance on Γ_h (one for all its cracks); T = 0: all at t."""
        arrival = np.full(len(points), self.time)
        if self.initial_age <= 0 or not self.wells:
            return arrival
        distance = self._well_distance(points)
        reach = self.comm.allreduce(float(distance.max(initial=0.0)), op=MPI.MAX)
        if reach > 0:
            arrival -= self.initial_age * (1 - (distance / reach) ** 2)
        return arrival

    def _vertex_positions(self, network: fracture.Network, fronts: bool = False) -> np.ndarray:
        """Where Γ_h's vertices go (m): the ridge smoothed along itself
        (:func:`fracture.smoothed_points`, σ = ``smoothing``), its tips at the damage's d_c
        points within ℓ = ``tip_radius``/2 (:func:`fracture.tip_points`; the ridge's last
        vertex is at most an edge, about h <= ℓ, short of it), so that the fluid reaches the
        tip. With ``fronts`` (within a step) each tip goes where :meth:`_front` puts it;
        without, the tips' brackets of the last step are dropped (a fresh extraction)."""
        if self._smoothed is None or self._smoothed[0] is not network:  # once per network
            self._smoothed = (network, fracture.smoothed_points(network, self.smoothing))
        smoothed = self._smoothed[1]
        lines = {}
        positions = fracture.tip_points(network, smoothed, self.damage, self.ridge_threshold,
                                        self.tip_radius / 2,
                                        self.smoothing or self.tip_radius / 2,
                                        self._tree(), lines)
        if not fronts or self.gamma is None:
            self._fronts = []
            return positions
        old = self.gamma.positions
        old_tips = old[np.bincount(self.gamma.network.edges.ravel(),
                                   minlength=len(old)) == 1]
        for tip, line in lines.items():
            current = old_tips[np.argmin(np.linalg.norm(old_tips - line[0], axis=1))]
            positions[tip] = self._front(line, positions[tip], current)
        return positions

    def _tree(self):
        """The bulk mesh's bounding-box tree (built once)."""
        if self._bulk_tree is None:
            msh = self.domain.mesh
            self._bulk_tree = geometry.bb_tree(msh, msh.topology.dim, padding=1e-10)
        return self._bulk_tree

    def _front(self, line, damage_point: np.ndarray, current: np.ndarray) -> np.ndarray:
        """Where a tip of Γ_h goes within a step (m): the fluid's front, on the line ``line``
        (point, direction, least s, most s: :func:`fracture.tip_points`), from its
        ``current`` position and the damage's d_c point ``damage_point``.

        The front s_f and the damage's d_c point s_d(s_f) (the staggered iterations
        converged with Γ_h ending at s_f) are consistent where s_d = s_f. s_d falls as s_f
        rises (a longer Γ_h holds the same fluid at a lower pressure, which drives the damage
        less), and steeply: moved to s_d at every convergence, a tip went back and forth (a
        500 cP KGD run: Γ_h 0.0857 ↔ 0.0869 m, 200 staggered iterations), and moved on only
        (as it was), it ended the steps where the damage it had grown into had fallen back
        below d_c (a Carter run: d 0.12–0.52 there), which the next step's fresh extraction
        dropped: Γ_h's length jumped by a cell from step to step. So the root of
        g(s_f) = s_d − s_f is bracketed within the step (g > 0: the front is short of the
        damage) and found by regula falsi (Illinois), until the front is within
        :data:`FRONT_TOLERANCE` ℓ of s_d or of the bracket's other end."""
        origin, direction, least, most = line
        s_f = float((current - origin) @ direction)  # (a new tip's may lie beyond its line)
        g = float((damage_point - origin) @ direction) - s_f
        front = next((f for f in self._fronts
                      if np.linalg.norm(f["point"] - current) <= self.tip_radius), None)
        if front is None:
            front = {"low": None, "high": None, "side": 0}
            self._fronts.append(front)
        side = 1 if g > 0 else -1
        bound = {"point": origin + s_f * direction, "g": g}
        if side > 0:
            front["low"] = bound
        else:
            front["high"] = bound
        if front["side"] == side:  # the same end moved twice: halve the other's g (Illinois)
            other = front["high"] if side > 0 else front["low"]
            if other is not None:
                other["g"] *= 0.5
        front["side"] = side
        tolerance = FRONT_TOLERANCE * self.tip_radius / 2
        s_new = s_f + g
        if front["low"] is not None and front["high"] is not None:
            low = float((front["low"]["point"] - origin) @ direction)
            high = float((front["high"]["point"] - origin) @ direction)
            g_low, g_high = front["low"]["g"], front["high"]["g"]
            s_new = low - g_low * (high - low) / (g_high - g_low)
            if not min(low, high) < s_new < max(low, high):
                s_new = 0.5 * (low + high)
            if abs(high - low) <= tolerance:
                s_new = s_f
        if abs(g) <= tolerance:
            s_new = s_f
        s_new = float(np.clip(s_new, least, most))
        point = origin + s_new * direction
        front["point"] = point
        return point

    def _move_tips(self, fronts: bool) -> bool:
        """Move Γ_h's tips with the converged damage (same edges, :meth:`_front`): if one
        moved by more than :data:`TIP_MOVE` ℓ, remeasure Γ_h and rebuild the operators, and
        the staggered iterations go on. The vertex volumes of the last step stay (the
        fluid's balance is unchanged). Returns True if they moved.

        Not at every staggered iteration: moved with each damage iterate, the tips kept the
        iterations from converging in some growing steps (KGD at h = ℓ: 200 iterations with
        max |Δd| stuck at 3e-2, three cut-backs in a row)."""
        network = self.gamma.network
        positions = self._vertex_positions(network, fronts)
        old = self.gamma.positions
        moved = np.abs(positions - old).max(initial=0.0)
        if moved <= TIP_MOVE * self.tip_radius / 2:
            return False
        self.gamma.move_vertices(positions)
        self._build_operators()
        if self._J is not None:  # the shares P, so the Jacobian's sparsity, changed
            self._J.destroy()
            self._J = None
        return True

    def broken_segments(self) -> list[tuple[tuple[float, float], tuple[float, float]]]:
        """The edges of Γ_h (m) to be broken through, with a core of half-width ``core``:
        those whose vertices both lie farther than ``core_margin`` from every tip of Γ_h (a
        vertex with one edge); none if ``core`` is 0.

        The damage solve breaks a band whose ridge is one vertex wide: the cells along it keep
        a stiffness (1 − d)² of a few per cent, which on a mesh of h ~ ℓ/2 holds the crack
        shut against its fluid (seen in a KGD trial: the aperture fell from 3e-5 m on the
        cored initial crack to 5e-6 m on the grown part, and the fluid could not follow the
        tip). Behind the tip the band is broken through as the initial cracks are
        (damage.initial_crack_core); within ``core_margin`` of a tip the damage evolves
        freely (with a margin of core + ℓ the cored profile raises d at the tip to at most
        (1 − 1/2)² = 0.25 (AT1), below the ridge threshold: the coring cannot move a tip).
        """
        network = self.gamma.network if self.gamma is not None else None
        if self.core <= 0 or network is None or len(network.edges) == 0:
            return []
        degree = np.bincount(network.edges.ravel(), minlength=len(network.points))
        tips = network.points[degree == 1]
        ends = network.points[network.edges]  # (edges, 2, 2)
        if len(tips):
            gap = np.linalg.norm(ends[:, :, None, :] - tips[None, None], axis=-1).min(axis=(1, 2))
            ends = ends[gap > self.core_margin]
        return [(tuple(a), tuple(b)) for a, b in ends.tolist()]

    def _well_dofs(self, gamma) -> list[int]:
        """The global Γ_h dof of each well (−1: not on Γ_h)."""
        return gamma.source_dofs[: len(self.wells)]

    def damage_load_energy(self):
        """(p_ext u − P̃(p ū))·∇d (J/m³): the fluid pressure's push on the damage, the
        d-derivative of the face load's work −Σ_i p_i L_i w̃_i with the band means ū_i held
        (module fracture; over the caps at the tips too). With u alone a rigid translation U
        of the rock pushed the damage by U·∇p_ext where p_ext drops to 0 at the edge of the
        reach (seen: damage cycling between 0.03 and 0.08 there, 7 cm off a crack, at every
        staggered iteration)."""
        u, _ = ufl.split(self.state)
        grad_d = ufl.grad(self.damage)
        moment = ufl.as_vector(self.face_pressure_moment)
        return self.face_pressure * ufl.inner(u, grad_d) - ufl.inner(moment, grad_d)

    def _assemble_residual(self, bcs) -> float:
        """The Biot residual minus the face load (M_Γ Ã)ᵀ (p_f − α p_0) plus the coupled
        leak-off's source G (l_n − (a_2/a_0) l_{n−1}) (class docstring), on free rows."""
        super()._assemble_residual(bcs)
        flow = self.flow
        values = flow.pressure.x.petsc_vec.copy()
        values.shift((1 - self.rock.biot_coefficient) * self.initial_pore_pressure)
        load = self._face_load.createVecRight()
        self._face_load.multTranspose(values, load)
        n = self._num_owned
        loads = load.array_r.copy()
        if self.leakoff.into_matrix and self._dt > 0:
            source = self._distributed_leak() - float(self.c2.value) * self._previous_leak
            loads -= self.pressure_scale * source
        for bc in bcs:
            dofs, count = bc.dof_indices()
            owned = dofs[:count]
            loads[owned[owned < n]] = 0.0
        self._rhs.array[:n] -= loads
        values.destroy()
        load.destroy()
        return self._rhs.norm()

    def _build_operators(self):
        """M_Γ A, M_Γ Ã (and C of the coupled leak-off) for the current d and Γ_h."""
        gamma = self.gamma
        for old in {id(m): m for m in (getattr(self, "_opening", None),
                                       getattr(self, "_face_load", None))
                    if m is not None}.values():
            old.destroy()
        self._opening = gamma.opening_matrix(self._band_forms, self.ridge_threshold)
        self._face_load = gamma.opening_matrix(self._band_forms, self.ridge_threshold,
                                               load=True) if gamma.caps else self._opening
        self._inverse_lumped = gamma.lumped_mass.copy()
        self._inverse_lumped.reciprocal()
        self._aperture_vector = self.flow.aperture.x.petsc_vec
        if self.leakoff.into_matrix:
            self._build_matrix_mean()

    def _build_matrix_mean(self):
        """C = diag(1/m̄) Pᵀ B (Γ dofs × state dofs): p̄_m = G C x (class docstring)."""
        gamma = self.gamma
        band = self._band_forms.matrix(self._band_pressure)
        # the shares of the stored volume (P̃: with caps, a tip vertex's take the cap ahead
        # of it too): a tip whose fluid front Γ_h drew back close to its neighbour
        # (HydraulicFracture._front) has no bulk of its own in P, and with P its m̄_i was 0
        mean = gamma.load_attribution.transposeMatMult(band)
        weight = gamma.projected(self._band_weight, load=True)  # m̄_i = ∫ ω_i |∇d| dx (m)
        empty = np.flatnonzero(weight.array_r <= 0)
        points = self.comm.allgather(gamma.points[empty].tolist())
        if any(points):
            raise RuntimeError(
                "leakoff.model = 'coupled': the lubrication-mesh vertices at "
                f"{[p for rank in points for p in rank]} m have no damage gradient within "
                f"fracture.reach = {self.reach:g} m (∫ ω_i |∇d| dx = 0), so their leak-off has "
                "no matrix to go to: increase fracture.reach")
        weight.reciprocal()
        mean.diagonalScale(weight, None)
        weight.destroy()
        # without the explicit zeros of the displacement columns (B's sparsity is the mixed
        # space's): Cᵀ diag(c) C would couple every dof of the band (measured: 6 times the
        # nonzeros of the (u, p_m, p_f) matrix, 2 times its LU time)
        indptr, indices, values = mean.getValuesCSR()
        mean.destroy()
        kept = values != 0
        rows = np.repeat(np.arange(len(indptr) - 1), np.diff(indptr))[kept]
        indptr = np.concatenate([[0], np.cumsum(np.bincount(rows, minlength=len(indptr) - 1))])
        if self._matrix_mean is not None:
            self._matrix_mean.destroy()
        self._matrix_mean = PETSc.Mat().createAIJ(
            size=((self.gamma.num_owned, self.gamma.num_global),
                  (self._num_owned, self.W.dofmap.index_map.size_global)),
            csr=(indptr.astype(PETSc.IntType), indices[kept].astype(PETSc.IntType),
                 values[kept]), comm=self.comm)

    def _distributed_leak(self) -> np.ndarray:
        """l_n = Cᵀ leak_n (m²): the step's leaked volume per owned state dof (nonzero at the
        pore-pressure dofs near Γ_h), at the current state (class docstring)."""
        leak = self._matrix_mean.createVecLeft()
        leak.array[:] = self._leak()
        out = self._matrix_mean.createVecRight()
        self._matrix_mean.multTranspose(leak, out)
        values = out.array_r.copy()
        leak.destroy()
        out.destroy()
        return values

    def _matrix_pressure(self) -> np.ndarray:
        """p̄_m,i (Pa, excess over the initial pore pressure) at the owned Γ_h vertices: the
        band mean of the matrix pore pressure next to each (class docstring)."""
        out = self._matrix_mean.createVecLeft()
        self._matrix_mean.mult(self._state_vector(), out)
        values = self.pressure_scale * out.array_r.copy()
        out.destroy()
        return values

    def _update_aperture(self):
        """aperture ← A u, stored volume ← M_Γ Ã u for the current state."""
        w = self._aperture_vector
        state = self._state_vector()
        self._opening.mult(state, w)
        w.pointwiseMult(w, self._inverse_lumped)
        w.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        self.flow.stored_volume = self._stored_volume(state)

    def _stored_volume(self, vector: PETSc.Vec) -> np.ndarray:
        """L_i w̃_i = (M_Γ Ã x)_i (m², owned Γ_h vertices) of the state vector ``vector``
        (:meth:`_state_vector`): the fluid volume it holds (class docstring)."""
        stored = self._face_load.createVecLeft()
        self._face_load.mult(vector, stored)
        out = stored.array_r[: self.gamma.num_owned].copy()
        stored.destroy()
        return out

    def _update_face_pressure(self):
        """p_ext = P̃ (s̃ (p_f − α p_0)), carried across the band (and over its caps, with
        tip_load = "caps") (Pa); s̃ the stored volume's scale (module fracture), so that the
        damage's load is the d-derivative of the face load's work Σ_i L_i p_i w̃_i."""
        flow = self.flow
        shift = (1 - self.rock.biot_coefficient) * self.initial_pore_pressure
        values = flow.pressure.x.petsc_vec.copy()
        values.shift(shift)
        gamma = self.gamma
        values.pointwiseMult(values, gamma.load_scale)
        gamma.extension(values, self.face_pressure.x.petsc_vec)
        self.face_pressure.x.scatter_forward()
        weight = gamma.projected(self._band_weight, load=True)
        for form, moment in zip(self._band_moments, self.face_pressure_moment):
            mean = gamma.projected(form, load=True)  # m̃_i ū_i,c
            a, m = mean.getArray(), weight.getArray(readonly=True)
            a[:] = np.divide(a, m, out=np.zeros_like(a), where=m > 0) * values.getArray(
                readonly=True)
            gamma.extension(mean, moment.x.petsc_vec)
            moment.x.scatter_forward()
            mean.destroy()
        weight.destroy()
        values.destroy()

    # -------------------------------------------------------------- solving
    def _set_jacobian(self, drained: bool) -> None:
        """A new monolithic Jacobian at the iterate ``_X``, for the SNES."""
        self._unpack(self._X)
        self._assemble_jacobian(drained)
        self._J = self._assemble_monolithic()
        self._snes.setJacobian(_weakly(self._snes_jacobian), self._J, self._J)

    def _create_snes(self):
        if self._snes is not None:  # a new Γ_h: new sizes
            self._snes.destroy()
            for old in (self._X, self._F, self._J):
                if old is not None:
                    old.destroy()
        n_state, n_flow = self._num_owned, self.gamma.num_owned
        self._X = PETSc.Vec().createMPI((n_state + n_flow, PETSc.DECIDE), comm=self.comm)
        self._F = self._X.duplicate()
        self._J = None
        snes = PETSc.SNES().create(self.comm)
        snes.setOptionsPrefix(SNES_PREFIX)
        opts = PETSc.Options()
        chosen = dict(FRACTURE_LINEAR_SOLVERS[self.fracture_linear_solver])
        iterative = self.fracture_linear_solver != "mumps"
        if iterative:
            chosen.update(ksp_rtol=self.linear_rtol, ksp_max_it=self.linear_max_iterations)
        if self.mumps_relaxation is not None and not iterative:
            chosen["mat_mumps_icntl_14"] = self.mumps_relaxation
        every = {key for options in FRACTURE_LINEAR_SOLVERS.values() for key in options} | {
            "mat_mumps_icntl_14"}
        for key in every - chosen.keys():  # left by an earlier run
            opts.delValue(f"{SNES_PREFIX}{key}")
        for key, value in {"snes_type": "newtonls", "snes_linesearch_type": "basic",
                           "snes_rtol": max(self.newton_rtol, FRACTURE_RTOL), "snes_atol": 0.0,
                           "snes_stol": 1e-12, "snes_max_it": self.newton_max_iterations,
                           **chosen}.items():
            opts[f"{SNES_PREFIX}{key}"] = value
        snes.setFunction(_weakly(self._snes_residual), self._F)
        snes.setFromOptions()
        if iterative:
            self._setup_fieldsplit_is(snes.getKSP().getPC())
        self._band_amg = None  # attached at the first Jacobian (_attach_band_amg)
        # the cored band's first iterates have large residuals on its broken cells (see
        # Poroelasticity._line_search): no divergence test on ‖R‖
        snes.setDivergenceTolerance(1e300)
        self._snes = snes
        if self._solver_monitor is not None:
            snes.setMonitor(_weakly(self._report_newton_iteration))

    @property
    def solver_monitor(self):
        """None, or a callable given one line of text (on every rank) per iteration of the
        (u, p_m, p_f) Newton (:meth:`_report_newton_iteration`) and, through the simulation's
        :func:`staggered`, per staggered iteration (config solver.monitor)."""
        return self._solver_monitor

    @solver_monitor.setter
    def solver_monitor(self, say) -> None:
        self._solver_monitor = say
        if self._snes is not None:
            self._snes.monitorCancel()
            if say is not None:
                self._snes.setMonitor(_weakly(self._report_newton_iteration))

    def _report_newton_iteration(self, snes: PETSc.SNES, iteration: int, norm: float) -> None:
        """Collective: the residual's norm by field (its u, p_m and p_f rows, as scaled in
        the SNES: class docstring), the Γ_h vertex with the largest p_f residual (where,
        its aperture and pressure at the last residual evaluation), how many vertices have
        a negative aperture, and the largest change of p_f (Pa) in the iteration."""
        n_state, n_flow = self._num_owned, self.gamma.num_owned
        residual = snes.getFunction()[0].array_r
        u_rows = self._u_dofs[self._u_dofs < n_state]
        p_rows = self._p_dofs[self._p_dofs < n_state]
        flow_rows = residual[n_state:]
        norms = [np.sqrt(self.comm.allreduce(float(np.sum(part**2)))) for part in (
            residual[u_rows], residual[p_rows], flow_rows)]
        aperture = self.flow.aperture.x.array[:n_flow]
        pressure = self.flow.pressure.x.array[:n_flow] + self.initial_pore_pressure
        worst = (-1.0, None)
        if n_flow:
            k = int(np.argmax(np.abs(flow_rows)))
            worst = (float(abs(flow_rows[k])), (*self.gamma.points[k], aperture[k],
                                                pressure[k]))
        worst = max(self.comm.allgather(worst), key=lambda item: item[0])[1]
        negative = self.comm.allreduce(int(np.sum(aperture < 0)))
        current = snes.getSolution().array_r[n_state:] * self.pressure_scale
        previous, self._monitored_pressure = self._monitored_pressure, current.copy()
        change = 0.0
        if iteration > 0 and previous is not None and len(previous) == len(current):
            change = float(np.abs(current - previous).max()) if n_flow else 0.0
        change = self.comm.allreduce(change, op=MPI.MAX)
        text = (f"    Newton {iteration:3d}: |R| {norm:.3e} (u {norms[0]:.3e}, p_m "
                f"{norms[1]:.3e}, p_f {norms[2]:.3e})")
        if worst is not None:
            text += (f"; largest p_f residual at ({worst[0]:.4f}, {worst[1]:.4f}) m, w "
                     f"{worst[2]:.3e} m, p_f {worst[3]:.4e} Pa")
        text += f"; w < 0 at {negative} vertices; p_f changed by {change:.3e} Pa at most"
        self._solver_monitor(text)

    def _setup_fieldsplit_is(self, pc: PETSc.PC) -> None:
        """The fields of the (u, p_m, p_f) vector ``_X``, in its global numbering.

        ``_X`` is laid out as the rows of :meth:`_assemble_monolithic` (a MatNest converted to
        AIJ): each rank owns one contiguous block of rows, its owned (u, p_m) dofs of W in
        their local order, then its owned Γ_h dofs; the block starts after the lower ranks'
        (u, p_m) and Γ_h rows, not at W's first owned row.
        """
        start = self._X.getOwnershipRange()[0]
        n_state, n_flow = self._num_owned, self.gamma.num_owned
        is_u = self._index_set(self._u_dofs, start)
        pressures = np.concatenate([self._index_set(self._p_dofs, start).getIndices(),
                                    start + n_state + np.arange(n_flow)])
        is_p = PETSc.IS().createGeneral(pressures.astype(PETSc.IntType), comm=self.comm)
        if self.fracture_linear_solver == "fieldsplit_amg":
            pairs = self._u_dofs.reshape(-1, 2)  # V's dofs: node k's x, y at 2k, 2k + 1
            pairs = pairs[pairs[:, 0] < self.W.dofmap.index_map.size_local]
            if not np.array_equal(pairs[:, 1], pairs[:, 0] + 1):
                raise RuntimeError("solver.fracture_linear = 'fieldsplit_amg': the x and y "
                                   "displacement dofs of a node are not consecutive in the "
                                   "(u, p_m) space, so GAMG cannot take them as node blocks")
            is_u.setBlockSize(2)
            is_u.compose("nearnullspace", self._rigid_body_modes(is_u, start))
        pc.setFieldSplitIS(("u", is_u), ("p", is_p))
        self._index_sets = (is_u, is_p)

    def _attach_band_amg(self, J: PETSc.Mat) -> None:
        """Make :class:`BandedAMG` the u block's preconditioner. PCFieldSplit creates the
        block's KSP only when it is set up, so it is set up here, in the first Jacobian's
        callback (with that Jacobian: the SNES then finds it up to date)."""
        ksp = self._snes.getKSP()
        ksp.setOperators(J, J)
        pc = ksp.getPC()
        pc.setUp()
        u_pc = pc.getFieldSplitSubKSP()[0].getPC()
        self._band_amg = BandedAMG(_weakly(self._band_rows))  # the PC holds its context
        u_pc.setType(PETSc.PC.Type.PYTHON)
        u_pc.setPythonContext(self._band_amg)

    def _band_rows(self) -> np.ndarray:
        """This rank's u dofs where d >= :data:`BAND_DAMAGE`, as positions among its rows of
        the u block (the owned u dofs in ascending order, as in the u index set)."""
        if self._damage_at_u is None:
            self._damage_at_u = fem.Function(self.V)
            self._damage_at_u_expression = fem.Expression(
                ufl.as_vector([self.damage, self.damage]), self.V.element.interpolation_points)
        self._damage_at_u.interpolate(self._damage_at_u_expression)
        owned = np.sort(self._u_dofs[self._u_dofs < self.W.dofmap.index_map.size_local])
        band = self._u_dofs[self._damage_at_u.x.array >= BAND_DAMAGE]
        return np.searchsorted(owned, np.sort(band[band < self.W.dofmap.index_map.size_local]))

    def _unpack(self, X: PETSc.Vec) -> None:
        n_state, n_flow = self._num_owned, self.gamma.num_owned
        x = X.array_r
        self.state.x.array[:n_state] = x[:n_state]
        self.state.x.scatter_forward()
        p = self.flow.pressure
        p.x.array[:n_flow] = self.pressure_scale * x[n_state:]
        p.x.scatter_forward()
        self._update_aperture()

    def _pack(self, X: PETSc.Vec) -> None:
        n_state, n_flow = self._num_owned, self.gamma.num_owned
        x = X.array
        x[:n_state] = self.state.x.array[:n_state]
        x[n_state:] = self.flow.pressure.x.array[:n_flow] / self.pressure_scale

    def _injected(self) -> np.ndarray:
        """Injected volume (m²) per owned Γ_h vertex over the current step."""
        gamma = self.gamma
        out = np.zeros(gamma.num_owned)
        for well, dof in zip(self.wells, self._well_dofs(gamma)):
            local = dof - gamma.global_offset
            if 0 <= local < gamma.num_owned:
                out[local] += well.injected(self._t_old, self.time)
        return out

    def _leak(self) -> np.ndarray:
        """Leaked volume (m²) per owned Γ_h vertex over the current step, at the current
        state."""
        matrix = self._matrix_pressure() if self.leakoff.into_matrix else None
        return self.flow.leaked(self._t_old, self.time, matrix)

    def _snes_residual(self, snes, X, F):
        self._unpack(X)
        self._assemble_residual(self._current_bcs)
        n_state = self._num_owned
        f = F.array
        f[:n_state] = self._rhs.array_r[:n_state]
        f[n_state:] = -self.pressure_scale * self.flow.residual(
            self._dt, self._injected(), self._leak(), float(self.theta.value),
            float(self.c2.value))

    def _snes_jacobian(self, snes, X, J, P):
        self._unpack(X)
        self._assemble_jacobian(self._current_drained)
        self._assemble_monolithic(out=J)
        if self.fracture_linear_solver == "fieldsplit_amg" and self._band_amg is None:
            self._attach_band_amg(J)

    def _assemble_monolithic(self, out=None) -> PETSc.Mat:
        G, dt, theta = self.pressure_scale, self._dt, float(self.theta.value)
        T, Tw = self.flow.jacobians(dt, theta)
        Tw.diagonalScale(None, self._inverse_lumped)
        flow_on_u = Tw.matMult(self._opening)
        lower = self._face_load.copy()
        if self.leakoff.model == "carter":  # leak_i(V_i), V = M_Γ Ã x: rows × (1 + ∂leak/∂V)
            scale = lower.createVecLeft()
            scale.array[:] = 1.0 + self.flow.leak_volume_derivative(self._t_old, self.time)
            lower.diagonalScale(L=scale)
            scale.destroy()
        lower.axpy(theta, flow_on_u, structure=PETSc.Mat.Structure.DIFFERENT_NONZERO_PATTERN)
        lower.scale(-G)
        T.scale(-G * G)
        biot, load, leak = self._A, self._load, []
        if self.leakoff.into_matrix:  # the blocks of the class docstring
            biot, load, leak = self._leak_blocks(lower)
        nest = PETSc.Mat().createNest([[biot, load], [lower, T]], comm=self.comm)
        out = nest.convert("aij", out=PETSc.Mat() if out is None else out)
        for m in (nest, T, Tw, flow_on_u, lower, *leak):
            m.destroy()
        return out

    def _leak_blocks(self, lower: PETSc.Mat) -> tuple[PETSc.Mat, PETSc.Mat, list]:
        """(J_biot, load) with the coupled leak-off's blocks added (new matrices), and
        ``lower`` += G² diag(c) C in place; the list holds the matrices to destroy."""
        G, dt = self.pressure_scale, self._dt
        conductance = self._matrix_mean.createVecLeft()
        conductance.array[:] = self.flow.leak_conductance(dt)  # c_i (m²/Pa)
        weighted = self._matrix_mean.copy()
        weighted.diagonalScale(conductance, None)  # diag(c) C
        conductance.destroy()
        different = PETSc.Mat.Structure.DIFFERENT_NONZERO_PATTERN
        lower.axpy(G * G, weighted, structure=different)
        storage = self._matrix_mean.transposeMatMult(weighted)  # Cᵀ diag(c) C
        storage.zeroRows(self._fixed_rows, diag=0.0)
        biot = self._A.copy()
        biot.axpy(-G * G, storage, structure=different)
        source = weighted.transpose(PETSc.Mat())  # Cᵀ diag(c)
        source.zeroRows(self._fixed_rows, diag=0.0)
        load = self._load.copy()
        load.axpy(G * G, source, structure=different)
        return biot, load, [weighted, storage, source, biot, load]

    def _newton(self, drained: bool) -> StepReport:
        if self._dt == 0.0 or self.fixed_pressure:  # t = 0+ (no fluid injected yet) or no
            report = super()._newton(drained)      # flow: p_f stays at its initial value
        else:
            report = self._monolithic(drained)
        self._update_face_pressure()  # for the damage solve that follows (not per residual)
        return report

    def _prepare(self, drained: bool) -> None:
        """The operators of a (u, p_m, p_f) solve for the current d, Γ_h and step."""
        bcs = self._bcs(drained)
        self._current_bcs, self._current_drained = bcs, drained
        self._build_operators()
        load = self._face_load.transpose(PETSc.Mat())
        load.scale(-self.pressure_scale)
        imap = self.W.dofmap.index_map
        rows = np.concatenate([bc.dof_indices()[0][: bc.dof_indices()[1]] for bc in bcs])
        self._fixed_rows = (rows + imap.local_range[0]).astype(PETSc.IntType)
        load.zeroRows(self._fixed_rows, diag=0.0)
        if self._load is not None:
            self._load.destroy()
        self._load = load

    def _monolithic(self, drained: bool) -> StepReport:
        self._prepare(drained)
        self._pack(self._X)
        if self.leakoff.into_matrix and self._J is not None:
            # C keeps only its nonzeros (_build_matrix_mean), so the leak blocks' sparsity
            # follows the damage, which changes between the staggered iterations: a Jacobian
            # converted into the previous matrix's pattern corrupted memory on 2 ranks
            # (double free in the KGD test); within one Newton solve C is fixed
            self._J.destroy()
            self._J = None
        if self._J is None:
            self._set_jacobian(drained)
        start = self._X.copy()
        its = linear = 0
        for line_search in LINE_SEARCHES:
            while True:  # again from the start if MUMPS only lacked workspace
                self._snes.getLineSearch().setType(line_search)
                start.copy(self._X)
                self._snes.solve(None, self._X)
                reason = self._snes.getConvergedReason()
                its += self._snes.getIterationNumber()
                linear += self._snes.getLinearSolveIterations()
                failed_linear = reason == PETSc.SNES.ConvergedReason.DIVERGED_LINEAR_SOLVE
                relaxation = larger_mumps_workspace(self._snes.getKSP()) if failed_linear \
                    else None
                if relaxation is None:
                    # a failed factorisation kept would fail the next line search's solves,
                    # and the cut-back step's, too
                    mumps_error = forget_failed_factorisation(self._snes.getKSP()) \
                        if failed_linear else None
                    break
                self.mumps_relaxation = relaxation  # kept for the rest of the run
                self._create_snes()
                start.copy(self._X)
                self._set_jacobian(drained)
            if reason > 0:
                break
        start.destroy()
        self._unpack(self._X)
        if reason < 0:
            linear_failure = ""
            if reason == PETSc.SNES.ConvergedReason.DIVERGED_LINEAR_SOLVE:
                ksp_reason = self._snes.getKSP().getConvergedReason()
                linear_failure = (", the linear solver failed: "
                                  f"{converged_reason(ksp_reason, PETSc.KSP.ConvergedReason)}")
                if mumps_error is not None:
                    linear_failure += f", MUMPS INFOG(1) = {mumps_error}"
            raise RuntimeError(f"the (u, p_m, p_f) Newton did not converge ("
                               f"{converged_reason(reason)}, residual "
                               f"{self._snes.getFunctionNorm():.3e}, line searches "
                               f"{', '.join(LINE_SEARCHES)}{linear_failure})")
        return StepReport(max(linear, its), its, its)

    # ------------------------------------------------------------- stepping
    def apply_load(self) -> StepReport:
        self._dt, self._t_old = 0.0, 0.0
        if self.gamma is None:
            self.update_fracture()
        return super().apply_load()

    def step(self, dt: float) -> StepReport:
        """One step; Γ_h is first extracted afresh from the last step's damage (rerouted, see
        :meth:`update_fracture`), here rather than when that step is accepted so that the
        step's record (its fracture volume, measured on Γ_h) is of the Γ_h it was solved on."""
        self._dt, self._t_old = dt, self.time
        self.update_fracture(reroute=True)
        self._within_step = True
        return super().step(dt)

    def commit_step(self) -> None:
        """After an accepted step: book the volumes, then rebuild Γ_h if the damage grew."""
        flow = self.flow
        self._unpack_state()
        volume = flow.volume()
        n = self.gamma.num_owned
        if self._dt == 0.0:
            self.initial_volume = fracture.global_sum(self.comm, volume)
            flow.previous_increment[:] = 0.0
        else:
            self.injected_volume += sum(w.injected(self._t_old, self.time) for w in self.wells)
            leak = self._leak()
            self.leaked_volume += fracture.global_sum(self.comm, leak)
            if self.leakoff.into_matrix:
                self._previous_leak = self._distributed_leak()
            flow.previous_increment[:n] = volume - flow.previous_volume[:n] + leak - \
                self._injected()
        flow.previous_volume[:n] = volume
        flow.previous_pressure.x.array[:] = flow.pressure.x.array
        self._within_step = False
        self.update_fracture()

    def _unpack_state(self):
        self._update_aperture()
        self._update_face_pressure()

    def snapshot(self):
        flow = self.flow
        return (super().snapshot(), self.gamma, self.gamma.positions.copy(), flow,
                flow.pressure.x.array.copy(),
                flow.previous_pressure.x.array.copy(), flow.previous_volume.copy(),
                flow.previous_increment.copy(), flow.arrival.copy(), self.rebuilds)

    def restore(self, snapshot) -> None:
        (base, gamma, positions, flow, pressure, previous, volume, increment, arrival,
         self.rebuilds) = snapshot
        super().restore(base)
        if not np.array_equal(positions, gamma.positions):  # Γ_h moved in the failed step
            gamma.move_vertices(positions)
        self.gamma, self.flow = gamma, flow  # (it may have been rebuilt)
        self._build_operators()
        # a new SNES and new vectors: an exception raised in a callback of the failed solve
        # leaves PETSc's read lock on the iterate's vector (seen after a Carter step failed:
        # "Vec locked for read-only access" in every cut-back that followed)
        self._create_snes()
        flow.pressure.x.array[:] = pressure
        flow.previous_pressure.x.array[:] = previous
        flow.previous_volume[:] = volume
        flow.previous_increment[:] = increment
        flow.arrival[:] = arrival
        self._update_face_pressure()

    def checkpoint_state(self) -> dict:
        """Collective: the rock's state (:meth:`Poroelasticity.checkpoint_state`), Γ_h (its
        graph, where its vertices are, and p_f, V^n, the BDF2 increments and the arrival
        times per graph vertex), the volumes booked so far (m²) and the leak of the last
        step into the matrix (coupled leak-off)."""
        out = super().checkpoint_state()
        gamma, flow = self.gamma, self.flow
        n = gamma.num_owned
        out["fracture"] = {
            "network": fracture.stored_network(gamma.network),
            "positions": gamma.positions.copy(),
            **{name: fracture.values_by_vertex(gamma, values) for name, values in (
                ("pressure", flow.pressure.x.array), ("previous_pressure",
                                                      flow.previous_pressure.x.array),
                ("previous_volume", flow.previous_volume[:n]),
                ("previous_increment", flow.previous_increment[:n]),
                ("arrival", flow.arrival))}}
        out.update(injected_volume=self.injected_volume, leaked_volume=self.leaked_volume,
                   initial_volume=self.initial_volume, rebuilds=self.rebuilds)
        if self.leakoff.into_matrix:
            leak = np.zeros(len(self.state.x.array))
            leak[: self._num_owned] = self._previous_leak
            out["previous_leak"] = self._gather_state(leak)
        return out

    def restore_checkpoint(self, stored: dict) -> None:
        """Set the state of :meth:`checkpoint_state`; Γ_h is rebuilt on the damage, which
        must be restored first."""
        super().restore_checkpoint(stored)
        saved = stored["fracture"]
        network = fracture.restored_network(saved["network"], self.damage.function_space)
        old_gamma, old_flow = self.gamma, self.flow
        self.gamma, self.flow = gamma, flow = self._lubrication(network, saved["positions"])
        self._discard(old_gamma, old_flow)
        self._smoothed, self._fronts = None, []
        self._build_operators()
        n = gamma.num_owned
        for name, target in (("pressure", flow.pressure.x.array),
                             ("previous_pressure", flow.previous_pressure.x.array),
                             ("arrival", flow.arrival)):
            target[:] = fracture.values_at_dofs(gamma, saved[name], f"fracture {name}")
        for name, target in (("previous_volume", flow.previous_volume),
                             ("previous_increment", flow.previous_increment)):
            target[:] = 0.0
            target[:n] = fracture.values_at_dofs(gamma, saved[name], f"fracture {name}")[:n]
        self.injected_volume, self.leaked_volume = (stored["injected_volume"],
                                                    stored["leaked_volume"])
        self.initial_volume, self.rebuilds = stored["initial_volume"], stored["rebuilds"]
        if self.leakoff.into_matrix:
            self._previous_leak = self._scattered_state(stored["previous_leak"],
                                                        "previous leak")[: self._num_owned]
        self._within_step = False
        self._update_aperture()
        self._update_face_pressure()
        self._create_snes()

    # ----------------------------------------------------------- diagnostics
    def fracture_volume(self) -> float:
        """Σ L_i w_i (m², per unit thickness): the fluid in Γ_h."""
        return fracture.global_sum(self.comm, self.flow.volume())

    def mass_balance_error(self) -> float:
        """(injected − stored − leaked − initial)/injected (0 before injection)."""
        if self.injected_volume == 0:
            return 0.0
        return (self.injected_volume + self.initial_volume - self.fracture_volume()
                - self.leaked_volume) / self.injected_volume

    def fracture_state(self) -> dict:
        """Γ_h with, at its vertices (every rank): p_f (absolute, Pa), the aperture w (m), the
        fluid volume V_i = L_i w̃_i a vertex holds (m² per unit thickness; with caps, a tip
        vertex's holds its cap's too: hfcoupled/fracture.py) and the arrival time t_0 (s),
        when the fracture reached it (Carter's leak-off clock; the initial cracks' from
        leakoff.initial_crack_age)."""
        out = self.gamma.geometry()
        _, pressure = self.gamma.gathered(self.flow.pressure.x.array)
        _, aperture = self.gamma.gathered(self.flow.aperture.x.array)
        _, volume = self.gamma.gathered(self.flow.volume())
        _, arrival = self.gamma.gathered(self.flow.arrival)
        out.update(fracture_pressure=(pressure + self.initial_pore_pressure).tolist(),
                   aperture=aperture.tolist(), fluid_volume=volume.tolist(),
                   arrival_time=arrival.tolist(), length=self.gamma.length)
        return out

    def well_values(self) -> list[tuple[float, float]]:
        """(p_f in Pa, w in m) at each well."""
        gamma, flow = self.gamma, self.flow
        out = []
        for dof in self._well_dofs(gamma):
            local = dof - gamma.global_offset
            mine = 0 <= local < gamma.num_owned
            value = ((flow.pressure.x.array[local] + self.initial_pore_pressure,
                      flow.aperture.x.array[local]) if mine else None)
            values = [v for v in self.comm.allgather(value) if v is not None]
            out.append(values[0])
        return out
