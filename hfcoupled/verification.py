"""Comparisons of a run with an analytical solution (``case.benchmark``).

A verification object follows the run: it asks for the times it must see exactly, adds columns
to timeseries.csv at every step, and at the end writes its errors (with the thresholds of the
verification plan, docs/validation.md) into summary.json and its plots.

Thresholds (issue #2, docs/validation.md):
- Terzaghi: relative L2 error of the excess pore pressure < 1% at consolidation degrees
  U = 0.2, 0.5, 0.8; settlement within 1% at every step; early-time pressure excursions outside
  the physical range [0, p_0] below 1% of the load.
- Mandel: centre pressure within 2% of the initial undrained pressure p_0 at every step,
  including the Mandel–Cryer rise above p_0.
- Griffith (issue #3): a crack of half-length a starts to grow under remote tension, or under a
  pressure on its faces, at σ_c = sqrt(E' G_c,eff/(π a))/F within 5 %, G_c,eff = G_c (1 +
  h/(c_w ℓ)) the toughness of the phase-field crack on a mesh of size h (Bourdin, Francfort &
  Marigo 2008, §8.1.1) and F = sqrt(sec(π a/W)) the finite-width factor. The whole load bracket
  of the onset step must lie within the tolerance; the error against the plain σ_c (nominal
  G_c, F = 1) is reported too.
"""

from __future__ import annotations

import math

import numpy as np
import ufl
from mpi4py import MPI

from dolfinx import fem

from . import analytical
from .config import Case, CaseError
from .metrics import PointSampler, gather_p1, line_points


def mesh_energy_factor(case: Case) -> float:
    """G_c,eff/G_c = 1 + h/(c_w ℓ): the phase-field crack's fracture energy on a mesh of size
    h (the damage mesh size; Bourdin, Francfort & Marigo 2008, §8.1.1)."""
    from .config import damage_mesh_size
    from .damage import NORMALISATION

    return 1 + damage_mesh_size(case) / (NORMALISATION[case["damage.functional"]]
                                         * case["damage.length_scale"])


def material(case: Case) -> analytical.BiotMaterial:
    r = case.rock
    return analytical.BiotMaterial(
        young_modulus=r.young_modulus, poisson_ratio=r.poisson_ratio,
        biot_coefficient=r.biot_coefficient, biot_modulus=r.biot_modulus,
        permeability=r.permeability, viscosity=case["fluid.viscosity"])


class Verification:
    """Base: no columns, no required times, no errors."""

    name = "none"
    columns: list[tuple[str, str]] = []
    #: the attributes :meth:`record` accumulates: a checkpoint keeps them
    recorded: tuple[str, ...] = ()

    def state(self) -> dict:
        """What :meth:`record` has accumulated (for a checkpoint)."""
        return {name: getattr(self, name) for name in self.recorded}

    def set_state(self, state: dict) -> None:
        for name in self.recorded:
            setattr(self, name, state[name])

    def required_times(self) -> list[float]:
        return []

    def record(self, time: float, problem) -> dict:
        return {}

    def summary(self) -> dict:
        return {}

    def plot(self, output) -> None:
        pass


