"""Report sections of benchmarks/damage_bar.py (results/damage_bar.json), used by report.py."""

from __future__ import annotations

from report import code, e, f, figure, measured, missing, pct, table

NAME = "damage_bar"
SECTION = "5"
TITLE = f"## {SECTION}. Damage: bar in tension and compression, dissipated energy\n"


def _lu(res):
    return sorted([r for r in res["runs"] if r["solver"] == "lu"], key=lambda r: -r["h_over_l"])


def _frac(x: float) -> str:
    return f"1/{1 / x:g}"


def summary_rows(res) -> list[list[str]]:
    if res is None:
        return []
    s = res["setup"]
    tol = s["peak_tolerance"]
    rows = []
    for model in ("AT1", "AT2"):
        p = res["peaks"][model]
        rows.append([f"{model} peak stress of the bar in tension",
                     f"within {tol:.0%} of the closed form",
                     f"{e(p['error'], 1)} (load step {pct(p['load_step_over_u_c'])} of u_c)",
                     "yes" if abs(p["error"]) < tol else "**no**", SECTION])
    for c in res["compression"]:
        rows.append([f"uniaxial compression at {c['max_stress_over_T']:.2f} T, {c['split']}",
                     f"max d < {s['compression_max_damage']:g}", e(c["damage_max"]),
                     "yes" if c["passed"] else "**no**", SECTION])
    lu = _lu(res)
    fin = lu[-1]
    rates = [x for x in res["rates"]["final_error_griffith"] if x is not None]
    lo, hi = s["rate_range"]
    rows.append(["notched bar: dissipated energy → G_c H under refinement",
                 f"converges at rate ≈ 1 (accepted {lo:g}–{hi:g}; AT1: G_c(1 + 3h/8ℓ))",
                 f"error {', '.join(pct(r['final']['error_griffith'], 1) for r in lu)} at h/ℓ = "
                 f"{', '.join(_frac(r['h_over_l']) for r in lu)}; rates "
                 f"{', '.join(f(x) for x in rates)}",
                 "yes" if rates and lo < min(rates) and max(rates) < hi
                 and fin["final"]["error_griffith"] > 0
                 and all(a["final"]["error_griffith"] > b["final"]["error_griffith"]
                         for a, b in zip(lu, lu[1:])) else "**no**", SECTION])
    return rows


