"""KGD: plane-strain hydraulic fractures from one well, against the self-similar solutions.

The seed's three toughness–viscosity transition cases (E' = 56 GPa, K_IC = 1.70 MPa m^0.5,
Q0 = 2e-7 m²/s, the TOTAL rate; μ = 500, 100 and 0.06 cP), each on demos/kgd.toml's set-up: one
wing (the well on the symmetry line x = 0, its rate Q0/2), an initial crack of 0.05 m holding
fluid at 3 MPa, 120 s, dry impermeable rock; on the demo's mesh (h = ℓ = 1 cm along the
embedded crack line, l/ℓ about 20–35 over the second half) and with ℓ and h halved (l/ℓ about
40–70). K_m = K'/(E'³ μ' Q0)^{1/4} with K' = 4 sqrt(2/π) K_IC, μ' = 12 μ: 1.42, 2.13, 13.6 (the
seed reports 1.44, 2.15, 13.77, Q0 total: the small difference is the seed's rounding of K' or
μ', not the rate convention, which would change K_m by 2^{1/4} = 19 %).

References (hfcoupled/analytical.py): the transition solution of K_m (the K vertex for
K_m >= 4), at the phase-field crack's toughness on the mesh, K_eff = K_IC sqrt(1 + 3h/(8ℓ))
(Bourdin, Francfort & Marigo 2008; the errors against the nominal K_IC are given too), taken at
the same fluid volume (t_eff = t + V_0/Q0) over the second half of each run. Tolerances from
issue #4: transition l 5 %, w(0) 10 %; K vertex (K_m >= 4) l 3 %, w(0) and p(0) 5 %. The
demo (500 cP, h = ℓ = 1 cm) also runs on 2 ranks: l(t) within 1 % of the 1-rank run (issue
#4); the demo's cost split is benchmarks/kgd_cost.py's.

The final state of each run is also checked against LEFM with its own pressure (lefm_check):
the stress intensity it grows at against K_eff, and its inlet opening against a sharp crack's
of the same length and pressure.

    .venv/bin/python benchmarks/kgd.py --jobs 2     # ~3 h on 2 cores (water at 5 mm alone > 2.5 h)
"""

from __future__ import annotations

import math
import sys
import time
import tomllib

import numpy as np

import _common as C

NAME = "kgd"
CASE = "demos/kgd.toml"
#: (label, viscosity Pa s); each runs the demo's 120 s (l stays within the refined band, 0.5 m)
CASES = [("500 cP", 0.5), ("100 cP", 0.1), ("0.06 cP", 6e-5)]
#: (label, overrides): the demo's mesh and one with ℓ and h halved (l/ℓ twice as large; the
#: same h/ℓ, so the same K_eff and reference)
_BAND = tomllib.loads((C.ROOT / CASE).read_text())["domain"]["refinements"][0]
RESOLUTIONS = [("h = ℓ = 1 cm", {}),
               ("h = ℓ = 5 mm", {"damage.length_scale": 0.005,
                                 "domain.refinements": [{**_BAND, "mesh_size": 0.005,
                                                         "width": 0.02}]})]
RANKS_TOLERANCE = 0.01  # issue #4: l(t) of the demo on 1 and 2 ranks
COLUMNS = ["time", "effective_time", "half_length", "half_length_reference",
           "well_aperture_0", "inlet_opening_reference", "well_pressure_0",
           "inlet_net_pressure_reference", "newton_iterations", "linear_iterations",
           "staggered_iterations", "cutbacks", "mass_balance_error", "dt"]


def spec(label: str, viscosity: float, resolution: str, overrides: dict) -> dict:
    return {"name": f"{label}, {resolution}", "case": CASE, "columns": COLUMNS,
            "fracture": True,
            "set": {"fluid.viscosity": viscosity, **overrides}}


def fluid_and_mesh(name: str) -> tuple[str, str]:
    """("500 cP", "h = ℓ = 1 cm") of a run's name (spec's "fluid, mesh[, 2 ranks]")."""
    fluid, mesh = name.split(", ", 1)
    return fluid, mesh


def lefm_check(out: dict) -> dict:
    """The final state against linear elastic fracture mechanics, from its own net pressure
    p(s) on Γ_h (s the distance from the well along the crack line, the pressure held at the
    tip vertex's value from there to l; no in-situ stress here, so p_f is the net pressure),
    for a crack of half-length l in an infinite plate (hfcoupled/analytical.py,
    crack_stress_intensity and crack_centre_opening): K_I, the stress intensity the crack
    grows at, to compare with the band's K_eff; and w(0)/w_sharp(0), the computed inlet
    opening over a sharp crack's under the same pressure (1 if the band is as compliant as
    the crack of length l)."""
    from hfcoupled import analytical, config
    from hfcoupled.damage import plane_strain_modulus

    case = config.load(C.ROOT / out["spec"]["case"]).with_overrides(out["overrides"])
    e_prime = plane_strain_modulus(case["rock.young_modulus"], case["rock.poisson_ratio"])
    v, fracture = out["summary"]["verification"], out["fracture"]
    length = v["final"]["half_length"]
    # the well at x = 0 on the line y = const (one wing): s = x
    along = np.clip([x for x, _ in fracture["vertices"]], 0.0, length)
    pressure = np.asarray(fracture["fracture_pressure"])
    k = analytical.crack_stress_intensity(along, pressure, length)
    sharp = analytical.crack_centre_opening(along, pressure, length, e_prime)
    return {"half_length_m": length, "gamma_extent_m": float(along.max()), "K_I": k,
            "K_I_over_K_eff": k / (config.kgd_toughness(case) * v["toughness_factor"]),
            "inlet_opening_over_sharp": v["final"]["inlet_opening"] / sharp}