class TerzaghiVerification(Verification):
    name = "terzaghi"
    recorded = ("settlement_errors", "excursion", "errors_at_degree", "profiles", "history")
    columns = [("settlement", "m"), ("settlement_analytical", "m"),
               ("pressure_error_l2", "-")]
    degrees = (0.2, 0.5, 0.8)

    def __init__(self, case: Case, problem):
        self.case = case
        self.height = case["domain.height"]
        self.width = case["domain.width"]
        self.load = case["boundary.top.normal_stress"]
        if self.load <= 0:
            raise CaseError(f"boundary.top.normal_stress = {self.load!r} Pa is not allowed with "
                            "case.benchmark = 'terzaghi': the load must be compressive (> 0)")
        if case["rock.permeability"] <= 0:
            raise CaseError("rock.permeability = 0.0 m^2 is not allowed with case.benchmark = "
                            "'terzaghi': consolidation needs a permeable rock")
        self.solution = analytical.Terzaghi(material(case), self.height, self.load)
        self.times = [self.solution.time_for_degree(U) for U in self.degrees]
        if self.times[-1] > case["time.end"]:
            raise CaseError(f"time.end = {case['time.end']!r} s is not allowed with "
                            f"case.benchmark = 'terzaghi': it must reach the time of 80% "
                            f"consolidation, {self.times[-1]:.6g} s")
        msh = problem.domain.mesh
        self.mesh = msh
        # ‖p_h − p‖/‖p‖ of the excess pressure, the series interpolated in P4; forms compiled once
        self.exact = fem.Function(fem.functionspace(msh, ("Lagrange", 4)))
        self.numerical = fem.Function(problem.Q)
        self.error_form = fem.form((self.numerical - self.exact) ** 2 * ufl.dx)
        self.norm_form = fem.form(self.exact**2 * ufl.dx)
        y = np.linspace(0.0, self.height, 201)
        self.profile_y = y
        self.top = PointSampler(msh, [[self.width / 2, self.height]])
        self.line = PointSampler(msh, line_points([self.width / 2, 0], [self.width / 2,
                                                                          self.height], 201))
        self.p0 = case["insitu.pore_pressure"]
        self.errors_at_degree: dict[float, float] = {}
        self.profiles: dict[float, np.ndarray] = {}
        self.settlement_errors: list[float] = []
        self.excursion = 0.0
        self.history: list[tuple[float, float, float]] = []

    def required_times(self):
        return list(self.times)

    def record(self, time, problem):
        u = problem.displacement()
        p = problem.pore_pressure()
        settlement = -float(self.top(u)[0, 1])
        exact_settlement = self.solution.settlement(time)
        self.settlement_errors.append(abs(settlement - exact_settlement) / exact_settlement)
        excess = p.x.array - self.p0
        owned = problem.Q.dofmap.index_map.size_local
        high = self.comm_max(excess[:owned].max()) - self.solution.initial_pressure
        low = -self.comm_min(excess[:owned].min())
        self.excursion = max(self.excursion, high / self.load, low / self.load)
        error = np.nan
        if time > 0:
            self.exact.interpolate(lambda x: self.solution.pressure(x[1], time))
            self.numerical.x.array[:] = p.x.array - self.p0
            error = np.sqrt(self._squared(self.error_form) / self._squared(self.norm_form))
            for U, t in zip(self.degrees, self.times):
                if np.isclose(time, t, rtol=1e-9):
                    self.errors_at_degree[U] = error
                    self.profiles[U] = self.line(p) - self.p0
        self.history.append((time, settlement, exact_settlement))
        return {"settlement": settlement, "settlement_analytical": exact_settlement,
                "pressure_error_l2": 0.0 if np.isnan(error) else error}

    def _squared(self, form) -> float:
        return self.mesh.comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM)

    def comm_max(self, value):
        return self.mesh.comm.allreduce(value, op=MPI.MAX)

    def comm_min(self, value):
        return self.mesh.comm.allreduce(value, op=MPI.MIN)

    def summary(self):
        checks = {}
        for U in self.degrees:
            checks[f"pressure_l2_error_U{int(U * 100)}"] = _check(self.errors_at_degree[U], 0.01)
        checks["settlement_max_relative_error"] = _check(max(self.settlement_errors), 0.01)
        checks["pressure_excursion_over_load"] = _check(self.excursion, 0.01)
        return {"benchmark": "terzaghi",
                "initial_pressure_Pa": self.solution.initial_pressure,
                "consolidation_coefficient_m2_per_s": self.solution.consolidation_coefficient,
                "times_of_degree_s": dict(zip([str(U) for U in self.degrees], self.times)),
                "errors": checks, "passed": all(c["passed"] for c in checks.values())}

    def plot(self, output):
        import matplotlib.pyplot as plt

        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4.2))
        y = self.profile_y
        for U, t in zip(self.degrees, self.times):
            line = ax1.plot(self.profiles[U] / self.load, y, "o", ms=3, markevery=8,
                            label=f"hfcoupled, U = {U:.1f}")[0]
            ax1.plot(self.solution.pressure(y, t) / self.load, y, "-", color=line.get_color(),
                     label="Terzaghi series" if U == self.degrees[0] else None)
        ax1.set_xlabel("excess pore pressure / load")
        ax1.set_ylabel("height y [m]")
        ax1.legend(fontsize=8)
        t, s, s_exact = np.array(self.history).T
        keep = t > 0
        ax2.semilogx(t[keep], s[keep] * 1e3, "o", ms=3, label="hfcoupled")
        tt = np.geomspace(t[keep].min(), t.max(), 200)
        ax2.semilogx(tt, [self.solution.settlement(x) * 1e3 for x in tt], "-",
                     label="Terzaghi series")
        ax2.set_xlabel("time [s]")
        ax2.set_ylabel("settlement [mm]")
        ax2.legend(fontsize=8)
        fig.suptitle(f"Terzaghi consolidation — {self.case['case.name']}")
        fig.tight_layout()
        output.save_figure(fig, "terzaghi.png")


