"""docs/validation.md and docs/performance.md text of benchmarks/heterogeneity_statistics.py."""

from __future__ import annotations

import numpy as np

from report import e, f, figure, measured, missing, pct, table

NAME = "heterogeneity_statistics"
SECTION = "[heterogeneity](#heterogeneity-weibull-fields-against-their-law)"


def _rejections(res: dict, kind: str, key: str = "ks_pvalues") -> list[int]:
    """Per m, the number of seeds with KS p < 0.05."""
    return [int(np.sum(np.array(r[kind][key]) < 0.05)) for r in res["shapes"]]


def _checks(res: dict) -> dict:
    s = res["setup"]
    limit = s["rejection_limit"]
    cell_index = max(max(abs(x) for x in r["cellwise"]["index_relative_errors"])
                     for r in res["shapes"])
    pooled = max(abs(r["correlated"]["pooled_index_relative_error"]) for r in res["shapes"])
    lag = max(abs(r["correlated"]["correlation"][k] - r["correlated"]["expected"][k])
              for r in res["shapes"] for k in r["correlated"]["correlation"])
    cellwise_run = next(r for r in res["runs"] if r["correlation_length"] == 0.0)
    st = cellwise_run["statistics"]
    return {
        "cellwise_ks": (max(_rejections(res, "cellwise")) <= limit),
        "correlated_ks": (max(_rejections(res, "correlated")) <= limit),
        "cell_index": (cell_index, cell_index < s["index_tolerance"]),
        "pooled_index": (pooled, pooled < s["index_tolerance"]),
        "lag": (lag, lag < s["lag_tolerance"]),
        "run": (st, st["ks_pvalue"] > 0.05
                and abs(st["index_relative_error"]) < s["index_tolerance"]),
        "ranks": all(r["statistics_identical_on_1_and_2_ranks"]
                     and r["plate_displacement_max_relative_difference"] < 1e-8
                     for r in res["runs"]),
    }


def _yes(ok: bool) -> str:
    return "yes" if ok else "**no**"


def summary_rows(res: dict) -> list[list[str]]:
    s, c = res["setup"], _checks(res)
    n, limit = s["seeds_per_shape"], s["rejection_limit"]
    st, run_ok = c["run"]
    worst_run_diff = max(r["plate_displacement_max_relative_difference"] for r in res["runs"])
    return [
        ["Weibull field, cell-wise: KS p > 0.05", f"≤ {limit} of {n} seeds below 0.05 "
         "(99.9% binomial)", f"{', '.join(map(str, _rejections(res, 'cellwise')))} for m = "
         f"{', '.join(f'{m:g}' for m in s['shapes'])}", _yes(c["cellwise_ks"]), SECTION],
        ["Weibull field, cell-wise: index h vs h(m)", "within 5 %",
         f"≤ {pct(c['cell_index'][0])} over {n * len(s['shapes'])} fields",
         _yes(c["cell_index"][1]), SECTION],
        ["Weibull field in a run (summary.json, m = "
         f"{s['run_shape']:g}, cell-wise)", "KS p > 0.05, h within 5 %",
         f"p = {st['ks_pvalue']:.3f}, h {st['index_relative_error']:+.2%}", _yes(run_ok),
         SECTION],
        ["correlated field: index (pooled), covariance at lags", "within 5 % / 0.05",
         f"{pct(c['pooled_index'][0])} / {c['lag'][0]:.3f}",
         _yes(c["pooled_index"][1] and c["lag"][1]), SECTION],
        ["heterogeneous run, 1 vs 2 ranks", "same field statistics; displacement to "
         "round-off", f"identical; {e(worst_run_diff, 1)}", _yes(c["ranks"]), SECTION],
    ]