def validation_section(res) -> str:
    out = [TITLE]
    if res is None:
        return "\n".join(out) + missing(NAME)
    s = res["setup"]
    out.append(
        f"**Set-up.** `{s['case']}`: a bar W × H = {s['width']:g} m × {s['height']:g} m in plane "
        f"strain, dry rock (α = 0) with E = {s['E']:.3g} Pa, ν = {s['nu']:g}, "
        f"T = {s['T']:.3g} Pa, G_c = {s['G_c']:g} J/m², so ℓ = 3 G_c E'/(8 T²) = "
        f"{s['length_scale']:g} m (E' = E/(1 − ν²)): the bar is {s['width'] / s['length_scale']:g} ℓ "
        f"long and {s['height'] / s['length_scale']:g} ℓ high. Left and bottom sides on rollers, "
        f"the right side moved by an imposed normal displacement ({s['rate_m_per_s']:g} m/s); "
        f"u_c = W T/E' = {s['u_c']:.4g} m ends the elastic stage of the intact bar. Structured "
        f"meshes (right diagonals). The stress of the intact bar is uniaxial and uniform, which "
        f"the P2 displacement represents exactly, so the homogeneous closed forms are exact "
        f"references for its peak: AT1 σ_c = sqrt(3 G_c E'/(8 ℓ)) (Tanné et al. 2018), AT2 "
        f"(3√3/16) sqrt(E' G_c/ℓ) (Pham et al. 2011), both written out in the benchmark script, "
        f"independently of `hfcoupled.damage`. AT2 uses the same ℓ (`damage.length_scale`).\n")
    out.append(f"**Command.** `{res['command']}`\n")
    out.append(measured(res))

    # --- peaks
    rows = []
    for model in ("AT1", "AT2"):
        p = res["peaks"][model]
        rows.append([model, _frac(p["h_over_l"]), f"{p['expected'] / 1e6:.4f}",
                     f"{p['peak_stress'] / 1e6:.4f}", e(p["error"]),
                     f"{s['peak_tolerance']:.0%}", pct(p["load_step_over_u_c"]),
                     f"{p['peak_displacement_over_u_c']:.4f}", e(p["damage_before_peak"], 1),
                     f"{p['damage_at_peak']:.3f}"])
    out.append("**Peak stress of the intact bar** (F/H at the right side, the largest over the "
               "steps). Tolerance 2 % (issue #3, for AT1; the same for AT2). The imposed "
               "displacement grows in equal steps that do not land on the AT1 peak, so the AT1 "
               "maximum lies up to one load step below σ_c:\n")
    out.append(table(["functional", "h/ℓ", "closed form [MPa]", "measured [MPa]", "error",
                      "tolerance", "load step / u_c", "u at peak / u_c", "max d before peak",
                      "max d at peak"], rows) + "\n")
    # --- compression
    rows = [[c["label"], f"{c['compression_factor']:.4g}", f"{c['max_stress_over_T']:.3f}",
             e(c["damage_max"]), f"< {s['compression_max_damage']:g}",
             "yes" if c["passed"] else "**no**"] for c in res["compression"]]
    out.append("**Uniaxial compression** (intact bar, h/ℓ = 1/2, pushed to 2.05 u_c in 20 steps). "
               "Tolerance max d < 0.01 at twice the tensile strength (issue #3). The "
               "volumetric–deviatoric split uses the star-convex factor γ* that puts the "
               "uniaxial compressive strength at `rock.compressive_strength` (default 10 T). "
               "That the check can fail (plain Amor, γ* = 0, breaks at about 1.1 T) is shown by "
               "`tests/test_damage.py::test_plain_amor_split_damages_in_compression` on a "
               "smaller bar; on this one the (u, p_m) Newton of that control run stagnates "
               "while the bar breaks, so it is not part of the benchmark:\n")
    out.append(table(["split", "γ*", "max compressive stress / T", "max d", "threshold", "met"], rows,
                     "lrrrll") + "\n")

    # --- dissipated energy
    lu = _lu(res)
    notch = s["notch"]
    out.append(
        f"**Dissipated energy under mesh refinement.** Past its peak the intact AT1 bar "
        f"softens uniformly (its dissipated energy is {res['peaks']['AT1']['uniformity']:.6f} "
        f"of that of a uniform damage equal to its max d): nothing selects where the crack forms, and "
        f"a crack on the boundary x = 0 or W would cost only half of G_c H. So the bar has a notch of length {notch['end'][1] - notch['start'][1]:g} m "
        f"(= ℓ) from the bottom at mid-length x = {notch['start'][0]:g} m, given through "
        f"`damage.initial_cracks` with the optimal AT1 profile. Of the three ways to place the "
        f"crack (a weak cell, a narrowed section, a notch) it is the one the case format "
        f"supports without touching the mesh or the material, and the final crack (notch "
        f"included) is one straight line through the height, whose Griffith energy is "
        f"exactly G_c H = {lu[0]['griffith_energy']:g} J/m and whose crack-length functional "
        f"is exactly H for the optimal profile. The notch damage present at t = 0 is part of "
        f"that crack and is not subtracted. Each mesh has a node line on x = W/2. The bar is "
        f"pulled to 1.2 u_c in 50 steps; the crack runs through the height within one step "
        f"(the staggered iterations of that step follow it); 'at break' is the "
        f"first step with the force below {s['broken_fraction']:.0%} of its peak, 'end' the "
        f"last step. Errors are relative, against the plain reference (G_c H, H) and against "
        f"the mesh's effective toughness G_c(1 + 3h/(8ℓ)) (DESIGN.md §3); the rate is the "
        f"observed order of the error against G_c H (or H).\n")
    rows = []
    rt = res["rates"]
    for i, r in enumerate(lu):
        fi, br = r["final"], r["at_break"]
        rate = (lambda key: f(rt[key][i - 1]) if i else "")
        rows.append([_frac(r["h_over_l"]), str(r["cells"]), f"{r['crack_x']:.4f}",
                     f"{r['peak_stress'] / 1e6:.3f}",
                     f"{br['dissipated_energy']:.4f}", pct(br["error_griffith"], 1),
                     rate("at_break_error_griffith"), pct(br["error_effective"], 1),
                     f"{fi['dissipated_energy']:.4f}", pct(fi["error_griffith"], 1),
                     rate("final_error_griffith"), pct(fi["error_effective"], 1),
                     f"{fi['crack_length'] / s['height']:.4f}", rate("final_crack_length_error"),
                     f"{r['force_after_over_peak']:.2e}"])
    out.append(table(["h/ℓ", "cells", "crack at x [m]", "peak F/H [MPa]", "energy at break [J/m]",
                      "vs G_c H", "rate", "vs effective", "energy at end [J/m]", "vs G_c H",
                      "rate", "vs effective", "crack length at end / H", "rate",
                      "final F / peak F"], rows) + "\n")
    out.append(f"Notch alone at t = 0: crack-length functional "
               f"{', '.join(f'{r['initial']['crack_length'] / s['height']:.3f}' for r in lu)} H "
               f"at h/ℓ = {', '.join(_frac(r['h_over_l']) for r in lu)} (its straight part plus a quarter-disc end, "
               f"(ℓ + πℓ/4)/H = {(1 + 3.141592653589793 / 4) * s['length_scale'] / s['height']:.3f} H "
               f"for the exact profile).\n")
    out.append(figure(NAME, "Damage bar: stress-displacement curves, dissipated energy, "
                            "mesh convergence"))
    out.append(_conclusion(res))
    return "\n".join(out)


