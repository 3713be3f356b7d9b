"""Tests of the plane-strain (KGD) hydraulic-fracture references in hfcoupled.analytical.

Serial, no MPI, no files; safe under ``mpiexec -n 2``. SI units. Q0 is the TOTAL injection rate
(both wings). Independent checks: published constants (with their source), quadrature of the
elasticity integral and of the volume, the lubrication equation between collocation points, exact
tip asymptotes, the weight-function stress intensity, and published asymptotic expansions near
the vertices (Garagash & Detournay 2005, Garagash 2006).
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from hfcoupled import analytical as an
from hfcoupled.analytical import (kgd_dimensionless_toughness, kgd_leakoff_vertex,
                                  kgd_power_law_viscosity_vertex, kgd_toughness_vertex,
                                  kgd_transition, kgd_viscosity_vertex, scaled_consistency,
                                  scaled_toughness, scaled_viscosity)

# Seed case (Li et al., seed 003, Table 1): E' = 56 GPa, K_IC = 1.70 MPa m^½, Q0 = 2e-7 m²/s.
E, KP, Q0 = 56e9, scaled_toughness(1.70e6), 2e-7
MU_500CP = scaled_viscosity(0.5)
T = 3.0  # s

GAMMA_K0 = (2 * math.sqrt(2) / math.pi) ** (2 / 3)


def toughness_for(km, mu=MU_500CP):
    """K' giving the dimensionless toughness km with E, Q0 and mu."""
    return km * (E**3 * mu * Q0) ** 0.25


def integral(f, a, b, rtol=1e-10, **kw):
    """quad with a relative tolerance only (the integrands here are ~1e-5 m)."""
    return quad(f, a, b, epsabs=0.0, epsrel=rtol, limit=200, **kw)[0]


def hilbert_pressure(opening, xi):
    """(1/(4π)) ⨍ Ω'(s) ds/(ξ − s) over (−1, 1) for an even Ω, by quadrature of a central
    difference of Ω (step 1e-4 of the distance to the ends; the Cauchy part by subtraction)."""
    def g(s):  # −Ω'(s) on (0, 1)
        h = 1e-4 * min(s, 1 - s)
        return -float(opening(s + h) - opening(s - h)) / (2 * h) if 0 < s < 1 - 1e-13 else 0.0

    gx = g(xi)
    pv = integral(lambda s: (g(s) - gx) / (s - xi), 0, 1, 1e-8, points=[xi]) \
        + gx * math.log((1 - xi) / xi)
    return (pv + integral(lambda s: g(s) / (s + xi), 0, 1, 1e-8)) / (4 * math.pi)


def stress_intensity(sol, t):
    """K_I = 2 sqrt(l/π) ∫_0^l p(x)/sqrt(l² − x²) dx (symmetric crack; Tada, Paris & Irwin 2000),
    with x = l sin φ."""
    l = sol.half_length(t)
    p = lambda phi: float(sol.net_pressure(l * min(math.sin(phi), 1 - 1e-15), t))  # noqa: E731
    return 2 * math.sqrt(l / math.pi) * integral(p, 0, math.pi / 2, 1e-9)


def stored_beyond(sol, x, t):
    """∫_x^l(t) w dx', m² (x' = l sin φ takes out the tip's square root)."""
    l = sol.half_length(t)
    return integral(lambda phi: float(sol.opening(l * math.sin(phi), t)) * l * math.cos(phi),
                    math.asin(x / l), math.pi / 2)


def volume(sol, t):
    return 2 * stored_beyond(sol, 0.0, t)


def storage_rate(sol, x, t):
    """d/dt ∫_x^l w dx' by a central difference, step 1e-3 t (1 − x/l) (the integral varies on the
    scale of the distance to the tip): truncation error ~1e-6."""
    dt = 1e-3 * t * (1 - x / sol.half_length(t))
    return (stored_beyond(sol, x, t + dt) - stored_beyond(sol, x, t - dt)) / (2 * dt)


