"""Analytical solutions of linear Biot poroelasticity, for verification.

Conventions (whole module)
--------------------------
* SI units: lengths in m, times in s, moduli, stresses and pressures in Pa,
  forces per unit thickness in N/m, permeability in m^2, viscosity in Pa s.
* Plane strain (eps_zz = 0); stresses are positive in tension.
* Pore pressures ``p`` are *excess* pressures over the initial pore pressure.
* Compressive loads are given as positive magnitudes.
* Constitutive law and storage equation (Biot 1941; Detournay & Cheng 1993)::

      sigma_ij = 2 G eps_ij + lambda eps_vol delta_ij - alpha p delta_ij
      d/dt (p / M + alpha eps_vol) = kappa * laplacian(p),   kappa = k / mu

* ``t = 0`` means the undrained state at ``t = 0+``: the closed-form undrained
  values are returned there, not a (slowly converging) series.

Solutions
---------
* :class:`Terzaghi` -- 1D consolidation of a column (Terzaghi 1923; Verruijt,
  *Theory and Problems of Poroelasticity*, 2013, ch. 2).
* :class:`Mandel` -- Mandel's problem (Mandel 1953), in the notation of Cheng &
  Detournay (1988), *Int. J. Numer. Anal. Methods Geomech.* 12, 551-572, and
  Abousleiman et al. (1996), *Geotechnique* 46(2), 187-195 (isotropic case).

* :func:`griffith_critical_stress`, :func:`centre_crack_width_factor`,
  :func:`sneddon_opening`, :func:`crack_stress_intensity` and :func:`crack_centre_opening`
  -- a straight crack of half-length a in an elastic plate (linear elastic fracture
  mechanics: Griffith 1921, Sneddon 1946, Tada, Paris & Irwin 2000).
* :func:`kgd_viscosity_vertex`, :func:`kgd_power_law_viscosity_vertex`,
  :func:`kgd_toughness_vertex`, :func:`kgd_transition`, :func:`kgd_leakoff_vertex` -- the
  plane-strain (KGD) hydraulic fracture driven at a total rate Q0 (Detournay 2016; Adachi &
  Detournay 2002; Garagash 2006), as :class:`KGDSolution` (section "hydraulic fracture (KGD)").

Detournay & Cheng (1993), "Fundamentals of poroelasticity", in *Comprehensive Rock
Engineering* vol. 2, ch. 5, is the source of the parameter relations and of c.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import quad
from scipy.optimize import brentq, least_squares, root
from scipy.special import beta, betainc, erfc, erfcx, eval_chebyt, eval_chebyu, hyp2f1

__all__ = ["BiotMaterial", "Terzaghi", "Mandel", "mandel_roots",
           "KGDSolution", "kgd_dimensionless_toughness", "kgd_viscosity_vertex",
           "kgd_power_law_viscosity_vertex", "kgd_toughness_vertex", "kgd_transition",
           "kgd_leakoff_vertex", "scaled_toughness", "scaled_viscosity", "scaled_consistency"]

#: Series terms are dropped once their time factor exp(-a^2 T) < exp(-_EXP_CUTOFF)
#: (e^-40 = 4e-18, below double precision relative to the leading term).
_EXP_CUTOFF = 40.0


def _time(t: float) -> float:
    """Validate a scalar, non-negative time (s)."""
    if np.ndim(t) != 0:
        raise TypeError("t must be a scalar time (s)")
    t = float(t)
    if not t >= 0.0:
        raise ValueError(f"time must be >= 0, got {t}")
    return t


@dataclass(frozen=True)
class BiotMaterial:
    """Isotropic, homogeneous Biot material (drained parameters).

    ``biot_modulus`` may be ``math.inf`` (incompressible fluid and grains, then
    use ``biot_coefficient = 1``); the derived quantities stay finite.
    """

    young_modulus: float  #: drained Young's modulus E, Pa
    poisson_ratio: float  #: drained Poisson ratio nu, -
    biot_coefficient: float  #: Biot-Willis coefficient alpha, -
    biot_modulus: float  #: Biot modulus M, Pa (1/M = storage at constant strain)
    permeability: float  #: intrinsic permeability k, m^2
    viscosity: float  #: fluid dynamic viscosity mu, Pa s

    def __post_init__(self) -> None:
        if not self.young_modulus > 0:
            raise ValueError("young_modulus must be > 0")
        if not -1.0 < self.poisson_ratio < 0.5:
            raise ValueError("poisson_ratio must lie in (-1, 0.5)")
        if not 0.0 < self.biot_coefficient <= 1.0:
            raise ValueError("biot_coefficient must lie in (0, 1]")
        if not self.biot_modulus > 0:
            raise ValueError("biot_modulus must be > 0 (math.inf allowed)")
        if not (self.permeability > 0 and self.viscosity > 0):
            raise ValueError("permeability and viscosity must be > 0")

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + nu)), Pa."""
        return self.young_modulus / (2.0 * (1.0 + self.poisson_ratio))

    @property
    def drained_bulk_modulus(self) -> float:
        """Drained (3D) bulk modulus K = E / (3 (1 - 2 nu)), Pa."""
        return self.young_modulus / (3.0 * (1.0 - 2.0 * self.poisson_ratio))

    @property
    def lame_lambda(self) -> float:
        """Drained Lame modulus lambda = K - 2G/3, Pa."""
        return self.drained_bulk_modulus - 2.0 * self.shear_modulus / 3.0

    @property
    def undrained_bulk_modulus(self) -> float:
        """K_u = K + alpha^2 M, Pa (inf if M is inf)."""
        return self.drained_bulk_modulus + self.biot_coefficient**2 * self.biot_modulus

    @property
    def skempton_coefficient(self) -> float:
        """Skempton's B = alpha M / K_u = alpha / (K/M + alpha^2), -."""
        a = self.biot_coefficient
        return a / (self.drained_bulk_modulus / self.biot_modulus + a * a)

    @property
    def undrained_poisson_ratio(self) -> float:
        """nu_u = (3 K_u - 2G) / (2 (3 K_u + G)), -  (0.5 if M is inf)."""
        r = self.shear_modulus / self.undrained_bulk_modulus  # G/K_u, 0 if K_u = inf
        return (3.0 - 2.0 * r) / (2.0 * (3.0 + r))

    @property
    def mobility(self) -> float:
        """kappa = k / mu, m^2/(Pa s)."""
        return self.permeability / self.viscosity

    @property
    def oedometric_modulus(self) -> float:
        """K_v = K + 4G/3 = lambda + 2G, Pa (uniaxial-strain modulus)."""
        return self.drained_bulk_modulus + 4.0 * self.shear_modulus / 3.0

    @property
    def consolidation_coefficient(self) -> float:
        """c = kappa M K_v / (K_v + alpha^2 M), m^2/s.

        The diffusivity of Biot's theory under uniaxial / plane strain
        (Detournay & Cheng 1993, "generalized consolidation coefficient");
        it governs both Terzaghi's and Mandel's problems.
        """
        kv, a = self.oedometric_modulus, self.biot_coefficient
        return self.mobility * kv / (kv / self.biot_modulus + a * a)


# ---------------------------------------------------------------------------
# Terzaghi
# ---------------------------------------------------------------------------


def _ierfc(x: np.ndarray) -> np.ndarray:
    """First integral of erfc: ierfc(x) = exp(-x^2)/sqrt(pi) - x erfc(x), x >= 0."""
    return np.exp(-x * x) * (1.0 / math.sqrt(math.pi) - x * erfcx(x))


