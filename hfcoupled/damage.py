"""Gradient (phase-field) damage: the field d ∈ [0, 1] from which fractures nucleate and grow.

Energy (Bourdin, Francfort & Marigo 2000; Pham, Amor, Marigo & Maurini 2011)::

    Π(u, d) = ∫ g(d) ψ⁺(ε) + ψ⁻(ε) dx + (G_c / c_w) ∫ (w(d)/ℓ + ℓ |∇d|²) dx,
    g(d) = (1 − d)² + k_res,

- AT1: w(d) = d, c_w = 8/3 — an elastic stage up to the strength σ_c = sqrt(3 G_c E' / (8 ℓ))
  (Tanné et al. 2018), so a tensile strength T and a toughness K_IC = sqrt(G_c E') are both
  honoured by choosing ℓ = 3 G_c E' / (8 T²);
- AT2: w(d) = d², c_w = 2 — damage from the first load; peak σ = (3√3/16) sqrt(E' G_c / ℓ).

E' = E/(1 − ν²) is the plane-strain modulus: a 2D bar in uniaxial tension stores
ψ = σ²/(2E'), so the 1D formulas hold with E'.

ε is the *total* strain, the in-situ strain ε_0 (from the effective in-situ stress, compressive)
plus the strain of the displacement, so that in-situ compression keeps cracks closed and must be
overcome by the fluid pressure before a crack opens. The split of ψ into a part that damage
degrades (ψ⁺) and one it does not (ψ⁻):

- ``volumetric_deviatoric`` (default; Amor, Marigo & Maurini 2009), with the star-convex
  correction of De Lorenzis & Maurini (2022): ψ⁺ = K/2 (⟨tr ε⟩₊² − γ* ⟨tr ε⟩₋²) + G |dev ε|²,
  ψ⁻ = (1 + γ*) K/2 ⟨tr ε⟩₋². Plain Amor (γ* = 0) damages a rock under uniaxial compression
  at about 1.1 T; γ* is chosen so that damage starts under uniaxial compression at
  ``compressive_strength`` (default 10 T, typical of rock), see :func:`compression_factor`.
- ``spectral`` (Miehe, Hofacker & Welschinger 2010): ψ⁺ = λ/2 ⟨tr ε⟩₊² + G Σ ⟨ε_i⟩₊².

Traces and deviators are those of the 3D plane-strain tensor (ε_zz = 0).

Irreversibility d ≥ d_prev is a bound constraint of the damage problem, solved by PETSc's
reduced-space active-set Newton (SNES ``vinewtonrsls``); no history field.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import ufl
from petsc4py import PETSc

from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc

from . import checkpoint
from .natural_fractures import distance_to_segments

MODELS = ("AT1", "AT2")
SPLITS = ("volumetric_deviatoric", "spectral")
NORMALISATION = {"AT1": 8.0 / 3.0, "AT2": 2.0}  # c_w = 4 ∫_0^1 sqrt(w(s)) ds


def converged_reason(reason: int, reasons=PETSc.SNES.ConvergedReason) -> str:
    """PETSc's name of a converged reason with its number, e.g. DIVERGED_MAX_IT (-5); a SNES
    reason unless ``reasons`` says otherwise (``PETSc.KSP.ConvergedReason``)."""
    names = {v: k for k, v in vars(reasons).items() if k.isupper() and isinstance(v, int)}
    return f"{names.get(reason, 'unknown reason')} ({reason})"


def mumps_factor(ksp: PETSc.KSP) -> PETSc.Mat | None:
    """The MUMPS LU factor of ``ksp``'s preconditioner; None for another preconditioner or
    before its set-up."""
    pc = ksp.getPC()
    if pc.getType() != PETSc.PC.Type.LU or pc.getFactorSolverType() != "mumps":
        return None
    try:
        return pc.getFactorMatrix()
    except PETSc.Error:  # not set up: no factor matrix
        return None


def forget_failed_factorisation(ksp: PETSc.KSP) -> int | None:
    """If the MUMPS LU factorisation of ``ksp``'s preconditioner failed, drop it and return
    MUMPS's error, INFOG(1) < 0; None for any other outcome or solver.

    PETSc skips the numeric factorisation of a MUMPS factor whose last phase failed until it
    is analysed again, so every later solve with that solver would fail (MUMPS error −3: a
    solve with no factorisation), the solves of a cut-back step included. After the reset
    (PCReset) the next set-up analyses the matrix afresh; it drops the operators too: set
    them again (a SNES does at each Newton iteration)."""
    factor = mumps_factor(ksp)
    error = factor.getMumpsInfog(1) if factor is not None else 0
    if error >= 0:
        return None
    ksp.getPC().reset()
    return error


def plane_strain_modulus(young_modulus: float, poisson_ratio: float) -> float:
    """E' = E / (1 − ν²) (Pa)."""
    return young_modulus / (1 - poisson_ratio**2)