def tip_suction(out: dict) -> dict:
    """How much of the reference's stress intensity its near-tip suction takes away.

    The viscous solution's net pressure falls to suction within a few per cent of l of the tip
    (the fluid must still reach the tip, where w → 0); a crack band of width ~2ℓ cannot carry
    that drop, it holds the fluid near the tip at about its tip vertex's pressure. K_I / K_eff
    of the reference's own pressure at the run's final t_eff (1 up to quadrature: the reference
    grows at K_eff) and with the pressure over its last ℓ and 2ℓ held at its value at l − ℓ
    (resp. l − 2ℓ): the load on the tip that the band's missing suction adds, as a multiple of
    K_eff. ``length_sensitivity``: d ln l / d ln K' of the reference at the same t_eff, to read
    such an excess as a change of length (−2/3 at the K vertex, 0 at the M vertex)."""
    from hfcoupled import analytical, config
    from hfcoupled.damage import plane_strain_modulus

    case = config.load(C.ROOT / out["spec"]["case"]).with_overrides(out["overrides"])
    v = out["summary"]["verification"]
    toughness = case["rock.fracture_toughness"] * v["toughness_factor"]
    e_prime = plane_strain_modulus(case["rock.young_modulus"], case["rock.poisson_ratio"])
    references = [analytical.kgd_transition(
        e_prime, analytical.scaled_toughness(toughness * factor),
        analytical.scaled_viscosity(case["fluid.viscosity"]), 2 * case["wells"][0]["rate"])
        for factor in (1.0, 1.02)]
    reference = references[0]
    t_eff = out["columns"]["effective_time"][-1]
    length, ell = reference.half_length(t_eff), case["damage.length_scale"]
    s = np.linspace(0.0, length, 40001)[:-1]
    pressure = reference.net_pressure(s, t_eff)
    ratios = {}
    for label, cut in (("none", 0.0), ("l", ell), ("2l", 2 * ell)):
        held = np.where(s > length - cut, np.interp(length - cut, s, pressure), pressure)
        ratios[label] = analytical.crack_stress_intensity(s, held, length) / toughness
    sensitivity = math.log(references[1].half_length(t_eff) / length) / math.log(1.02)
    return {"effective_time_s": t_eff, "reference_half_length_m": length,
            "K_I_over_K_eff": ratios, "length_sensitivity": sensitivity}


def digest(out: dict) -> dict:
    v = out["summary"]["verification"]
    return {"name": out["name"], "ranks": out["ranks"], "dofs": out["summary"]["dofs"],
            "versions": out["versions"], "lefm": lefm_check(out),
            "toughness_factor": v["toughness_factor"],
            "wall_s": out["wall_s"],
            "K_m": v["dimensionless_toughness_K_m"],
            "K_m_effective": v["effective_dimensionless_toughness_K_m"],
            "regime": v["regime"], "solution": v["solution"], "errors": v["errors"],
            "max_relative_errors": v["max_relative_errors"],
            "nominal_errors": v.get("max_relative_errors_nominal_toughness"),
            "passed": v["passed"], "compared_from_s": v["compared_from_s"],
            "steps": len(out["columns"]["time"]) - 1,
            "mass_balance_error_max": float(np.max(np.abs(out["columns"]["mass_balance_error"]))),
            "columns": out["columns"]}


def rank_difference(one: dict, two: dict) -> float:
    """max |l_2/l_1 − 1| over the second half, at the 1-rank run's times (the two runs take
    the same steps unless a cut-back differs; l is interpolated in t otherwise)."""
    t1, l1 = np.array(one["columns"]["time"]), np.array(one["columns"]["half_length"])
    t2, l2 = np.array(two["columns"]["time"]), np.array(two["columns"]["half_length"])
    late = t1 >= 0.5 * t1[-1]
    return float(np.max(np.abs(np.interp(t1[late], t2, l2) / l1[late] - 1)))


