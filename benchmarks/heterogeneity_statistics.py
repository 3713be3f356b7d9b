"""Weibull heterogeneity: the sampled fields against their law, in runs and on 1 and 2 ranks.

Reference: the Weibull(m) law of the multipliers λ, scale λ_0 = 1/Γ(1 + 1/m) (mean 1), whose
coefficient of variation is the heterogeneity index h(m) = sqrt(Γ(1+2/m) − Γ(1+1/m)²)/Γ(1+1/m)
(hfcoupled.heterogeneity), and for correlated fields the covariance exp(−r²/ℓ_c²) of the
Gaussian scores Φ⁻¹(1 − U). Every statistic is computed by heterogeneity.field_statistics, the
function that writes summary.json["heterogeneity"]["statistics"].

1. Fields (serial), m = 2, 3, 5, 15, SEEDS_PER_SHAPE seeds per m (different seeds for each m:
   with the same seed all m share the same U and the same KS distance):
   - cell-wise (ℓ_c = 0), unit square by gmsh, h = 0.01 m (~23,000 cells): the KS p-value of
     each field, the measured index against h(m);
   - correlated (ℓ_c = 0.05 m), structured 100 x 100 x 2 mesh: the KS p-value with all cells
     counted as independent (not meaningful) and with the effective sample size A/(π ℓ_c²)
     (127 here) that summary.json uses; the index pooled over the seeds; the correlation of
     the scores at lags 0.02, 0.05, 0.1 m.
   For a correct generator the p-values are uniform on (0, 1): p < 0.05 for about 5% of the
   seeds. Threshold: at most the 99.9% binomial quantile (Binomial(n, 0.05)) of them.
2. Runs through ``hfcoupled.run`` (demos/mandel.toml without its benchmark, 5 steps, E
   heterogeneous with m = 3, h = 0.015 m, ~10,000 cells), cell-wise and correlated, each on 1
   and on 2 ranks: the statistics in summary.json (KS p > 0.05 and h within 5% for the
   cell-wise field) must be the same on 1 and 2 ranks, and the plate displacement agree to
   solver round-off.

Thresholds: KS p > 0.05 (issue #3); h within 5% (issue #3; the standard error of the CV of
~10,000-23,000 values is 0.5-0.9%); lag correlations within 0.05 of exp(−r²/ℓ_c²) (standard
error ~0.01 from ~12,000 independent pairs).

    .venv/bin/python benchmarks/heterogeneity_statistics.py        # ~3 min on 2 cores
"""

from __future__ import annotations

import sys
import time

import numpy as np

import _common as C

NAME = "heterogeneity_statistics"
SHAPES = [2.0, 3.0, 5.0, 15.0]
SEEDS_PER_SHAPE = 100
ELL = 0.05  # m
LAGS = [0.02, 0.05, 0.1]  # m
TIMED_LENGTHS = [0.2, 0.05, 0.02, 0.01, 0.005, 0.0025]  # m
INDEX_TOLERANCE = 0.05
LAG_TOLERANCE = 0.05
RUN_SHAPE = 3.0
RUN_SEED = 11
RUN_CASE = "demos/mandel.toml"


def run_spec(correlation_length: float) -> dict:
    return {"name": f"mandel E m={RUN_SHAPE:g} l_c={correlation_length:g}", "case": RUN_CASE,
            "columns": ["time", "plate_displacement"],
            "set": {"case.benchmark": "none", "domain.mesh_size": 0.015,
                    "heterogeneity.fields": ["E"], "heterogeneity.weibull_shape": RUN_SHAPE,
                    "heterogeneity.seed": RUN_SEED,
                    "heterogeneity.correlation_length": correlation_length,
                    "time.end": 0.05, "time.dt": 0.01, "time.dt_growth": 1.0,
                    "output.profiles": []}}


def runs(jobs: int) -> tuple[list[dict], dict]:
    """The runs of part 2 on 1 and 2 ranks (before this process initialises MPI)."""
    specs = [run_spec(0.0), run_spec(0.2)]
    serial = C.run_specs(specs, jobs, label=f"{NAME} 1 rank")
    if C.under_mpiexec() or C.mpiexec() is None:
        raise RuntimeError("the 2-rank runs need mpiexec: run this script without mpiexec")
    parallel = C.run_specs(specs, 1, launcher=C.mpiexec() + ["-n", "2"],
                           label=f"{NAME} 2 ranks")
    out = []
    for spec, one, two in zip(specs, serial, parallel):
        het1, het2 = one["summary"]["heterogeneity"], two["summary"]["heterogeneity"]
        w1 = np.array(one["columns"]["plate_displacement"])
        w2 = np.array(two["columns"]["plate_displacement"])
        out.append({"correlation_length": spec["set"]["heterogeneity.correlation_length"],
                    "cells": one["summary"]["cells"], "statistics": het1["statistics"]["E"],
                    "statistics_identical_on_1_and_2_ranks": het1 == het2,
                    "plate_displacement_m": w1.tolist(),
                    "plate_displacement_max_relative_difference":
                        float(np.max(np.abs(w2 - w1)) / np.max(np.abs(w1))),
                    "wall_s": {"1": one["wall_s"], "2": two["wall_s"]}})
    return out, serial[0]["versions"]


