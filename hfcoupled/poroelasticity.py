"""Quasi-static Biot poroelasticity: displacement u (P2) and matrix pore pressure p_m (P1).

Small strain, plane strain, tension-positive stress::

    div σ = 0,     σ = σ_0 + C:ε(u) − α (p_m − p_0) I
    ∂ζ/∂t − div(κ ∇p_m) = 0,     ζ = α div u + (p_m − p_0)/M,     κ = k/μ

u is the displacement from the in-situ state (σ_0, p_0), which is in equilibrium by itself, so
an unloaded model stays at rest. Loads (tractions, a rigid plate) act from t = 0+.

Time discretisation: the fluid content ζ is differenced by backward Euler or by variable-step
BDF2 (second order; its first step is backward Euler). With coefficients a_0, a_1, a_2 of the
step, the mass equation becomes  ζ_n − θ div(κ∇p_n) = ζ*,  θ = Δt/a_0,
ζ* = −(a_1 ζ_{n−1} + a_2 ζ_{n−2})/a_0, and the loading at t = 0+ is the undrained (θ = 0)
limit. Multiplying it by −1 gives a symmetric saddle-point system; the Taylor–Hood pair P2–P1
is inf-sup stable, so the undrained limit shows no pressure oscillation.

Solvers: MUMPS LU (default), or GMRES preconditioned by a block-triangular fieldsplit whose
pressure block is the fixed-stress approximation of the Schur complement,
(1/M + α²/K_dr) M_p + θ K_p (Kim, Tchelepi & Juanes 2011; White, Castelletto & Tchelepi 2016),
with GAMG on both blocks and the rigid-body modes as the displacement near-nullspace.

Rigid plates (Mandel's problem) carry a given total force with a uniform unknown normal
displacement U. The step is linear in U, so it is solved twice on the same matrix — once with
U = 0 and the loads, once with U = 1 and nothing else — and combined so that the consistent
reaction force equals the applied force.

Heterogeneous stiffness: with a ``young_modulus_multiplier`` λ_E (a DG0 field, dimensionless),
Young's modulus is E(x) = E λ_E(x) and the whole drained stiffness C(x) = λ_E(x) C scales with
it (ν uniform). Everything derived from C follows cell by cell: the effective stress, the
damage split ψ± (its moduli), the in-situ strain ε_0 = C(x)⁻¹ σ'_0 = ε_0(E)/λ_E (so that the
uniform in-situ stress stays in equilibrium and an unloaded model at rest), the undrained
response (α, M uniform) and the drained bulk modulus of the fixed-stress preconditioner block.
Only the pressure scaling s = G uses the nominal E (it is a change of unknown, not physics).
"""

from __future__ import annotations

from dataclasses import dataclass

import basix.ufl
import numpy as np
import ufl
from mpi4py import MPI
from petsc4py import PETSc

from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc

from . import checkpoint
from .meshing import SIDE_TAGS, Domain


#: secant iterations of the critical-point line search (Poroelasticity._line_search)
CRITICAL_POINT_ITERATIONS = 6
#: solver.split_active_set: a cell whose tension/compression state switched this many times
#: within one solve stays in tension (taken as open); at most SPLIT_SOLVES Newton solves
SPLIT_SWITCHES = 3
SPLIT_SOLVES = 40


@dataclass(frozen=True)
class BiotRock:
    """Drained elastic and hydraulic properties (SI): E (Pa), ν, α, M (Pa), k (m²), μ (Pa s)."""

    young_modulus: float
    poisson_ratio: float
    biot_coefficient: float
    biot_modulus: float
    permeability: float
    viscosity: float

    @property
    def shear_modulus(self) -> float:
        return self.young_modulus / (2 * (1 + self.poisson_ratio))

    @property
    def lame_lambda(self) -> float:
        nu = self.poisson_ratio
        return self.young_modulus * nu / ((1 + nu) * (1 - 2 * nu))

    @property
    def plane_strain_bulk_modulus(self) -> float:
        """λ + G: the 2D drained bulk modulus used by the fixed-stress split (Pa)."""
        return self.lame_lambda + self.shear_modulus

    @property
    def mobility(self) -> float:
        return self.permeability / self.viscosity


@dataclass(frozen=True)
class SideCondition:
    """Boundary condition on one side of the rectangle (see docs/case-format.md)."""

    mechanical: str = "free"  # free | roller | fixed | traction | rigid_plate | displacement
    normal_stress: float = 0.0     # Pa, compression positive (traction)
    normal_stress_rate: float = 0.0  # Pa/s (traction): N(t) = normal_stress + rate · t
    displacement_rate: float = 0.0  # m/s, outward normal (displacement)
    shear_stress: float = 0.0      # Pa, along the counter-clockwise tangent (traction)
    force: float = 0.0             # N/m, compression positive (rigid_plate)
    hydraulic: str = "no_flow"     # no_flow | drained
    pressure: float = 0.0          # Pa, absolute (drained)


@dataclass
class StepReport:
    """What one solve did: linear iterations and solves summed over its Newton iterations."""

    linear_iterations: int
    solves: int
    newton_iterations: int = 1
    staggered_iterations: int = 0  # (u, p_m) ↔ d iterations (0: no damage)
    damage_iterations: int = 0     # damage SNES iterations, summed
    stopped: bool = False          # the staggered loop ended early (damage.stop_crack_length)
    frozen_cells: int = 0          # cells held in tension by solver.split_active_set

    def add(self, more: "StepReport") -> None:
        """Count another solve's iterations into this report."""
        self.linear_iterations += more.linear_iterations
        self.solves += more.solves
        self.newton_iterations += more.newton_iterations
        self.frozen_cells = max(self.frozen_cells, more.frozen_cells)