class Terzaghi:
    """1D consolidation of a column of height H: bottom (y=0) fixed and impermeable,
    top (y=H) loaded by a compressive traction `load` applied at t=0+ and drained
    (excess p = 0). Lateral sides: rollers, no flow (uniaxial strain).

    Terzaghi (1923); Biot form as in Verruijt (2013), ch. 2. With the time factor
    T = c t / H^2 and m_k = (2k+1) pi / 2::

        p / p0 = sum_k 2 (-1)^k / m_k  cos(m_k y / H) exp(-m_k^2 T)        (Fourier)
        U(T)   = 1 - sum_k 2 / m_k^2 exp(-m_k^2 T)

    The Fourier series is used for T >= 0.25, where at most ~5 terms exceed the
    e^-40 cut-off. For T < 0.25 the equivalent image (erfc) series, with
    z = H - y and s = 2 sqrt(T) (Carslaw & Jaeger 1959, ch. 3; Verruijt 2013)::

        p / p0 = 1 - sum_n (-1)^n [erfc((2n + z/H)/s) + erfc((2n + 2 - z/H)/s)]
        U(T)   = 2 sqrt(T/pi) + 4 sqrt(T) sum_{n>=1} (-1)^n ierfc(n / sqrt(T))

    converges in a few terms, so both are exact to round-off for all t > 0.
    Displacement: eps_yy = (alpha p - load) / K_v, u_y(0) = 0.

    Parameters: material, height H (m), load (Pa, compression positive),
    terms (max. number of series terms; the default is far more than needed).
    """

    _SWITCH_T = 0.25

    def __init__(self, material: BiotMaterial, height: float, load: float, terms: int = 200):
        if not height > 0:
            raise ValueError("height must be > 0")
        if int(terms) < 1:
            raise ValueError("terms must be >= 1")
        self.material = material
        self.height = float(height)
        self.load = float(load)
        self.terms = int(terms)
        m = material
        kv, a = m.oedometric_modulus, m.biot_coefficient
        #: undrained excess pressure p0 = alpha M load / (K_v + alpha^2 M), Pa
        self.initial_pressure = a * self.load / (kv / m.biot_modulus + a * a)
        #: c = kappa M K_v / (K_v + alpha^2 M), m^2/s
        self.consolidation_coefficient = m.consolidation_coefficient
        self._m = (2.0 * np.arange(self.terms) + 1.0) * (math.pi / 2.0)

    # -- helpers ----------------------------------------------------------
    def time_factor(self, t: float) -> float:
        """T = c t / H^2, -."""
        return self.consolidation_coefficient * _time(t) / self.height**2

    def _active_modes(self, T: float) -> np.ndarray:
        m = self._m
        return m[m * m * T <= _EXP_CUTOFF] if T > 0 else m

    def _n_images(self, T: float) -> int:
        # erfc(n / sqrt(T)) < 1e-20 once n > 6.7 sqrt(T); +2 for safety
        return min(self.terms, int(7.0 * math.sqrt(T)) + 2)

    def _pressure_ratio(self, zeta: np.ndarray, T: float) -> np.ndarray:
        """p/p0 at zeta = y/H (array) for T > 0."""
        if T >= self._SWITCH_T:
            m = self._active_modes(T)
            coef = 2.0 * (-1.0) ** np.arange(m.size) / m * np.exp(-m * m * T)
            return np.cos(np.multiply.outer(zeta, m)) @ coef
        s = 2.0 * math.sqrt(T)
        z = 1.0 - zeta
        out = np.ones_like(zeta)
        for n in range(self._n_images(T)):
            out -= (-1.0) ** n * (erfc((2 * n + z) / s) + erfc((2 * n + 2 - z) / s))
        return out

    def _integral_ratio(self, zeta: np.ndarray, T: float) -> np.ndarray:
        """(1/(p0 H)) int_0^y p dy' at zeta = y/H for T > 0."""
        if T >= self._SWITCH_T:
            m = self._active_modes(T)
            coef = 2.0 * (-1.0) ** np.arange(m.size) / (m * m) * np.exp(-m * m * T)
            return np.sin(np.multiply.outer(zeta, m)) @ coef
        # int_{z}^{1} p dz' = P(1) - P(z), P(z) = int_0^z p dz' (z = 1 - zeta)
        rt = math.sqrt(T)

        def prim(z):
            acc = np.array(z, dtype=float, copy=True)
            for n in range(self._n_images(T)):
                acc -= (-1.0) ** n * 2.0 * rt * (
                    _ierfc(np.asarray(n / rt)) - _ierfc((2 * n + z) / (2 * rt))
                    + _ierfc((2 * n + 2 - z) / (2 * rt)) - _ierfc(np.asarray((n + 1) / rt))
                )
            return acc

        return prim(np.ones_like(zeta)) - prim(1.0 - zeta)

    def _unconsolidated(self, T: float) -> float:
        """1 - U(T)."""
        if T >= self._SWITCH_T:
            m = self._active_modes(T)
            return float(np.sum(2.0 / (m * m) * np.exp(-m * m * T)))
        rt = math.sqrt(T)
        n = np.arange(1, self._n_images(T) + 1)
        u = 2.0 * rt / math.sqrt(math.pi) + 4.0 * rt * np.sum((-1.0) ** n * _ierfc(n / rt))
        return 1.0 - float(u)

    # -- public API -------------------------------------------------------
    def pressure(self, y: ArrayLike, t: float) -> np.ndarray:
        """Excess pore pressure p(y, t), Pa, at heights y (m, 0 <= y <= H).

        t = 0 returns the undrained value p0 everywhere (limit t -> 0+ for y < H).
        """
        y = np.asarray(y, dtype=float)
        T = self.time_factor(t)
        if T == 0.0:
            return np.full(y.shape, self.initial_pressure)
        return self.initial_pressure * self._pressure_ratio(y / self.height, T)

    def degree_of_consolidation(self, t: float) -> float:
        """U(t) = (s(t) - s(0+)) / (s(inf) - s(0+)), -; U(0) = 0."""
        T = self.time_factor(t)
        return 0.0 if T == 0.0 else 1.0 - self._unconsolidated(T)

    def settlement(self, t: float) -> float:
        """Downward displacement of the top, m (positive = compression).

        s(t) = s0 + (s_inf - s0) U(t), s0 = load H / (K_v + alpha^2 M) (undrained, at 0+),
        s_inf = load H / K_v (drained).
        """
        return self.undrained_settlement + (
            self.drained_settlement - self.undrained_settlement
        ) * self.degree_of_consolidation(t)

    @property
    def undrained_settlement(self) -> float:
        """s(0+) = load H / (K_v + alpha^2 M), m."""
        m = self.material
        kv_m = m.oedometric_modulus / m.biot_modulus  # K_v / M (0 if M = inf)
        return self.drained_settlement * kv_m / (kv_m + m.biot_coefficient**2)

    @property
    def drained_settlement(self) -> float:
        """s(inf) = load H / K_v, m."""
        return self.load * self.height / self.material.oedometric_modulus

    def time_for_degree(self, degree: float) -> float:
        """Time t (s) at which U(t) = degree, 0 < degree < 1 (brentq on log T)."""
        if not 0.0 < degree < 1.0:
            raise ValueError("degree must lie in (0, 1)")
        f = lambda s: 1.0 - self._unconsolidated(math.exp(s)) - degree  # noqa: E731
        s = brentq(f, math.log(1e-16), math.log(60.0), xtol=1e-13, rtol=1e-15)
        return math.exp(s) * self.height**2 / self.consolidation_coefficient

    def vertical_displacement(self, y: ArrayLike, t: float) -> np.ndarray:
        """u_y(y, t), m (negative = downward); u_y(0) = 0, u_y(H) = -settlement(t).

        u_y = (alpha int_0^y p dy' - load y) / K_v.
        """
        y = np.asarray(y, dtype=float)
        T = self.time_factor(t)
        m = self.material
        H, p0 = self.height, self.initial_pressure
        integral = y * p0 if T == 0.0 else p0 * H * self._integral_ratio(y / H, T)
        return (m.biot_coefficient * integral - self.load * y) / m.oedometric_modulus


# ---------------------------------------------------------------------------
# Mandel
# ---------------------------------------------------------------------------