class MandelVerification(Verification):
    name = "mandel"
    recorded = ("history", "profiles")
    columns = [("centre_pressure", "Pa"), ("centre_pressure_analytical", "Pa"),
               ("plate_displacement", "m"), ("plate_displacement_analytical", "m")]
    profile_times = (0.01, 0.1, 0.5, 1.0)  # c t / a²

    def __init__(self, case: Case, problem):
        self.case = case
        self.a = case["domain.width"]
        self.b = case["domain.height"]
        force = case["boundary.top.force"]
        if force <= 0:
            raise CaseError(f"boundary.top.force = {force!r} N/m is not allowed with "
                            "case.benchmark = 'mandel': the force must be compressive (> 0)")
        self.solution = analytical.Mandel(material(case), self.a, self.b, force)
        c = self.solution.consolidation_coefficient
        self.times = [s * self.a**2 / c for s in self.profile_times
                      if s * self.a**2 / c <= case["time.end"]]
        msh = problem.domain.mesh
        self.centre = PointSampler(msh, [[0.0, 0.0]])
        self.line = PointSampler(msh, line_points([0, self.b / 2], [self.a, self.b / 2], 101))
        self.p0 = case["insitu.pore_pressure"]
        self.history = []
        self.profiles = {}

    def required_times(self):
        return list(self.times)

    def record(self, time, problem):
        p = problem.pore_pressure()
        centre = float(self.centre(p)[0]) - self.p0
        exact = float(self.solution.pressure(0.0, time))
        plate = problem.plate_displacement
        plate_exact = float(self.solution.plate_displacement(time))
        self.history.append((time, centre, exact, plate, plate_exact))
        for t in self.times:
            if np.isclose(time, t, rtol=1e-9):
                self.profiles[t] = self.line(p) - self.p0
        return {"centre_pressure": centre + self.p0,
                "centre_pressure_analytical": exact + self.p0,
                "plate_displacement": plate, "plate_displacement_analytical": plate_exact}

    def summary(self):
        t, p, p_exact, w, w_exact = np.array(self.history).T
        p0 = self.solution.initial_pressure
        checks = {"centre_pressure_max_error_over_p0": _check(np.max(np.abs(p - p_exact)) / p0,
                                                             0.02)}
        peak, peak_exact = p.max() / p0, p_exact.max() / p0
        plate_error = np.max(np.abs(w - w_exact)) / np.max(np.abs(w_exact))
        return {"benchmark": "mandel", "initial_pressure_Pa": p0,
                "consolidation_coefficient_m2_per_s": self.solution.consolidation_coefficient,
                "centre_pressure_peak_over_p0": peak,
                "centre_pressure_peak_over_p0_analytical": peak_exact,
                "plate_displacement_max_relative_error": plate_error,
                "mandel_cryer_rise": bool(peak > 1.0),
                "errors": checks,
                "passed": all(c["passed"] for c in checks.values()) and bool(peak > 1.0)}

    def plot(self, output):
        import matplotlib.pyplot as plt

        c = self.solution.consolidation_coefficient
        p0 = self.solution.initial_pressure
        t, p, p_exact, *_ = np.array(self.history).T
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4.2))
        keep = t > 0
        tau = t[keep] * c / self.a**2
        ax1.semilogx(tau, p[keep] / p0, "o", ms=3, label="hfcoupled")
        tt = np.geomspace(tau.min(), tau.max(), 300)
        ax1.semilogx(tt, [self.solution.pressure(0.0, s * self.a**2 / c) / p0 for s in tt], "-",
                     label="Mandel series")
        ax1.axhline(1.0, color="0.6", lw=0.8, ls=":")
        ax1.set_xlabel("c t / a²")
        ax1.set_ylabel("centre pore pressure / p₀")
        ax1.legend(fontsize=8)
        x = np.linspace(0, self.a, 101)
        for time, values in self.profiles.items():
            line = ax2.plot(x / self.a, values / p0, "o", ms=3, markevery=5,
                            label=f"c t/a² = {time * c / self.a**2:.2g}")[0]
            ax2.plot(x / self.a, self.solution.pressure(x, time) / p0, "-",
                     color=line.get_color())
        ax2.set_xlabel("x / a")
        ax2.set_ylabel("pore pressure / p₀")
        ax2.legend(fontsize=8, loc="lower left", title="points: hfcoupled, lines: series")
        fig.suptitle(f"Mandel's problem — {self.case['case.name']}")
        fig.tight_layout()
        output.save_figure(fig, "mandel.png")