def fields() -> dict:
    """Part 1: the statistics of many fields, serial."""
    import hfcoupled  # noqa: F401  (before dolfinx)
    from mpi4py import MPI
    from scipy import stats
    from scipy.spatial import cKDTree

    from dolfinx import mesh as dmesh
    from hfcoupled import heterogeneity, meshing

    comm = MPI.COMM_SELF
    gmsh_mesh = meshing.rectangle(comm, 1.0, 1.0, 0.01).mesh
    grid_mesh = meshing.rectangle(comm, 1.0, 1.0, 0.01, structured=True).mesh
    cells = np.arange(grid_mesh.topology.index_map(2).size_local, dtype=np.int32)
    centroids = dmesh.compute_midpoints(grid_mesh, 2, cells)[:, :2]
    tree = cKDTree(centroids)
    pairs = {}
    for lag in LAGS:  # cells exactly `lag` apart along x and along y
        pairs[lag] = []
        for shift in ([lag, 0.0], [0.0, lag]):
            distance, partner = tree.query(centroids + shift, distance_upper_bound=1e-9)
            found = np.isfinite(distance)
            pairs[lag].append((np.flatnonzero(found), partner[found]))

    def values_of(function):
        return function.x.array[function.function_space.dofmap.list[cells, 0]]

    rows, histograms = [], {}
    for i, m in enumerate(SHAPES):
        seeds = range(i * SEEDS_PER_SHAPE, (i + 1) * SEEDS_PER_SHAPE)
        law = heterogeneity.weibull_law(m)
        cellwise = []
        for seed in seeds:
            field = heterogeneity.weibull_multipliers(gmsh_mesh, m, seed)
            cellwise.append(heterogeneity.field_statistics(field, m))
            if seed == seeds[0]:
                values = field.x.array
                edges = np.linspace(0.0, values.max(), 61)
                counts, _ = np.histogram(values, edges, density=True)
                histograms[str(m)] = {"edges": edges.tolist(), "density": counts.tolist()}
        correlated, pooled, correlations = [], [], {lag: [] for lag in LAGS}
        for seed in seeds:
            field = heterogeneity.weibull_multipliers(grid_mesh, m, seed, ELL)
            s = heterogeneity.field_statistics(field, m, ELL)
            s["ks_pvalue_all_cells"] = float(stats.kstwo.sf(s["ks_statistic"], s["cells"]))
            correlated.append(s)
            v = values_of(field)
            pooled.append(v)
            z = stats.norm.isf(law.sf(v))  # the Gaussian scores Φ⁻¹(1 − U), U = 1 − F(λ)
            for lag in LAGS:
                correlations[lag] += [np.corrcoef(z[a], z[b])[0, 1] for a, b in pairs[lag]]
        pooled = np.concatenate(pooled)
        h = heterogeneity.weibull_index(m)
        rows.append({
            "m": m, "h": h, "seeds": [seeds.start, seeds.stop],
            "cellwise": {
                "cells": cellwise[0]["cells"],
                "ks_pvalues": [s["ks_pvalue"] for s in cellwise],
                "index_relative_errors": [s["index_relative_error"] for s in cellwise],
                "means": [s["mean"] for s in cellwise]},
            "correlated": {
                "cells": correlated[0]["cells"], "ks_samples": correlated[0]["ks_samples"],
                "ks_pvalues": [s["ks_pvalue"] for s in correlated],
                "ks_pvalues_all_cells": [s["ks_pvalue_all_cells"] for s in correlated],
                "index_relative_errors": [s["index_relative_error"] for s in correlated],
                "pooled_index_relative_error": float(pooled.std() / pooled.mean() / h - 1),
                "pooled_mean": float(pooled.mean()),
                "correlation": {str(lag): float(np.mean(correlations[lag])) for lag in LAGS},
                "expected": {str(lag): float(np.exp(-((lag / ELL) ** 2))) for lag in LAGS}}})

    timings = []
    for ell in [0.0] + TIMED_LENGTHS:
        started = time.perf_counter()
        heterogeneity.weibull_multipliers(gmsh_mesh, 5.0, 1, ell)
        seconds = time.perf_counter() - started
        grid = heterogeneity._grid_sizes(np.ones(2), ell)[1] if ell else [0, 0]
        timings.append({"correlation_length": ell, "grid": grid, "seconds": seconds})
    return {"cells": int(gmsh_mesh.topology.index_map(2).size_global),
            "structured_cells": int(cells.size), "shapes": rows, "histograms": histograms,
            "timings": timings}


def rejection_limit(n: int, level: float = 0.05) -> int:
    """The 99.9% quantile of Binomial(n, level): the most seeds with p < level that a
    correct generator exceeds with probability < 0.1%."""
    from scipy import stats

    return int(stats.binom.ppf(0.999, n, level))