def mandel_roots(ratio: float, count: int, start: int = 0) -> np.ndarray:
    """Positive roots alpha_n, n = start .. start+count-1, of tan(a) = ratio * a.

    For ratio = (1 - nu)/(nu_u - nu) > 1 (always, as nu_u < 1), the n-th root
    (n >= 0) lies in (n pi, n pi + pi/2), excluding a = 0 for n = 0, and tends
    to (n + 1/2) pi from below as n or ratio grows. Solved by vectorised
    bisection on the pole-free form g(a) = sin a - ratio a cos a, whose sign
    changes on each bracket (g(n pi) = -ratio n pi (-1)^n, g(n pi + pi/2) = (-1)^n;
    near 0, g ~ (1 - ratio) a < 0); 80 halvings reach machine precision.
    """
    if not ratio > 1.0:
        raise ValueError("ratio must be > 1")
    n = np.arange(start, start + count, dtype=float)
    lo = n * math.pi
    hi = lo + math.pi / 2.0
    lo = np.where(n == 0, 1e-6 * min(1.0, math.sqrt(3.0 * (ratio - 1.0))), lo)
    g = lambda a: np.sin(a) - ratio * a * np.cos(a)  # noqa: E731
    glo = g(lo)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        gm = g(mid)
        left = np.sign(gm) == np.sign(glo)
        lo = np.where(left, mid, lo)
        glo = np.where(left, gm, glo)
        hi = np.where(left, hi, mid)
    return 0.5 * (lo + hi)