def power_law_flux(sol, x, t, m_prime, n):
    """q = sign(−p_x) (w^{2n+1} |p_x|/M')^{1/n}, p_x by a central difference (step 1e-3 of the
    distance to the tip: relative error ~1e-7 even where p is singular at the tip)."""
    h = 1e-3 * (sol.half_length(t) - abs(x))
    dpdx = float(sol.net_pressure(x + h, t) - sol.net_pressure(x - h, t)) / (2 * h)
    w = float(sol.opening(x, t))
    return -math.copysign((w ** (2 * n + 1) * abs(dpdx) / m_prime) ** (1 / n), dpdx)


# ---------------------------------------------------------------------- dimensionless toughness
def test_seed_dimensionless_toughness_uses_the_total_rate():
    # Seed 003, Sect. 3.2 and Table 1: K_m = 1.44, 2.15, 13.77 for mu = 500, 100, 0.06 cP.
    seed = {0.5: 1.44, 0.1: 2.15, 0.06e-3: 13.77}
    total = {mu: kgd_dimensionless_toughness(E, KP, scaled_viscosity(mu), Q0) for mu in seed}
    wing = {mu: kgd_dimensionless_toughness(E, KP, scaled_viscosity(mu), Q0 / 2) for mu in seed}
    assert [round(total[mu], 3) for mu in seed] == [1.424, 2.129, 13.606]
    for mu, km in seed.items():
        # total rate: 1.1-1.2 % below the seed, the same for all three (a rounding of E', K_IC or
        # Q0 in the seed); the one-wing rate is 2^{1/4} = 19 % higher and does not fit.
        assert total[mu] / km == pytest.approx(0.989, abs=0.003)
        assert wing[mu] / total[mu] == pytest.approx(2**0.25, rel=1e-12, abs=0)
        assert abs(wing[mu] / km - 1) > 0.15


def test_scaled_material_groups():
    assert scaled_toughness(1.0) == pytest.approx(math.sqrt(32 / math.pi), rel=1e-15, abs=0)
    assert scaled_viscosity(1e-3) == pytest.approx(0.012, rel=1e-15, abs=0)
    assert scaled_consistency(0.3, 1.0) == pytest.approx(scaled_viscosity(0.3), rel=1e-15, abs=0)
    # M' = 2^{n+1} (2n+1)^n k / n^n (seed 003, eq. 6)
    assert scaled_consistency(1.0, 0.5) == pytest.approx(2**1.5 * 2**0.5 / 0.5**0.5, rel=1e-15,
                                                         abs=0)


# --------------------------------------------------------------------------- K vertex
def test_toughness_vertex_published_constants_and_lefm():
    sol = kgd_toughness_vertex(E, KP, Q0)
    # Garagash (2006), EFM 73, zero-viscosity solution (toughness scaling): γ = 2/π^{2/3},
    # Ω/γ = π^{1/3}/2 sqrt(1 − ξ²), Π = π^{1/3}/8; Dontsov (2017) K vertex 0.9324, 0.6828.
    assert sol.gamma == pytest.approx(2 / math.pi ** (2 / 3), rel=1e-14, abs=0)
    assert sol.gamma == pytest.approx(0.9324, abs=5e-5)
    assert sol.opening_shape(0.0) == pytest.approx(0.6828, abs=5e-5)
    assert sol.pressure_shape(0.3) == pytest.approx(math.pi ** (1 / 3) / 8, rel=1e-14, abs=0)
    l, p = sol.half_length(T), sol.inlet_pressure(T)
    k_ic = KP / math.sqrt(32 / math.pi)
    assert stress_intensity(sol, T) == pytest.approx(k_ic, rel=1e-10, abs=0)
    assert p * math.sqrt(math.pi * l) == pytest.approx(k_ic, rel=1e-12, abs=0)
    x = np.linspace(-1.2, 1.2, 13) * l
    assert np.allclose(sol.opening(x, T), an.sneddon_opening(x, l, p, E), rtol=1e-12, atol=0)
    assert volume(sol, T) == pytest.approx(Q0 * T, rel=1e-8, abs=0)