class GriffithVerification(Verification):
    """Onset of growth of the one initial crack (``damage.initial_cracks``) under a rising load.

    The load is the remote tension −N(t) of the top side (traction) or the crack pressure p(t).
    Growth has started at the first step in which the tip (:meth:`tip`: the farthest broken
    vertex on the crack's line) moves by more than :attr:`growth` × a: load-controlled
    growth is unstable, so the crack then runs, and the onset lies between the loads of that
    step and the one before. (Before it the tip does not move, but the band widens and its
    damage functional grows: by 30 % on h = ℓ. That growth is no propagation, so the damage
    functional does not tell the onset.) The domain may be a half or a quarter of the plate
    (:class:`config.GriffithCrack`).
    """

    name = "griffith"
    recorded = ("history", "snapshots")
    columns = [("load", "Pa"), ("load_over_critical", "-"), ("crack_tip", "m")]
    broken = 0.95  # d at which a vertex counts as broken, for the tip
    growth = 0.125  # of a, per tip, in one step: a run (the tip does not move before it)
    tolerance = 0.05  # the 5 %

    def __init__(self, case: Case, problem, field):
        from .damage import plane_strain_modulus
        from .config import damage_mesh_size, griffith_crack

        self.case, self.problem, self.field = case, problem, field
        self.crack = griffith_crack(case)
        self.half_length = a = self.crack.half_length
        self.by_pressure = problem.has_crack_pressure
        E = plane_strain_modulus(case["rock.young_modulus"], case["rock.poisson_ratio"])
        gc, ell = case["rock.critical_energy_release_rate"], case["damage.length_scale"]
        self.h, self.ell = damage_mesh_size(case), ell
        self.effective_gc = gc * mesh_energy_factor(case)
        self.width_factor = analytical.centre_crack_width_factor(a, self.crack.plate_width)
        self.plain = analytical.griffith_critical_stress(E, gc, a)
        self.critical = analytical.griffith_critical_stress(E, self.effective_gc, a,
                                                            self.width_factor)
        self.history = []  # (t, load, crack length, tip)
        self.snapshots = {}
        # the vertices on the crack's line (within h of it), and their distance along it from
        # the crack's centre (m)
        space = field.d.function_space
        xy = space.tabulate_dof_coordinates()[:space.dofmap.index_map.size_local, :2]
        centre = self.crack.centre
        self._on_line = np.abs(xy[:, 1] - centre[1]) <= self.h
        self._along = np.abs(xy[self._on_line, 0] - centre[0])

    def tip(self) -> float:
        """Half-length (m) of the crack as broken: the farthest vertex on its line with
        d >= :attr:`broken` from the centre (the band's width does not enter it)."""
        broken = self.field.d.x.array[:self._on_line.size][self._on_line] >= self.broken
        local = self._along[broken].max() if broken.any() else 0.0
        return self.problem.comm.allreduce(local, op=MPI.MAX)

    def load(self, t: float) -> float:
        if self.by_pressure:
            return self.problem.crack_pressure_value
        top = self.case
        return -(top["boundary.top.normal_stress"] + top["boundary.top.normal_stress_rate"] * t)

    def record(self, time, problem):
        load = self.load(time)
        tip = self.tip()
        self.history.append((time, load, self.field.crack_length(), tip))
        if len(self.history) == 1:
            self.snapshots["initial"] = (load, gather_p1(self.field.d))
        return {"load": load, "load_over_critical": load / self.critical, "crack_tip": tip}

    def onset(self):
        """Index of the onset step, or None."""
        tips = np.array([h[3] for h in self.history])
        grown = np.nonzero(np.diff(tips) > self.growth * self.half_length)[0] + 1
        return int(grown[0]) if grown.size else None

    def summary(self):
        self.snapshots["final"] = (self.history[-1][1], gather_p1(self.field.d))
        index = self.onset()
        out = {"benchmark": "griffith", "loading": "crack_pressure" if self.by_pressure
               else "remote_tension", "half_length_m": self.half_length,
               "length_scale_m": self.ell, "h_over_length_scale": self.h / self.ell,
               "half_length_over_length_scale": self.half_length / self.ell,
               "effective_critical_energy_release_rate_J_per_m2": self.effective_gc,
               "width_factor": self.width_factor,
               "critical_stress_Pa": self.critical, "critical_stress_plain_Pa": self.plain,
               "plate_width_m": self.crack.plate_width,
               "copies_of_the_domain": self.crack.copies,
               # of the band in the domain (a symmetry line halves it), damage functional
               "initial_crack_length_m": self.history[0][2],
               "initial_tip_m": self.history[0][3], "final_tip_m": self.history[-1][3],
               "growth_threshold_m": self.growth * self.half_length}
        if index is None or index == 0:
            out.update(propagated=False if index is None else "at the first load",
                       errors={}, passed=False)
            return out
        lower, upper = self.history[index - 1][1], self.history[index][1]
        worst = max(abs(lower - self.critical), abs(upper - self.critical)) / self.critical
        midpoint = (lower + upper) / 2
        checks = {"onset_bracket_error": _check(worst, self.tolerance)}
        out.update(propagated=True, onset_load_lower_Pa=lower, onset_load_upper_Pa=upper,
                   onset_load_Pa=midpoint,
                   relative_error=(midpoint - self.critical) / self.critical,
                   relative_error_plain=(midpoint - self.plain) / self.plain,
                   errors=checks, passed=checks["onset_bracket_error"]["passed"])
        return out

    def plot(self, output):
        if self.problem.comm.rank != 0:  # the snapshots are gathered on rank 0
            return
        import matplotlib.pyplot as plt
        from matplotlib.tri import Triangulation

        _, load, length, tip = np.array(self.history).T
        fig, axes = plt.subplots(1, 3, figsize=(16, 4.4), gridspec_kw={"wspace": 0.5})
        ax = axes[0]
        ax.plot(load / 1e6, tip, "o-", ms=3, label=f"crack tip (farthest d ≥ {self.broken:g})")
        ax.axvline(self.critical / 1e6, color="C1", label="sqrt(E' G_c,eff/(π a))/F")
        ax.axvline(self.plain / 1e6, color="C2", ls="--", label="sqrt(E' G_c/(π a))")
        ax.set_xlabel("crack pressure [MPa]" if self.by_pressure else "remote tension [MPa]")
        ax.set_ylabel("half-length of the broken crack [m]")
        functional = ax.twinx()
        functional.plot(load / 1e6, length, "s:", ms=2.5, color="0.5")
        functional.set_ylabel("crack length (damage functional) [m]" if self.crack.copies == 1
                              else "crack length (damage functional) in the domain "
                              f"(1/{self.crack.copies} of the crack) [m]", color="0.4",
                              fontsize=8)
        ax.legend(fontsize=8, loc="upper left")
        a, centre = self.half_length, self.crack.centre
        for ax, key in zip(axes[1:], ("initial", "final")):
            value, (xy, d) = self.snapshots[key]
            near = ((np.abs(xy[:, 0] - centre[0]) < 2.5 * a)
                    & (np.abs(xy[:, 1] - centre[1]) < 0.75 * a))
            xy, d = _mirrored(xy[near], d[near], self.crack.mirrored_x, self.crack.mirrored_y)
            tri = Triangulation(xy[:, 0], xy[:, 1])
            image = ax.tripcolor(tri, d, shading="gouraud", cmap="inferno_r", vmin=0,
                                 vmax=1)
            ax.set_aspect("equal")
            ax.set_title(f"damage, {key}: load {value / 1e6:.3g} MPa")
            ax.set_xlabel("x [m]")
            ax.set_ylabel("y [m]")
        fig.colorbar(image, ax=axes[1:], shrink=0.8, label="d")
        fig.suptitle(f"Griffith — {self.case['case.name']}: a = {a:g} m, ℓ = {self.ell:g} m, "
                     f"h/ℓ = {self.h / self.ell:.3g}")
        output.save_figure(fig, "griffith.png")