class Mandel:
    """Mandel's problem, plane strain, quarter model: specimen |x|<=a, |y|<=b between
    rigid frictionless plates at y=+-b, lateral faces x=+-a traction-free and drained.
    A compressive force is applied at t=0+ to the plates. `force` is the force on the
    half specimen 0<=x<=a per unit thickness (N/m), i.e. F in Cheng & Detournay's
    notation where the total force on the plate is 2F.

    Solution (Mandel 1953; Cheng & Detournay 1988; Abousleiman et al. 1996), with
    T = c t / a^2, alpha_n the roots of tan(alpha_n) = (1-nu)/(nu_u-nu) alpha_n,
    D_n = alpha_n - sin(alpha_n) cos(alpha_n), A_n = sin(alpha_n)/D_n, E_n = exp(-alpha_n^2 T)::

        p      = 2 p0 sum A_n [cos(alpha_n x/a) - cos(alpha_n)] E_n,   p0 = F B (1+nu_u) / (3a)
        s_yy   = -F/a - 2F/a (nu_u-nu)/(1-nu) sum A_n cos(alpha_n x/a) E_n
                 + 2F/a sum A_n cos(alpha_n) E_n                       (s_xx = s_xy = 0)
        u_x    = F/(G a) [nu/2 - nu_u sum A_n cos(alpha_n) E_n] x
                 + F/G sum cos(alpha_n)/D_n sin(alpha_n x/a) E_n
        u_y    = F/(G a) [-(1-nu)/2 + (1-nu_u) sum A_n cos(alpha_n) E_n] y

    c = kappa M K_v / (K_v + alpha^2 M) (Detournay & Cheng 1993), identical to
    Cheng & Detournay's 2 kappa B^2 G (1-nu)(1+nu_u)^2 / (9 (1-nu_u)(nu_u-nu)).

    Limits: undrained (t=0+) p = p0, s_yy = -F/a, u_y(b) = -F (1-nu_u) b / (2 G a),
    u_x(a) = F nu_u / (2G); drained (t -> inf) p = 0, u_y(b) = -F (1-nu) b / (2 G a),
    u_x(a) = F nu / (2G) (uniform sigma_yy = -F/a, sigma_xx = 0, plane-strain elasticity
    with nu_u resp. nu).

    Convergence: terms with alpha_n^2 T > 40 (E_n < 4e-18) are dropped, and roots
    beyond the precomputed `terms` are added on demand, so the series are exact to
    round-off for T >= 40/(pi * max_terms)^2 ~ 1.6e-9 (below that the series are
    truncated at max_terms roots). The pressure and stress series
    converge only conditionally at T = 0, hence t = 0 returns the closed-form
    undrained state. Cost ~ (number of points) x sqrt(40/T)/pi cosines per call.

    Parameters: material, half_width a (m), half_height b (m), force F (N/m,
    compression positive), terms (number of roots precomputed, >= 1).
    """

    max_terms = 50_000
    _CHUNK = 2_000_000  # max. points x terms evaluated at once (memory bound)

    def __init__(self, material: BiotMaterial, half_width: float, half_height: float,
                 force: float, terms: int = 200):
        if not (half_width > 0 and half_height > 0):
            raise ValueError("half_width and half_height must be > 0")
        if int(terms) < 1:
            raise ValueError("terms must be >= 1")
        self.material = material
        self.half_width = float(half_width)
        self.half_height = float(half_height)
        self.force = float(force)
        self.terms = int(terms)
        nu, nu_u = material.poisson_ratio, material.undrained_poisson_ratio
        if not nu_u > nu:
            raise ValueError("nu_u must exceed nu (needs alpha^2 M > 0)")
        self.poisson_ratio, self.undrained_poisson_ratio = nu, nu_u
        self.shear_modulus = material.shear_modulus
        #: p0 = F B (1 + nu_u) / (3a), Pa
        self.initial_pressure = (
            self.force * material.skempton_coefficient * (1.0 + nu_u) / (3.0 * self.half_width)
        )
        #: Mandel's c = kappa M K_v / (K_v + alpha^2 M), m^2/s
        self.consolidation_coefficient = material.consolidation_coefficient
        #: (1 - nu) / (nu_u - nu), the slope in tan(alpha) = ratio * alpha
        self.root_ratio = (1.0 - nu) / (nu_u - nu)
        self._all_roots = mandel_roots(self.root_ratio, self.terms)

    @property
    def roots(self) -> np.ndarray:
        """The first `terms` roots alpha_n of tan(alpha) = (1-nu)/(nu_u-nu) alpha."""
        r = self._all_roots[: self.terms].copy()
        r.flags.writeable = False
        return r

    def time_factor(self, t: float) -> float:
        """T = c t / a^2, -."""
        return self.consolidation_coefficient * _time(t) / self.half_width**2

    def _modes(self, T: float):
        """Roots with exp(-alpha^2 T) above the cut-off, extending the cache if needed."""
        r = self._all_roots
        while r[-1] ** 2 * T <= _EXP_CUTOFF and r.size < self.max_terms:
            need = int(math.sqrt(_EXP_CUTOFF / T) / math.pi) + 2
            extra = min(max(need, 2 * r.size), self.max_terms) - r.size
            r = np.concatenate([r, mandel_roots(self.root_ratio, extra, start=r.size)])
            self._all_roots = r
        r = r[r * r * T <= _EXP_CUTOFF]
        sc = np.sin(r) * np.cos(r)
        return r, r - sc, np.exp(-r * r * T)

    def _spatial_sum(self, xi: np.ndarray, coef: np.ndarray, r: np.ndarray, fn) -> np.ndarray:
        """sum_n coef_n fn(r_n xi), chunked over n; xi = x/a (any shape)."""
        flat = xi.ravel()
        out = np.zeros_like(flat)
        step = max(1, self._CHUNK // max(1, flat.size))
        for i in range(0, r.size, step):
            out += fn(np.multiply.outer(flat, r[i:i + step])) @ coef[i:i + step]
        return out.reshape(xi.shape)

    def _time_sum(self, T: float) -> float:
        """S(T) = sum A_n cos(alpha_n) E_n (-> (nu_u-nu)/(2(1-nu_u)) as T -> 0)."""
        if T == 0.0:
            nu, nu_u = self.poisson_ratio, self.undrained_poisson_ratio
            return (nu_u - nu) / (2.0 * (1.0 - nu_u))
        r, d, e = self._modes(T)
        return float(np.sum(np.sin(r) * np.cos(r) / d * e))

    def pressure(self, x: ArrayLike, t: float) -> np.ndarray:
        """Excess pore pressure p(x, t), Pa (independent of y; even in x).

        t = 0 returns the undrained p0 everywhere (limit t -> 0+ for |x| < a).
        """
        x = np.asarray(x, dtype=float)
        T = self.time_factor(t)
        if T == 0.0:
            return np.full(x.shape, self.initial_pressure)
        r, d, e = self._modes(T)
        coef = np.sin(r) / d * e
        xi = np.abs(x) / self.half_width
        series = self._spatial_sum(xi, coef, r, np.cos) - float(np.sum(coef * np.cos(r)))
        return 2.0 * self.initial_pressure * series

    def vertical_stress(self, x: ArrayLike, t: float) -> np.ndarray:
        """Total vertical stress sigma_yy(x, t), Pa (tension positive; -F/a at t=0+)."""
        x = np.asarray(x, dtype=float)
        F, a = self.force, self.half_width
        T = self.time_factor(t)
        if T == 0.0:
            return np.full(x.shape, -F / a)
        nu, nu_u = self.poisson_ratio, self.undrained_poisson_ratio
        r, d, e = self._modes(T)
        coef = np.sin(r) / d * e
        xi = np.abs(x) / a
        spatial = self._spatial_sum(xi, coef, r, np.cos)
        return -F / a - 2.0 * F / a * (nu_u - nu) / (1.0 - nu) * spatial + 2.0 * F / a * self._time_sum(T)

    def vertical_strain(self, t: float) -> float:
        """Uniform eps_yy(t), - (negative = shortening)."""
        T = self.time_factor(t)
        nu, nu_u = self.poisson_ratio, self.undrained_poisson_ratio
        G, F, a = self.shear_modulus, self.force, self.half_width
        return F / (G * a) * (-(1.0 - nu) / 2.0 + (1.0 - nu_u) * self._time_sum(T))

    def vertical_displacement(self, y: ArrayLike, t: float) -> np.ndarray:
        """u_y(y, t) = eps_yy(t) y, m (origin fixed at the specimen centre)."""
        return self.vertical_strain(t) * np.asarray(y, dtype=float)

    def plate_displacement(self, t: float) -> float:
        """u_y at y = b, m (negative = downward)."""
        return self.vertical_strain(t) * self.half_height

    def horizontal_displacement(self, x: ArrayLike, t: float) -> np.ndarray:
        """u_x(x, t), m (odd in x; positive = outward for x > 0)."""
        x = np.asarray(x, dtype=float)
        nu, nu_u = self.poisson_ratio, self.undrained_poisson_ratio
        G, F, a = self.shear_modulus, self.force, self.half_width
        T = self.time_factor(t)
        if T == 0.0:
            return F * nu_u / (2.0 * G * a) * x
        r, d, e = self._modes(T)
        wave = self._spatial_sum(x / a, np.cos(r) / d * e, r, np.sin)
        return F / (G * a) * (nu / 2.0 - nu_u * self._time_sum(T)) * x + F / G * wave

    def lateral_displacement(self, t: float) -> float:
        """u_x at x = a, m (positive = outward bulging)."""
        nu, nu_u = self.poisson_ratio, self.undrained_poisson_ratio
        T = self.time_factor(t)
        return self.force / self.shear_modulus * (nu / 2.0 + (1.0 - nu_u) * self._time_sum(T))


# --------------------------------------------------------------------------- fracture mechanics
def griffith_critical_stress(plane_strain_modulus: float, energy_release_rate: float,
                             half_length: float, width_factor: float = 1.0) -> float:
    """Remote tension (Pa) at which a crack of half-length a (m) starts to grow (Griffith).

    K_I = F σ sqrt(π a) reaches K_IC = sqrt(E' G_c) (Irwin), E' = E/(1 − ν²) (Pa), G_c in
    J/m²; F = 1 in an infinite plate. By superposition, a uniform pressure on the crack faces
    of an otherwise unloaded plate gives the same K_I, so this is also the critical pressure.
    """
    return math.sqrt(plane_strain_modulus * energy_release_rate / (math.pi * half_length)) \
        / width_factor


def centre_crack_width_factor(half_length: float, width: float) -> float:
    """F = sqrt(sec(π a / W)) of a centre crack 2a in a strip of width W (Feddersen 1966).

    Tada, Paris & Irwin (2000), *The Stress Analysis of Cracks Handbook*, p. 2.2: within 0.3 %
    for a/W ≤ 0.35 of the strip with free sides under remote tension.
    """
    ratio = half_length / width
    if not 0 <= ratio < 0.5:
        raise ValueError(f"a/W = {ratio!r} must lie in [0, 0.5)")
    return math.sqrt(1 / math.cos(math.pi * ratio))


def sneddon_opening(x: ArrayLike, half_length: float, net_pressure: float,
                    plane_strain_modulus: float) -> np.ndarray:
    """Opening w(x) (m) of a crack −a < x < a under a uniform net pressure p (Pa), infinite
    plate: w = 4 p a/E' sqrt(1 − x²/a²) (Sneddon 1946); zero outside the crack. Its area
    is ∫ w dx = 2π p a²/E'."""
    x = np.asarray(x, dtype=float)
    inside = np.clip(1 - (x / half_length) ** 2, 0.0, None)
    return 4 * net_pressure * half_length / plane_strain_modulus * np.sqrt(inside)


def _symmetric_pressure(positions: ArrayLike, net_pressure: ArrayLike,
                        half_length: float) -> tuple[Callable[[float], float], np.ndarray]:
    """p(|x|) (Pa) interpolated linearly between the samples, held at the last sample's value
    beyond it (up to the tip), and the angles θ = arcsin(s/a) of the samples inside the crack
    (the kinks of p(a sin θ), for the quadrature), for the integrals below."""
    a = _positive("half_length", half_length)
    s, p = np.asarray(positions, dtype=float), np.asarray(net_pressure, dtype=float)
    if s.ndim != 1 or s.shape != p.shape or s.size == 0:
        raise ValueError(f"positions and net_pressure must be 1D arrays of one length; got "
                         f"shapes {s.shape} and {p.shape}")
    if np.any(s < 0) or np.any(s > a * (1 + 1e-12)):
        raise ValueError(f"positions must lie in [0, half_length = {a!r}]; got "
                         f"[{s.min()!r}, {s.max()!r}]")
    order = np.argsort(s)
    s, p = s[order], p[order]
    return lambda x: float(np.interp(x, s, p)), np.arcsin(np.clip(s[(s > 0) & (s < a)] / a, 0, 1))


def _piecewise_quad(integrand: Callable[[float], float], kinks: np.ndarray) -> float:
    """∫_0^{π/2} integrand dθ, by adaptive quadrature (scipy) between consecutive kinks."""
    edges = np.unique(np.concatenate([[0.0], kinks, [math.pi / 2]]))
    return float(sum(quad(integrand, lo, hi)[0] for lo, hi in zip(edges[:-1], edges[1:])))


def crack_stress_intensity(positions: ArrayLike, net_pressure: ArrayLike,
                           half_length: float) -> float:
    """K_I (Pa m^½) at the tips of a crack −a < x < a in an infinite plate whose faces carry
    the symmetric net pressure p(|x|) (Pa), sampled at ``positions`` (distances from the
    centre, m; :func:`_symmetric_pressure`):

        K_I = 2 sqrt(a/π) ∫_0^a p(s) ds / sqrt(a² − s²) = 2 sqrt(a/π) ∫_0^{π/2} p(a sin θ) dθ

    (the weight function of the centre crack, Tada, Paris & Irwin 2000, p. 5.1). A uniform p
    gives p sqrt(π a). For a hydraulic fracture's computed pressure it is the stress intensity
    the crack grows at (LEFM), to compare with its toughness."""
    p, kinks = _symmetric_pressure(positions, net_pressure, half_length)
    value = _piecewise_quad(lambda theta: p(half_length * math.sin(theta)), kinks)
    return 2 * math.sqrt(half_length / math.pi) * value


def crack_centre_opening(positions: ArrayLike, net_pressure: ArrayLike, half_length: float,
                         plane_strain_modulus: float) -> float:
    """Opening w(0) (m) at the centre of a crack −a < x < a in an infinite plate under the
    symmetric net pressure p(|x|) (Pa) of :func:`crack_stress_intensity`:

        w(0) = (4/(π E')) ∫_0^a p(s) ln((a + r)/(a − r)) ds,   r = sqrt(a² − s²)

    (the opening of a pair of point loads ±s, integrated; Tada, Paris & Irwin 2000, p. 5.1),
    i.e. (4 a/(π E')) ∫_0^{π/2} p(a sin θ) cos θ · 2 ln cot(θ/2) dθ. A uniform p gives
    4 p a/E' (Sneddon)."""
    e = _positive("plane_strain_modulus", plane_strain_modulus)
    p, kinks = _symmetric_pressure(positions, net_pressure, half_length)
    value = _piecewise_quad(lambda theta: p(half_length * math.sin(theta)) * math.cos(theta)
                            * 2 * math.log(1 / math.tan(theta / 2)), kinks)
    return 4 * half_length / (math.pi * e) * value


# -------------------------------------------------------------------- hydraulic fracture (KGD)
# Plane-strain (KGD) fracture −l < x < l in an infinite elastic solid, driven by a fluid injected at
# x = 0 at the TOTAL rate Q0 (m²/s per unit height; each wing takes Q0/2). SI units; p is the net
# pressure p_f − σ_0 (Pa). Material groups: E' = E/(1 − ν²), K' = 4 sqrt(2/π) K_IC, μ' = 12 μ,
# power law τ = k γ̇ⁿ with M' = 2^{n+1} (2n+1)ⁿ k / nⁿ, Carter C' = 2 C_L. Equations (Detournay
# 2016, Annu. Rev. Fluid Mech. 48, 311-339; Adachi & Detournay 2002, Int. J. Numer. Anal. Methods
# Geomech. 26, 579-604):
#   elasticity   p(x) = E'/(4π) ⨍ ∂w/∂s ds / (x − s)
#   lubrication  ∂w/∂t + ∂q/∂x + g = 0 (g: leak-off),  q |q|^{n−1} = −(w^{2n+1}/M') ∂p/∂x
#                (n = 1: q = −w³/μ' ∂p/∂x)
#   tips         w → (K'/E') sqrt(l − |x|) (K_I = K_IC); volume ∫ w dx = Q0 t − leaked volume.
# Every solution here is self-similar: l = γ L(t), w = W(t) Ω(ξ), p = P(t) Π(ξ), ξ = x/l, with
# W = ε L, P = ε E' and, in these variables, Π = (1/(4πγ)) ⨍ Ω'(s) ds/(ξ − s) and, without
# leak-off, γ ∫ Ω dξ = 1.
#
# Numerics (own, verified in tests/test_analytical_kgd.py). The opening is a sum of functions whose
# pressures are known in closed form (G = γ Π), and the lubrication equation is enforced at
# Chebyshev points ξ_j = cos θ_j, θ_j = (j + 1/2) π/(2M):
#   (1 − ξ²)^β ↔ G = β B(1/2, β)/(2π) ₂F₁(1/2 − β, 1; 1/2; ξ²)   (tip power β; polynomial G
#        for β = 1/2 + k)
#   sin(nθ), n odd ↔ G = n sin(nθ)/(4 sin θ)                      (Chebyshev, ξ = cos θ)
#   Ω** = 4r + 2ξ² L, L = ln((1 − r)/(1 + r)), r = sqrt(1 − ξ²) ↔ G = 2 − π|ξ|   (inlet flux jump;
#        Adachi & Detournay 2002)
#   Ω₃ = 2r + ξ⁴ L ↔ G = 7/12 + 3/2 ξ² − π|ξ|³                    (next inlet term; this work)
#   Ω_log = 4r + 4|ξ| arcsin|ξ| − 2π ↔ G = −ln(2r)               (viscous log-pressure at a
#        tough tip)


def _positive(name: str, value: float) -> float:
    """A finite value > 0, else ValueError naming it."""
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name} = {value!r} must be a finite number > 0")
    return v