# --------------------------------------------------------------------------- M vertex
def test_viscosity_vertex_published_constants():
    sol = kgd_viscosity_vertex(E, MU_500CP, Q0)
    # Adachi & Detournay (2002) γ_m0 = 0.6152 (Garagash & Detournay 2005: 0.61524) and Dontsov
    # (2017, vertex solution of his KGD code): γ_m0 = 0.6159, Ω_m0(0) = 1.1265 — all in the
    # total-rate scaling L = (E' Q0³ t⁴/μ')^{1/6}. The published values spread by 0.1 % (truncated
    # series: the 7-term Gegenbauer series misses the volume balance by 0.3 %), hence 1e-3.
    assert sol.gamma == pytest.approx(0.6152, rel=1e-3, abs=0)
    assert sol.gamma == pytest.approx(0.6159, rel=1e-3, abs=0)
    assert sol.opening_shape(0.0) == pytest.approx(1.1265, rel=1e-3, abs=0)
    assert math.isnan(float(sol.net_pressure(1.01 * sol.half_length(T), T)))


@pytest.mark.parametrize("n", [1.0, 0.8])
def test_viscosity_vertex_tip_asymptote(n):
    # w → β (Vⁿ M'/E')^{1/(2+n)} s^{2/(2+n)}, β^{2+n} = 2 (2+n)²/n tan(πn/(2+n)) (Adachi & Detournay
    # 2002; seed 003 eq. 17); n = 1: β_m = 2^{1/3} 3^{5/6}. Checked at s = 1e-8 l, where the next
    # tip term (relative s^{5/6}) is < 1e-6; tolerance from the series truncation (~1e-5). A
    # square-root (K_I ≠ 0) term would be s^{-1/6} = 22 times larger here: it is absent too.
    m_prime = scaled_consistency(0.5, n)
    sol = kgd_power_law_viscosity_vertex(E, m_prime, n, Q0)
    l = sol.half_length(T)
    speed = (n + 1) / (n + 2) * l / T
    b = (2 * (2 + n) ** 2 / n * math.tan(math.pi * n / (2 + n))) ** (1 / (2 + n))
    if n == 1:
        assert b == pytest.approx(2 ** (1 / 3) * 3 ** (5 / 6), rel=1e-14, abs=0)
    s = 1e-8 * l
    tip = b * (speed**n * m_prime / E) ** (1 / (2 + n)) * s ** (2 / (2 + n))
    assert float(sol.opening(l - s, T)) == pytest.approx(tip, rel=1e-4, abs=0)


@pytest.mark.parametrize("n", [1.0, 0.8])
def test_viscosity_vertex_volume_and_mass_balance(n):
    m_prime = scaled_consistency(0.5, n)
    sol = kgd_power_law_viscosity_vertex(E, m_prime, n, Q0)
    assert volume(sol, T) == pytest.approx(Q0 * T, rel=1e-6, abs=0)
    # lubrication in integral form, between collocation points: d/dt ∫_x^l w dx' = q(x, t)
    for frac in (0.2, 0.55, 0.9):
        x = frac * sol.half_length(T)
        rate = storage_rate(sol, x, T)
        # the least-squares residual of the 18-term series is < 1e-4 for ξ > 0.02 (2e-4 at ξ → 0)
        assert rate == pytest.approx(power_law_flux(sol, x, T, m_prime, n), rel=1e-4, abs=0)


@pytest.mark.parametrize("n", [1.0, 0.8])
def test_viscosity_vertex_elasticity_by_quadrature(n):
    sol = kgd_power_law_viscosity_vertex(E, 1.0, n, Q0)
    for xi in (0.1, 0.5, 0.9):
        assert hilbert_pressure(sol.opening_shape, xi) / sol.gamma == pytest.approx(
            float(sol.pressure_shape(xi)), abs=1e-6)


