"""Nonlocal damage: how the kernel and the horizon δ change the peak load of a cracked plate.

Case: benchmarks/cases/centre_crack.toml, the quarter of a plate 20ℓ × 24ℓ with a centre crack
2a = 8ℓ (a/b = 0.4), ℓ = 10 mm, AT1, pulled at its ends under displacement control (45 steps
of 1 µm, about 2.8% of the local peak's displacement; the loading ends at 1.25 times that
displacement, after every run has broken through). The stress at the crack tip is far from
uniform, so the average of ψ⁺ matters there. Runs: the local model and the nonlocal one for
each kernel (constant, conical, cubic) × δ/ℓ = 0.5, 1, 2 on a structured mesh of h/ℓ = 1/2,
and each kernel with δ = ℓ on one of h/ℓ = 1/3 (the convergence under refinement; h = ℓ/4 with
δ = 2ℓ would need ~14 million kernel weights per run, see hfcoupled/nonlocal_damage.py).

References:

- the local limit, LEFM (Griffith–Irwin): the remote stress at which K_I = σ sqrt(πa) F(a/b)
  reaches K_IC = sqrt(E' G_c), F = (1 − 0.025 α² + 0.06 α⁴) sqrt(sec(πα/2)) for the centre
  crack in a strip (Tada, Paris & Irwin, The Stress Analysis of Cracks Handbook, 3rd ed., 2000,
  part 2; 0.1% for an infinitely long strip under uniform stress, our plate is 1.2 times as
  high as wide and pulled by a uniform displacement), given with
  the nominal G_c and with the mesh's effective G_c (1 + 3h/(8ℓ)) (DESIGN.md §3);
- the nonlocal runs against the local run on the same mesh (what averaging changes), and the
  dissipated energy against G_c (1 + 3h/(8ℓ)) × the crack's new length (half band: (b − a)/2
  minus the tip's quarter cap πℓ/8), at the break (the first step after the peak whose force is
  below half the peak) and at the end of the loading.

Why the loading stops soon after the break: once the crack is open, its band holds a ψ⁺ that
grows with the opening (the strain of the broken band, ~ E (w/h)²/2), and the average hands it
to the rock within δ of the band, which goes on damaging while the force is nil: the band widens
and the dissipated energy rises with the opening. With δ = ℓ on h = ℓ/2 the staggered
iterations of that widening cycle (a damage bump ~2ℓ wide at y ≈ δ wanders along the band with
a period of ~110 iterations; under-relaxation ω = 0.5, 0.25 and Anderson mixing m = 3, 5 do not
converge it either): a first plan loaded to 60 µm stalled there from 49–54 µm. The fixed point
of the (non-variational) nonlocal model is not attracting there; the study measures the peak and
the break, both well before. The break itself (the crack runs through the ligament in the step
after the peak) converges, slowly: up to 282 staggered iterations (cubic, δ = ℓ, h = ℓ/3), so
the case allows 1000 (damage.max_iterations) with the default convergence test.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/nonlocal_kernels.py --jobs 1
    # 14 runs, ~5 min on one core (h = ℓ/3: 25-50 s a run, h = ℓ/2: 10-16 s)
"""

from __future__ import annotations

import math
import sys
import time
import tomllib

import numpy as np

import _common as C

NAME = "nonlocal_kernels"
CASE = "benchmarks/cases/centre_crack.toml"
KERNELS = ["constant", "conical", "cubic"]
HORIZONS = [0.5, 1.0, 2.0]  # δ/ℓ
MESHES = [1 / 2, 1 / 3]  # h/ℓ
#: a kernel's mean squared radius over its horizon, ∫ω ρ³ dρ / ∫ω ρ dρ in units of δ², for the ω
#: of hfcoupled/nonlocal_damage.py: constant (1/4)/(1/2), conical (1/20)/(1/6), cubic
#: (1/4 − 1/2 + 2/7)/(3/20)
MEAN_SQUARED_RADIUS = {"constant": 1 / 2, "conical": 3 / 10, "cubic": 5 / 21}
COLUMNS = ["time", "force_top", "dissipated_energy", "staggered_iterations", "damage_iterations",
           "crack_length"]