def scaled_toughness(fracture_toughness: float) -> float:
    """K' = 4 sqrt(2/π) K_IC (Pa m^½) from the mode-I toughness K_IC (Pa m^½)."""
    return 4.0 * math.sqrt(2.0 / math.pi) * _positive("fracture_toughness", fracture_toughness)


def scaled_viscosity(viscosity: float) -> float:
    """μ' = 12 μ (Pa s) from the dynamic viscosity μ (Pa s)."""
    return 12.0 * _positive("viscosity", viscosity)


def scaled_consistency(consistency: float, flow_index: float) -> float:
    """M' = 2^{n+1} (2n+1)ⁿ k / nⁿ (Pa sⁿ) of a power-law fluid τ = k γ̇ⁿ (k in Pa sⁿ);
    n = 1 gives μ' = 12 μ."""
    n = _flow_index(flow_index)
    return 2.0 ** (n + 1) * (2 * n + 1) ** n / n**n * _positive("consistency", consistency)


def _flow_index(flow_index: float) -> float:
    n = float(flow_index)
    if not 0.0 < n <= 1.0:
        raise ValueError(f"flow_index = {flow_index!r} must lie in (0, 1] "
                         "(shear-thinning or Newtonian)")
    return n


def kgd_dimensionless_toughness(plane_strain_modulus: float, scaled_toughness: float,
                                scaled_viscosity: float, total_rate: float) -> float:
    """K_m = K' / (E'³ μ' Q0)^{1/4} (-), with Q0 the TOTAL injection rate (m²/s, both wings).

    Constant in time for a Newtonian fluid without leak-off; K_m ≲ 1 viscosity-, K_m ≳ 4
    toughness-dominated (Detournay 2016). Seed case (Li et al., seed 003, Table 1: E' = 56 GPa,
    K_IC = 1.70 MPa m^½, Q0 = 2e-7 m²/s; μ = 500, 100, 0.06 cP): this total-rate convention
    gives K_m = 1.424, 2.129, 13.61 against the seed's 1.44, 2.15, 13.77 (1.1-1.2 % higher
    for all three: a difference in E', K_IC or Q0 as evaluated there, not in the convention;
    E' = 55.2 GPa reproduces them within 0.2 %). The one-wing
    rate Q0/2 would give 2^{1/4} times more (1.693, 2.532, 16.18), so the seed, like Dontsov
    (2017), counts Q0 for both wings.
    """
    e = _positive("plane_strain_modulus", plane_strain_modulus)
    k = float(scaled_toughness)
    if not (math.isfinite(k) and k >= 0):
        raise ValueError(f"scaled_toughness = {scaled_toughness!r} must be a finite number >= 0")
    mu = _positive("scaled_viscosity", scaled_viscosity)
    q0 = _positive("total_rate", total_rate)
    return k / (e**3 * mu * q0) ** 0.25


@dataclass(frozen=True)
class KGDSolution:
    """Self-similar KGD solution: l(t) = γ L1 t^a, w(x, t) = W1 t^b Ω(x/l), p = P1 t^c Π(x/l).

    SI units (t in s, x and l in m, w in m, p in Pa). ``opening_shape`` Ω and
    ``pressure_shape`` Π take ξ = x/l in [-1, 1] (arrays); Ω(±1) = 0.
    """

    regime: str  #: "M", "M(n=...)", "K", "MK(K_m=...)", "M~", "K~"
    gamma: float  #: γ, half-length in units of L(t)
    length_scale: float  #: L1 = L(1 s), m s^-a
    length_exponent: float  #: a
    opening_scale: float  #: W1, m s^-b
    opening_exponent: float  #: b
    pressure_scale: float  #: P1, Pa s^-c
    pressure_exponent: float  #: c
    opening_shape: Callable[[np.ndarray], np.ndarray] = field(repr=False)
    pressure_shape: Callable[[np.ndarray], np.ndarray] = field(repr=False)

    def half_length(self, t: float) -> float:
        """l(t), m."""
        return self.gamma * self.length_scale * _positive("t", t) ** self.length_exponent

    def opening(self, x: ArrayLike, t: float) -> np.ndarray:
        """w(x, t), m; zero for |x| >= l."""
        xi = np.asarray(x, dtype=float) / self.half_length(t)
        w = self.opening_scale * t**self.opening_exponent * self.opening_shape(np.clip(xi, -1, 1))
        return np.where(np.abs(xi) < 1, w, 0.0)

    def net_pressure(self, x: ArrayLike, t: float) -> np.ndarray:
        """p(x, t), Pa, for |x| < l (NaN outside the fracture)."""
        xi = np.asarray(x, dtype=float) / self.half_length(t)
        inside = np.abs(xi) < 1
        pi = self.pressure_shape(np.where(inside, xi, 0.0))
        return np.where(inside, self.pressure_scale * t**self.pressure_exponent * pi, np.nan)

    def inlet_opening(self, t: float) -> float:
        """w(0, t), m."""
        return float(self.opening(0.0, t))

    def inlet_pressure(self, t: float) -> float:
        """p(0, t), Pa."""
        return float(self.net_pressure(0.0, t))


