"""Griffith: onset of growth of a crack band under remote tension and under crack pressure.

demos/griffith.toml (a straight damage band of half-length a = 0.1 m in the middle of a 1 m
plate, E = 10 GPa, ν = 0.2, G_c = 100 J/m², AT1, dry rock; the quarter x, y >= 0 modelled, the
crack on both symmetry lines) is run for several ℓ (a/ℓ) and mesh sizes h in the band around
the crack line (h/ℓ), loaded either by a rising remote tension on the top side or by a rising
pressure on the crack faces. The load starts at 0.4 and rises by 5 % of sqrt(E' G_c/(π a)) per
step; the cap on crack growth (a/4 per step) halves the step down to 1/16 of it around the
onset, so that the onset is bracketed within 0.31 % of the load. The onset is the step in which
the tip (the farthest vertex with d >= 0.95 on the crack's line) moves by more than a/8.
One run models the whole plate instead (the crack inside the mesh, its band free to lose its
symmetry), at a/ℓ = 20, h/ℓ = 1/2, under tension.

Reference (independent of the code): Griffith/Irwin, σ_c = sqrt(E' G_c,eff/(π a))/F, with the
effective toughness G_c,eff = G_c (1 + 3h/(8ℓ)) of the AT1 band on a mesh of size h (Bourdin,
Francfort & Marigo 2008) and F = sqrt(sec(π a/W)) the width factor of a centre crack (Tada,
Paris & Irwin 2000; 1.025 here). By superposition the critical crack pressure equals σ_c.
Tolerance 5 % (issue #3), applied to the whole load bracket of the onset step. The error
against the plain σ_c = sqrt(E' G_c/(π a)) (nominal G_c, F = 1) is reported too.

    .venv/bin/python benchmarks/griffith.py          # ~25 min on 2 cores (quiet)
"""

from __future__ import annotations

import math
import sys
import time

import _common as C

NAME = "griffith"
CASE = "demos/griffith.toml"
A = 0.1               # crack half-length, m (the demo's)
E_PRIME = 1e10 / (1 - 0.2**2)
GC = 100.0
PLAIN = math.sqrt(E_PRIME * GC / (math.pi * A))
#: (model, loading, a/ℓ, h/ℓ): four h/ℓ at a/ℓ = 20 under both loadings, the ℓ/a series at
#: h/ℓ = 1/2, h/ℓ = 1/4 at a/ℓ = 40 (the trend with h at a smaller ℓ/a), and the whole plate.
PLAN = ([("quarter", loading, 20, h) for loading in ("tension", "pressure")
         for h in (1.0, 1 / 2, 1 / 3, 1 / 4)]
        + [("quarter", loading, r, 0.5) for loading in ("tension", "pressure") for r in (5, 10, 40)]
        + [("quarter", "tension", 40, 0.25)]
        + [("whole", "tension", 20, 0.5)])
START = 0.4  # the load at t = 0+, of sqrt(E' G_c/(π a)): low enough for the first solve to be easy
COLUMNS = ["time", "dt", "load", "crack_length", "crack_tip", "staggered_iterations",
           "cutbacks"]