def length_scale_from_strength(model: str, energy_release_rate: float, young_modulus: float,
                               poisson_ratio: float, tensile_strength: float) -> float:
    """ℓ (m) for which the homogeneous peak stress equals the tensile strength T (Pa)."""
    E = plane_strain_modulus(young_modulus, poisson_ratio)
    if model == "AT1":
        return 3 * energy_release_rate * E / (8 * tensile_strength**2)
    return 27 * energy_release_rate * E / (256 * tensile_strength**2)


def peak_stress(model: str, energy_release_rate: float, young_modulus: float,
                poisson_ratio: float, length_scale: float) -> float:
    """Peak stress (Pa) of a homogeneous bar in uniaxial tension (plane strain)."""
    E = plane_strain_modulus(young_modulus, poisson_ratio)
    if model == "AT1":
        return np.sqrt(3 * energy_release_rate * E / (8 * length_scale))
    return 3 * np.sqrt(3) / 16 * np.sqrt(E * energy_release_rate / length_scale)


def compression_factor(poisson_ratio: float, strength_ratio: float) -> float:
    """γ* of the star-convex split for a uniaxial compressive strength ``strength_ratio`` × T.

    Damage starts where ψ⁺ reaches the value it has at the tensile strength, T²/(2E') (AT1:
    the elastic limit). Under plane-strain uniaxial compression σ_yy = −r T, ψ⁺ is affine in
    γ*; solve for it (0 if plain Amor is already strong enough). Independent of E and T.
    """
    nu, E = poisson_ratio, 1.0
    K = E / (3 * (1 - 2 * nu))
    G = E / (2 * (1 + nu))
    sigma = -strength_ratio  # in units of T
    eps_xx = -nu * (1 + nu) * sigma / E
    eps_yy = (1 - nu**2) * sigma / E
    tr = eps_xx + eps_yy
    deviatoric = G * (eps_xx**2 + eps_yy**2 - tr**2 / 3)
    onset = (1 - nu**2) / (2 * E)  # T²/(2E') with T = 1
    return max(0.0, (deviatoric - onset) / (K * tr**2 / 2))


@dataclass(frozen=True)
class DamageModel:
    """Parameters of the damage energy (SI). ``energy_release_rate`` may be a DG0 Function."""

    model: str
    energy_release_rate: object  # G_c, J/m² (float or fem.Function for heterogeneity)
    length_scale: object          # ℓ, m (float or DG0 fem.Function for heterogeneity)
    residual_stiffness: float = 1e-6
    split: str = "volumetric_deviatoric"
    compression_factor: float = 0.0  # γ*

    @property
    def normalisation(self) -> float:
        return NORMALISATION[self.model]

    def degradation(self, d):
        return (1 - d) ** 2 + self.residual_stiffness

    def local_dissipation(self, d):
        return d if self.model == "AT1" else d**2

    def dissipation_density(self, d):
        """(G_c/c_w)(w(d)/ℓ + ℓ |∇d|²), J/m³; its integral is the dissipated energy."""
        return self.energy_release_rate / self.normalisation * (
            self.local_dissipation(d) / self.length_scale
            + self.length_scale * ufl.inner(ufl.grad(d), ufl.grad(d)))


def strain_energy_split(eps, young_modulus, poisson_ratio, split: str, gamma: float = 0.0):
    """(ψ⁺, ψ⁻) in J/m³ for the plane-strain strain tensor ``eps`` (2×2 UFL expression).

    ``young_modulus`` E (Pa) is a number or, for heterogeneous rock, a UFL expression (a DG0
    field); ν and γ* are numbers (γ* does not depend on E, see :func:`compression_factor`).
    """
    E, nu = young_modulus, poisson_ratio
    K = E / (3 * (1 - 2 * nu))
    G = E / (2 * (1 + nu))
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    tr = ufl.tr(eps)
    tr_pos, tr_neg = _positive(tr), _negative(tr)
    if split == "volumetric_deviatoric":
        deviatoric = G * (ufl.inner(eps, eps) - tr**2 / 3)
        return (K / 2 * (tr_pos**2 - gamma * tr_neg**2) + deviatoric,
                (1 + gamma) * K / 2 * tr_neg**2)
    if split == "spectral":
        half_gap = ufl.sqrt(((eps[0, 0] - eps[1, 1]) / 2) ** 2 + eps[0, 1] ** 2 + 1e-30)
        e1, e2 = tr / 2 + half_gap, tr / 2 - half_gap
        positive = lam / 2 * tr_pos**2 + G * (_positive(e1) ** 2 + _positive(e2) ** 2)
        negative = lam / 2 * tr_neg**2 + G * (_negative(e1) ** 2 + _negative(e2) ** 2)
        return positive, negative
    raise ValueError(f"damage.split = {split!r}: allowed {', '.join(SPLITS)}")