# -- basis functions: each returns (Ω, G, dG/dξ, ∫_ξ^1 Ω) at x = |ξ|, one column per function
def _power_terms(betas: np.ndarray, x: np.ndarray):
    z = x[:, None] ** 2
    c = betas * beta(0.5, betas) / (2 * math.pi)
    return ((1 - z) ** betas, c * hyp2f1(0.5 - betas, 1.0, 0.5, z),
            c * 4 * (0.5 - betas) * x[:, None] * hyp2f1(1.5 - betas, 2.0, 1.5, z),
            0.5 * beta(0.5, betas + 1) * (1 - betainc(0.5, betas + 1, z)))


def _sine_terms(modes: np.ndarray, x: np.ndarray):
    th = np.arccos(x)[:, None]
    u = eval_chebyu(modes - 1, x[:, None])  # sin(nθ)/sin θ
    with np.errstate(divide="ignore", invalid="ignore"):  # dG only at collocation points |ξ| < 1
        du = (modes * eval_chebyt(modes, x[:, None]) - x[:, None] * u) / (x[:, None] ** 2 - 1)
    low = np.where(modes > 1, modes - 1, 1)
    integral = 0.5 * (np.where(modes > 1, np.sin(low * th) / low, th)
                      - np.sin((modes + 1) * th) / (modes + 1))
    return np.sin(modes * th), modes * u / 4, modes * du / 4, integral


def _inlet_terms(x: np.ndarray):
    r, a = np.sqrt(1 - x * x), np.arcsin(x)
    lg = 2 * np.log(np.where(x > 0, x, 1) / (1 + r))  # L = ln((1 − r)/(1 + r)) = 2 ln(x/(1 + r))
    i2 = 2 * math.pi / 3 - 8 / 3 * x * r - 4 / 3 * a - 2 / 3 * x**3 * lg
    i4 = 17 * math.pi / 40 - x**5 / 5 * lg - x * r - a \
        + 0.4 * (3 * a / 8 - x * r / 2 + x * r * (1 - 2 * x * x) / 8)
    return (np.column_stack([4 * r + 2 * x * x * lg, 2 * r + x**4 * lg]),
            np.column_stack([2 - math.pi * x, 7 / 12 + 1.5 * x * x - math.pi * x**3]),
            np.column_stack([np.full_like(x, -math.pi), 3 * x - 3 * math.pi * x * x]),
            np.column_stack([i2, i4]))


def _log_terms(x: np.ndarray):
    r, a = np.sqrt(1 - x * x), np.arcsin(x)
    with np.errstate(divide="ignore"):
        g, dg = -np.log(2 * r), x / r**2
    integral = -math.pi / 2 - 3 * x * r - (1 + 2 * x * x) * a + 2 * math.pi * x
    return 4 * r + 4 * x * a - 2 * math.pi, g, dg, integral


@dataclass(frozen=True)
class _Profile:
    """Ω(ξ) = Σ a_k (1 − ξ²)^{β_k} + Σ b_n sin(nθ) + B Ω** + B₃ Ω₃ + C Ω_log and its G = γ Π."""

    powers: tuple[float, ...] = ()
    modes: int = 0  # sine modes n = 1, 3, ..., 2 modes − 1
    log: bool = False  # with Ω_log and without Ω₃ (which the sine modes already represent)
    coefficients: tuple[float, ...] = ()

    def terms(self, x: np.ndarray):
        parts = []
        if self.powers:
            parts.append(_power_terms(np.array(self.powers), x))
        if self.modes:
            parts.append(_sine_terms(2.0 * np.arange(self.modes) + 1, x))
        parts.append([v[:, :1] if self.log else v for v in _inlet_terms(x)])
        if self.log:
            parts.append(tuple(v[:, None] for v in _log_terms(x)))
        return [np.hstack([p[i] for p in parts]) for i in range(4)]

    def volume(self) -> np.ndarray:
        """∫_{-1}^{1} of each basis function."""
        v = [beta(0.5, np.array(self.powers) + 1)] if self.powers else []
        if self.modes:
            v.append(np.r_[math.pi / 2, np.zeros(self.modes - 1)])
        v.append([4 * math.pi / 3, -math.pi] if self.log else [4 * math.pi / 3, 17 * math.pi / 20])
        return np.concatenate(v)

    def _at(self, xi: ArrayLike, which: int) -> np.ndarray:
        xi = np.asarray(xi, dtype=float)
        x = np.minimum(np.abs(xi).ravel(), 1.0)
        return (self.terms(x)[which] @ np.asarray(self.coefficients)).reshape(xi.shape)

    def opening(self, xi: ArrayLike) -> np.ndarray:
        return self._at(xi, 0)

    def pressure(self, xi: ArrayLike) -> np.ndarray:
        """G(ξ) = γ Π(ξ)."""
        return self._at(xi, 1)


def _collocation(m: int) -> np.ndarray:
    return np.cos((np.arange(m) + 0.5) * math.pi / (2 * m))


#: Tip-power and half-integer terms of the vertex series (8 each: γ, Ω(0), Π(0) converged to ~1e-7).
_VERTEX_TERMS = 8


def _vertex_powers(alpha: float) -> tuple[float, ...]:
    """Exponents α + k (tip) and 3/2 + k (K_I-free smooth-pressure part), k < _VERTEX_TERMS."""
    k = range(_VERTEX_TERMS)
    return tuple(alpha + i for i in k) + tuple(1.5 + i for i in k)


@lru_cache(maxsize=16)
def _viscosity_vertex(n: float) -> tuple[float, _Profile]:
    """γ and Ω of the power-law M vertex (least squares at 4 points per unknown).

    Ω^{2n+1} (−Π') = γ^{n+1} [∫_ξ^1 Ω + (n+1)/(n+2) ξ Ω]ⁿ, γ ∫ Ω = 1, Ω ~ (1 − ξ)^{2/(2+n)} at the
    tip; solved in the velocity form Ω^{(n+1)/n} (−G')^{1/n} = γ^{(n+2)/n} (∫_ξ^1 Ω/Ω + b ξ)."""
    alpha, b = 2 / (2 + n), (n + 1) / (n + 2)
    powers = _vertex_powers(alpha)
    shape = _Profile(powers=powers)
    x = _collocation(4 * (len(powers) + 2))
    om, _, dg, integral = shape.terms(x)
    vol = shape.volume()

    def residual(c):
        o, d = om @ c, dg @ c
        velocity = o ** ((n + 1) / n) * np.sign(-d) * np.abs(d) ** (1 / n)
        return velocity - (1 / (vol @ c)) ** ((n + 2) / n) * ((integral @ c) / o + b * x)

    guess = np.zeros(len(powers) + 2)
    guess[0], guess[len(powers)] = 1.06, 0.04  # ≈ the Newtonian solution's leading terms
    c = least_squares(residual, guess, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15).x
    return 1 / (vol @ c), _Profile(powers=powers, coefficients=tuple(c))