def overrides(model: str, loading: str, a_over_ell: float, h_over_ell: float) -> dict:
    ell = A / a_over_ell
    h = ell * h_over_ell
    copies = 4 if model == "quarter" else 1
    values = {
        "damage.length_scale": ell,
        "damage.max_crack_growth": A / 4 / copies,
        # the initial band's length (2a + πℓ/2) plus 2a (the crack runs; before it the band
        # widens, its tip stays put)
        "damage.stop_crack_length": (2 * A + math.pi * ell / 2 + 2 * A) / copies,
        "time.dt": 1.0, "time.dt_min": 1.0 / 16, "time.end": 20.0, "output.plots": False}
    if model == "quarter":
        # h within 3ℓ of the crack line, up to 2a from the centre
        values["domain.refinements"] = [{"start": [0.0, 0.0], "end": [2 * A, 0.0],
                                         "mesh_size": h, "width": 3 * ell}]
    else:  # the 1 m plate, rollers on its bottom and left sides, the crack in its middle
        values.update({"domain.width": 1.0, "domain.height": 1.0, "domain.mesh_size": 0.1,
                       "damage.initial_cracks": [{"start": [0.5 - A, 0.5],
                                                  "end": [0.5 + A, 0.5]}],
                       "domain.refinements": [{"start": [0.5 - 2 * A, 0.5],
                                               "end": [0.5 + 2 * A, 0.5],
                                               "mesh_size": h, "width": 3 * ell}]})
    if loading == "tension":
        values.update({"boundary.top.normal_stress": -START * PLAIN,
                       "boundary.top.normal_stress_rate": -0.05 * PLAIN})
    else:
        values.update({"boundary.top.mechanical": "free", "boundary.top.normal_stress": 0.0,
                       "boundary.top.normal_stress_rate": 0.0,
                       "damage.crack_pressure": START * PLAIN,
                       "damage.crack_pressure_rate": 0.05 * PLAIN})
    return values


def digest(out: dict, model: str, loading: str, a_over_ell: float, h_over_ell: float) -> dict:
    s = out["summary"]
    v = s["verification"]
    col = out["columns"]
    row = {"model": model, "loading": loading, "a_over_ell": a_over_ell,
           "h_over_ell": h_over_ell, "dofs": s["dofs"], "cells": s["cells"], "steps": s["steps"],
           "staggered_iterations": int(sum(col["staggered_iterations"])),
           "cutbacks": int(sum(col["cutbacks"])), "wall_s": out["wall_s"],
           "propagated": v["propagated"], "passed": v["passed"],
           "critical": v["critical_stress_Pa"], "plain": v["critical_stress_plain_Pa"],
           "width_factor": v["width_factor"],
           "effective_gc": v["effective_critical_energy_release_rate_J_per_m2"],
           "copies": v["copies_of_the_domain"],
           "series": {"load": col["load"], "crack_length": col["crack_length"],
                      "crack_tip": col["crack_tip"]}}
    if v["propagated"] is True:
        row.update(lower=v["onset_load_lower_Pa"], upper=v["onset_load_upper_Pa"],
                   onset=v["onset_load_Pa"], error=v["relative_error"],
                   error_plain=v["relative_error_plain"],
                   bracket_error=v["errors"]["onset_bracket_error"]["value"])
    # before the onset: the tip's advance and the widening of the band (damage functional,
    # whole crack) from the first load to the last step before the onset
    tips, lengths = col["crack_tip"], col["crack_length"]
    last = (col["load"].index(row["lower"]) if "lower" in row else len(tips) - 1)
    row["tip_advance_before_onset"] = tips[last] - tips[0]
    row["functional_growth_before_onset"] = (lengths[last] - lengths[0]) * row["copies"]
    return row


def compute(jobs: int) -> dict:
    started = time.perf_counter()
    machine = C.machine()
    specs = [{"name": f"{model} {loading} a/l={r:g} h/l={h:.3g}", "case": CASE,
              "columns": COLUMNS, "set": overrides(model, loading, r, h)}
             for model, loading, r, h in PLAN]
    outs = C.run_specs(specs, jobs, label=NAME)
    runs = [digest(out, *plan) for out, plan in zip(outs, PLAN)]
    return {"benchmark": NAME, "machine": machine, "versions": outs[0]["versions"],
            "wall_s": time.perf_counter() - started,
            "setup": {"case": CASE, "half_length_m": A, "plane_strain_modulus_Pa": E_PRIME,
                      "critical_energy_release_rate_J_per_m2": GC, "plain_critical_Pa": PLAIN,
                      "tolerance": 0.05, "load_step": 0.05, "load_resolution": 0.05 / 16},
            "runs": runs, "command": f".venv/bin/python benchmarks/{NAME}.py"}