def test_power_law_vertex_scaling_and_newtonian_limit():
    n = 0.8
    sol = kgd_power_law_viscosity_vertex(E, scaled_consistency(0.5, n), n, Q0)
    # l ∝ t^{(n+1)/(n+2)}, w ∝ t^{1/(n+2)}, p ∝ t^{−n/(n+2)} (Adachi & Detournay 2002)
    exponents = (("half_length", 9 / 14), ("inlet_opening", 5 / 14), ("inlet_pressure", -4 / 14))
    for f, exponent in exponents:
        assert math.log(getattr(sol, f)(8 * T) / getattr(sol, f)(T), 8) == pytest.approx(
            exponent, rel=1e-12, abs=0)
    # this work's constants (docstring); continuity n → 1 against the Newtonian vertex
    constants = (sol.gamma, float(sol.opening_shape(0.0)), float(sol.pressure_shape(0.0)))
    assert constants == pytest.approx((0.6277284, 1.1268796, 0.5556145), abs=2e-7)
    newton = kgd_viscosity_vertex(E, MU_500CP, Q0)
    near = kgd_power_law_viscosity_vertex(E, MU_500CP, 1 - 1e-6, Q0)
    for f in ("half_length", "inlet_opening", "inlet_pressure"):
        assert getattr(near, f)(T) == pytest.approx(getattr(newton, f)(T), rel=1e-5, abs=0)


# --------------------------------------------------------------------------- transition (MK)
@pytest.mark.parametrize("km", [1.44, 13.77])
def test_transition_lefm_volume_and_lubrication(km):
    kp = toughness_for(km)
    sol = kgd_transition(E, kp, MU_500CP, Q0)
    k_ic = kp / math.sqrt(32 / math.pi)
    assert stress_intensity(sol, T) == pytest.approx(k_ic, rel=1e-6, abs=0)
    assert volume(sol, T) == pytest.approx(Q0 * T, rel=1e-8, abs=0)
    for xi in (0.3, 0.8):
        assert hilbert_pressure(sol.opening_shape, xi) / sol.gamma == pytest.approx(
            float(sol.pressure_shape(xi)), abs=1e-6 * km)
    for frac in (0.05, 0.5, 0.97):
        x = frac * sol.half_length(T)
        rate = storage_rate(sol, x, T)
        assert rate == pytest.approx(power_law_flux(sol, x, T, MU_500CP, 1.0), rel=1e-5, abs=0)


def test_transition_this_work_constants_and_convergence():
    expect = {1.44: (0.5723612, 1.174904, 0.580750), 2.15: (0.5098704, 1.283745, 0.673514),
              13.77: (0.1622827, 3.923022, 6.043970)}  # this work (docstring of kgd_transition)
    for km, (g, om0, pi0) in expect.items():
        sol = kgd_transition(E, toughness_for(km), MU_500CP, Q0)
        assert (sol.gamma, float(sol.opening_shape(0.0)), float(sol.pressure_shape(0.0))) == \
            pytest.approx((g, om0, pi0), rel=2e-6, abs=0)
    # halving the Chebyshev modes changes γ by < 1e-6 at K_m = 1.44 (error ~ N^-1.5)
    assert abs(an._transition(1.44, 128)[0] - an._transition(1.44)[0]) < 1e-6


def test_transition_tends_to_the_toughness_vertex():
    # Garagash (2006), first-order small viscosity in the toughness scaling, M = K_m^-4:
    # γ = γ_k0 − 32(1 + 6 ln 2)/(9 π^{5/3}) M, Ω/γ(0) = π^{1/3}/2 + c(2π − 5/6 + ln 2 − ln 8) M,
    # Π(0) = π^{1/3}/8 + c(1/24 + ln 4) M, c = 8/(3 π^{2/3}). The remainder must be O(M²): our
    # solution gives 36 M², −47 M², −19 M² for K_m = 6 .. 30, hence the bound 50 M².
    c = 8 / (3 * math.pi ** (2 / 3))
    for km in (6.0, 13.77, 30.0):
        m = km**-4
        sol = kgd_transition(E, toughness_for(km), MU_500CP, Q0)
        gamma_k = sol.gamma * km ** (2 / 3)
        omega_bar = km ** (-2 / 3) * float(sol.opening_shape(0.0)) / gamma_k
        pi_k = km ** (-4 / 3) * float(sol.pressure_shape(0.0))
        gamma_1 = GAMMA_K0 - 32 * (1 + 6 * math.log(2)) / (9 * math.pi ** (5 / 3)) * m
        omega_1 = math.pi ** (1 / 3) / 2 + c * (2 * math.pi - 5 / 6 + math.log(2) - math.log(8)) * m
        pi_1 = math.pi ** (1 / 3) / 8 + c * (1 / 24 + math.log(4)) * m
        assert max(abs(gamma_k - gamma_1), abs(omega_bar - omega_1), abs(pi_k - pi_1)) < 50 * m**2
        # and the K vertex itself within the first-order correction 2.9 M
        assert abs(gamma_k / GAMMA_K0 - 1) < 3 * m


