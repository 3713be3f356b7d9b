"""KGD: plane-strain hydraulic fractures from one well, against the self-similar solutions.

The seed's three toughness–viscosity transition cases (E' = 56 GPa, K_IC = 1.70 MPa m^0.5,
Q0 = 2e-7 m²/s, the TOTAL rate; μ = 500, 100 and 0.06 cP), each on demos/kgd.toml's mesh: one
wing (the well on the symmetry line x = 0, its rate Q0/2), an initial crack of 0.05 m holding
fluid at 3 MPa, h = ℓ = 1 cm along the embedded crack line, dry impermeable rock. K_m =
K'/(E'³ μ' Q0)^{1/4} with K' = 4 sqrt(2/π) K_IC, μ' = 12 μ: 1.42, 2.13, 13.6 (the seed reports
1.44, 2.15, 13.77, Q0 total: the small difference is the seed's rounding of K' or μ', not the
rate convention, which would change K_m by 2^{1/4} = 19 %).

References (hfcoupled/analytical.py): the transition solution of K_m (the K vertex for
K_m >= 4), at the phase-field crack's toughness on the mesh, K_eff = K_IC sqrt(1 + 3h/(8ℓ))
(Bourdin, Francfort & Marigo 2008; the errors against the nominal K_IC are given too), taken at
the same fluid volume (t_eff = t + V_0/Q0) over the second half of each run. Tolerances from
issue #4: transition l 5 %, w(0) 10 %; K vertex (K_m >= 4) l 3 %, w(0) and p(0) 5 %. The
500 cP case also runs on 2 ranks: l(t) within 1 % of the 1-rank run (issue #4), and gives
the cost split of docs/performance.md.

    .venv/bin/python benchmarks/kgd.py --jobs 2     # ~15 min on 2 cores
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

import _common as C

NAME = "kgd"
CASE = "demos/kgd.toml"
#: (label, viscosity Pa s, time.end s): the end keeps l within the refined band (0.5 m)
CASES = [("500 cP", 0.5, 40.0), ("100 cP", 0.1, 30.0), ("0.06 cP", 6e-5, 40.0)]
RANKS_TOLERANCE = 0.01  # issue #4: l(t) of the demo on 1 and 2 ranks
COLUMNS = ["time", "effective_time", "half_length", "half_length_reference",
           "well_aperture_0", "inlet_opening_reference", "well_pressure_0",
           "inlet_net_pressure_reference", "newton_iterations", "linear_iterations",
           "staggered_iterations", "cutbacks", "mass_balance_error", "dt"]


def spec(label: str, viscosity: float, end: float, timers: bool = False) -> dict:
    return {"name": label, "case": CASE, "columns": COLUMNS, "timers": timers, "fracture": True,
            "set": {"fluid.viscosity": viscosity, "time.end": end}}


def dry_tip_toughness(out: dict) -> dict:
    """The stress intensity of the final state with the net pressure p(0) on the whole crack,
    K = p sqrt(π l), and on Γ_h only, p sqrt(π l) (2/π) arcsin(l_Γ/l) (a crack of half-length
    l loaded over |x| < l_Γ; Tada, Paris & Irwin), l the fracture's half-length, l_Γ Γ_h's
    extent from the well (its tips follow the damage to d_c, so l_Γ ≈ l). For a
    toughness-dominated crack (p uniform) it is the toughness the crack grows at."""
    v = out["summary"]["verification"]
    extent = max(x for x, _ in out["fracture"]["vertices"])  # the well at x = 0 (one wing)
    length, pressure = v["final"]["half_length"], v["final"]["inlet_net_pressure"]
    ratio = min(extent / length, 1.0)
    return {"gamma_extent_m": extent, "half_length_m": length,
            "K_dry_tip": pressure * math.sqrt(math.pi * length) * 2 / math.pi * math.asin(ratio),
            "K_wet_tip": pressure * math.sqrt(math.pi * length)}


def digest(out: dict) -> dict:
    v = out["summary"]["verification"]
    return {"name": out["name"], "ranks": out["ranks"], "dofs": out["summary"]["dofs"],
            "versions": out["versions"], "tip": dry_tip_toughness(out),
            "toughness_factor": v["toughness_factor"],
            "wall_s": out["wall_s"], "split_s": out.get("split_s"),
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
    specs = [spec(label, mu, end, timers=(k == 0)) for k, (label, mu, end) in enumerate(CASES)]
    runs = [digest(o) for o in C.run_specs(specs, jobs, label=NAME)]
    launcher = None if C.under_mpiexec() else C.mpiexec()
    parallel = None
    if launcher is not None:
        label, mu, end = CASES[0]
        out = C.run_specs([spec(label + ", 2 ranks", mu, end, timers=True)], 1,
                          launcher=launcher + ["-n", "2"], label=NAME)[0]
        parallel = digest(out)
        parallel["difference_from_1_rank"] = rank_difference(runs[0], parallel)
    return {"benchmark": NAME, "machine": C.machine(), "versions": runs[0]["versions"],
            "wall_s": time.perf_counter() - started, "case": CASE, "runs": runs,
            "parallel": parallel, "ranks_tolerance": RANKS_TOLERANCE,
            "command": f".venv/bin/python benchmarks/{NAME}.py --jobs 2"}


def plot(res: dict) -> None:
    plt = C.pyplot()
    runs = res["runs"]
    fig, axes = plt.subplots(len(runs), 3, figsize=(13, 3.4 * len(runs)), squeeze=False)
    for row, r in zip(axes, runs):
        c = {k: np.array(v, dtype=float) for k, v in r["columns"].items()}
        te = c["effective_time"]
        late = c["time"] >= 0.5 * c["time"][-1]
        series = [("half-length l [m]", c["half_length"], c["half_length_reference"]),
                  ("inlet opening w(0) [mm]", 1e3 * c["well_aperture_0"],
                   1e3 * c["inlet_opening_reference"]),
                  ("inlet net pressure p(0) [MPa]", 1e-6 * c["well_pressure_0"],
                   1e-6 * c["inlet_net_pressure_reference"])]
        for ax, (label, value, reference) in zip(row, series):
            ax.plot(te[1:], reference[1:], "k-", lw=1.2, label=f"{r['solution']}, K_eff")
            ax.plot(te, value, "o", ms=3, color="C0", label="hfcoupled")
            ax.plot(te[late], value[late], "o", ms=3, color="C3", label="compared")
            ax.set_xlabel("t + V0/Q0 [s]")
            ax.set_ylabel(label)
        row[0].set_title(f"{r['name']}: K_m = {r['K_m']:.2f} (K_eff: {r['K_m_effective']:.2f})",
                         fontsize=9)
        row[0].legend(fontsize=7)
    p = res.get("parallel")
    if p is not None:
        c = p["columns"]
        axes[0][0].plot(c["effective_time"], c["half_length"], "x", ms=4, color="C2",
                        label="2 ranks")
        axes[0][0].legend(fontsize=7)
    fig.suptitle("KGD, one wing, h = ℓ = 1 cm: l, w(0), p(0) against the transition solution")
    fig.tight_layout()
    C.save_figure(fig, f"{NAME}.png")


def main(argv=None) -> int:
    return C.benchmark_main(NAME, __doc__.splitlines()[0], compute, plot, argv, jobs_default=2)


if __name__ == "__main__":
    sys.exit(main())