class Poroelasticity:
    """The Biot problem on a :class:`~hfcoupled.meshing.Domain`.

    ``state`` holds the current (u, (p_m − p_0)/s) on the mixed P2–P1 space; ``step`` advances
    it; :meth:`displacement` and :meth:`pore_pressure` give the fields in SI units.
    """

    def __init__(self, domain: Domain, rock: BiotRock, sides: dict[str, SideCondition],
                 initial_pore_pressure: float = 0.0, scheme: str = "bdf2",
                 linear_solver: str = "mumps", rtol: float = 1e-10, max_iterations: int = 500,
                 options_prefix: str = "biot_", insitu_stress=((0.0, 0.0), (0.0, 0.0)),
                 damage_model=None, damage=None, newton_rtol: float = 1e-9,
                 newton_max_iterations: int = 25, crack_pressure: float = 0.0,
                 crack_pressure_rate: float = 0.0, young_modulus_multiplier=None,
                 split_active_set: bool = False):
        self.domain, self.rock, self.sides = domain, rock, sides
        # E(x) = rock.young_modulus × λ_E(x): a DG0 fem.Function, or 1 (uniform rock)
        self.young_modulus_multiplier = young_modulus_multiplier
        self._stiffness = 1.0 if young_modulus_multiplier is None else young_modulus_multiplier
        # Total in-situ stress σ_0 (Pa, tension positive) and the damage it may feel: with no
        # damage the problem is linear and σ_0, in equilibrium by itself, drops out.
        self.insitu_stress = np.asarray(insitu_stress, dtype=float)
        self.damage_model, self.damage = damage_model, damage
        # the split's tension (1) / compression (0) state per cell, frozen within a Newton
        # solve (solver.split_active_set; P1 strains are constant on a cell)
        self.tension = None
        if split_active_set and damage_model is not None:
            if damage_model.split != "volumetric_deviatoric":
                raise ValueError("solver.split_active_set needs damage.split = "
                                 f"'volumetric_deviatoric', not {damage_model.split!r}")
            self.tension = fem.Function(fem.functionspace(domain.mesh, ("DG", 0)),
                                        name="tension")
            self.tension.x.array[:] = 1.0
        self.linear = damage_model is None
        self.newton_rtol, self.newton_max_iterations = newton_rtol, newton_max_iterations
        self.initial_pore_pressure = initial_pore_pressure
        self.scheme = scheme
        msh = domain.mesh
        self.comm = msh.comm
        cell = msh.basix_cell()
        P2 = basix.ufl.element("Lagrange", cell, 2, shape=(msh.geometry.dim,))
        P1 = basix.ufl.element("Lagrange", cell, 1)
        self.W = W = fem.functionspace(msh, basix.ufl.mixed_element([P2, P1]))
        self.V, self._u_dofs = _collapse(W.sub(0))
        self.Q, self._p_dofs = _collapse(W.sub(1))

        # The pressure unknown is (p_m − p_0)/s with s = G, and the mass equation is multiplied
        # by s, so that all blocks of the matrix scale like G (Pa): without it the pressure
        # rows are ~1e-19 of the displacement rows and Krylov solvers lose orthogonality.
        self.pressure_scale = rock.shear_modulus
        self.state = fem.Function(W, name="state")
        self._history = [fem.Function(W), fem.Function(W)]  # states n-1, n-2
        self._previous_dt: float | None = None
        self._steps_taken = 0
        self.time = 0.0  # s

        # Step coefficients: θ = Δt/a0 and history weights a1/a0, a2/a0.
        self.theta = fem.Constant(msh, 0.0)
        self.c1 = fem.Constant(msh, -1.0)
        self.c2 = fem.Constant(msh, 0.0)
        self.load_factor = fem.Constant(msh, 0.0)  # 0 before t = 0+, 1 after
        self.time_value = fem.Constant(msh, 0.0)   # t (s) in time-dependent loads
        # Uniform pressure on the faces of the damaged band (Pa): p(t) = p_0 + rate · t from 0+.
        self._crack_pressure_law = (crack_pressure, crack_pressure_rate)
        self.crack_pressure = fem.Constant(msh, 0.0)
        self.has_crack_pressure = damage is not None and (crack_pressure or crack_pressure_rate)

        self._build_forms()
        self._build_boundary_conditions()
        if self.tension is not None:  # tr(ε_0 + ε(u)) per cell, for update_tension
            space = self.tension.function_space
            self._trace = fem.Function(space)
            self._trace_expression = fem.Expression(
                ufl.tr(self.total_strain(ufl.split(self.state)[0])),
                space.element.interpolation_points)
        # of the iterative linear solvers (solver.rtol, solver.max_iterations)
        self.linear_rtol, self.linear_max_iterations = rtol, max_iterations
        self._ksp = self._create_solver(linear_solver, rtol, max_iterations, options_prefix)
        self._matrix_key = None
        self._A = self._P = None
        self._rhs = fem_petsc.create_vector(self.W)
        self._solution = fem_petsc.create_vector(self.W)
        self._state_copy = fem_petsc.create_vector(self.W)

    # ------------------------------------------------------------------ forms
    def _elastic_stress(self, eps):
        r = self.rock
        return self._stiffness * (2 * r.shear_modulus * eps
                                  + r.lame_lambda * ufl.tr(eps) * ufl.Identity(2))

    @property
    def young_modulus(self):
        """E(x) (Pa): a float, or a UFL expression (DG0) when heterogeneous."""
        return self.rock.young_modulus * self._stiffness

    def insitu_strain(self) -> np.ndarray:
        """ε_0 = C⁻¹ : (σ_0 + α p_0 I) for the nominal E, plane strain (the strain of the
        effective in-situ stress); :meth:`total_strain` divides it by λ_E cell by cell."""
        r = self.rock
        E, nu = r.young_modulus, r.poisson_ratio
        s = self.insitu_stress + r.biot_coefficient * self.initial_pore_pressure * np.eye(2)
        exx = ((1 - nu**2) * s[0, 0] - nu * (1 + nu) * s[1, 1]) / E
        eyy = ((1 - nu**2) * s[1, 1] - nu * (1 + nu) * s[0, 0]) / E
        exy = s[0, 1] * (1 + nu) / E
        return np.array([[exx, exy], [exy, eyy]])

    def total_strain(self, u):
        """ε_0 + ε(u): what the damage split sees."""
        return ufl.as_matrix(self.insitu_strain().tolist()) / self._stiffness + ufl.sym(
            ufl.grad(u))

    def stress_increment(self, u):
        """σ' − σ'_0: effective stress over its in-situ value (Pa).

        Undamaged: C : ε(u). Damaged: ∂/∂ε [g(d) ψ⁺ + ψ⁻] at the total strain, minus σ'_0, so that
        damage releases the in-situ stress it degrades (a crack must be opened against S_h).
        """
        if self.linear:
            return self._elastic_stress(ufl.sym(ufl.grad(u)))
        from .damage import strain_energy_split

        m, r = self.damage_model, self.rock
        eps = ufl.variable(self.total_strain(u))
        if self.tension is not None:
            positive, negative = self._frozen_split_energy(eps)
        else:
            positive, negative = strain_energy_split(eps, self.young_modulus, r.poisson_ratio,
                                                     m.split, m.compression_factor)
        stress = ufl.diff(m.degradation(self.damage) * positive + negative, eps)
        s0 = self.insitu_stress + r.biot_coefficient * self.initial_pore_pressure * np.eye(2)
        return stress - ufl.as_matrix(s0.tolist())

    def _frozen_split_energy(self, eps):
        """(ψ⁺, ψ⁻) of the volumetric-deviatoric split (J/m³) with ⟨tr ε⟩₊² = χ tr² ε and
        ⟨tr ε⟩₋² = (1 − χ) tr² ε for the cell state χ = :attr:`tension`: the split's energy
        while χ = H(tr ε), quadratic in ε for a fixed χ. Damage is driven by this ψ⁺ too, so
        that a cell held in tension while compressed has ψ⁺ >= 0 (the split's own ψ⁺ there,
        −γ* K/2 tr² + G |dev ε|², is negative and makes d's energy concave)."""
        m, nu = self.damage_model, self.rock.poisson_ratio
        bulk = self.young_modulus / (3 * (1 - 2 * nu))
        shear = self.young_modulus / (2 * (1 + nu))
        chi, gamma = self.tension, m.compression_factor
        tr = ufl.tr(eps)
        deviatoric = shear * (ufl.inner(eps, eps) - tr**2 / 3)
        return (bulk / 2 * (chi - gamma * (1 - chi)) * tr**2 + deviatoric,
                (1 + gamma) * bulk / 2 * (1 - chi) * tr**2)

    def update_tension(self, switches: np.ndarray) -> int:
        """Set χ = 1 where tr(ε_0 + ε(u)) >= 0, else 0, except on cells that have switched
        :data:`SPLIT_SWITCHES` times (``switches``, counted per solve), which stay in tension.
        Returns the number of cells (global) that switched."""
        self._trace.interpolate(self._trace_expression)
        state = np.where(self._trace.x.array >= 0.0, 1.0, 0.0)
        state[switches >= SPLIT_SWITCHES] = 1.0
        switched = state != self.tension.x.array
        switches[switched] += 1
        self.tension.x.array[:] = state
        owned = self.tension.function_space.dofmap.index_map.size_local
        return self.comm.allreduce(int(switched[:owned].sum()), op=MPI.SUM)

    def _solve(self, drained: bool) -> StepReport:
        """A Newton solve; with :attr:`tension` (solver.split_active_set), Newton solves with
        the split's cell states frozen, each state then updated from the solution, until no
        cell switches (at most :data:`SPLIT_SOLVES` solves)."""
        if self.tension is None:
            return self._newton(drained)
        report = StepReport(0, 0, 0)
        switches = np.zeros_like(self.tension.x.array)
        for _ in range(SPLIT_SOLVES):
            report.add(self._newton(drained))
            if self.update_tension(switches) == 0:
                owned = self.tension.function_space.dofmap.index_map.size_local
                report.frozen_cells = self.comm.allreduce(
                    int((switches[:owned] >= SPLIT_SWITCHES).sum()), op=MPI.SUM)
                return report
        raise RuntimeError(f"the split's tension/compression cell states did not settle in "
                           f"{SPLIT_SOLVES} Newton solves")

    def driving_energy(self):
        """⟨ψ⁺⟩₊ at the total strain (J/m³): the energy damage releases.

        The volumetric-deviatoric split's ψ⁺ = K/2 (⟨tr ε⟩₊² − γ* ⟨tr ε⟩₋²) + G |dev ε|² is
        negative under a volumetric compression that outweighs the shear (γ* > 0), and then
        g(d) ψ⁺ is concave in d: a damage solve on a band the fluid's suction compresses
        failed so (50 Newton iterations). Where ψ⁺ < 0 its derivative would lower d, which
        irreversibility forbids anyway; its positive part keeps d's energy convex."""
        from .damage import strain_energy_split

        m, r = self.damage_model, self.rock
        u, _ = ufl.split(self.state)
        if self.tension is not None:
            positive = self._frozen_split_energy(self.total_strain(u))[0]
        else:
            positive, _ = strain_energy_split(self.total_strain(u), self.young_modulus,
                                              r.poisson_ratio, m.split, m.compression_factor)
        return ufl.max_value(positive, 0.0)

    def crack_pressure_work(self):
        """p u·∇d (J/m³), whose integral is minus the work of the crack pressure on the opening.

        The crack opening volume of a damage band is V = −∫ u·∇d dx (Bourdin, Chukwudozie &
        Yoshioka 2012), so the potential of a pressure p on its faces is −p V; its variation
        in u is the load on the faces, in d the pressure's push on the crack to grow.
        """
        u, _ = ufl.split(self.state)
        return self.crack_pressure * ufl.inner(u, ufl.grad(self.damage))

    @property
    def crack_pressure_value(self) -> float:
        """The crack pressure now (Pa)."""
        return float(self.crack_pressure.value)

    def fluid_content(self, u, p):
        """ζ = α div u + (p_m − p_0)/M (dimensionless), with p the excess pressure (Pa)."""
        return self.rock.biot_coefficient * ufl.div(u) + p / self.rock.biot_modulus

    def _fluid_content_of(self, state):
        u, p_scaled = ufl.split(state)
        return self.fluid_content(u, self.pressure_scale * p_scaled)

    def _build_forms(self):
        r = self.rock
        alpha, M = r.biot_coefficient, r.biot_modulus
        u, p_scaled = ufl.split(self.state)
        v, q_scaled = ufl.TestFunctions(self.W)
        p, q = self.pressure_scale * p_scaled, self.pressure_scale * q_scaled
        ds = ufl.Measure("ds", domain=self.domain.mesh, subdomain_data=self.domain.facet_tags)
        dx = ufl.dx
        kappa = r.mobility
        self._ds = ds

        zeta_star = -(self.c1 * self._fluid_content_of(self._history[0])
                      + self.c2 * self._fluid_content_of(self._history[1]))
        mechanical = ufl.inner(self.stress_increment(u), ufl.sym(ufl.grad(v))) * dx
        residual = mechanical + (-alpha * p * ufl.div(v) - self.fluid_content(u, p) * q
                                 - self.theta * kappa * ufl.inner(ufl.grad(p), ufl.grad(q))
                                 + zeta_star * q) * dx
        for side, cond in self.sides.items():
            if cond.mechanical == "traction":
                residual -= ufl.inner(self._traction(side), v) * ds(SIDE_TAGS[side])
        if self.has_crack_pressure:  # δ/δu of crack_pressure_work
            residual += self.crack_pressure * ufl.inner(v, ufl.grad(self.damage)) * dx
        trial = ufl.TrialFunction(self.W)
        self.residual = fem.form(residual)
        self.jacobian = fem.form(ufl.derivative(residual, self.state, trial))

        # The fixed-stress preconditioner: displacement block plus an SPD pressure block.
        K_fs = r.plane_strain_bulk_modulus * self._stiffness  # per cell when E varies
        _, p_trial = ufl.split(trial)
        p_trial = self.pressure_scale * p_trial
        a_pre = ufl.derivative(mechanical, self.state, trial) + (
            (1 / M + alpha**2 / K_fs) * p_trial * q
            + self.theta * kappa * ufl.inner(ufl.grad(p_trial), ufl.grad(q))) * dx
        self.a_pre = fem.form(a_pre)

    def _traction(self, side):
        """Applied traction increment on a side (Pa): −N n + S t, ramped by load_factor."""
        cond = self.sides[side]
        n = self.domain.outward_normal(side)
        tangent = np.array([-n[1], n[0]])
        t = -cond.normal_stress * n + cond.shear_stress * tangent
        rate = -cond.normal_stress_rate * n
        return (self.load_factor * ufl.as_vector([float(t[0]), float(t[1])])
                + self.time_value * ufl.as_vector([float(rate[0]), float(rate[1])]))

    # ---------------------------------------------------- boundary conditions
    def _build_boundary_conditions(self):
        self.plate_side = None
        for side, cond in self.sides.items():
            if cond.mechanical == "rigid_plate":
                self.plate_side = side
                self._plate_axis = 0 if side in ("left", "right") else 1
                self._plate_sign = self.domain.outward_normal(side)[self._plate_axis]
        self.plate_value = fem.Constant(self.domain.mesh, 0.0)
        self._imposed = {side: fem.Constant(self.domain.mesh, 0.0) for side, c in
                         self.sides.items() if c.mechanical == "displacement"}
        self._mechanical_bcs, self._pressure_bcs = self._boundary_conditions(unit=False)
        self._build_reactions()
        if self.plate_side is not None:
            # The unit plate response: plate normal displacement 1, every other value 0.
            self._unit_bcs = self._boundary_conditions(unit=True)

    def _boundary_conditions(self, unit: bool):
        """Dirichlet conditions of the sides; ``unit``: the plate at 1 and all others at 0."""
        msh, tags = self.domain.mesh, self.domain.facet_tags
        fdim = msh.topology.dim - 1
        mechanical, pressure = [], []
        for side, cond in self.sides.items():
            facets = tags.find(SIDE_TAGS[side])
            normal_axis = 0 if side in ("left", "right") else 1
            if cond.mechanical == "fixed":
                dofs = fem.locate_dofs_topological((self.W.sub(0), self.V), fdim, facets)
                mechanical.append(fem.dirichletbc(fem.Function(self.V), dofs, self.W.sub(0)))
            elif cond.mechanical in ("roller", "rigid_plate", "displacement"):
                sub = self.W.sub(0).sub(normal_axis)
                dofs = fem.locate_dofs_topological(sub, fdim, facets)
                if cond.mechanical == "roller" or (unit and cond.mechanical == "displacement"):
                    value = PETSc.ScalarType(0)
                elif cond.mechanical == "displacement":
                    value = self._imposed[side]
                else:
                    value = fem.Constant(msh, 1.0) if unit else self.plate_value
                mechanical.append(fem.dirichletbc(value, dofs, sub))
            if cond.hydraulic == "drained":
                dofs = fem.locate_dofs_topological((self.W.sub(1), self.Q), fdim, facets)
                value = fem.Function(self.Q)
                if not unit:
                    value.x.array[:] = ((cond.pressure - self.initial_pore_pressure)
                                        / self.pressure_scale)
                pressure.append(fem.dirichletbc(value, dofs, self.W.sub(1)))
        return mechanical, pressure

    def _build_reactions(self):
        """Consistent reactions of the sides whose normal displacement is imposed.

        The reaction on a side is the momentum residual tested with v = n on that side (and 0
        elsewhere): exact for the discrete solution, unlike an integral of σ·n.
        """
        fdim = self.domain.mesh.topology.dim - 1
        u, p_scaled = ufl.split(self.state)
        p = self.pressure_scale * p_scaled
        self._reaction_forms = {}
        for side, cond in self.sides.items():
            if cond.mechanical not in ("rigid_plate", "displacement"):
                continue
            axis = 0 if side in ("left", "right") else 1
            facets = self.domain.facet_tags.find(SIDE_TAGS[side])
            Vc, _ = _collapse(self.V.sub(axis))
            v = fem.Function(self.V)
            dofs = fem.locate_dofs_topological((self.V.sub(axis), Vc), fdim, facets)[0]
            v.x.array[dofs] = self.domain.outward_normal(side)[axis]
            internal = (ufl.inner(self.stress_increment(u), ufl.sym(ufl.grad(v)))
                        - self.rock.biot_coefficient * p * ufl.div(v)) * ufl.dx
            applied = [ufl.inner(self._traction(s), v) * self._ds(SIDE_TAGS[s])
                       for s, c in self.sides.items() if c.mechanical == "traction"]
            self._reaction_forms[side] = (
                fem.form(internal), fem.form(sum(applied[1:], applied[0])) if applied else None)
            if side == self.plate_side:
                self._unit_response = fem.Function(self.W)
                self._tangent_force_form = fem.form(
                    ufl.derivative(internal, self.state, self._unit_response))

    def normal_force(self, side: str) -> float:
        """Compressive normal force (N/m) the rock exerts on a plate or displaced side."""
        internal, applied = self._reaction_forms[side]
        local = fem.assemble_scalar(internal)
        if applied is not None:
            local -= fem.assemble_scalar(applied)
        return -self.comm.allreduce(local, op=MPI.SUM)

    def plate_force(self) -> float:
        """Compressive normal force carried by the rigid plate (N/m)."""
        return self.normal_force(self.plate_side)

    def _plate_force_tangent(self) -> float:
        """d(plate force)/dU for the unit plate response held in ``_unit_response``."""
        return -self.comm.allreduce(fem.assemble_scalar(self._tangent_force_form), op=MPI.SUM)

    @property
    def plate_displacement(self) -> float:
        """Normal displacement of the rigid plate along its outward normal (m)."""
        return self._plate_sign * float(self.plate_value.value)

    # ----------------------------------------------------------------- solver
    def _create_solver(self, kind, rtol, max_iterations, prefix):
        ksp = PETSc.KSP().create(self.comm)
        ksp.setOptionsPrefix(prefix)
        opts = PETSc.Options()
        if kind == "mumps":
            opts[f"{prefix}ksp_type"] = "preonly"
            opts[f"{prefix}pc_type"] = "lu"
            opts[f"{prefix}pc_factor_mat_solver_type"] = "mumps"
        elif kind == "fieldsplit":
            opts[f"{prefix}ksp_type"] = "gmres"
            opts[f"{prefix}ksp_gmres_restart"] = 200
            opts[f"{prefix}ksp_pc_side"] = "right"  # the tolerance then bounds the true residual
            opts[f"{prefix}ksp_rtol"] = rtol
            opts[f"{prefix}ksp_atol"] = 0.0
            opts[f"{prefix}ksp_max_it"] = max_iterations
            opts[f"{prefix}ksp_error_if_not_converged"] = True
            opts[f"{prefix}pc_type"] = "fieldsplit"
            opts[f"{prefix}pc_fieldsplit_type"] = "schur"
            opts[f"{prefix}pc_fieldsplit_schur_fact_type"] = "upper"
            opts[f"{prefix}pc_fieldsplit_schur_precondition"] = "a11"
            for field in ("u", "p"):
                opts[f"{prefix}fieldsplit_{field}_ksp_type"] = "preonly"
                opts[f"{prefix}fieldsplit_{field}_pc_type"] = "gamg"
            opts[f"{prefix}fieldsplit_u_pc_gamg_threshold"] = 0.01
        else:
            raise ValueError(f"solver.linear = {kind!r}: allowed mumps, fieldsplit")
        self._linear_solver = kind
        ksp.setFromOptions()
        return ksp

    def _setup_fieldsplit(self):
        pc = self._ksp.getPC()
        start = self.W.dofmap.index_map.local_range[0]
        is_u = self._index_set(self._u_dofs, start)
        is_p = self._index_set(self._p_dofs, start)
        is_u.compose("nearnullspace", self._rigid_body_modes(is_u, start))
        pc.setFieldSplitIS(("u", is_u), ("p", is_p))
        self._index_sets = (is_u, is_p)

    def _index_set(self, dofs, start: int) -> PETSc.IS:
        """The owned ones of the local W dofs ``dofs`` as global rows of a vector whose owned
        block of this rank starts at row ``start`` with the owned W dofs in local order."""
        owned = np.sort(dofs[dofs < self.W.dofmap.index_map.size_local])
        return PETSc.IS().createGeneral((owned + start).astype(PETSc.IntType), comm=self.comm)

    def _rigid_body_modes(self, is_u, start: int) -> PETSc.NullSpace:
        """Translations and the in-plane rotation, on the displacement rows of ``is_u`` (an
        :meth:`_index_set` with the same ``start``)."""
        n_local = self.W.dofmap.index_map.size_local
        coords = np.zeros((n_local, 2))
        component = np.full(n_local, -1)
        for c in range(2):
            Vc, dofs = _collapse(self.W.sub(0).sub(c))
            xc = Vc.tabulate_dof_coordinates()[:, :2]
            mask = dofs < n_local
            coords[dofs[mask]] = xc[mask]
            component[dofs[mask]] = c
        rows = is_u.getIndices() - start
        x, comp = coords[rows], component[rows]
        modes = [np.where(comp == 0, 1.0, 0.0), np.where(comp == 1, 1.0, 0.0),
                 np.where(comp == 0, -x[:, 1], x[:, 0])]
        vectors = []
        for values in modes:
            vec = PETSc.Vec().createMPI((rows.size, PETSc.DECIDE), comm=self.comm)
            vec.setArray(values)
            for other in vectors:  # modified Gram–Schmidt
                vec.axpy(-vec.dot(other), other)
            vec.scale(1 / vec.norm())
            vectors.append(vec)
        return PETSc.NullSpace().create(vectors=vectors, comm=self.comm)

    def _bcs(self, drained: bool, unit: bool = False):
        mechanical, pressure = self._unit_bcs if unit else (self._mechanical_bcs,
                                                            self._pressure_bcs)
        return mechanical + (pressure if drained else [])

    def _assemble_jacobian(self, drained: bool):
        """The Jacobian; for linear problems only when Δt or the boundary conditions change."""
        key = (float(self.theta.value), drained)
        if self.linear and key == self._matrix_key:
            return
        bcs = self._bcs(drained)
        if self._A is None:
            self._A = fem_petsc.create_matrix(self.jacobian)
            if self._linear_solver == "fieldsplit":
                self._P = fem_petsc.create_matrix(self.a_pre)
        self._A.zeroEntries()
        fem_petsc.assemble_matrix(self._A, self.jacobian, bcs=bcs)
        self._A.assemble()
        if self._linear_solver == "fieldsplit":
            self._P.zeroEntries()
            fem_petsc.assemble_matrix(self._P, self.a_pre, bcs=bcs)
            self._P.assemble()
            self._ksp.setOperators(self._A, self._P)
            if self._matrix_key is None:
                self._setup_fieldsplit()
        else:
            self._ksp.setOperators(self._A)
        self._matrix_key = key

    def _linear_solve(self, rhs) -> int:
        """Solve J x = rhs into ``_solution``; returns the Krylov iterations (1 for LU)."""
        self._ksp.solve(rhs, self._solution)
        reason = self._ksp.getConvergedReason()
        if reason < 0:
            from .damage import forget_failed_factorisation

            if forget_failed_factorisation(self._ksp) is not None:
                self._matrix_key = None  # set the operators again at the next assembly
            raise RuntimeError(f"linear solver diverged (PETSc reason {reason})")
        return max(1, self._ksp.getIterationNumber())

    @property
    def _num_owned(self) -> int:
        return self.W.dofmap.index_map.size_local * self.W.dofmap.index_map_bs

    def _state_vector(self, function=None):
        """A PETSc copy of the state (or of ``function``, a state of the same space): numpy
        writes to state.x never reach a PETSc Vec unseen."""
        vec = self._state_copy
        vec.array_w[:] = (self.state if function is None else function).x.array[
            : self._num_owned]
        vec.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        return vec

    def _newton(self, drained: bool) -> StepReport:
        """Newton's method on the step residual, with the rigid-plate force as a constraint.

        Each iteration solves J δ = R(w) (Dirichlet rows carry w − g) and sets w ← w − δ; with
        a rigid plate it also solves J Δ = lifting of a unit plate displacement and adds the
        plate increment ΔU Δ that makes the linearised plate force equal the applied one.
        Linear problems (no damage) are solved by one iteration.
        """
        owned = self._num_owned
        bcs = self._bcs(drained)
        floor = self._residual_floor()
        iterations, solves, first, norm = 0, 0, None, 0.0
        for newton in range(1, self.newton_max_iterations + 2):
            self._assemble_jacobian(drained)
            norm = self._assemble_residual(bcs)
            first = norm if first is None else first
            if newton > 1 and norm <= max(self.newton_rtol * first, floor):
                return StepReport(iterations, solves, newton - 1)
            if newton > self.newton_max_iterations:
                break
            iterations += self._linear_solve(self._rhs)
            solves += 1
            update = self._solution.norm()
            if self.linear or self.plate_side is not None:
                self.state.x.array[:owned] -= self._solution.array_r[:owned]
                self.state.x.scatter_forward()
            else:
                self._line_search(bcs, norm)
            if self.plate_side is not None:
                iterations += self._plate_correction(drained)
                solves += 1
            # Converged when the residual has dropped by newton_rtol, or when the update is
            # at round-off of the state (the residual of an already converged state is noise).
            if self.linear or update <= 1e-12 * max(self._state_vector().norm(), 1e-300):
                return StepReport(iterations, solves, newton)
        raise RuntimeError(f"Newton did not converge in {self.newton_max_iterations} "
                           f"iterations (residual {norm:.3e}, first {first:.3e})")

    def _residual_floor(self) -> float:
        """The residual norm below which Newton stops whatever its first residual: 1e-12 of
        the nodal forces of the effective in-situ stress σ'_0 (0 without damage or σ'_0).

        With heterogeneous E the in-situ strain ε_0/λ_E and the stiffness λ_E C cancel in
        every cell only up to round-off, so a step without load starts from a residual of
        ~1e-16 of those forces that no Newton iteration can reduce by newton_rtol.
        """
        if not hasattr(self, "_floor"):
            self._floor = 0.0
            r = self.rock
            s0 = self.insitu_stress + r.biot_coefficient * self.initial_pore_pressure * np.eye(2)
            if not self.linear and np.any(s0):
                v, _ = ufl.TestFunctions(self.W)
                forces = fem_petsc.assemble_vector(fem.form(
                    ufl.inner(ufl.as_matrix(s0.tolist()), ufl.sym(ufl.grad(v))) * ufl.dx))
                forces.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
                self._floor = 1e-12 * forces.norm()
                forces.destroy()
        return self._floor

    def _assemble_residual(self, bcs) -> float:
        """R(w) into ``_rhs`` (Dirichlet rows: w − g); returns its norm."""
        b = self._rhs
        with b.localForm() as local:
            local.set(0.0)
        fem_petsc.assemble_vector(b, self.residual)
        state = self._state_vector()
        fem_petsc.apply_lifting(b, [self.jacobian], bcs=[bcs], x0=[state], alpha=-1.0)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        fem_petsc.set_bc(b, bcs, state, -1.0)
        return b.norm()

    def _line_search(self, bcs, norm: float, halvings: int = 8) -> None:
        """w ← w − λ δ at the critical point of the energy along the Newton direction (secant
        on φ'(λ) = R(w − λδ)·δ, as PETSc's ``cp`` line search); if that fails, λ halved until
        ‖R‖ decreases, and if none decreases it, the λ with the smallest ‖R‖ (the last, tiny
        λ would stall Newton).

        Where damage has broken whole cells (a crack with d = 1 across cells, a bar at its
        break), their nodes are held only where the band is in compression: full Newton steps
        flip cells between tension and compression, and a search on ‖R‖ stalls (the notched
        bar at h/ℓ = 1/8 did, after 8 cut-backs) while the energy along the direction still
        has a clear minimum, which the secant finds.
        """
        owned = self._num_owned
        start = self.state.x.array[:owned].copy()
        step = self._solution.array_r[:owned].copy()

        def slope(lam):
            self.state.x.array[:owned] = start - lam * step
            self.state.x.scatter_forward()
            residual = self._assemble_residual(bcs)
            return self.comm.allreduce(float(self._rhs.array_r[:owned] @ step),
                                       op=MPI.SUM), residual

        lam0, (g0, _) = 0.0, slope(0.0)
        first = g0
        lam1, (g1, residual) = 1.0, slope(1.0)
        for _ in range(CRITICAL_POINT_ITERATIONS):
            if not np.isfinite(g1) or g1 == g0 or abs(g1) <= 1e-3 * abs(first):
                break
            lam0, lam1 = lam1, max(min(lam1 - g1 * (lam1 - lam0) / (g1 - g0), 2.0), 1e-4)
            g0, (g1, residual) = g1, slope(lam1)
        # a descent direction (φ'(0) > 0) and a critical point found: the energy decreased,
        # even where the residual norm did not (kinks)
        if first > 0 and np.isfinite(residual) and (
                abs(g1) <= 1e-3 * abs(first) or residual < (1 - 1e-4 * lam1) * norm):
            return
        lam, best = 1.0, (np.inf, 1.0)
        for _ in range(halvings):
            self.state.x.array[:owned] = start - lam * step
            self.state.x.scatter_forward()
            residual = self._assemble_residual(bcs)
            if residual < (1 - 1e-4 * lam) * norm:
                return
            best = min(best, (residual, lam))
            lam /= 2
        self.state.x.array[:owned] = start - best[1] * step
        self.state.x.scatter_forward()

    def _plate_correction(self, drained: bool) -> int:
        owned = self._num_owned
        unit_bcs = self._bcs(drained, unit=True)
        b = self._rhs
        with b.localForm() as local:
            local.set(0.0)
        fem_petsc.apply_lifting(b, [self.jacobian], bcs=[unit_bcs])
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        fem_petsc.set_bc(b, unit_bcs)
        iterations = self._linear_solve(b)
        self._unit_response.x.array[:owned] = self._solution.array_r[:owned]
        self._unit_response.x.scatter_forward()
        target = self.load_factor.value * self.sides[self.plate_side].force
        increment = (target - self.plate_force()) / self._plate_force_tangent()
        self.state.x.array[:] += increment * self._unit_response.x.array
        self.plate_value.value = float(self.plate_value.value) + increment
        return iterations

    # -------------------------------------------------------------- stepping
    def apply_load(self) -> StepReport:
        """The loading at t = 0+: undrained (θ = 0), from the in-situ state."""
        self.theta.value = 0.0
        self.c1.value, self.c2.value = -1.0, 0.0
        self._history[0].x.array[:] = self.state.x.array
        self._history[1].x.array[:] = self.state.x.array
        self.load_factor.value = 1.0
        self.time = 0.0
        self._set_time_dependent_loads()
        report = self._solve(drained=False)
        self._steps_taken = 0
        self._previous_dt = None
        return report

    def _set_time_dependent_loads(self):
        """Imposed displacements, traction ramps and the crack pressure at ``self.time``."""
        self.time_value.value = self.time
        initial, rate = self._crack_pressure_law
        self.crack_pressure.value = float(self.load_factor.value) * (initial + rate * self.time)
        for side, value in self._imposed.items():
            axis = 0 if side in ("left", "right") else 1
            sign = self.domain.outward_normal(side)[axis]
            value.value = sign * self.sides[side].displacement_rate * self.time

    def step(self, dt: float) -> StepReport:
        """Advance by Δt (s)."""
        self._begin_step(dt)
        report = self._solve(drained=True)
        self._previous_dt = dt
        self._steps_taken += 1
        return report

    def _begin_step(self, dt: float) -> None:
        """The step's coefficients, history and loads at t + Δt (before its solve)."""
        if self.scheme == "bdf2" and self._previous_dt is not None:
            w = dt / self._previous_dt
            a0, a1, a2 = (1 + 2 * w) / (1 + w), -(1 + w), w * w / (1 + w)
        else:
            a0, a1, a2 = 1.0, -1.0, 0.0
        self.theta.value = dt / a0
        self.c1.value, self.c2.value = a1 / a0, a2 / a0
        self._history[1].x.array[:] = self._history[0].x.array
        self._history[0].x.array[:] = self.state.x.array
        self.time += dt
        self._set_time_dependent_loads()

    def damage_load_energy(self):
        """The density (J/m³, UFL) of the potential of loads that depend on d, for the damage
        problem: the crack pressure's, or None."""
        return self.crack_pressure_work() if self.has_crack_pressure else None

    def update_fracture(self) -> bool:
        """Rebuild the fracture geometry from the damage; True if it changed (the step is
        then solved again). The rock alone has none."""
        return False

    def commit_step(self) -> None:
        """Called once a step (or the t = 0+ load) is accepted: nothing to do for the rock
        alone (:class:`hfcoupled.coupling.HydraulicFracture` books its volumes here)."""

    def resolve(self) -> StepReport:
        """Solve the current step again (same Δt and history), after the damage changed."""
        return self._solve(drained=self._matrix_key[1] if self._matrix_key else True)

    def snapshot(self):
        """Everything :meth:`step` changes, to :meth:`restore` after a failed step."""
        return ([f.x.array.copy() for f in (self.state, *self._history)], self._previous_dt,
                self._steps_taken, float(self.plate_value.value), self.time)

    def restore(self, snapshot) -> None:
        arrays, self._previous_dt, self._steps_taken, plate, self.time = snapshot
        self._set_time_dependent_loads()
        for f, values in zip((self.state, *self._history), arrays):
            f.x.array[:] = values
        self.plate_value.value = plate

    def checkpoint_state(self) -> dict:
        """Collective: the accepted state for a restart (:mod:`hfcoupled.checkpoint`; fields
        gathered on rank 0): (u, p_m) now and at the two previous steps, the time (s), the
        last Δt (s), the steps taken, the plate's displacement (m) and the split's cell
        states (solver.split_active_set)."""
        out = {"time": self.time, "previous_dt": self._previous_dt,
               "steps_taken": self._steps_taken, "plate": float(self.plate_value.value)}
        for name, function in zip(("state", "history_1", "history_2"),
                                  (self.state, *self._history)):
            out[name] = self._gather_state(function.x.array)
        if self.tension is not None:
            out["tension"] = checkpoint.gather_nodal(self.tension.function_space,
                                                     self.tension.x.array)
        return out

    def restore_checkpoint(self, stored: dict) -> None:
        """Set the state written by :meth:`checkpoint_state` (from any number of ranks)."""
        for name, function in zip(("state", "history_1", "history_2"),
                                  (self.state, *self._history)):
            function.x.array[:] = self._scattered_state(stored[name], name)
        self.time, self._previous_dt = stored["time"], stored["previous_dt"]
        self._steps_taken = stored["steps_taken"]
        self.plate_value.value = stored["plate"]
        self.load_factor.value = 1.0
        self._set_time_dependent_loads()
        if self.tension is not None:
            if "tension" not in stored:
                raise checkpoint.CheckpointError(
                    "the checkpoint has no split cell states: it was written without "
                    "solver.split_active_set")
            self.tension.x.array[:] = checkpoint.scatter_nodal(
                self.tension.function_space, stored["tension"], "tension")

    def _gather_state(self, values: np.ndarray) -> dict:
        """A state-space array as (u, p_m) by node (:func:`checkpoint.gather_nodal`)."""
        return {"u": checkpoint.gather_nodal(self.V, values[self._u_dofs]),
                "p": checkpoint.gather_nodal(self.Q, values[self._p_dofs])}

    def _scattered_state(self, stored: dict, name: str) -> np.ndarray:
        """The local state-space array of :meth:`_gather_state`'s ``stored``."""
        values = np.zeros(len(self.state.x.array))
        values[self._u_dofs] = checkpoint.scatter_nodal(self.V, stored["u"], f"{name}: u")
        values[self._p_dofs] = checkpoint.scatter_nodal(self.Q, stored["p"], f"{name}: p_m")
        return values

    # ---------------------------------------------------------------- output
    def displacement(self) -> fem.Function:
        u = fem.Function(self.V, name="u")
        u.x.array[:] = self.state.x.array[self._u_dofs]
        return u

    def pore_pressure(self) -> fem.Function:
        """Absolute matrix pore pressure p_m (Pa) as a P1 function."""
        p = fem.Function(self.Q, name="p_m")
        p.x.array[:] = (self.state.x.array[self._p_dofs] * self.pressure_scale
                        + self.initial_pore_pressure)
        return p

    @property
    def num_dofs(self) -> int:
        imap = self.W.dofmap.index_map
        return imap.size_global * self.W.dofmap.index_map_bs


def _collapse(space):
    collapsed, dofs = space.collapse()
    return collapsed, np.concatenate([np.asarray(d) for d in dofs]) if isinstance(
        dofs, (list, tuple)) else np.asarray(dofs)