def test_transition_tends_to_the_viscosity_vertex():
    # Garagash & Detournay (2005), J. Appl. Mech. 72, first-order small toughness (viscosity
    # scaling): γ = γ_m0 − 0.17475 ε, ε = 0.1076 K_m^3.16796. Our (γ_m0 − γ)/ε at K_m = 0.5 and
    # 0.7 (ε = 0.012, 0.035; M vertex and transition solved independently) must extrapolate
    # linearly in ε to 0.17475 within 2 % (the published B, b are fits; our error in γ ~1e-5 is
    # 0.1 % of the correction), and at K_m = 0.5 hold it within 5 % (second order O(ε)).
    gamma_m0 = kgd_viscosity_vertex(E, MU_500CP, Q0).gamma
    eps = {km: 0.1076 * km**3.16796 for km in (0.5, 0.7)}
    ratio = {km: (gamma_m0 - kgd_transition(E, toughness_for(km), MU_500CP, Q0).gamma) / e
             for km, e in eps.items()}
    slope = (ratio[0.7] - ratio[0.5]) / (eps[0.7] - eps[0.5])
    assert ratio[0.5] - slope * eps[0.5] == pytest.approx(0.17475, rel=0.02, abs=0)
    assert ratio[0.5] == pytest.approx(0.17475, rel=0.05, abs=0)
    assert ratio[0.5] * eps[0.5] / gamma_m0 < 0.0035  # the M vertex is within 0.35 % at K_m = 0.5


def test_transition_length_decreases_with_toughness_between_the_vertices():
    kms = [0.5, 0.8, 1.2, 2.0, 3.0, 5.0, 8.0]
    gammas = [kgd_transition(E, toughness_for(k), MU_500CP, Q0).gamma for k in kms]
    assert all(a > b for a, b in zip(gammas, gammas[1:]))
    gamma_m0 = kgd_viscosity_vertex(E, MU_500CP, Q0).gamma
    # shorter than either vertex: both mechanisms dissipate (l ≤ min(l_m, l_k))
    assert all(g < min(gamma_m0, GAMMA_K0 * k ** (-2 / 3)) for g, k in zip(gammas, kms))


# --------------------------------------------------------------------------- leak-off vertices
def leakoff_rate(sol, cp, t, lo=0.0):
    """∫_{lo}^{l} C'/sqrt(t − t0(x)) dx, x = l sin φ, with the exposure time τ = t − t0(x) from
    l(t − τ) = x (brentq to a relative 1e-14, as τ → 0 at the tip)."""
    l = sol.half_length(t)

    def integrand(phi):
        x = l * math.sin(phi)
        tau = brentq(lambda tau: sol.half_length(t - tau) - x, 0.0, t * (1 - 1e-15),
                     xtol=1e-300, rtol=1e-14)
        return cp / math.sqrt(tau) * l * math.cos(phi)

    return integral(integrand, math.asin(lo / l), math.pi / 2)


@pytest.mark.parametrize("kind", ["viscosity", "toughness"])
def test_leakoff_vertex_global_balance_and_scaling(kind):
    c_l = 1e-5
    extra = {"scaled_viscosity": MU_500CP} if kind == "viscosity" else {"scaled_toughness": KP}
    sol = kgd_leakoff_vertex(Q0, c_l, E, **extra)
    assert sol.half_length(T) == pytest.approx(Q0 * math.sqrt(T) / (2 * math.pi * c_l), rel=1e-14,
                                               abs=0)
    # Dontsov (2017) vertices: l = 0.3183 Q0 t^½/C' for M~ and K~
    assert sol.half_length(T) / (Q0 * math.sqrt(T) / (2 * c_l)) == pytest.approx(0.3183, abs=5e-5)
    assert 2 * leakoff_rate(sol, 2 * c_l, T) == pytest.approx(Q0, rel=1e-8, abs=0)
    for f, exponent in (("half_length", 0.5), ("inlet_opening", 0.25), ("inlet_pressure", -0.25)):
        assert math.log(getattr(sol, f)(8 * T) / getattr(sol, f)(T), 8) == pytest.approx(
            exponent, rel=1e-12, abs=0)