def _conclusion(res) -> str:
    s = res["setup"]
    tol = s["peak_tolerance"]
    a1, a2 = res["peaks"]["AT1"], res["peaks"]["AT2"]
    lu = _lu(res)
    comp = res["compression"]
    r_end = [x for x in res["rates"]["final_error_griffith"] if x is not None]
    r_brk = [x for x in res["rates"]["at_break_error_griffith"] if x is not None]
    text = (
        f"**Conclusion.** The peak stress of the intact bar is {pct(a1['error'])} off the AT1 "
        f"closed form (tolerance {tol:.0%}; the load step is {pct(a1['load_step_over_u_c'])} of "
        f"u_c, so this is the load resolution) with no damage before the peak (max d "
        f"{e(a1['damage_before_peak'], 1)}), and {e(a2['error'], 1)} (relative) off the AT2 "
        f"closed form. "
        f"Uniaxial compression at {min(c['max_stress_over_T'] for c in comp):.2f} T leaves "
        f"max d = {', '.join(f'{e(c['damage_max'], 1)} ({c['split']})' for c in comp)} "
        f"(threshold {s['compression_max_damage']:g})")
    text += (
        f". The dissipated energy of the notched bar converges to Griffith's G_c H at first "
        f"order, as the AT1 estimate G_c(1 + 3h/(8ℓ)) predicts: at the end of the loading it "
        f"is {', '.join(pct(r['final']['error_griffith'], 1) for r in lu)} above G_c H at h/ℓ = "
        f"{', '.join(_frac(r['h_over_l']) for r in lu)} (observed rates "
        f"{', '.join(f(x) for x in r_end)}), and within "
        f"{pct(max(abs(r['final']['error_effective']) for r in lu), 1)} of the effective value; "
        f"at the breaking step it is {', '.join(pct(r['at_break']['error_griffith'], 1) for r in lu)} "
        f"(rates {', '.join(f(x) for x in r_brk)}). Between the break and the end the energy "
        f"still grows by {', '.join(pct(r['final']['dissipated_energy'] / r['at_break']['dissipated_energy'] - 1, 1) for r in lu)}, "
        f"shrinking with h: the P1 damage reaches 1 only at the nodes of the crack line, the "
        f"elements next to it keep some stiffness ((1 − d)² at their quadrature points), keep "
        f"carrying a small force (final force / peak in the table) and keep damaging. The "
        f"crack forms at the notch on every mesh (x = "
        f"{', '.join(f'{r['crack_x']:.4f}' for r in lu)} m against {s['notch']['start'][0]:g} m, "
        f"to the resolution of the sampling line). The plain error is "
        f"{pct(lu[-1]['final']['error_griffith'], 1)} on the finest mesh; driving it below "
        f"1 % needs h ≲ ℓ/38 by the same estimate (3h/(8ℓ) < 0.01)."
        + (" Issue #3 asks for h/ℓ = 1/8 too: it is not in this table (see the docstring of "
           "`benchmarks/damage_bar.py`)." if min(r["h_over_l"] for r in lu) > 0.125 + 1e-9
           else "") + "\n")
    return text