@lru_cache(maxsize=1)
def _leakoff_viscosity_vertex() -> _Profile:
    """Ω of the M̃ vertex with w = (μ' Q0 l²/E')^{1/4} Ω, p = E' (μ' Q0 l²/E')^{1/4}/l · G:
    Ω³ (−G') = arccos(ξ)/π (the flux of Carter leak-off, storage neglected), Ω ~ (1 − ξ)^{5/8}."""
    powers = _vertex_powers(5 / 8)
    shape = _Profile(powers=powers)
    x = _collocation(4 * (len(powers) + 2))
    om, _, dg, _ = shape.terms(x)
    flux = np.arccos(x) / math.pi
    guess = np.zeros(len(powers) + 2)
    guess[0], guess[len(powers)] = 1.4, 0.04
    c = least_squares(lambda c: (om @ c) ** 3 * -(dg @ c) / flux - 1, guess, method="lm",
                      xtol=1e-15, ftol=1e-15, gtol=1e-15).x
    return _Profile(powers=powers, coefficients=tuple(c))


#: Chebyshev modes of the transition solution; γ converged to < 1e-5 (K_m = 0.5) .. 1e-8 (K_m ≥ 4).
_TRANSITION_MODES = 256
#: Smallest K_m solved: below it the tip boundary layer (~K_m⁶ l) needs far more modes.
KGD_TRANSITION_MIN_KM = 0.5


def _transition_newton(km: float, n: int, guess: np.ndarray | None):
    """Newton for Ω³ G' + γ³ (∫_ξ^1 Ω + 2/3 ξ Ω) = 0 at n+1 points, γ ∫ Ω = 1 and the tip
    Ω → K_m sqrt(γ (1 − ξ)) (K_I = K_IC), from `guess` or the K vertex; returns (x, converged)."""
    shape = _Profile(modes=n, log=True)
    size = n + 2  # coefficients: n sine modes, Ω**, Ω_log
    x = _collocation(size - 1)
    om, _, dg, integral = shape.terms(x)
    vol = shape.volume()
    tip = np.r_[2.0 * np.arange(n) + 1, 0.0, 0.0]  # Ω/sqrt(2(1 − ξ)) at ξ → 1: Σ n b_n
    rows = size - 1

    def equations(p):
        c, g = p[:size], p[size]
        o, d, i = om @ c, dg @ c, integral @ c
        flux = i + 2 / 3 * x * o
        res = np.r_[o**3 * d + g**3 * flux, g * (vol @ c) - 1, tip @ c - km * math.sqrt(g / 2)]
        jac = np.zeros((size + 1, size + 1))
        jac[:rows, :size] = (3 * o**2 * d)[:, None] * om + (o**3)[:, None] * dg \
            + g**3 * (integral + (2 / 3 * x)[:, None] * om)
        jac[:rows, size] = 3 * g**2 * flux
        jac[rows, :size], jac[rows, size] = g * vol, vol @ c
        jac[rows + 1, :size], jac[rows + 1, size] = tip, -km / (2 * math.sqrt(2 * g))
        return res, jac

    if guess is None:  # K vertex with the length of the nearer vertex
        guess = np.zeros(size + 1)
        guess[size] = min(0.6154, (2 * math.sqrt(2) / (math.pi * km)) ** (2 / 3))
        guess[0] = 2 / (math.pi * guess[size])
    sol = root(equations, guess, jac=True, method="hybr", options={"xtol": 1e-13})
    c, g = sol.x[:size], sol.x[size]
    flux_scale = g**3 * np.max(np.abs(integral @ c + 2 / 3 * x * (om @ c))) if g > 0 else 0.0
    ok = (g > 0 and np.all(om @ c > 0) and np.max(np.abs(sol.fun[:rows])) < 1e-9 * flux_scale
          and np.max(np.abs(sol.fun[rows:])) < 1e-10 * max(1.0, km))
    return sol.x, ok


@lru_cache(maxsize=64)
def _transition(km: float, modes: int = _TRANSITION_MODES) -> tuple[float, _Profile]:
    p, ok = _transition_newton(km, modes, None)
    if not ok:  # continuation from the toughness side, where Newton converges from the K vertex
        p = None
        for k in np.geomspace(max(4.0, km), km, 12):
            p, ok = _transition_newton(float(k), modes, p)
    if not ok:
        raise RuntimeError(f"KGD transition solution did not converge for K_m = {km}")
    return float(p[-1]), _Profile(modes=modes, log=True, coefficients=tuple(p[:-1]))


def _self_similar(regime, gamma, length, exponents, e_prime, eps, omega, pi) -> KGDSolution:
    """KGDSolution with L = length t^a, ε = eps t^(b−a), W = ε L, P = E' ε; (a, b) = exponents."""
    a, b = exponents
    return KGDSolution(regime, float(gamma), length, a, eps * length, b, e_prime * eps, b - a,
                       omega, pi)


def kgd_power_law_viscosity_vertex(plane_strain_modulus: float, scaled_consistency: float,
                                   flow_index: float, total_rate: float) -> KGDSolution:
    """Viscosity-dominated (M) vertex for a power-law fluid, zero toughness, impermeable rock.

    Q0 = ``total_rate`` is the TOTAL rate (m²/s, both wings; one wing gets Q0/2); M' (Pa sⁿ)
    from :func:`scaled_consistency`. Scaling (Adachi & Detournay 2002):
    L = (E' Q0^{n+2} t^{2n+2}/M')^{1/(2n+4)}, ε = (M'/(E' tⁿ))^{1/(n+2)}, so
    l ∝ t^{(n+1)/(n+2)}, w ∝ t^{1/(n+2)}, p ∝ t^{−n/(n+2)}; tip w ~ (l − x)^{2/(n+2)}.
    Numerical self-similar solution (see the section notes); its lubrication residual is < 1e-4
    for n >= 0.6 (2e-4 next to the inlet), 1e-3 at n = 0.2. This work: n = 1: γ = 0.615411,
    Ω(0) = 1.125835, Π(0) = 0.544817; n = 0.8: γ = 0.627728, Ω(0) = 1.126880, Π(0) = 0.555615.
    """
    e = _positive("plane_strain_modulus", plane_strain_modulus)
    m = _positive("scaled_consistency", scaled_consistency)
    n = _flow_index(flow_index)
    q0 = _positive("total_rate", total_rate)
    gamma, shape = _viscosity_vertex(n)
    length = (e * q0 ** (n + 2) / m) ** (1 / (2 * n + 4))
    eps = (m / e) ** (1 / (n + 2))
    return _self_similar("M" if n == 1 else f"M(n={n:g})", gamma, length,
                         ((n + 1) / (n + 2), 1 / (n + 2)), e, eps,
                         shape.opening, lambda xi: shape.pressure(xi) / gamma)


def kgd_viscosity_vertex(plane_strain_modulus: float, scaled_viscosity: float,
                         total_rate: float) -> KGDSolution:
    """Viscosity-dominated (M) vertex, Newtonian fluid, zero toughness, impermeable rock.

    Q0 = ``total_rate`` is the TOTAL rate (m²/s, both wings; one wing gets Q0/2), μ' = 12 μ.
    l = γ_m0 (E' Q0³ t⁴/μ')^{1/6}, w = (μ' Q0³ t²/E')^{1/6} Ω_m0(ξ), p = (E'² μ'/t)^{1/3} Π_m0(ξ).
    This work (numerical, see the section notes): γ_m0 = 0.615411, Ω_m0(0) = 1.125835,
    Π_m0(0) = 0.544817, tip Ω_m0 → β_m (2/3)^{1/3} γ_m0 (1 − ξ)^{2/3}, β_m = 2^{1/3} 3^{5/6}.
    Published, all in this total-rate scaling: γ_m0 = 0.6152 (Adachi & Detournay 2002;
    Garagash & Detournay 2005 use 0.61524), Ω_m0(0) = 1.1265 and γ_m0 = 0.6159 (Dontsov 2017,
    vertex formulas of his published KGD code); the truncated series of Adachi & Detournay
    (7 Gegenbauer terms) and Garagash & Detournay (3 terms) give Ω_m0(0) = 1.1233 and 1.1329 and
    miss the volume balance by 0.3 % and 0.7 %.
    """
    mu = _positive("scaled_viscosity", scaled_viscosity)
    return kgd_power_law_viscosity_vertex(plane_strain_modulus, mu, 1.0, total_rate)


