"""Fracture flow on Γ_h: Reynolds' lubrication equation with leak-off (DESIGN.md §5).

    ∂w/∂t + ∂q/∂s + q_L = Σ_wells Q_well δ(s − s_well),   q = −k(w, ∂p/∂s) ∂p/∂s,

with the power-law fluid τ = K γ̇ⁿ of the parallel-plate (cubic-law) solution
q|q|^{n−1} = −(w^{2n+1}/M') ∂p/∂s, M' = 2^{n+1}(2n+1)ⁿ K / nⁿ, i.e.

    k = (w^{2n+1}/M')^{1/n} |∂p/∂s|^{1/n − 1};   Newtonian (n = 1, K = μ): k = w³/μ', μ' = 12 μ.

Units: w (m), p (Pa), s (m), q (m²/s), Q_well (m²/s: the total rate into the well, both
wings), q_L (m/s: the volume that leaves both faces per unit length and time).

Discretisation: P1 on Γ_h, backward Euler (or BDF2, below), lumped storage. Per time step
[t_n, t_{n+1}] and Γ_h vertex i (test function φ_i), in m² (volumes per unit thickness):

    L_i w̃_i − V_i^n + Δt ∫_Γ k(w) ∂p ∂φ_i ds + leak_i − Σ_wells ∫ Q dt δ_i,well = 0,

where L_i w̃_i is the stored volume (w̃ = w but at the tips, see the end), V_i^n the fluid volume at
i at t_n (L_i w̃_i of the last step, carried over when Γ_h is rebuilt), the injected volume is the
exact integral of the rate schedule over the step, and leak_i the volume leaked in the step:
- Carter: q_L = 2 C_L / sqrt(t − t_0,i) (C_L per face, two faces; t_0,i the arrival of the
  fracture at vertex i), integrated exactly: leak_i = 4 C_L L_i (sqrt(t_{n+1} − t_0) −
  sqrt(t_n − t_0)), limited by the fluid that reaches the vertex: leak_i = c_i φ(V_i/(δ c_i)),
  c_i that Carter volume, V_i the stored volume at the step's end, φ(x) = x⁺/(1 + (x⁺)^q)^{1/q}
  a smooth min(x⁺, 1), δ = 0.1, q = 8 (CARTER_LIMITER_*). Where V_i > 2δ c_i it is Carter's
  (within 0.05 %); below, leak_i ≤ V_i/δ, so a vertex loses at most 1/(1 + δ) of the fluid
  that reaches it in the step (what it held plus what flowed in) and keeps the rest. That
  bites at the vertices Γ_h has just reached, in their first step: unlimited, such a vertex
  loses 4 C_L L_i sqrt(Δt/2), more than the thin tip lets flow in within the step when Δt is
  small (C_L = 7.7e-5 m/s^0.5, h = 1 cm, Δt = 0.02 s: 3e-7 m² against about 1e-7 m² held);
  the pressure there fell without bound, Newton failed at every cut-back (c_i ∝ sqrt(Δt):
  cutting made it worse) and a Carter crack never got past breakdown (demos/kgd_leakoff.toml:
  t = 0.017 s after 15 min). The limiter's ∂leak_i/∂V_i enters the Jacobian
  (:meth:`ReynoldsFlow.leak_volume_derivative`).
- Coupled: q_L = λ_L (p_f − p̄_m) through both faces together (λ_L in m/(Pa s)), backward
  Euler and implicit in both pressures: leak_i = Δt λ_L L_i (p_f,i − p̄_m,i), p̄_m,i the
  matrix pore pressure next to vertex i (its band mean, given by the coupling:
  hfcoupled/coupling.py, where the same volume enters the Biot equation as a source).
BDF2 (``time.scheme = "bdf2"``, from the second step on, as the Biot equations): with
X_i = V_i + leaked − injected (cumulative, per vertex) the scheme a_0 X^{n+1} + a_1 X^n +
a_2 X^{n−1} = −Δt F^{n+1} (a_0 + a_1 + a_2 = 0, F the flux term) reads

    ΔX_i^{n+1} − (a_2/a_0) ΔX_i^n + θ ∫_Γ k(w) ∂p ∂φ_i ds = 0,   θ = Δt/a_0,

ΔX^{n+1} the backward-Euler residual's volumes above. The injected and the Carter volumes are
exact integrals over the steps, so this is BDF2 for them too (exact for a constant rate, and
for the coupled leak's Δt λ_L L_i (p_f − p̄_m) when the pressures are steady); Σ_i ΔX_i = 0
in every step keeps the balance exact. ΔX^n is carried onto a rebuilt Γ_h with its sum
(:meth:`LubricationMesh.carried`). (Over 40 s, with the band's caps, the KGD demo's 500 cP
crack ran 6.5 % long at Δt ≤ 2 s and 3–6 % at Δt ≤ 0.5 s with backward Euler, but 6.4 % and
6.3 % at Δt ≤ 2 and 1 s with BDF2: that dependence on the step is not the flow's time error
alone.)
Pressure stabilisation: the aperture of a vertex is read off the displacement across a damage
band some 4ℓ wide, so pressure modes shorter than ℓ open the band almost not at all, and a volume
constraint per vertex (the storage term when the flow is slow: a closed crack, a viscous fluid,
the first steps at a well's point source) makes them blow up into a checkerboard (seen: 3.6 MPa
at the well, −1 MPa at its neighbours, after one step of a 0.1 Pa s fluid). As for the P1–P1
Biot equations (Aguilar, Gaspar, Lisbona & Rodrigo 2008, τ = h²/(4(λ + 2G))), the residual gets

    + ∫_Γ τ ∂(p − p^n) ∂φ_i ds,   τ = β h_Γ² ℓ/E'  (m³/Pa),

h_Γ the Γ_h edge length, ℓ/E' the band's compliance per unit pressure (m/Pa), β
(``fracture.pressure_stabilization``) of order one. It sums to zero over the vertices (the
fluid mass is unchanged, the balance stays exact) and it vanishes with the step's pressure
change; a pressure mode of wavenumber k sees it as a compliance τk² next to the crack's own
4/(E'k), i.e. a relative (β/4)(h/ℓ)²(kℓ)³: 0.2 % at the wavelength 20ℓ for β = 1, h = ℓ/2,
but 15 times the crack's compliance at the grid scale k = π/h.
Tips: zero flux (natural), and in k the aperture is taken as 0 at the tips (the ends of Γ_h that
are not sources), as a sharp crack's is: k's aperture is the P1 interpolant of the vertex apertures
with the tips' set to 0 (:meth:`ReynoldsFlow.mobility_aperture`). The band's own aperture at a tip
is not 0 (its tip is blunt over ℓ: at h = ℓ = 1 cm, 500 cP, w(tip) = 8 µm against w(0) = 56 µm),
and with it in k the last edge let the fluid through too easily: the net pressure at the tip stayed
positive where the sharp crack's falls to a suction, and the crack ran long and thin (KGD demo, 1
rank, over the second half: l 3.9 % longer than the transition solution on average, at most 5.6 %,
p(0) 2.7 % off at most; with the tips at 0 +2.6 %, 3.5 % and 0.8 %, about the excess a band 5 %
stiffer than the crack gives. Water, whose pressure is uniform, does not notice. The product w χ
instead, which is not 0 but tapers the whole last edge, gave +2.4 % and 3.8 % but a 10 % pressure
peak where the tip stuck for a step). A minimum aperture w_0 > 0 is added, k(w_0 + max(w, 0)), so
that the equation stays non-degenerate where the crack is closed and at the tips; storage uses the
stored volume L_i w̃_i that the coupling gives (``stored_volume``: the band's opening volume, with
its caps at the tips, hfcoupled/fracture.py), so the balance is exact.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import ufl
from petsc4py import PETSc

from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc

from .fracture import LubricationMesh

RHEOLOGIES = ("newtonian", "power_law")
#: |∂p/∂s| regularisation of the power-law mobility (Pa/m): k stays finite and positive
#: where the pressure is flat (n < 1 makes k vanish like |∂p/∂s|^{1/n − 1})
GRADIENT_FLOOR = 1.0
#: δ and q of the Carter leak's limiter φ(V/(δ c)), φ(x) = x/(1 + x^q)^{1/q} (module docstring)
CARTER_LIMITER_FRACTION = 0.1
CARTER_LIMITER_EXPONENT = 8


@dataclass(frozen=True)
class Fluid:
    """Newtonian (viscosity μ, Pa s) or power law (index n, consistency K in Pa sⁿ)."""

    rheology: str = "newtonian"
    viscosity: float = 1e-3
    power_law_index: float = 1.0
    consistency: float = 0.0

    @property
    def index(self) -> float:
        return 1.0 if self.rheology == "newtonian" else self.power_law_index

    @property
    def modulus(self) -> float:
        """μ' = 12 μ (Newtonian) or M' = 2^{n+1}(2n+1)ⁿ K/nⁿ (Pa sⁿ)."""
        if self.rheology == "newtonian":
            return 12.0 * self.viscosity
        n, K = self.power_law_index, self.consistency
        return 2 ** (n + 1) * (2 * n + 1) ** n * K / n**n


@dataclass(frozen=True)
class Leakoff:
    model: str = "none"             # none | carter | coupled (config.LEAKOFF_MODELS)
    carter_coefficient: float = 0.0  # C_L (m/s^0.5) per face, Carter
    coefficient: float = 0.0         # λ_L (m/(Pa s)) of both faces together, coupled

    @property
    def into_matrix(self) -> bool:
        """The leaked fluid enters the matrix (coupled, λ_L > 0)."""
        return self.model == "coupled" and self.coefficient > 0


class ReynoldsFlow:
    """The discrete lubrication equation on one Γ_h (rebuilt with Γ_h).

    Holds the fracture pressure ``pressure`` (excess over the initial pore pressure, Pa), the
    mechanical aperture ``aperture`` (m, set by the coupling from the displacement), the vertex
    volumes V^n and arrival times t_0.
    """

    def __init__(self, gamma: LubricationMesh, fluid: Fluid, leakoff: Leakoff,
                 min_aperture: float, stabilization: float = 0.0):
        """``stabilization``: β ℓ/E' (m/Pa) of the pressure stabilisation (0: none)."""
        self.gamma, self.fluid, self.leakoff = gamma, fluid, leakoff
        self.min_aperture = min_aperture
        space = gamma.space
        self.pressure = fem.Function(space, name="fracture_pressure_excess")
        self.aperture = fem.Function(space, name="aperture")
        self.away_from_tips = fem.Function(space, name="away_from_tips")  # χ: 0 at tips, else 1
        self.away_from_tips.x.array[:] = 1.0
        self.away_from_tips.x.array[gamma.tip_dofs] = 0.0
        self.previous_pressure = fem.Function(space, name="previous_pressure")  # p^n (Pa)
        self.previous_volume = np.zeros(len(self.pressure.x.array))  # V^n (m²), local
        # ΔX^n (m², local): the last step's V^n − V^{n−1} + leak − injected, for BDF2
        self.previous_increment = np.zeros(len(self.pressure.x.array))
        # L_i w̃_i (m², owned vertices), if the coupling gives one: the stored volume, whose
        # aperture w̃ differs from ``aperture`` (the mobility's) at the tips (coupling.py)
        self.stored_volume: np.ndarray | None = None
        self.arrival = np.zeros(len(self.pressure.x.array))          # t_0 (s), local
        q = ufl.TestFunction(space)
        trial = ufl.TrialFunction(space)
        flux = self.mobility() * ufl.inner(ufl.grad(self.pressure), ufl.grad(q)) * ufl.dx(
            domain=gamma.mesh)
        self.flux = fem.form(flux)
        self.flux_pressure = fem.form(ufl.derivative(flux, self.pressure, trial))
        self.stabilizing = self.stabilizing_pressure = None
        if stabilization > 0:
            tau = stabilization * ufl.CellDiameter(gamma.mesh)**2
            stabilizing = tau * ufl.inner(ufl.grad(self.pressure - self.previous_pressure),
                                          ufl.grad(q)) * ufl.dx(domain=gamma.mesh)
            self.stabilizing = fem.form(stabilizing)
            self.stabilizing_pressure = fem.form(ufl.derivative(stabilizing, self.pressure,
                                                                trial))
        self.flux_aperture = fem.form(ufl.derivative(flux, self.aperture, trial))
        self._flux_vector = fem_petsc.create_vector(space)
        self._stabilizing_vector = fem_petsc.create_vector(space)

    def destroy(self) -> None:
        """Destroy this flow's PETSc vectors (collective), when Γ_h is replaced
        (fracture.InPlaceAssembler says why)."""
        for vector in (self._flux_vector, self._stabilizing_vector):
            vector.destroy()

    @property
    def lumped(self) -> np.ndarray:
        """L_i (m) at the owned vertices, of Γ_h's current geometry."""
        return self.gamma.lumped_mass.array_r[: self.gamma.num_owned]

    def mobility_aperture(self):
        """The aperture k sees (m): the P1 interpolant of the vertex apertures with the tips'
        set to 0 (module docstring, Tips), a UFL expression of ``aperture``.

        On an edge from a vertex a to a tip, χ = ``away_from_tips`` falls from 1 to 0 and
        the aperture w = w_tip + χ (w_a − w_tip), so w_a = w + (1 − χ) ∂w/∂χ with
        ∂w/∂χ = ∇w·∇χ/|∇χ|², and the interpolant is w_a χ; elsewhere ∇χ = 0 and it is w."""
        w, chi = self.aperture, self.away_from_tips
        slope = ufl.inner(ufl.grad(chi), ufl.grad(chi))
        on_tip_edge = ufl.gt(slope, 0.0)
        from_the_tip = ufl.inner(ufl.grad(w), ufl.grad(chi)) / ufl.conditional(on_tip_edge,
                                                                                 slope, 1.0)
        return ufl.conditional(on_tip_edge, (w + (1 - chi) * from_the_tip) * chi, w)

    def mobility(self):
        """k (m^{2+1/n}/(Pa^{1/n} s)... = m³/(Pa s) for n = 1) of w_0 + max(w, 0), w the
        :meth:`mobility_aperture`."""
        w = self.min_aperture + ufl.max_value(self.mobility_aperture(), 0.0)
        n, modulus = self.fluid.index, self.fluid.modulus
        if n == 1.0:
            return w**3 / modulus
        gradient = ufl.grad(self.pressure)
        magnitude = ufl.inner(gradient, gradient) + GRADIENT_FLOOR**2
        return (w ** (2 * n + 1) / modulus) ** (1 / n) * magnitude ** ((1 / n - 1) / 2)

    @property
    def owned(self) -> int:
        return self.gamma.num_owned

    def volume(self) -> np.ndarray:
        """The fluid volume at the owned vertices (m²): ``stored_volume`` if set, else
        L_i w_i."""
        if self.stored_volume is not None:
            return self.stored_volume.copy()
        return self.lumped * self.aperture.x.array[: self.owned]

    def leaked(self, t_old: float, t_new: float,
               matrix_pressure: np.ndarray | None = None) -> np.ndarray:
        """leak_i (m²) over [t_old, t_new] at the owned vertices; ``matrix_pressure`` p̄_m,i
        (Pa, excess over the initial pore pressure, owned vertices): needed by the coupled
        model, where the leak is that of the current p_f and p̄_m (backward Euler)."""
        n = self.owned
        if self.leakoff.into_matrix:
            return self.leak_conductance(t_new - t_old) * (self.pressure.x.array[:n]
                                                           - matrix_pressure)
        if self.leakoff.model == "carter" and self.leakoff.carter_coefficient > 0:
            return self._carter(t_old, t_new)[0]
        return np.zeros(n)

    def leak_volume_derivative(self, t_old: float, t_new: float) -> np.ndarray:
        """∂leak_i/∂V_i (dimensionless) at the owned vertices, V_i the stored volume: the
        Carter leak's limiter (module docstring); 0 for the other models."""
        if self.leakoff.model == "carter" and self.leakoff.carter_coefficient > 0:
            return self._carter(t_old, t_new)[1]
        return np.zeros(self.owned)

    def _carter(self, t_old: float, t_new: float) -> tuple[np.ndarray, np.ndarray]:
        """(leak_i, ∂leak_i/∂V_i) of Carter's law over [t_old, t_new], limited (module
        docstring): leak_i = c_i φ(V_i/(δ c_i)), c_i = 4 C_L L_i (sqrt(t_new − t_0) −
        sqrt(t_old − t_0)), V_i the stored volume."""
        n = self.owned
        start = self.arrival[:n]
        root = np.sqrt(np.maximum(t_new - start, 0.0)) - np.sqrt(
            np.maximum(t_old - start, 0.0))
        carter = 4 * self.leakoff.carter_coefficient * self.lumped * root
        volume = np.maximum(self.volume(), 0.0)
        leak, slope = np.zeros(n), np.zeros(n)
        on = carter > 0
        delta, q = CARTER_LIMITER_FRACTION, CARTER_LIMITER_EXPONENT
        r = volume[on] / (delta * carter[on])
        base = 1.0 + r ** q
        leak[on] = carter[on] * r * base ** (-1.0 / q)
        slope[on] = base ** (-1.0 / q - 1.0) * (volume[on] > 0) / delta
        return leak, slope

    def leak_conductance(self, dt: float) -> np.ndarray:
        """Δt λ_L L_i (m²/Pa) at the owned vertices: ∂leak_i/∂p_f,i = −∂leak_i/∂p̄_m,i of the
        coupled model (0 for the others)."""
        if not self.leakoff.into_matrix:
            return np.zeros(self.owned)
        return dt * self.leakoff.coefficient * self.lumped

    def residual(self, dt: float, injected: np.ndarray, leak: np.ndarray,
                 theta: float | None = None, history: float = 0.0) -> np.ndarray:
        """The step residual (m²) at the owned vertices; ``injected`` the injected volume per
        owned vertex over the step, ``leak`` the leaked volume; BDF2 (module docstring):
        ``theta`` θ = Δt/a_0 (s; default Δt: backward Euler) and ``history`` a_2/a_0."""
        n = self.owned
        theta = dt if theta is None else theta
        out = self.volume() - self.previous_volume[:n] + leak - injected
        if history:
            out -= history * self.previous_increment[:n]
        out += theta * self._assembled(self._flux_vector, self.flux).array_r[:n]
        if self.stabilizing is not None:
            out += self._assembled(self._stabilizing_vector, self.stabilizing).array_r[:n]
        return out

    @staticmethod
    def _assembled(b: PETSc.Vec, form) -> PETSc.Vec:
        with b.localForm() as local:
            local.set(0.0)
        fem_petsc.assemble_vector(b, form)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        return b

    def jacobians(self, dt: float, theta: float | None = None) -> tuple[PETSc.Mat, PETSc.Mat]:
        """(∂R/∂p_f in m²/Pa, ∂/∂w of ∫ k ∂p ∂φ ds in m/s) of the step residual: assembled.
        ∂R/∂p_f includes the coupled leak's Δt λ_L L_i (diagonal); its p̄_m derivative is the
        coupling's (hfcoupled/coupling.py). ``theta`` as for :meth:`residual`."""
        T = fem_petsc.assemble_matrix(self.flux_pressure)
        T.assemble()
        T.scale(dt if theta is None else theta)
        if self.leakoff.into_matrix:
            diagonal = T.createVecLeft()
            diagonal.array[:] = self.leak_conductance(dt)
            T.setDiagonal(diagonal, addv=PETSc.InsertMode.ADD)
            diagonal.destroy()
        if self.stabilizing_pressure is not None:
            S = fem_petsc.assemble_matrix(self.stabilizing_pressure)
            S.assemble()
            T.axpy(1.0, S)  # same sparsity (P1 on Γ_h)
            S.destroy()
        Tw = fem_petsc.assemble_matrix(self.flux_aperture)
        Tw.assemble()
        return T, Tw