def performance_section(res) -> str:
    out = ["## Gradient damage: the notched bar (benchmarks/damage_bar.py)\n"]
    if res is None:
        return "\n".join(out) + missing(NAME)
    m = res["machine"]
    s = res["setup"]
    out.append(
        f"The notched-bar runs of [validation.md §{SECTION}](validation.md) (`{s['case']}`, AT1, "
        f"h/ℓ = {', '.join(_frac(x) for x in sorted(s['h_over_l'], reverse=True))}, 50 load "
        f"steps to 1.2 u_c, one of which breaks the bar) with the two damage linear solvers "
        f"(`damage.linear_solver`): `lu` (MUMPS) and `iterative` (CG + GAMG, rtol 1e-10), the "
        f"(u, p_m) Newton solves with MUMPS in both. One MPI rank per run, one BLAS thread, "
        f"{res['jobs']} runs at a time on {m['nproc']} cores{code(m)}, measured {m['date']} "
        f"(load average {', '.join(f'{x:g}' for x in m.get('load_average_1_5_15min') or [])}): "
        f"the times are indicative, the iteration counts exact. Wall time = the whole "
        f"`hfcoupled.run`; 'Newton' is the time inside the (u, p_m) solves "
        f"(`apply_load`, `step`, `resolve`), 'damage' inside `DamageField.solve` (SNES "
        f"vinewtonrsls), 'other' the rest (set-up, JIT-loaded forms, per-step damage "
        f"functionals and reaction forces). dofs: P2–P1 (u, p_m) + P1 damage. Staggered "
        f"iterations: (u, p_m) ↔ d alternations, summed over the steps (the breaking step "
        f"alone in brackets).\n")
    out.append(f"**Command.** `{res['command']}`\n")
    rows = []
    runs = sorted(res["runs"], key=lambda r: (-r["h_over_l"], r["solver"]))
    for r in runs:
        rows.append([_frac(r["h_over_l"]), r["solver"],
                     f"{r['dofs_displacement_pressure']} + {r['dofs_damage']}", str(r["steps"]),
                     str(r["cutbacks"]),
                     f"{r['staggered_iterations']} ({r['staggered_iterations_break_step']})",
                     str(r["damage_iterations"]), str(r["newton_iterations"]),
                     f"{r['wall_s']:.1f}", f"{r['mechanics_s']:.1f}", f"{r['damage_s']:.1f}",
                     f"{r['other_s']:.1f}", f"{r['final']['dissipated_energy']:.5f}"])
    out.append(table(["h/ℓ", "damage solver", "dofs", "steps", "cut-backs",
                      "staggered it. (break step)", "damage SNES it.", "Newton it.",
                      "wall [s]", "Newton [s]", "damage [s]", "other [s]",
                      "dissipated energy [J/m]"], rows, "llrrrrrrrrrrr") + "\n")
    out.append(_performance_conclusion(res))
    return "\n".join(out)


def _performance_conclusion(res) -> str:
    runs = res["runs"]
    pairs = []
    for ratio in sorted({r["h_over_l"] for r in runs}, reverse=True):
        lu = next(r for r in runs if r["h_over_l"] == ratio and r["solver"] == "lu")
        it = next(r for r in runs if r["h_over_l"] == ratio and r["solver"] == "iterative")
        pairs.append((ratio, lu, it))
    finest = pairs[-1][1]
    share = finest["staggered_iterations_break_step"] / finest["staggered_iterations"]
    diff = max(abs(it["final"]["dissipated_energy"] / lu["final"]["dissipated_energy"] - 1)
               for _, lu, it in pairs)
    return (
        f"**Conclusion.** The cost is dominated by the step that breaks the bar: on the finest "
        f"mesh it takes {finest['staggered_iterations_break_step']} of the "
        f"{finest['staggered_iterations']} staggered iterations ({share:.0%}); alternate "
        f"minimisation converges slowly (linearly) through the snap-back ("
        f"{', '.join(str(lu['staggered_iterations_break_step']) for _, lu, _ in pairs)} "
        f"iterations in that step at h/ℓ = {', '.join(_frac(x) for x, _, _ in pairs)}). Each "
        f"staggered iteration re-solves (u, p_m) by Newton (Jacobian reassembled and solved by "
        f"MUMPS at every Newton iteration), and that is where the time goes: "
        f"{', '.join(f'{lu['mechanics_s'] / lu['wall_s']:.0%}' for _, lu, _ in pairs)} of the "
        f"wall time (lu runs). Damage time, lu → iterative: "
        f"{', '.join(f'{lu['damage_s']:.1f} → {it['damage_s']:.1f} s' for _, lu, it in pairs)}; "
        f"the two solvers give dissipated energies within {diff:.1e} of each other (relative), "
        f"the staggered tolerance being max |Δd| ≤ 1e-4.\n")