def compute(jobs: int) -> dict:
    started = time.perf_counter()
    machine = C.machine()
    run_results, versions = runs(jobs)
    data = fields()
    return {"benchmark": NAME, "machine": machine, "versions": versions,
            "wall_s": time.perf_counter() - started,
            "setup": {"shapes": SHAPES, "seeds_per_shape": SEEDS_PER_SHAPE,
                      "correlation_length": ELL, "lags": LAGS,
                      "index_tolerance": INDEX_TOLERANCE, "lag_tolerance": LAG_TOLERANCE,
                      "rejection_limit": rejection_limit(SEEDS_PER_SHAPE),
                      "run_case": RUN_CASE, "run_shape": RUN_SHAPE, "run_seed": RUN_SEED},
            "runs": run_results, **data,
            "command": f".venv/bin/python benchmarks/{NAME}.py"}


def plot(res: dict) -> None:
    from scipy import special, stats

    plt = C.pyplot()
    fig, (ax1, ax2, ax3) = plt.subplots(1, 3, figsize=(14, 4.2))
    for i, m in enumerate(res["setup"]["shapes"]):
        hist = res["histograms"][str(m)]
        edges = np.array(hist["edges"])
        ax1.stairs(hist["density"], edges, color=f"C{i}", alpha=0.8,
                   label=f"m = {m:g} (one cell-wise field)")
        x = np.linspace(1e-3, edges[-1], 400)
        ax1.plot(x, stats.weibull_min(m, scale=1 / special.gamma(1 + 1 / m)).pdf(x),
                 color=f"C{i}", lw=0.9, ls="--")
    ax1.set_xlim(0, 2.6)
    ax1.set_xlabel("multiplier λ")
    ax1.set_ylabel("density")
    ax1.set_title("histograms (solid) vs Weibull(m) pdf (dashed)")
    ax1.legend(fontsize=7)

    shapes = np.array(res["setup"]["shapes"])
    mm = np.geomspace(1.5, 20, 200)
    formula = [np.sqrt(special.gamma(1 + 2 / x) - special.gamma(1 + 1 / x) ** 2)
               / special.gamma(1 + 1 / x) for x in mm]
    ax2.plot(mm, formula, "k-", lw=1, label="h(m) formula")
    h = np.array([r["h"] for r in res["shapes"]])
    for kind, marker, shift in (("cellwise", "o", 0.97), ("correlated", "s", 1.03)):
        errors = [np.array(r[kind]["index_relative_errors"]) for r in res["shapes"]]
        measured = [hh * (1 + e) for hh, e in zip(h, errors)]
        ax2.errorbar(shapes * shift, [x.mean() for x in measured],
                     yerr=[[x.mean() - x.min() for x in measured],
                           [x.max() - x.mean() for x in measured]],
                     fmt=marker, ms=4, capsize=2,
                     label=f"{kind} (mean, range over seeds)")
    for r in res["runs"]:
        s = r["statistics"]
        ax2.plot(res["setup"]["run_shape"], s["index_measured"], "x", ms=8,
                 label=f"run, ℓ_c = {r['correlation_length']:g} m")
    ax2.set_xscale("log")
    ax2.set_xticks(shapes, [f"{m:g}" for m in shapes])
    ax2.minorticks_off()
    ax2.set_xlabel("Weibull modulus m")
    ax2.set_ylabel("heterogeneity index (CV of the field)")
    ax2.set_title("measured index vs h(m)")
    ax2.legend(fontsize=7)

    q = np.linspace(0, 1, 101)
    curves = (("cellwise", "ks_pvalues", "cell-wise, n cells"),
              ("correlated", "ks_pvalues", "correlated, effective N = A/(π ℓ_c²)"),
              ("correlated", "ks_pvalues_all_cells", "correlated, all n cells (invalid)"))
    for j, (kind, key, label) in enumerate(curves):
        p = np.sort(np.concatenate([r[kind][key] for r in res["shapes"]]))
        ax3.plot(p, np.arange(1, p.size + 1) / p.size, color=f"C{j}", label=label)
    ax3.plot(q, q, "k:", lw=0.8, label="uniform (correct test)")
    ax3.axvline(0.05, color="r", lw=0.8, ls="-.")
    ax3.set_xlabel("KS p-value")
    ax3.set_ylabel("fraction of fields with a smaller p-value")
    ax3.set_title(f"KS p-values of {len(res['shapes']) * res['setup']['seeds_per_shape']} "
                  "fields of each kind")
    ax3.legend(fontsize=7)
    fig.suptitle("Weibull heterogeneity fields against their law")
    fig.tight_layout()
    C.save_figure(fig, f"{NAME}.png")


def main(argv=None) -> int:
    return C.benchmark_main(NAME, __doc__.splitlines()[0], compute, plot, argv)


if __name__ == "__main__":
    sys.exit(main())