def geometry() -> dict:
    case = tomllib.loads((C.ROOT / CASE).read_text())
    crack = case["damage"]["initial_cracks"][0]
    rock = case["rock"]
    return {"ell": case["damage"]["length_scale"], "b": case["domain"]["width"],
            "a": crack["end"][0] - crack["start"][0], "E": rock["young_modulus"],
            "nu": rock["poisson_ratio"], "G_c": rock["critical_energy_release_rate"],
            "step_m": case["time"]["dt"] * case["boundary"]["top"]["displacement_rate"],
            "displacement_rate_m_per_s": case["boundary"]["top"]["displacement_rate"],
            "end_displacement_m": case["time"]["end"] * case["boundary"]["top"][
                "displacement_rate"]}


def lefm_peak_force(g: dict, energy_release_rate: float) -> float:
    """Force on the quarter's top side (N/m) at which K_I = K_IC, uniform remote stress."""
    alpha = g["a"] / g["b"]
    shape = (1 - 0.025 * alpha**2 + 0.06 * alpha**4) * math.sqrt(1 / math.cos(math.pi * alpha / 2))
    toughness = math.sqrt(g["E"] / (1 - g["nu"] ** 2) * energy_release_rate)
    return toughness / (math.sqrt(math.pi * g["a"]) * shape) * g["b"]


def spec(h_over_ell: float, kernel: str | None, horizon: float | None, ell: float) -> dict:
    overrides = {"domain.mesh_size": h_over_ell * ell}
    name = f"h=l/{round(1 / h_over_ell)} "
    if kernel is None:
        name += "local"
    else:
        overrides.update({"damage.model": "nonlocal", "damage.kernel": kernel,
                          "damage.horizon": horizon * ell})
        name += f"{kernel} d/l={horizon:g}"
    return {"name": name, "case": CASE, "set": overrides, "columns": COLUMNS}


def digest(out: dict, g: dict, h_over_ell: float, kernel, horizon) -> dict:
    col = {k: np.asarray(v) for k, v in out["columns"].items()}
    force = np.abs(col["force_top"])
    peak = int(np.argmax(force))
    below_half = np.flatnonzero(force[peak:] < force[peak] / 2)
    broken = peak + int(below_half[0]) if below_half.size else None  # the break's step
    dissipated = col["dissipated_energy"] - col["dissipated_energy"][0]
    s = out["summary"]["damage"]
    effective = g["G_c"] * (1 + 3 * h_over_ell / 8)
    new_crack = (g["b"] - g["a"]) / 2 - math.pi * g["ell"] / 8
    return {"h_over_ell": h_over_ell, "kernel": kernel, "horizon_over_ell": horizon,
            "cells": out["summary"]["cells"], "steps": out["summary"]["steps"],
            "peak_force_N_per_m": float(force[peak]), "peak_step": peak,
            # how well the steps resolve the peak: the force's rise over the step before it
            "peak_last_step_rise": float((force[peak] - force[peak - 1]) / force[peak]),
            "peak_displacement_m": float(col["time"][peak] * g["displacement_rate_m_per_s"]),
            "break_step": broken,
            "break_displacement_m": None if broken is None else float(
                col["time"][broken] * g["displacement_rate_m_per_s"]),
            "end_displacement_m": float(col["time"][-1] * g["displacement_rate_m_per_s"]),
            "force_after_break_over_peak": None if broken is None else float(
                force[broken] / force[peak]),
            "final_force_over_peak": float(force[-1] / force[peak]),
            "dissipated_energy_at_break_J_per_m": None if broken is None else float(
                dissipated[broken]),
            "dissipated_energy_J_per_m": float(dissipated[-1]),
            "dissipation_reference_J_per_m": effective * new_crack,
            "crack_length_increase_m": float(col["crack_length"][-1] - col["crack_length"][0]),
            "staggered_iterations": int(col["staggered_iterations"].sum()),
            "staggered_iterations_peak_step": int(col["staggered_iterations"].max()),
            "damage_iterations": int(col["damage_iterations"].sum()),
            "summary_kernel": s.get("kernel"), "summary_horizon_m": s.get("horizon_m"),
            "wall_s": out["wall_s"]}


