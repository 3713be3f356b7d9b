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

* :func:`griffith_critical_stress`, :func:`centre_crack_width_factor` and
  :func:`sneddon_opening` -- a straight crack of half-length a in an elastic plate (linear
  elastic fracture mechanics: Griffith 1921, Sneddon 1946, Tada, Paris & Irwin 2000).

Detournay & Cheng (1993), "Fundamentals of poroelasticity", in *Comprehensive Rock
Engineering* vol. 2, ch. 5, is the source of the parameter relations and of c.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq
from scipy.special import erfc, erfcx

__all__ = ["BiotMaterial", "Terzaghi", "Mandel", "mandel_roots"]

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