def compute(jobs: int) -> dict:
    started = time.perf_counter()
    grid = [(j, k) for j in range(len(RESOLUTIONS)) for k in range(len(CASES))]
    specs = [spec(*CASES[k], *RESOLUTIONS[j]) for j, k in grid]
    # the costliest first (the finer mesh, then the thinner fluid: its stick-slip growth takes
    # the most steps), so that the longest run does not start last with the other core idle
    order = sorted(range(len(grid)), key=lambda i: (-grid[i][0], CASES[grid[i][1]][1]))
    outs = C.run_specs([specs[i] for i in order], jobs, label=NAME)
    runs = [digest(outs[order.index(i)]) for i in range(len(specs))]
    for i, run in enumerate(runs):  # the transition runs only (not kgd_leakoff's)
        run["tip_suction"] = tip_suction(outs[order.index(i)])
    launcher = None if C.under_mpiexec() else C.mpiexec()
    parallel = None
    if launcher is not None:  # the demo
        (label, mu), (resolution, overrides) = CASES[0], RESOLUTIONS[0]
        out = C.run_specs([spec(label, mu, resolution + ", 2 ranks", overrides)],
                          1, launcher=launcher + ["-n", "2"], label=NAME)[0]
        parallel = digest(out)
        parallel["difference_from_1_rank"] = rank_difference(runs[0], parallel)
    return {"benchmark": NAME, "machine": C.machine(), "versions": runs[0]["versions"],
            "wall_s": time.perf_counter() - started, "case": CASE, "runs": runs,
            "parallel": parallel, "ranks_tolerance": RANKS_TOLERANCE,
            "command": f".venv/bin/python benchmarks/{NAME}.py --jobs 2"}


def plot_run(row, run: dict, k: int, reference_label: str, run_label: str,
             time_label: str) -> None:
    """l, w(0), p(0) of one run (colour C{k}; the second half filled) on three axes against
    the reference columns, drawn with the first run (k = 0)."""
    c = {key: np.array(v, dtype=float) for key, v in run["columns"].items()}
    te, late = c["effective_time"], c["time"] >= 0.5 * c["time"][-1]
    series = [("half-length l [m]", c["half_length"], c["half_length_reference"]),
              ("inlet opening w(0) [mm]", 1e3 * c["well_aperture_0"],
               1e3 * c["inlet_opening_reference"]),
              ("inlet net pressure p(0) [MPa]", 1e-6 * c["well_pressure_0"],
               1e-6 * c["inlet_net_pressure_reference"])]
    for ax, (label, value, reference) in zip(row, series):
        if k == 0:
            ax.plot(te[1:], reference[1:], "k-", lw=1.2, label=reference_label)
        ax.plot(te, value, "o", ms=3, mfc="none", color=f"C{k}")
        ax.plot(te[late], value[late], "o", ms=3, color=f"C{k}",
                label=f"{run_label} (filled: compared)")
        ax.set_xlabel(time_label)
        ax.set_ylabel(label)


def plot_runs(name: str, runs: list[dict], reference_label, time_label: str,
              title: str) -> None:
    """docs/figures/<name>.png: l, w(0), p(0) of each run (one colour each) on one row of
    three axes against the first run's reference; ``reference_label(run)`` names it."""
    plt = C.pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    for k, r in enumerate(runs):
        plot_run(axes, r, k, reference_label(r), r["name"], time_label)
    axes[0].legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    C.save_figure(fig, f"{name}.png")


def plot(res: dict) -> None:
    """One row per fluid: l, w(0), p(0) of each resolution against the reference."""
    if any("lefm" not in r for r in res["runs"]):  # an older kgd.py's (report_kgd.current)
        print("benchmarks/results/kgd.json predates this benchmarks/kgd.py: no figure; rerun it",
              file=sys.stderr)
        return
    plt = C.pyplot()
    fluids = {}
    for r in res["runs"]:
        fluids.setdefault(fluid_and_mesh(r["name"])[0], []).append(r)
    fig, axes = plt.subplots(len(fluids), 3, figsize=(13, 3.4 * len(fluids)), squeeze=False)
    for row, (fluid, runs) in zip(axes, fluids.items()):
        for k, r in enumerate(runs):
            plot_run(row, r, k, f"{r['solution']}, K_eff", fluid_and_mesh(r["name"])[1],
                     "t + V0/Q0 [s]")
        row[0].set_title(f"{fluid}: K_m = {runs[0]['K_m']:.2f} "
                         f"(K_eff: {runs[0]['K_m_effective']:.2f})", fontsize=9)
        row[0].legend(fontsize=7)
    p = res.get("parallel")
    if p is not None:
        c = p["columns"]
        axes[0][0].plot(c["effective_time"], c["half_length"], "x", ms=4, color="C2",
                        label=fluid_and_mesh(p["name"])[1])
        axes[0][0].legend(fontsize=7)
    fig.suptitle("KGD, one wing: l, w(0), p(0) against the transition solution at K_eff")
    fig.tight_layout()
    C.save_figure(fig, f"{NAME}.png")


def main(argv=None) -> int:
    return C.benchmark_main(NAME, __doc__.splitlines()[0], compute, plot, argv, jobs_default=2)


if __name__ == "__main__":
    sys.exit(main())
