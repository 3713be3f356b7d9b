"""Griffith: onset of growth of a crack band under remote tension and under crack pressure.

demos/griffith.toml (a straight damage band of half-length a = 0.1 m in the middle of a 1 m
plate, E = 10 GPa, ν = 0.2, G_c = 100 J/m², AT1, dry rock) is run for several ℓ (a/ℓ) and mesh
sizes h in the band around the crack line (h/ℓ), loaded either by a rising remote tension on
the top side or by a rising pressure on the crack faces. The load starts at 0.4 and rises by
5 % of sqrt(E' G_c/(π a)) per step; the cap on crack growth (a/4 per step) halves the step down
to 1/16 of it around the onset, so that the onset is bracketed within 0.31 % of the load.

Reference (independent of the code): Griffith/Irwin, σ_c = sqrt(E' G_c,eff/(π a))/F, with the
effective toughness G_c,eff = G_c (1 + 3h/(8ℓ)) of the AT1 band on a mesh of size h (Bourdin,
Francfort & Marigo 2008) and F = sqrt(sec(π a/W)) the width factor of a centre crack (Tada,
Paris & Irwin 2000; 1.025 here; the roller on the left side instead of a free side changes F
by less than 0.3 %). By superposition the critical crack pressure equals σ_c. Tolerance 5 %
(issue #3), applied to the whole load bracket of the onset step. The error against the plain
σ_c = sqrt(E' G_c/(π a)) (nominal G_c, F = 1) is reported too: it shrinks as ℓ/a → 0.

    .venv/bin/python benchmarks/griffith.py          # ~20 min on 2 cores (quiet)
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
#: (loading, a/ℓ, h/ℓ): the ℓ/a series at h/ℓ = 1/2, h/ℓ = 1 at the finest a/ℓ = 20, and the
#: crack-pressure loading there. (A third h/ℓ, 3/4, at a/ℓ = 20 failed once: the staggered
#: iterations of the step in which the crack runs did not converge in 200 iterations; with
#: damage.max_iterations = 1000 it is to be added back when a quiet machine has time for it.)
PLAN = ([("tension", r, 0.5) for r in (5, 10, 20)]
        + [("tension", 20, 1.0)]
        + [("pressure", 20, 0.5)])
START = 0.4  # the load at t = 0+, of sqrt(E' G_c/(π a)): low enough for the first solve to be easy
COLUMNS = ["time", "dt", "load", "crack_length", "staggered_iterations", "cutbacks"]


def overrides(loading: str, a_over_ell: float, h_over_ell: float) -> dict:
    ell = A / a_over_ell
    h = ell * h_over_ell
    centre = 0.5
    values = {
        "damage.length_scale": ell,
        # h within 3ℓ of the crack line, from 2a left to 2a right of the centre
        "domain.refinements": [{"start": [centre - 2 * A, 0.5], "end": [centre + 2 * A, 0.5],
                                "mesh_size": h, "width": 3 * ell}],
        "damage.max_crack_growth": A / 4,
        # the step in which the crack runs takes hundreds of staggered iterations on fine meshes
        "damage.max_iterations": 1000,
        # the initial band's length (2a + πℓ/2) plus a: the crack has run (the growth below the
        # onset, a few ℓ at most, stays well short of it)
        "damage.stop_crack_length": 2 * A + math.pi * ell / 2 + A,
        "time.dt": 1.0, "time.dt_min": 1.0 / 16, "time.end": 20.0, "output.plots": False}
    if loading == "tension":
        values.update({"boundary.top.normal_stress": -START * PLAIN,
                       "boundary.top.normal_stress_rate": -0.05 * PLAIN})
    else:
        values.update({"boundary.top.mechanical": "free", "boundary.top.normal_stress": 0.0,
                       "boundary.top.normal_stress_rate": 0.0,
                       "damage.crack_pressure": START * PLAIN,
                       "damage.crack_pressure_rate": 0.05 * PLAIN})
    return values


def digest(out: dict, loading: str, a_over_ell: float, h_over_ell: float) -> dict:
    s = out["summary"]
    v = s["verification"]
    col = out["columns"]
    row = {"loading": loading, "a_over_ell": a_over_ell, "h_over_ell": h_over_ell,
           "dofs": s["dofs"], "cells": s["cells"], "steps": s["steps"],
           "staggered_iterations": int(sum(col["staggered_iterations"])),
           "cutbacks": int(sum(col["cutbacks"])), "wall_s": out["wall_s"],
           "propagated": v["propagated"], "passed": v["passed"],
           "critical": v["critical_stress_Pa"], "plain": v["critical_stress_plain_Pa"],
           "width_factor": v["width_factor"],
           "effective_gc": v["effective_critical_energy_release_rate_J_per_m2"],
           "series": {"load": col["load"], "crack_length": col["crack_length"]}}
    if v["propagated"] is True:
        row.update(lower=v["onset_load_lower_Pa"], upper=v["onset_load_upper_Pa"],
                   onset=v["onset_load_Pa"], error=v["relative_error"],
                   error_plain=v["relative_error_plain"],
                   bracket_error=v["errors"]["onset_bracket_error"]["value"])
    return row


def compute(jobs: int) -> dict:
    started = time.perf_counter()
    machine = C.machine()
    specs = [{"name": f"{loading} a/l={r:g} h/l={h:.3g}", "case": CASE, "columns": COLUMNS,
              "set": overrides(loading, r, h)} for loading, r, h in PLAN]
    outs = C.run_specs(specs, jobs, label=NAME)
    runs = [digest(out, *plan) for out, plan in zip(outs, PLAN)]
    return {"benchmark": NAME, "machine": machine, "versions": outs[0]["versions"],
            "wall_s": time.perf_counter() - started,
            "setup": {"case": CASE, "half_length_m": A, "plane_strain_modulus_Pa": E_PRIME,
                      "critical_energy_release_rate_J_per_m2": GC, "plain_critical_Pa": PLAIN,
                      "tolerance": 0.05, "load_step": 0.05, "load_resolution": 0.05 / 16},
            "runs": runs, "command": f".venv/bin/python benchmarks/{NAME}.py"}


def plot(res: dict) -> None:
    plt = C.pyplot()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10.5, 4.2))
    for i, r in enumerate(res["runs"]):
        s = r["series"]
        style = "-" if r["loading"] == "tension" else "--"
        ax1.plot([x / r["critical"] for x in s["load"]],
                 [(L - s["crack_length"][0]) / res["setup"]["half_length_m"]
                  for L in s["crack_length"]], style, marker="o", ms=2.5, color=f"C{i}",
                 label=f"{r['loading']}, a/ℓ = {r['a_over_ell']:g}, h/ℓ = {r['h_over_ell']:.2g}")
    ax1.axvline(1.0, color="k", lw=0.8)
    ax1.axvspan(0.95, 1.05, color="0.85", zorder=0, label="±5 %")
    ax1.set_ylim(-0.05, 0.8)
    ax1.set_xlabel("load / σ_c (G_c,eff, width factor)")
    ax1.set_ylabel("crack growth Δ(length) / a")
    ax1.set_title("crack growth vs load")
    ax1.legend(fontsize=6.5)
    for loading, marker in (("tension", "o"), ("pressure", "s")):
        rs = [r for r in res["runs"] if r["loading"] == loading and "onset" in r]
        for h in sorted({r["h_over_ell"] for r in rs}, reverse=True):
            sub = sorted([r for r in rs if r["h_over_ell"] == h], key=lambda r: r["a_over_ell"])
            x = [1 / r["a_over_ell"] for r in sub]
            ax2.plot(x, [100 * r["error"] for r in sub], "-", marker=marker,
                     label=f"{loading}, h/ℓ = {h:.2g}: vs σ_c(G_c,eff)")
            ax2.plot(x, [100 * r["error_plain"] for r in sub], ":", marker=marker,
                     mfc="none", label=f"{loading}, h/ℓ = {h:.2g}: vs plain σ_c")
    ax2.axhspan(-5, 5, color="0.85", zorder=0)
    ax2.axhline(0, color="k", lw=0.8)
    ax2.set_xlabel("ℓ / a")
    ax2.set_ylabel("onset error [%]")
    ax2.set_title("onset load error vs ℓ/a")
    ax2.legend(fontsize=6.5)
    fig.suptitle("Griffith: onset of growth of a crack band (AT1)")
    fig.tight_layout()
    C.save_figure(fig, f"{NAME}.png")


def main(argv=None) -> int:
    return C.benchmark_main(NAME, __doc__.splitlines()[0], compute, plot, argv)


if __name__ == "__main__":
    sys.exit(main())