def _frac(x: float) -> str:
    return "1" if x == 1 else f"1/{1 / x:g}"


def plot(res: dict) -> None:
    plt = C.pyplot()
    fig, (ax1, ax2, ax3) = plt.subplots(1, 3, figsize=(15, 4.4))
    a = res["setup"]["half_length_m"]
    runs = [r for r in res["runs"] if r["a_over_ell"] == 20]
    for i, r in enumerate(runs):
        s = r["series"]
        ax1.plot([x / r["critical"] for x in s["load"]], [(t - a) / a for t in s["crack_tip"]],
                 "-" if r["loading"] == "tension" else "--", marker="o", ms=2.5,
                 color=f"C{i}", label=f"{r['model']}, {r['loading']}, h/ℓ = "
                 f"{_frac(r['h_over_ell'])}")
    ax1.axvline(1.0, color="k", lw=0.8)
    ax1.axvspan(0.95, 1.05, color="0.85", zorder=0, label="±5 %")
    ax1.set_xlim(0.8, 1.15)  # the tip stands still before 0.8
    ax1.set_xlabel("load / σ_c (G_c,eff, width factor)")
    ax1.set_ylabel("tip advance / a")
    ax1.set_title("a/ℓ = 20: the tip against the load")
    ax1.legend(fontsize=6.5)
    for ax, key, fixed in ((ax2, "h_over_ell", ("a_over_ell", 20)),
                           (ax3, "a_over_ell", ("h_over_ell", 0.5))):
        for loading, marker in (("tension", "o"), ("pressure", "s")):
            sub = sorted([r for r in res["runs"] if r["loading"] == loading
                          and r["model"] == "quarter" and r[fixed[0]] == fixed[1]
                          and "onset" in r], key=lambda r: r[key])
            x = [r[key] if key == "h_over_ell" else 1 / r[key] for r in sub]
            ax.plot(x, [100 * r["error"] for r in sub], "-", marker=marker,
                    label=f"{loading}: vs σ_c(G_c,eff)")
            ax.plot(x, [100 * r["error_plain"] for r in sub], ":", marker=marker, mfc="none",
                    label=f"{loading}: vs plain σ_c")
        if key == "h_over_ell":  # the same against h at a/ℓ = 40
            sub = sorted([r for r in res["runs"] if r["model"] == "quarter"
                          and r["loading"] == "tension" and r["a_over_ell"] == 40
                          and "onset" in r], key=lambda r: r[key])
            if len(sub) > 1:
                ax.plot([r[key] for r in sub], [100 * r["error"] for r in sub], "--", marker="^",
                        color="0.3", label="tension, a/ℓ = 40: vs σ_c(G_c,eff)")
        whole = [r for r in res["runs"] if r["model"] == "whole" and "onset" in r]
        for r in whole:
            x = r[key] if key == "h_over_ell" else 1 / r[key]
            ax.plot([x], [100 * r["error"]], "kx", ms=8, label="whole plate, tension")
        ax.axhspan(-5, 5, color="0.85", zorder=0)
        ax.axhline(0, color="k", lw=0.8)
        ax.set_ylabel("onset error [%]")
        ax.legend(fontsize=6.5)
    ax2.set_xlabel("h / ℓ")
    ax2.set_title("onset error vs mesh size (a/ℓ = 20 unless marked)")
    ax3.set_xlabel("ℓ / a")
    ax3.set_title("h/ℓ = 1/2: onset error vs ℓ/a")
    fig.suptitle("Griffith: onset of growth of a crack band (AT1), quarter plate")
    fig.tight_layout()
    C.save_figure(fig, f"{NAME}.png")


def main(argv=None) -> int:
    return C.benchmark_main(NAME, __doc__.splitlines()[0], compute, plot, argv)


if __name__ == "__main__":
    sys.exit(main())