def compute(jobs: int) -> dict:
    started = time.perf_counter()
    machine = C.machine()
    g = geometry()
    # every kernel × δ on the coarser mesh; on the finer one δ = ℓ only (cost: see docstring)
    plan = [(h, None, None) for h in MESHES] + [
        (h, k, d) for h in MESHES for k in KERNELS for d in HORIZONS
        if h == MESHES[0] or d == 1.0]
    outs = C.run_specs([spec(h, k, d, g["ell"]) for h, k, d in plan], jobs=jobs, label=NAME)
    runs = [digest(out, g, *p) for out, p in zip(outs, plan)]
    local = {r["h_over_ell"]: r for r in runs if r["kernel"] is None}
    for r in runs:
        r["peak_over_local"] = r["peak_force_N_per_m"] / local[r["h_over_ell"]][
            "peak_force_N_per_m"]
        r["peak_over_lefm"] = r["peak_force_N_per_m"] / lefm_peak_force(g, g["G_c"])
        r["peak_over_lefm_effective"] = r["peak_force_N_per_m"] / lefm_peak_force(
            g, g["G_c"] * (1 + 3 * r["h_over_ell"] / 8))
    return {"benchmark": NAME, "machine": machine, "versions": outs[0]["versions"],
            "wall_s": time.perf_counter() - started, "jobs": jobs,
            "command": f".venv/bin/python benchmarks/{NAME}.py --jobs {jobs}",
            "setup": {**g, "case": CASE, "kernels": KERNELS, "horizons_over_ell": HORIZONS,
                      "mean_squared_radius_over_horizon_squared": MEAN_SQUARED_RADIUS,
                      "meshes_h_over_ell": MESHES,
                      "lefm_peak_force_N_per_m": lefm_peak_force(g, g["G_c"])},
            "runs": runs}


def plot(res: dict) -> None:
    plt = C.pyplot()
    fig, (left, middle, right) = plt.subplots(1, 3, figsize=(13, 4.0))
    setup = res["setup"]
    markers = {"constant": "s", "conical": "^", "cubic": "o"}
    colours = {"constant": "C0", "conical": "C1", "cubic": "C2"}
    lefm = setup["lefm_peak_force_N_per_m"]
    coarse = max(setup["meshes_h_over_ell"])
    for h in setup["meshes_h_over_ell"]:
        style = dict(ls="--" if h == coarse else "-", mfc="none" if h == coarse else None)
        runs = [r for r in res["runs"] if r["h_over_ell"] == h]
        local = next(r for r in runs if r["kernel"] is None)
        for kernel in setup["kernels"]:
            mine = sorted((r for r in runs if r["kernel"] == kernel),
                          key=lambda r: r["horizon_over_ell"])
            look = dict(style, color=colours[kernel], marker=markers[kernel])
            horizons = [0] + [r["horizon_over_ell"] for r in mine]
            left.plot(horizons, [r["peak_force_N_per_m"] / lefm for r in [local] + mine],
                      label=f"{kernel}, h = ℓ/{round(1 / h)}", **look)
            right.plot(horizons, [r["dissipated_energy_at_break_J_per_m"]
                                  / r["dissipation_reference_J_per_m"] for r in [local] + mine],
                       **look)
            reach = math.sqrt(setup["mean_squared_radius_over_horizon_squared"][kernel])
            middle.plot([r["horizon_over_ell"] * reach for r in mine],
                        [r["peak_over_local"] for r in mine],
                        **dict(look, ls="none"), label=f"{kernel}, h = ℓ/{round(1 / h)}")
    left.axhline(1.0, color="k", lw=0.8, label="LEFM, nominal G_c")
    for h in setup["meshes_h_over_ell"]:
        left.axhline(math.sqrt(1 + 3 * h / 8), color="grey", lw=0.8,
                     ls="--" if h == coarse else "-",
                     label=f"LEFM, G_c,eff of h = ℓ/{round(1 / h)}")
    left.set_xlabel("δ/ℓ (0: local)")
    left.set_ylabel("peak force / LEFM (nominal G_c)")
    left.set_ylim(top=1.45)  # room for the legend above the LEFM lines
    left.legend(ncol=2, fontsize=6, loc="upper right")
    middle.set_xlabel("kernel's rms radius δ sqrt(⟨ρ²⟩) / ℓ")
    middle.set_ylabel("peak force / local peak (same mesh)")
    middle.legend(ncol=1, fontsize=7)
    right.axhline(1.0, color="k", lw=0.8)
    right.set_xlabel("δ/ℓ (0: local)")
    right.set_ylabel("dissipated at the break / (G_c,eff × new crack)")
    fig.suptitle("Centre-cracked plate (a/b = 0.4, a = 4ℓ), AT1: nonlocal kernels; dashed, "
                 "open: h = ℓ/2, solid, filled: h = ℓ/3")
    fig.tight_layout()
    C.save_figure(fig, f"{NAME}.png")


if __name__ == "__main__":
    sys.exit(C.benchmark_main(NAME, __doc__.splitlines()[0], compute, plot))