def kgd_toughness_vertex(plane_strain_modulus: float, scaled_toughness: float,
                         total_rate: float) -> KGDSolution:
    """Toughness-dominated (K) vertex: zero viscosity, impermeable rock (Spence & Sharp 1985;
    Garagash 2006, Eng. Fract. Mech. 73, 456-481).

    Q0 = ``total_rate`` is the TOTAL rate (m²/s, both wings; one wing gets Q0/2). Uniform
    pressure with K_I = p sqrt(π l) = K_IC and the elliptic (Sneddon) opening, whose area
    2π p l²/E' = Q0 t: l = γ_k0 (E' Q0 t/K')^{2/3}, w = (K'² Q0 t/E'²)^{1/3} Ω_k0 sqrt(1 − ξ²),
    p = (K'⁴/(E' Q0 t))^{1/3} Π_k0 with γ_k0 = (2 sqrt 2/π)^{2/3} = 0.9324,
    Ω_k0 = π^{−1/3} = 0.6828, Π_k0 = π^{1/3}/8 = 0.1831.
    """
    e = _positive("plane_strain_modulus", plane_strain_modulus)
    k = _positive("scaled_toughness", scaled_toughness)
    q0 = _positive("total_rate", total_rate)
    gamma = (2 * math.sqrt(2) / math.pi) ** (2 / 3)
    omega0, pi0 = math.pi ** (-1 / 3), math.pi ** (1 / 3) / 8
    return _self_similar("K", gamma, (e * q0 / k) ** (2 / 3), (2 / 3, 1 / 3), e,
                         (k**4 / (e**4 * q0)) ** (1 / 3),
                         lambda xi: omega0 * np.sqrt(1 - np.asarray(xi) ** 2),
                         lambda xi: np.full(np.shape(xi), pi0))


def kgd_transition(plane_strain_modulus: float, scaled_toughness: float, scaled_viscosity: float,
                   total_rate: float) -> KGDSolution:
    """Toughness-viscosity (MK) solution, Newtonian fluid, impermeable rock, any K_m >= 0.5.

    Q0 = ``total_rate`` is the TOTAL rate (m²/s, both wings; one wing gets Q0/2). Without leak-off
    the solution is self-similar for every K_m = K'/(E'³ μ' Q0)^{1/4} (Garagash 2006), in the
    viscosity scaling of :func:`kgd_viscosity_vertex`: l = γ(K_m) (E' Q0³ t⁴/μ')^{1/6}, etc.
    Numerical solution (section notes): 256 Chebyshev modes plus the inlet and tip-log terms,
    Newton (scipy root), cached per K_m. γ is converged to ~1e-5 at K_m = 0.5 and to ~1e-8
    for K_m >= 4. It joins the first-order small-toughness solution of Garagash & Detournay
    (2005, J. Appl. Mech. 72, 916-928) near K_m = 0.5 and the small-viscosity one of Garagash
    (2006) for K_m >= 4. This work: γ = 0.57236, 0.50987, 0.16228 and Ω(0) = 1.1749, 1.2837,
    3.9230 at K_m = 1.44, 2.15, 13.77. Below K_m = 0.5 (γ within 0.35 % of the M vertex) use
    :func:`kgd_viscosity_vertex`.
    """
    e = _positive("plane_strain_modulus", plane_strain_modulus)
    mu = _positive("scaled_viscosity", scaled_viscosity)
    q0 = _positive("total_rate", total_rate)
    km = kgd_dimensionless_toughness(e, scaled_toughness, mu, q0)
    if not km >= KGD_TRANSITION_MIN_KM:
        raise ValueError(f"K_m = {km:.4g} (from scaled_toughness = {scaled_toughness!r}) must be "
                         f">= {KGD_TRANSITION_MIN_KM}; use kgd_viscosity_vertex below it")
    gamma, shape = _transition(km)
    return _self_similar(f"MK(K_m={km:.4g})", gamma, (e * q0**3 / mu) ** (1 / 6), (2 / 3, 1 / 3), e,
                         (mu / e) ** (1 / 3), shape.opening, lambda xi: shape.pressure(xi) / gamma)


def kgd_leakoff_vertex(total_rate: float, carter_coefficient: float, plane_strain_modulus: float, *,
                       scaled_viscosity: float | None = None,
                       scaled_toughness: float | None = None) -> KGDSolution:
    """Leak-off-dominated vertex (storage negligible, all injected fluid leaks off): M̃ if
    ``scaled_viscosity`` μ' is given (zero toughness), K̃ if ``scaled_toughness`` K' is given
    (zero viscosity); exactly one of them.

    Q0 = ``total_rate`` is the TOTAL rate (m²/s, both wings; one wing gets Q0/2). Carter leak-off:
    each face loses C_L/sqrt(t − t0(x)) (m/s), so a unit length of fracture loses
    C'/sqrt(t − t0(x)), C' = 2 C_L (``carter_coefficient`` is C_L, m/s^½). Global balance with
    l = a sqrt(t), t0 = x²/a²: Q0 = ∫_{−l}^{l} C' dx/sqrt(t − x²/a²) = π a C', hence, for both
    vertices (Bunger, Detournay & Garagash 2005; Adachi & Detournay 2008)

        l = Q0 sqrt(t)/(π C') = Q0 sqrt(t)/(2π C_L)     (γ = 1/π = 0.3183, L = Q0 t^½/C').

    M̃: q = (Q0/π) arccos(x/l) and the numerical solution of Ω³(−Π') = arccos(ξ)/π (tip
    (1 − ξ)^{5/8}, Lenoach 1995): w = (μ' Q0³ t/(E' C'²))^{1/4} Ω_m̃(ξ),
    p = E' (μ' C'²/(E' Q0 t))^{1/4} Π_m̃(ξ); this work Ω_m̃(0) = 0.81639 (Dontsov 2017: 0.8165),
    Π_m̃(0) = 0.75147.
    K̃: uniform p = K'/(4 sqrt(2 l)), elliptic w: w(0) = (K'⁴ Q0² t/(E'⁴ C'²))^{1/4}/sqrt(2π)
    (Ω_k̃0 = 0.3989), Π_k̃0 = sqrt(π)/(4 sqrt 2) = 0.3133 in the scale (K'⁴ C'²/(Q0² t))^{1/4}.
    """
    q0 = _positive("total_rate", total_rate)
    cp = 2 * _positive("carter_coefficient", carter_coefficient)
    e = _positive("plane_strain_modulus", plane_strain_modulus)
    if (scaled_viscosity is None) == (scaled_toughness is None):
        raise ValueError("give exactly one of scaled_viscosity (M~ vertex) or scaled_toughness "
                         f"(K~ vertex); got {scaled_viscosity!r} and {scaled_toughness!r}")
    length = q0 / cp
    if scaled_viscosity is not None:
        mu = _positive("scaled_viscosity", scaled_viscosity)
        shape = _leakoff_viscosity_vertex()
        root_pi = math.sqrt(math.pi)
        return _self_similar("M~", 1 / math.pi, length, (0.5, 0.25), e,
                             (mu * cp**2 / (e * q0)) ** 0.25,
                             lambda xi: shape.opening(xi) / root_pi,
                             lambda xi: root_pi * shape.pressure(xi))
    k = _positive("scaled_toughness", scaled_toughness)
    omega0, pi0 = 1 / math.sqrt(2 * math.pi), math.sqrt(math.pi) / (4 * math.sqrt(2))
    return _self_similar("K~", 1 / math.pi, length, (0.5, 0.25), e,
                         (k**4 * cp**2 / (e**4 * q0**2)) ** 0.25,
                         lambda xi: omega0 * np.sqrt(1 - np.asarray(xi) ** 2),
                         lambda xi: np.full(np.shape(xi), pi0))