def _mirrored(xy, values, in_x: bool, in_y: bool):
    """Points and values with their mirror images about x = 0 and/or y = 0 (a half or quarter
    model drawn whole); the points on a mirror line are not repeated."""
    for axis, mirror in ((0, in_x), (1, in_y)):
        if mirror:
            off = xy[:, axis] > 1e-9 * np.abs(xy).max()
            image = xy[off].copy()
            image[:, axis] *= -1
            xy, values = np.vstack([xy, image]), np.concatenate([values, values[off]])
    return xy, values


def _check(value: float, tolerance: float) -> dict:
    return {"value": float(value), "tolerance": tolerance, "passed": bool(value < tolerance)}


def for_case(case: Case, problem, field=None) -> Verification:
    kind = case["case.benchmark"]
    if kind == "griffith":
        return GriffithVerification(case, problem, field)
    if kind == "terzaghi":
        return TerzaghiVerification(case, problem)
    if kind == "mandel":
        return MandelVerification(case, problem)
    if kind == "kgd":
        return KGDVerification(case, problem)
    return Verification()


class KGDVerification(Verification):
    """A plane-strain (KGD) hydraulic fracture from one well at a constant rate, against the
    self-similar solution of its regime (:mod:`hfcoupled.analytical`; Q0 the TOTAL rate):

    - Newtonian fluid, no leak-off: K_m = K'/(E'³ μ' Q0)^{1/4}; K_m < 0.5: the M vertex
      (l, w(0) within 5 %, p(0) within 10 %), else the toughness–viscosity solution (l within
      5 %, w(0) within 10 %; for K_m >= 4, the K-vertex regime: l within 3 %, w(0) and p(0)
      within 5 %) — the tolerances of issue #4;
    - power-law fluid, no leak-off: the power-law M vertex (l within 5 %);
    - Carter leak-off: the leak-off-dominated limit l = Q0 sqrt(t)/(2π C_L) (l within 5 %).

    With the well on the left side (x = 0, a roller: :func:`hfcoupled.config.kgd_mirrored`)
    the domain is the right half of the plane and the run one wing of the fracture: the well's
    rate is half the total (Q0 = 2 × rate), l is the extent of Γ_h from the well, and the
    fluid volumes are doubled for t_eff. The symmetry then holds by construction; in the whole
    plane one wing can run ahead of the other (seen on h = ℓ: 0.17 against 0.11 m).

    The run starts from an initial crack holding the fluid volume V_0 of its initial pressure
    (with Carter leak-off, having leaked for leakoff.initial_crack_age T: t_eff adds T);
    the references are taken at the same fluid volume, t_eff = t + V_0/Q0 (they start from
    nothing at t = 0), and the errors over the second half of the run, t >= time.end/2, when
    the initial crack is forgotten. Measured: w(0) and p(0) − σ_n, the aperture and the net
    pressure at the well, and l, the extent of the fracture from the well along the initial
    crack's line: Γ_h's last vertex, continued along the line to where d (P1) falls to the
    ridge threshold d_c that bounds Γ_h (Γ_h itself grows one vertex, h, at a time: at h = ℓ
    that was 7 % of l).

    The references of a regime with toughness use the phase-field crack's toughness on the
    mesh, K_eff = K_IC sqrt(1 + h/(c_w ℓ)) (G_c,eff = G_c (1 + h/(c_w ℓ)), Bourdin, Francfort
    & Marigo 2008, §8.1.1, as for the Griffith check; h the damage mesh size); the errors
    against the nominal K_IC are reported too (``max_relative_errors_nominal_toughness``).
    """

    name = "kgd"
    recorded = ("history",)
    columns = [("effective_time", "s"), ("half_length", "m"),
               ("half_length_reference", "m"), ("inlet_opening_reference", "m"),
               ("inlet_net_pressure_reference", "Pa")]

    def __init__(self, case: Case, problem):
        from .config import damage_mesh_size, kgd_mirrored, kgd_toughness
        from .damage import plane_strain_modulus

        self.case, self.problem = case, problem

        well = case["wells"][0]
        self.wings = 1 if kgd_mirrored(case) else 2  # wings in the domain
        self.rate = float(well["rate"]) * 2 / self.wings  # Q0, both wings
        e_prime = plane_strain_modulus(case["rock.young_modulus"], case["rock.poisson_ratio"])
        self.mesh_size = damage_mesh_size(case)
        self.toughness_factor = math.sqrt(mesh_energy_factor(case))
        nominal = analytical.scaled_toughness(kgd_toughness(case))
        toughness = nominal * self.toughness_factor
        self.closure = case["insitu.s_hmin"]  # isotropic (config checks): σ_n on the crack
        (x0, y0), (x1, y1) = (case["damage.initial_cracks"][0][k] for k in ("start", "end"))
        self.direction = np.array([x1 - x0, y1 - y0]) / math.hypot(x1 - x0, y1 - y0)
        self.well = np.array(well["position"], dtype=float)
        self.line = self._line_sampler(problem.domain.mesh, case)
        self.km = self.effective_km = None
        self.nominal_solution = None  # the same as self.solution where toughness plays no part
        # Carter: the initial crack has leaked for leakoff.initial_crack_age before t = 0,
        # i.e. the volume Q0 T went in before the run (all of it lost, in the vertex)
        self.age = case["leakoff.initial_crack_age"]
        if case["leakoff.model"] == "carter":
            self.regime = "leak-off vertex"
            self.solution, self.nominal_solution = (analytical.kgd_leakoff_vertex(
                self.rate, case["leakoff.carter_coefficient"], e_prime,
                scaled_toughness=k) for k in (toughness, nominal))
            self.tolerances = {"half_length": 0.05}
        elif case["fluid.rheology"] == "power_law":
            n, k = case["fluid.power_law_index"], case["fluid.consistency"]
            self.regime = f"power-law M vertex (n = {n:g})"
            self.solution = analytical.kgd_power_law_viscosity_vertex(
                e_prime, analytical.scaled_consistency(k, n), n, self.rate)
            self.tolerances = {"half_length": 0.05}
        else:
            mu = analytical.scaled_viscosity(case["fluid.viscosity"])
            self.km = analytical.kgd_dimensionless_toughness(e_prime, nominal, mu, self.rate)
            self.effective_km = self.km * self.toughness_factor
            if self.km < analytical.KGD_TRANSITION_MIN_KM:
                self.regime = "M vertex"
                self.solution = analytical.kgd_viscosity_vertex(e_prime, mu, self.rate)
                self.tolerances = {"half_length": 0.05, "inlet_opening": 0.05,
                                   "inlet_net_pressure": 0.10}
            else:
                self.solution, self.nominal_solution = (
                    analytical.kgd_transition(e_prime, k, mu, self.rate)
                    for k in (toughness, nominal))
                if self.km >= 4:
                    self.regime = "toughness-dominated (K_m >= 4)"
                    self.tolerances = {"half_length": 0.03, "inlet_opening": 0.05,
                                       "inlet_net_pressure": 0.05}
                else:
                    self.regime = "toughness-viscosity transition"
                    self.tolerances = {"half_length": 0.05, "inlet_opening": 0.10}
        self.history = []  # (t, t_eff, l, w(0), p(0) − σ_n)
        self.profile = None

    def _line_sampler(self, mesh, case: Case):
        """Points (spaced h/4) on the initial crack's line through the well, across the
        domain, with their distance s from the well (m, signed along the crack)."""
        box = np.array([case["domain.width"], case["domain.height"]])
        reach = []
        for sign in (1.0, -1.0):
            step = sign * self.direction
            with np.errstate(divide="ignore"):
                limits = np.where(step > 0, (box - self.well) / step,
                                  np.where(step < 0, -self.well / step, np.inf))
            reach.append(sign * max(0.0, limits.min() * (1 - 1e-9)))
        count = int(np.ceil((reach[0] - reach[1]) / (self.mesh_size / 4))) + 1
        self.line_s = np.linspace(reach[1], reach[0], count)
        return PointSampler(mesh, self.well + self.line_s[:, None] * self.direction)

    def half_length(self) -> float:
        """l (m): half the fracture's extent along the line, one wing's with the well on the
        symmetry line (class docstring)."""
        s_gamma = (np.asarray(self.problem.gamma.all_points) - self.well) @ self.direction
        damage = self.line(self.problem.damage)
        threshold = self.problem.ridge_threshold
        extent = 0.0
        for sign, end in ((1.0, s_gamma.max()), (-1.0, -s_gamma.min())):
            along = sign * self.line_s
            start = along[along <= end + 1e-12].max(initial=0.0)  # the last sample on Γ_h
            beyond = np.flatnonzero(along >= start - 1e-12)
            beyond = beyond[np.argsort(along[beyond])]
            tip = max(end, 0.0)
            for previous, k in zip(beyond[:-1], beyond[1:]):
                if damage[previous] < threshold:  # Γ_h's end is off the line: keep it
                    break
                if damage[k] < threshold:  # d falls to d_c between the two samples
                    fraction = (damage[previous] - threshold) / (damage[previous] - damage[k])
                    s = self.line_s[previous] + fraction * (self.line_s[k] - self.line_s[previous])
                    tip = max(tip, sign * s)
                    break
            extent += tip
        return extent / self.wings

    def record(self, time, problem):
        pressure, aperture = problem.well_values()[0]
        effective = time + self.age + problem.initial_volume * (2 / self.wings) / self.rate
        row = (time, effective, self.half_length(), aperture, pressure - self.closure)
        self.history.append(row)
        sol = self.solution
        if effective <= 0:  # t = 0, no fluid in the initial crack: the solution's start,
            references = (0.0, 0.0, 0.0)  # l = w = 0 (its pressure is unbounded there)
        else:
            references = (sol.half_length(effective), sol.inlet_opening(effective),
                          sol.inlet_pressure(effective))
        return {"effective_time": effective, "half_length": row[2],
                **dict(zip(("half_length_reference", "inlet_opening_reference",
                            "inlet_net_pressure_reference"), references))}

    def summary(self):
        t, te, length, opening, pressure = np.array(self.history).T
        late = (t >= 0.5 * t[-1]) & (t > 0)
        sol = self.solution
        measured = {"half_length": length, "inlet_opening": opening,
                    "inlet_net_pressure": pressure}

        def references(solution):
            return {"half_length": np.array([solution.half_length(x) for x in te]),
                    "inlet_opening": np.array([solution.inlet_opening(x) for x in te]),
                    "inlet_net_pressure": np.array([solution.inlet_pressure(x) for x in te])}

        def relative_errors(reference):
            return {k: np.abs(measured[k][late] / reference[k][late] - 1) for k in measured}

        reference = references(sol)
        errors = relative_errors(reference)
        checks = {f"{k}_max_relative_error": _check(errors[k].max(), tol)
                  for k, tol in self.tolerances.items()}
        points, aperture = self.problem.gamma.gathered(self.problem.flow.aperture.x.array)
        s = (points - self.well) @ self.direction
        if self.wings == 1:  # the other wing, by symmetry
            s, aperture = np.concatenate([s, -s]), np.concatenate([aperture, aperture])
        self.profile = (s, aperture, te[-1])
        out = {"benchmark": "kgd", "regime": self.regime, "solution": sol.regime,
               "total_rate_m2_per_s": self.rate, "dimensionless_toughness_K_m": self.km,
               "mesh_size_m": self.mesh_size, "toughness_factor": self.toughness_factor,
               "effective_dimensionless_toughness_K_m": self.effective_km,
               "time_shift_s": float(te[0] - t[0]), "compared_from_s": float(t[late][0])
               if late.any() else None,
               "max_relative_errors": {k: float(v.max()) for k, v in errors.items()},
               "final": {k: float(measured[k][-1]) for k in measured},
               "final_reference": {k: float(reference[k][-1]) for k in reference},
               "errors": checks, "passed": all(c["passed"] for c in checks.values())}
        if self.nominal_solution is not None:
            nominal = relative_errors(references(self.nominal_solution))
            out["max_relative_errors_nominal_toughness"] = {k: float(v.max())
                                                            for k, v in nominal.items()}
        return out

    def plot(self, output):
        if self.problem.comm.rank != 0:
            return
        import matplotlib.pyplot as plt
        from matplotlib import ticker

        t, te, length, opening, pressure = np.array(self.history).T
        sol = self.solution
        first = te[te > 0][0]  # te = 0 at t = 0 when the initial crack holds no fluid
        fine = np.geomspace(first, te[-1], 200)
        fig, axes = plt.subplots(1, 4, figsize=(17, 4))
        series = [("half-length l [m]", length, sol.half_length),
                  ("inlet opening w(0) [mm]", opening * 1e3,
                   lambda x: 1e3 * sol.inlet_opening(x)),
                  ("inlet net pressure p(0) [MPa]", pressure / 1e6,
                   lambda x: sol.inlet_pressure(x) / 1e6)]
        nominal = self.nominal_solution
        for k, (ax, (label, values, exact)) in enumerate(zip(axes, series)):
            ax.plot(te, values, "o", ms=3, label="hfcoupled")
            ax.plot(fine, [exact(x) for x in fine], "-",
                    label=sol.regime + (", K_eff" if nominal is not None else ""))
            if nominal is not None:
                plain = (nominal.half_length, lambda x: 1e3 * nominal.inlet_opening(x),
                         lambda x: nominal.inlet_pressure(x) / 1e6)[k]
                ax.plot(fine, [plain(x) for x in fine], "--", lw=0.8, label="nominal K_IC")
            ax.axvline(te[0] + 0.5 * (t[-1] - t[0]), color="0.6", lw=0.8, ls=":")
            if te[-1] > 3 * first:
                ax.set_xscale("log")
                # labels at 1, 2, 5 × 10^k: the default labels every minor tick of a short
                # log axis, and "2×10¹3×10¹4×10¹" ran together
                ax.xaxis.set_minor_locator(ticker.LogLocator(subs=(2.0, 5.0)))
                ax.xaxis.set_major_formatter(ticker.FormatStrFormatter("%g"))
                ax.xaxis.set_minor_formatter(ticker.FormatStrFormatter("%g"))
            ax.set_xlabel("t + V0/Q0 [s]")
            ax.set_ylabel(label)
            ax.legend(fontsize=8)
        s, w, t_end = self.profile
        ax = axes[3]
        order = np.argsort(s)
        ax.plot(s[order], w[order] * 1e3, "o-", ms=2.5, label="hfcoupled, Γ_h")
        x = np.linspace(-sol.half_length(t_end), sol.half_length(t_end), 301)
        ax.plot(x, sol.opening(x, t_end) * 1e3, "-", label=sol.regime)
        ax.set_xlabel("distance from the well [m]")
        ax.set_ylabel("opening w [mm]")
        ax.set_title(f"opening at t = {t[-1]:.3g} s")
        ax.legend(fontsize=8)
        fig.suptitle(f"KGD — {self.case['case.name']}: {self.regime}"
                     + (f", K_m = {self.km:.3g} (K_eff: {self.effective_km:.3g})"
                        if self.km is not None else ""))
        output.save_figure(fig, "kgd.png")