def validation_section(res: dict | None) -> str:
    out = ["## Heterogeneity: Weibull fields against their law\n"]
    if res is None:
        return "\n".join(out) + missing(NAME)
    s, c = res["setup"], _checks(res)
    n, limit = s["seeds_per_shape"], s["rejection_limit"]
    out.append(
        "**Reference.** The multipliers λ of a heterogeneous property (P = P₀ λ, "
        "`hfcoupled/heterogeneity.py`) follow the Weibull law of modulus m and scale "
        "λ₀ = 1/Γ(1 + 1/m) (mean 1), whose coefficient of variation is the heterogeneity index "
        "h(m) = √(Γ(1+2/m) − Γ(1+1/m)²)/Γ(1+1/m). Correlated fields (ℓ_c > 0) have Gaussian "
        "scores Φ⁻¹(1 − U) with covariance exp(−r²/ℓ_c²). All statistics below come from "
        "`heterogeneity.field_statistics`, the function that writes "
        "`summary.json[\"heterogeneity\"][\"statistics\"]` in every heterogeneous run.\n")
    out.append(
        f"**Set-up.** m = {', '.join(f'{m:g}' for m in s['shapes'])}, {n} seeds for each m "
        f"(different seeds per m). Cell-wise fields on the unit square meshed by gmsh "
        f"(h = 0.01 m, {res['cells']} cells); correlated fields (ℓ_c = "
        f"{s['correlation_length']:g} m) on the structured 100 × 100 × 2 mesh "
        f"({res['structured_cells']} cells), whose centroids repeat exactly at the lags "
        f"{', '.join(f'{x:g}' for x in s['lags'])} m. Runs: `{s['run_case']}` without its "
        f"benchmark, E heterogeneous (m = {s['run_shape']:g}, seed {s['run_seed']}), h = "
        f"0.015 m, 5 steps, cell-wise and with ℓ_c = 0.2 m, each on 1 and 2 ranks.\n")
    out.append(f"**Command.** `{res['command']}`\n")
    out.append(measured(res))
    rows = []
    for r in res["shapes"]:
        cw, co = r["cellwise"], r["correlated"]
        err = np.array(cw["index_relative_errors"])
        rows.append([f"{r['m']:g}", f"{r['h']:.4f}",
                     f"{int(np.sum(np.array(cw['ks_pvalues']) < 0.05))} / {n}",
                     f"{np.median(cw['ks_pvalues']):.2f}",
                     f"{err.mean():+.2%} (max {np.abs(err).max():.2%})",
                     f"{int(np.sum(np.array(co['ks_pvalues_all_cells']) < 0.05))} / {n}",
                     f"{int(np.sum(np.array(co['ks_pvalues']) < 0.05))} / {n}",
                     f"{np.median(co['ks_pvalues']):.2f}",
                     f"{co['pooled_index_relative_error']:+.2%}",
                     " ".join(f"{co['correlation'][k]:.3f} ({co['expected'][k]:.3f})"
                              for k in co["correlation"])])
    out.append("Per m: seeds with KS p < 0.05 (a correct generator gives Binomial("
               f"{n}, 0.05), mean {0.05 * n:g}; threshold ≤ {limit}, its 99.9% quantile), the "
               "median p-value, the measured index against h(m) (mean and largest error over "
               "the seeds); for correlated fields the same with all cells counted as "
               "independent and with the effective sample size N = A/(π ℓ_c²) = "
               f"{res['shapes'][0]['correlated']['ks_samples']} of summary.json, the index of "
               "all seeds pooled and the correlation of the scores at the lags (expected):\n")
    out.append(table(["m", "h(m)", "cell-wise p < 0.05", "median p", "index error",
                      "correlated p < 0.05, all cells", "same, N = A/(πℓ_c²)", "median p",
                      "pooled index error", "score correlation at lags"], rows,
                     "rrrrrrrrrl") + "\n")
    rows = []
    for r in res["runs"]:
        st = r["statistics"]
        rows.append([f"{r['correlation_length']:g}", str(r["cells"]), f"{st['mean']:.4f}",
                     f"{st['index_measured']:.4f}", f"{st['index_formula']:.4f}",
                     f"{st['index_relative_error']:+.2%}", f"{st['ks_statistic']:.4f}",
                     str(st["ks_samples"]), f"{st['ks_pvalue']:.3f}",
                     "yes" if r["statistics_identical_on_1_and_2_ranks"] else "**no**",
                     e(r["plate_displacement_max_relative_difference"], 1)])
    out.append("The runs (E heterogeneous), as reported in their summary.json:\n")
    out.append(table(["ℓ_c [m]", "cells", "mean λ", "index", "h(m)", "error", "KS D",
                      "KS N", "KS p", "statistics identical, 1 vs 2 ranks",
                      "plate displacement, max rel. difference 1 vs 2 ranks"], rows,
                     "rrrrrrrrrcr") + "\n")
    out.append(figure(NAME, "Weibull field statistics"))
    st, run_ok = c["run"]
    out.append(
        "**Conclusion.** The cell-wise fields follow the Weibull law: their KS p-values are "
        "uniform (figure, right) and fall below 0.05 for "
        f"{', '.join(map(str, _rejections(res, 'cellwise')))} of {n} seeds (m = "
        f"{', '.join(f'{m:g}' for m in s['shapes'])}), within the binomial threshold "
        f"({_yes(c['cellwise_ks'])}); their index matches h(m) within "
        f"{pct(c['cell_index'][0])} ({_yes(c['cell_index'][1])} for 5 %). The cell-wise run's "
        f"summary.json reports p = {st['ks_pvalue']:.3f} and an index within "
        f"{abs(st['index_relative_error']):.2%} of h(m) ({_yes(run_ok)}), and the same "
        f"statistics on 1 and 2 ranks ({_yes(c['ranks'])}). A single field fails p > 0.05 "
        "with probability 5 % even when correct, which is why the generator is judged on "
        "many seeds here.\n\n"
        "Correlated fields have the Weibull marginal too (pooled index within "
        f"{pct(c['pooled_index'][0])}, score correlations within {c['lag'][0]:.3f} of "
        "exp(−r²/ℓ_c²)), but their cell values are not independent: the textbook KS p-value "
        "with all cells as samples rejects almost every correct field (figure, right, green), "
        "so it is not reported. summary.json uses N = A/(π ℓ_c²) independent values instead, "
        "the number that gives the domain average of the field its variance. That p-value "
        "is conservative: the p-values cluster near 1 (orange curve, below the diagonal), "
        "and p < 0.05 occurred for "
        f"{', '.join(map(str, _rejections(res, 'correlated')))} of {n} seeds "
        f"({_yes(c['correlated_ks'])} for the threshold), so for correlated fields a small "
        "p-value is a real rejection while a large one carries little information; the "
        "index of one correlated field also scatters more (about h/√(2N)).\n")
    return "\n".join(out)


def performance_section(res: dict | None) -> str:
    out = ["## Heterogeneity fields: cost\n"]
    if res is None:
        return "\n".join(out) + missing(NAME)
    out.append(measured(res))
    rows = [[("0 (cell-wise)" if t["correlation_length"] == 0 else f"{t['correlation_length']:g}"),
             ("—" if t["correlation_length"] == 0 else f"{t['grid'][0]} × {t['grid'][1]}"),
             f(t["seconds"] * 1e3, 1)] for t in res["timings"]]
    out.append(f"Time to draw one m = 5 field on the unit square ({res['cells']} cells, one "
               "rank) against the correlation length (the correlated field is an FFT on a "
               "grid of spacing ℓ_c/4 padded by 8 ℓ_c):\n")
    out.append(table(["ℓ_c [m]", "FFT grid", "time [ms]"], rows, "rrr") + "\n")
    return "\n".join(out)