def test_leakoff_viscosity_vertex_constants_tip_and_flux():
    c_l = 1e-5
    cp = 2 * c_l
    sol = kgd_leakoff_vertex(Q0, c_l, E, scaled_viscosity=MU_500CP)
    # Dontsov (2017) M~ vertex: w(0) = 0.8165 (μ' Q0³ t/(E' C'²))^{1/4} (4 digits)
    scale = (MU_500CP * Q0**3 * T / (E * cp**2)) ** 0.25
    assert sol.inlet_opening(T) / scale == pytest.approx(0.8165, abs=2e-4)
    # Lenoach (1995) tip w = β (4 μ'² C'² V/E'²)^{1/8} s^{5/8}, β = 4/(15^{1/4} (√2 − 1)^{1/4})
    l = sol.half_length(T)
    s, speed = 1e-8 * l, l / (2 * T)
    b = 4 / (15**0.25 * (math.sqrt(2) - 1) ** 0.25)
    tip = b * (4 * MU_500CP**2 * cp**2 * speed / E**2) ** 0.125 * s ** 0.625
    assert float(sol.opening(l - s, T)) == pytest.approx(tip, rel=1e-4, abs=0)
    # no storage: the flux at x feeds the leak-off beyond x
    for frac in (0.2, 0.6, 0.9):
        x = frac * l
        assert power_law_flux(sol, x, T, MU_500CP, 1.0) == pytest.approx(
            leakoff_rate(sol, cp, T, lo=x), rel=1e-4, abs=0)  # series residual < 1e-4 for ξ > 0.02


def test_leakoff_toughness_vertex_lefm():
    sol = kgd_leakoff_vertex(Q0, 1e-5, E, scaled_toughness=KP)
    k_ic = KP / math.sqrt(32 / math.pi)
    assert stress_intensity(sol, T) == pytest.approx(k_ic, rel=1e-10, abs=0)
    # Dontsov (2017) K~ vertex: w(0) = 0.3989 (K'⁴ Q0² t/(E'⁴ C'²))^{1/4}
    assert sol.opening_shape(0.0) == pytest.approx(0.3989, abs=5e-5)


# --------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("call, name", [
    (lambda v: kgd_viscosity_vertex(v, MU_500CP, Q0), "plane_strain_modulus"),
    (lambda v: kgd_viscosity_vertex(E, v, Q0), "scaled_viscosity"),
    (lambda v: kgd_power_law_viscosity_vertex(E, v, 0.8, Q0), "scaled_consistency"),
    (lambda v: kgd_viscosity_vertex(E, MU_500CP, v), "total_rate"),
    (lambda v: kgd_toughness_vertex(E, v, Q0), "scaled_toughness"),
    (lambda v: kgd_transition(E, KP, v, Q0), "scaled_viscosity"),
    (lambda v: kgd_dimensionless_toughness(E, KP, MU_500CP, v), "total_rate"),
    (lambda v: kgd_leakoff_vertex(Q0, v, E, scaled_viscosity=MU_500CP), "carter_coefficient"),
    (lambda v: kgd_leakoff_vertex(Q0, 1e-5, E, scaled_toughness=v), "scaled_toughness"),
    (lambda v: kgd_toughness_vertex(E, KP, Q0).half_length(v), "t"),
    (lambda v: scaled_toughness(v), "fracture_toughness"),
])
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, math.inf])
def test_bad_positive_inputs(call, name, value):
    with pytest.raises(ValueError, match=rf"^{name} = .* must be a finite number > 0"):
        call(value)