def _positive(x):
    return (x + abs(x)) / 2


def _negative(x):
    return (x - abs(x)) / 2


class DamageField:
    """The damage d (P1) and its bound-constrained minimisation for a driving energy ψ⁺.

    Made in two steps, because the mechanics needs d and the damage problem needs the
    mechanics' ψ⁺: ``DamageField(mesh)``, then :meth:`setup`. ``solve`` minimises
    ∫ g(d) ψ⁺ + dissipation over lower ≤ d ≤ 1, ``lower`` being the damage of the last
    converged step (irreversibility); ``commit`` accepts the current d as that bound.
    """

    def __init__(self, mesh):
        self.space = fem.functionspace(mesh, ("Lagrange", 1))
        self.d = fem.Function(self.space, name="d")
        self.lower = fem.Function(self.space)
        self.committed = np.zeros_like(self.lower.x.array)  # the last accepted step's d
        self.upper = fem.Function(self.space)
        self.upper.x.array[:] = 1.0

    def setup(self, model: DamageModel, driving_energy, linear_solver: str = "lu",
              prefix: str = "damage_", load_energy=None, driving_measure=ufl.dx) -> None:
        """``driving_energy`` ψ⁺ (J/m³, UFL); ``load_energy`` (J/m³, UFL, optional): a density
        of the potential of loads that depends on d, such as the crack pressure's;
        ``driving_measure``: where ∫ g(d) ψ⁺ is integrated (a quadrature-space ψ⁺ needs its
        own rule, see :mod:`hfcoupled.nonlocal_damage`)."""
        self.model = model
        d, test = self.d, ufl.TestFunction(self.space)
        energy = (model.degradation(d) * driving_energy * driving_measure
                  + model.dissipation_density(d) * ufl.dx)
        if load_energy is not None:
            energy = energy + load_energy * ufl.dx
        residual = ufl.derivative(energy, d, test)
        options = {"snes_type": "vinewtonrsls", "snes_rtol": 1e-9,
                   "snes_atol": 1e-13 * self._residual_scale(model),
                   "snes_stol": 0.0, "snes_max_it": 50}
        if linear_solver == "lu":
            options.update({"ksp_type": "preonly", "pc_type": "lu",
                            "pc_factor_mat_solver_type": "mumps"})
        else:
            options.update({"ksp_type": "cg", "pc_type": "gamg", "ksp_rtol": 1e-10})
        self.problem = fem_petsc.NonlinearProblem(residual, d, petsc_options_prefix=prefix,
                                                  petsc_options=options)
        self.energy_form = fem.form(model.dissipation_density(d) * ufl.dx)
        self.crack_length_form = fem.form(
            (model.local_dissipation(d) / model.length_scale
             + model.length_scale * ufl.inner(ufl.grad(d), ufl.grad(d)))
            / model.normalisation * ufl.dx)

    def _residual_scale(self, model: DamageModel) -> float:
        """‖(G_c / (c_w ℓ), φ_i)‖ (J/m): the size of the residual's entries.

        Its rounding floor is ~5e-16 of this norm (measured: 1.2e-6 J/m on 1 km cells, 4e-10
        on a KGD mesh with a 6.4 m far field), so the absolute tolerance is 1e-13 of it rather
        than a fixed number: a fixed 1e-10 J/m lay below that floor on such meshes, whose
        damage solves then ran to their iteration limit.
        """
        test = ufl.TestFunction(self.space)
        vector = fem_petsc.assemble_vector(fem.form(
            model.energy_release_rate / (model.normalisation * model.length_scale) * test
            * ufl.dx))
        vector.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        norm = vector.norm()
        vector.destroy()
        return norm

    def solve(self) -> int:
        """One bound-constrained minimisation; returns SNES iterations."""
        self.problem.solver.setVariableBounds(self.lower.x.petsc_vec, self.upper.x.petsc_vec)
        self.problem.solve()
        snes = self.problem.solver
        reason = snes.getConvergedReason()
        if reason < 0:  # a RuntimeError: the time step is cut back
            forget_failed_factorisation(snes.getKSP())
            raise RuntimeError(f"the damage solve (bound-constrained Newton, "
                               f"{snes.getType()}) did not converge: {converged_reason(reason)} "
                               f"after {snes.getIterationNumber()} iterations, residual "
                               f"{snes.getFunctionNorm():.3e}")
        return snes.getIterationNumber()

    def add_cracks(self, segments, core: float = 0.0, amplitude: float = 1.0) -> None:
        """Damage straight cracks [(start, end), …] (m) with the optimal profile across them.

        The 1D optimal profile of the functional: AT1 d = (1 − ρ/(2ℓ))² for ρ < 2ℓ, AT2
        d = exp(−ρ/ℓ), with ρ = max(r − core, 0), r the distance to the nearest segment: d = 1
        within ``core`` (m) of it. Multiplied by ``amplitude`` (d_0 in (0, 1]: a partly damaged
        band), and the larger of it and the damage already there is kept. It becomes the
        irreversibility bound too.
        """
        if not segments:
            return
        self.d.x.array[:] = np.maximum(self.d.x.array, amplitude * self._profile(segments, core))
        self.commit()

    def break_along(self, segments, core: float) -> None:
        """Within a step: d and its lower bound raised to the cored profile of
        :meth:`add_cracks` around ``segments`` (m) — the fracture behind the tips of a
        fluid-driven crack (:meth:`hfcoupled.coupling.HydraulicFracture.broken_segments`).
        Not committed: :meth:`reset` (a failed step) undoes it."""
        if not segments:
            return
        profile = self._profile(segments, core)
        self.d.x.array[:] = np.maximum(self.d.x.array, profile)
        self.lower.x.array[:] = np.maximum(self.lower.x.array, profile)
        self.lower.x.petsc_vec.stateIncrease()

    def _profile(self, segments, core: float) -> np.ndarray:
        ell = self.model.length_scale
        if not isinstance(ell, (int, float)):
            raise ValueError("initial damage (damage.initial_cracks, natural_fractures seeded as "
                             "damage, the cored fracture of a fluid-driven crack) needs a uniform "
                             "damage.length_scale")
        x = self.space.tabulate_dof_coordinates()[:, :2]
        r = np.maximum(distance_to_segments(x, segments) - core, 0.0)
        if self.model.model == "AT1":
            return np.where(r < 2 * ell, (1 - r / (2 * ell)) ** 2, 0.0)
        return np.exp(-r / ell)

    def commit(self) -> None:
        self.lower.x.array[:] = self.d.x.array
        self.lower.x.petsc_vec.stateIncrease()  # numpy wrote behind PETSc's back
        self.committed[:] = self.d.x.array

    def checkpoint_state(self) -> dict:
        """Collective: the accepted damage by node, gathered on rank 0 (for a restart)."""
        return {"d": checkpoint.gather_nodal(self.space, self.d.x.array)}

    def restore_checkpoint(self, stored: dict) -> None:
        """Set the damage of :meth:`checkpoint_state` and accept it (the lower bound)."""
        self.d.x.array[:] = checkpoint.scatter_nodal(self.space, stored["d"], "damage")
        self.commit()

    def reset(self) -> None:
        """Back to the last committed damage (after a failed step)."""
        self.d.x.array[:] = self.committed
        self.lower.x.array[:] = self.committed
        self.lower.x.petsc_vec.stateIncrease()

    def max_change(self, previous: np.ndarray) -> float:
        """max |d − previous| over the mesh."""
        from mpi4py import MPI

        owned = self.space.dofmap.index_map.size_local
        local = np.abs(self.d.x.array[:owned] - previous[:owned]).max() if owned else 0.0
        return self.space.mesh.comm.allreduce(local, op=MPI.MAX)

    def _global(self, form) -> float:
        comm = self.space.mesh.comm
        from mpi4py import MPI

        return comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM)

    def dissipated_energy(self) -> float:
        """Energy dissipated by damage, J/m (per unit thickness)."""
        return self._global(self.energy_form)

    def crack_length(self) -> float:
        """Crack length from the damage functional, (1/c_w)∫(w/ℓ + ℓ|∇d|²) dx (m)."""
        return self._global(self.crack_length_form)

    def max_damage(self) -> float:
        from mpi4py import MPI

        owned = self.space.dofmap.index_map.size_local
        local = self.d.x.array[:owned].max() if owned else 0.0
        return self.space.mesh.comm.allreduce(local, op=MPI.MAX)