@pytest.mark.parametrize("n", [0.0, -0.5, 1.5, math.nan])
def test_bad_flow_index(n):
    with pytest.raises(ValueError, match=r"flow_index = .* must lie in \(0, 1\]"):
        kgd_power_law_viscosity_vertex(E, 1.0, n, Q0)


def test_bad_toughness_and_vertex_choice():
    with pytest.raises(ValueError, match=r"scaled_toughness = -1.0 must be a finite number >= 0"):
        kgd_dimensionless_toughness(E, -1.0, MU_500CP, Q0)
    with pytest.raises(ValueError, match=r"K_m = 0.3 .* must be >= 0.5; use kgd_viscosity_vertex"):
        kgd_transition(E, toughness_for(0.3), MU_500CP, Q0)
    for extra in ({}, {"scaled_viscosity": MU_500CP, "scaled_toughness": KP}):
        with pytest.raises(ValueError, match="exactly one of scaled_viscosity"):
            kgd_leakoff_vertex(Q0, 1e-5, E, **extra)


# ---------------------------------------------------------- crack of any symmetric pressure
def test_crack_integrals_of_a_uniform_pressure_are_sneddons():
    a, p = 0.15, 2e6
    s = np.linspace(0.0, a, 7)
    assert an.crack_stress_intensity(s, np.full(7, p), a) == pytest.approx(
        p * math.sqrt(math.pi * a), rel=1e-12, abs=0)
    assert an.crack_centre_opening(s, np.full(7, p), a, E) == pytest.approx(
        float(an.sneddon_opening(0.0, a, p, E)), rel=1e-12, abs=0)
    # one sample: held to the tip
    assert an.crack_stress_intensity([0.0], [p], a) == pytest.approx(
        p * math.sqrt(math.pi * a), rel=1e-12, abs=0)


def test_crack_integrals_of_the_gegenbauer_pair():
    """p = (3/2) P (1 − 2ξ²) opens the crack as (4 P a/E') (1 − ξ²)^{3/2} (the (1 − ξ²)^β pair
    of the section's header with β = 3/2): w(0) = 4 P a/E' and K_I = 0; the samples'
    linear interpolation converges at second order."""
    a, P = 0.15, 2e6
    errors = []
    for n in (51, 101):
        s = np.linspace(0.0, a, n)
        p = 1.5 * P * (1 - 2 * (s / a) ** 2)
        errors.append(an.crack_centre_opening(s, p, a, E) / (4 * P * a / E) - 1)
        assert abs(an.crack_stress_intensity(s, p, a)) < 1e-3 * P * math.sqrt(math.pi * a)
    assert abs(errors[1]) < 2e-4
    assert 3.5 < errors[0] / errors[1] < 4.5


def test_crack_integrals_of_the_transition_solution():
    """The transition solution's pressure, sampled, gives back its toughness and its inlet
    opening (independent of how the solution was built: Chebyshev pairs, collocation)."""
    kp = 2.5 * (E**3 * MU_500CP * Q0) ** 0.25
    sol = kgd_transition(E, kp, MU_500CP, Q0)
    l = sol.half_length(T)
    s = l * np.sin(np.linspace(0.0, math.pi / 2, 400))[:-1]  # dense at the tip
    p = sol.net_pressure(s, T)
    assert an.crack_stress_intensity(s, p, l) == pytest.approx(
        kp / math.sqrt(32 / math.pi), rel=1e-3, abs=0)  # the log tip pressure cut: 3.3e-4
    assert an.crack_centre_opening(s, p, l, E) == pytest.approx(
        sol.inlet_opening(T), rel=1e-5, abs=0)


@pytest.mark.parametrize("positions, pressure, match", [
    ([0.0, 0.2], [1.0, 1.0], "positions must lie in"),
    ([-0.01, 0.1], [1.0, 1.0], "positions must lie in"),
    ([0.0, 0.1], [1.0], "one length"),
])
def test_crack_integrals_refuse_bad_samples(positions, pressure, match):
    with pytest.raises(ValueError, match=match):
        an.crack_stress_intensity(positions, pressure, 0.15)
