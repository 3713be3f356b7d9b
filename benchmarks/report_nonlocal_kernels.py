"""docs/validation.md section of benchmarks/nonlocal_kernels.py (see report.py SECTION_MODULES).

Every statement of the findings is computed from the JSON: orderings, signs and ranges are
tested here and the sentence says what was found, not what was expected.
"""

from __future__ import annotations

import math

import report as R

NAME = "nonlocal_kernels"


def _local(res, h):
    return next(r for r in res["runs"] if r["kernel"] is None and r["h_over_ell"] == h)


def _nonlocal(res, h=None):
    return [r for r in res["runs"] if r["kernel"] is not None
            and (h is None or r["h_over_ell"] == h)]


def _mesh(h) -> str:
    return f"h = ℓ/{round(1 / h)}"


def _ells(x) -> str:
    """x ℓ, written as a length (ℓ, 2ℓ, 0.5ℓ)."""
    return "ℓ" if x == 1 else f"{x:g}ℓ"


def _rms_radius(r, res) -> float:
    """The kernel's root-mean-square reach δ sqrt(⟨ρ²⟩), in units of ℓ."""
    return r["horizon_over_ell"] * math.sqrt(
        res["setup"]["mean_squared_radius_over_horizon_squared"][r["kernel"]])


def _lefm_effective(h) -> float:
    """LEFM peak with G_c (1 + 3h/(8ℓ)) over the one with the nominal G_c."""
    return math.sqrt(1 + 3 * h / 8)


def summary_rows(res) -> list[list[str]]:
    changes = [r["peak_over_local"] - 1 for r in _nonlocal(res)]
    return [
        # a = 4ℓ is not the a ≫ ℓ limit of LEFM: a study of the size of that effect, no
        # tolerance (the Griffith benchmark measures its trend with ℓ/a)
        ["centre crack a = 4ℓ, local AT1 peak force vs LEFM (Tada), nominal / effective G_c",
         "study (a = 4ℓ)",
         ", ".join(f"{_mesh(h)}: {R.pct(_local(res, h)['peak_over_lefm'] - 1, 1)} / "
                   f"{R.pct(_local(res, h)['peak_over_lefm_effective'] - 1, 1)}"
                   for h in res["setup"]["meshes_h_over_ell"]), "—", "nonlocal kernels"],
        ["centre crack, nonlocal peak force vs local (3 kernels × δ/ℓ = 0.5–2)", "study",
         f"{R.pct(min(changes), 1)} to {R.pct(max(changes), 1)}", "—", "nonlocal kernels"]]


def validation_section(res) -> str:
    out = ["## Nonlocal damage: kernels and horizon (centre-cracked plate)\n"]
    if res is None:
        return "\n".join(out + [R.missing(NAME)])
    s = res["setup"]
    ell = s["ell"]
    out.append(
        f"A plate 20ℓ wide and 24ℓ high with a centre crack 2a = 8ℓ (a/b = {s['a'] / s['b']:.1f},"
        f" ℓ = {ell * 1e3:g} mm, E = {s['E']:.3g} Pa, ν = {s['nu']:g}, G_c = {s['G_c']:g} J/m², "
        f"AT1), modelled as its quarter (`{s['case']}`) on structured meshes, pulled by a uniform "
        f"displacement of its ends in steps of {s['step_m'] * 1e6:g} µm up to "
        f"{s['end_displacement_m'] * 1e6:g} µm. The driving force of the damage is the local ψ⁺ "
        "(local) or its kernel average over a horizon δ (nonlocal: `damage.model = "
        "\"nonlocal\"`, hfcoupled/nonlocal_damage.py), kernels ω(ρ) = 1 (constant), 1 − ρ "
        "(conical), 1 − 3ρ² + 2ρ³ (cubic), ρ = r/δ; every kernel × δ/ℓ = "
        f"{', '.join(f'{d:g}' for d in s['horizons_over_ell'])} on h = ℓ/2, and δ = ℓ on "
        "h = ℓ/3 (the refinement). "
        f"References: LEFM, K_I = σ sqrt(πa) F(a/b) = K_IC (Tada's centre-crack F, "
        f"{s['lefm_peak_force_N_per_m'] / 1e3:.1f} kN/m on the quarter's top), with the nominal "
        "G_c and with the mesh's G_c (1 + 3h/(8ℓ)); and for the nonlocal runs the local run on "
        "the same mesh. The peak is the largest force of the steps: it is resolved to the "
        "force's rise over the step before it, "
        f"{R.pct(min(r['peak_last_step_rise'] for r in res['runs']), 1)} to "
        f"{R.pct(_resolution(res['runs']), 1)} of the peak here. The break is the first step "
        "after the peak whose force is below half the peak; the dissipated energy is compared with "
        "G_c (1 + 3h/(8ℓ)) × the new crack (half band, (b − a)/2 − πℓ/8) at the break and at "
        "the end of the loading.\n")
    out.append(f"**Command.** `{res['command']}`\n")
    out.append(R.measured(res))
    rows = []
    for h in s["meshes_h_over_ell"]:
        for r in [_local(res, h)] + sorted(_nonlocal(res, h), key=lambda r: (
                r["kernel"], r["horizon_over_ell"])):
            reference = r["dissipation_reference_J_per_m"]
            at_break = r["dissipated_energy_at_break_J_per_m"]
            rows.append([f"ℓ/{round(1 / h)}", r["kernel"] or "local",
                         "—" if r["kernel"] is None else f"{r['horizon_over_ell']:g}",
                         f"{r['peak_force_N_per_m'] / 1e3:.1f}",
                         f"{r['peak_displacement_m'] * 1e6:.0f}",
                         R.pct(r["peak_over_lefm"] - 1, 1),
                         R.pct(r["peak_over_lefm_effective"] - 1, 1),
                         "—" if r["kernel"] is None else R.pct(r["peak_over_local"] - 1, 1),
                         "—" if r["break_displacement_m"] is None
                         else f"{r['break_displacement_m'] * 1e6:.0f}",
                         R.f(r["force_after_break_over_peak"], 3),
                         "—" if at_break is None else f"{at_break / reference:.2f}",
                         f"{r['dissipated_energy_J_per_m'] / reference:.2f}",
                         f"{r['staggered_iterations']} ({r['staggered_iterations_peak_step']})"])
    out.append(R.table(["h", "kernel", "δ/ℓ", "peak force (kN/m)", "at (µm)", "vs LEFM",
                        "vs LEFM, G_c eff", "vs local", "break at (µm)",
                        "force after break / peak", "dissipated / G_c,eff × new crack: "
                        "at break", "at end", "staggered its (worst step)"], rows,
                       "lllrrrrrrrrrr") + "\n")
    out.append(R.figure(NAME, "peak force and dissipated energy against δ/ℓ per kernel"))
    out.append(_findings(res))
    return "\n".join(out)


def _signed_range(values) -> str:
    return (R.pct(min(values), 1) if len(values) == 1 or max(values) - min(values) < 5e-4
            else f"{R.pct(min(values), 1)} to {R.pct(max(values), 1)}")


def _local_limit(res) -> str:
    meshes = res["setup"]["meshes_h_over_ell"]
    local = {h: _local(res, h) for h in meshes}
    nominal = ", ".join(f"{R.pct(local[h]['peak_over_lefm'] - 1, 1)} ({_mesh(h)})"
                        for h in meshes)
    effective = ", ".join(f"{R.pct(local[h]['peak_over_lefm_effective'] - 1, 1)}"
                          for h in meshes)
    text = (f"*Local limit.* The local AT1 peak is {nominal} off LEFM with the nominal G_c, "
            f"and {effective} with the mesh's effective G_c. ")
    if len(meshes) > 1:
        coarse, fine = max(meshes), min(meshes)
        peak_change = (local[fine]["peak_force_N_per_m"] / local[coarse]["peak_force_N_per_m"]
                       - 1)
        toughness_change = _lefm_effective(fine) / _lefm_effective(coarse) - 1
        shift = (local[fine]["peak_over_lefm_effective"]
                 - local[coarse]["peak_over_lefm_effective"])
        text += (f"From {_mesh(coarse)} to ℓ/{round(1 / fine)} the local peak moves by "
                 f"{R.pct(peak_change, 1)}, the square root of the effective G_c by "
                 f"{R.pct(toughness_change, 1)}: the ratio to the effective-G_c LEFM peak "
                 f"changes by {100 * shift:+.1f} points"
                 + (", so the mesh enters the local peak mostly through G_c,eff and the "
                    "deficit against LEFM is the model's, not the mesh's. "
                    if abs(shift) < abs(peak_change) / 2 else
                    ", so G_c,eff does not account for most of the mesh's effect. "))
    s = res["setup"]
    text += (f"The crack is short: a = {s['a'] / s['ell']:g}ℓ is "
             f"{s['a'] / (8 * s['ell'] / 3):.1f} Irwin lengths E' G_c/σ_c² ≈ 8ℓ/3 of AT1 "
             "(σ_c = sqrt(3 G_c E'/(8ℓ))), the damage profile of the initial crack reaches 2ℓ "
             "past its tip and the process zone in front of it is of size ℓ, so the plate "
             "fails below the LEFM load, as if the crack were longer; LEFM is the a ≫ ℓ "
             "limit.")
    griffith = R.C.read_result("griffith")
    onsets = sorted((r["a_over_ell"], r["error"]) for r in (griffith or {}).get("runs", [])
                    if r["loading"] == "tension" and r.get("propagated") is True
                    and r.get("model") == "quarter"
                    and r["h_over_ell"] == max(meshes))
    if onsets:
        ours = local[max(meshes)]["peak_over_lefm_effective"] - 1
        trend = (onsets[0][0] > s["a"] / s["ell"] and abs(ours) > abs(onsets[0][1])
                 and all(abs(e1) > abs(e2) for (_, e1), (_, e2) in zip(onsets, onsets[1:])))
        text += (f" The Griffith benchmark (centre crack under remote tension, quarter plate, "
                 f"{_mesh(max(meshes))}"
                 ", the onset against the effective-G_c LEFM load) measured "
                 + ", ".join(f"{R.pct(e, 1)} at a/ℓ = {a:g}" for a, e in onsets)
                 + f"; {R.pct(ours, 1)} at a/ℓ = {s['a'] / s['ell']:g} here "
                 + ("continues that trend." if trend else "does not continue that trend."))
    return text


def _resolution(runs) -> float:
    """How well the steps resolve the peaks of these runs: the largest rise of the force over
    the step before a peak, relative to the peak (a peak between two steps is missed by less)."""
    return max(r["peak_last_step_rise"] for r in runs)


def _horizon_and_kernel(res) -> str:
    s = res["setup"]
    kernels, horizons = s["kernels"], s["horizons_over_ell"]
    msr = s["mean_squared_radius_over_horizon_squared"]
    sweep = max(s["meshes_h_over_ell"])  # the mesh with every kernel × δ
    by = {(r["kernel"], r["horizon_over_ell"]): r for r in _nonlocal(res, sweep)}
    local = _local(res, sweep)
    resolution = _resolution(list(by.values()) + [local])
    per_kernel = "; ".join(
        f"{k}: " + ", ".join(R.pct(by[(k, d)]["peak_over_local"] - 1, 1) for d in horizons)
        for k in kernels)
    falling = [k for k in kernels
               if all(by[(k, d2)]["peak_force_N_per_m"] < by[(k, d1)]["peak_force_N_per_m"]
                      for d1, d2 in zip(horizons, horizons[1:]))]
    lines = [f"*Horizon and kernel* ({_mesh(sweep)}). Against the local run, the peak force "
             f"changes by, for δ/ℓ = {', '.join(f'{d:g}' for d in horizons)}: {per_kernel} "
             f"(the steps resolve these peaks to {R.pct(resolution, 1)} or better: the "
             "largest rise of the force over the step before a peak)."]
    below = all(r["peak_over_local"] < 1 for r in by.values())
    if len(falling) == len(kernels):
        lines.append("For every kernel the peak falls as δ grows" + (
            ", and every nonlocal peak is below the local one." if below else "."))
    else:
        lines.append(f"The peak falls monotonically with δ only for "
                     f"{', '.join(falling) or 'no kernel'}.")
    reach_order = sorted(kernels, key=lambda k: -msr[k])
    ordered = [d for d in horizons if all(
        by[(a, d)]["peak_force_N_per_m"] < by[(b, d)]["peak_force_N_per_m"]
        for a, b in zip(reach_order, reach_order[1:]))]
    lines.append(
        "At one δ the kernels differ in how far they reach: their mean squared radius, "
        "δ² ∫ω ρ³ dρ / ∫ω ρ dρ, is "
        + ", ".join(f"{msr[k]:.2f} δ² ({k})" for k in reach_order) + "; "
        + ("the peaks are in that order at every δ (the farther the reach, the lower the "
           "peak)." if len(ordered) == len(horizons) else
           f"the peaks are in that order at δ/ℓ = {', '.join(f'{d:g}' for d in ordered)} "
           "only." if ordered else "the peaks are in that order at no δ."))
    runs = sorted(by.values(), key=lambda r: _rms_radius(r, res))
    gaps = [a["peak_over_local"] - b["peak_over_local"] for a, b in zip(runs, runs[1:])]
    if all(g > 0 for g in gaps):
        closest = min(range(len(gaps)), key=lambda i: gaps[i])
        a, b = runs[closest], runs[closest + 1]
        lines.append(
            f"Taking all {len(runs)} nonlocal runs together, sorted by the kernel's rms radius "
            f"δ sqrt(⟨ρ²⟩) (from {_rms_radius(runs[0], res):.2f}ℓ to "
            f"{_rms_radius(runs[-1], res):.2f}ℓ), the peak falls with it without exception, "
            "on one curve for the three kernels (figure, middle): what sets the peak is how "
            "far the kernel reaches more than its shape. The closest neighbours on that "
            f"curve, {_run_name(a)} and {_run_name(b)} (rms radii "
            f"{_rms_radius(a, res):.2f}ℓ and {_rms_radius(b, res):.2f}ℓ), differ by "
            f"{100 * gaps[closest]:.1f} points"
            + (f", no more than the peaks' resolution: their order is not resolved."
               if gaps[closest] <= resolution else "."))
    else:
        lines.append(
            f"Sorted by the kernel's rms radius δ sqrt(⟨ρ²⟩), the {len(runs)} nonlocal peaks do "
            "not fall monotonically: the kernel's shape matters beyond its reach.")
    nominal = [r["peak_over_lefm"] - 1 for r in by.values()]
    effective = [r["peak_over_lefm_effective"] - 1 for r in by.values()]
    farther = all(abs(x) > abs(local["peak_over_lefm"] - 1) for x in nominal) and all(
        abs(x) > abs(local["peak_over_lefm_effective"] - 1) for x in effective)
    lines.append(
        f"Against LEFM the nonlocal peaks are {_signed_range(nominal)} off with the nominal "
        f"G_c and {_signed_range(effective)} with the effective one (local: "
        f"{R.pct(local['peak_over_lefm'] - 1, 1)}, "
        f"{R.pct(local['peak_over_lefm_effective'] - 1, 1)})"
        + (": averaging moves the peak away from LEFM, not towards it." if farther else ".")
        + " The average takes in ψ⁺ from inside the initial crack's damage band, where the "
        "strain of the opening crack concentrates, and hands it to the rock within δ of the "
        "band, so damage ahead of the tip starts at a lower load.")
    return " ".join(lines)


def _run_name(r) -> str:
    return f"{r['kernel']} δ = {_ells(r['horizon_over_ell'])}"


def _refinement(res) -> str:
    s = res["setup"]
    meshes = s["meshes_h_over_ell"]
    if len(meshes) < 2:
        return ""
    coarse, fine = max(meshes), min(meshes)
    common = sorted({r["horizon_over_ell"] for r in _nonlocal(res, fine)})
    by = {(r["h_over_ell"], r["kernel"], r["horizon_over_ell"]): r for r in _nonlocal(res)}
    local = {h: _local(res, h) for h in meshes}
    local_move = local[fine]["peak_force_N_per_m"] / local[coarse]["peak_force_N_per_m"] - 1
    lines = []
    for d in common:
        pairs = {k: (by[(coarse, k, d)], by[(fine, k, d)]) for k in s["kernels"]}
        moves = {k: b["peak_force_N_per_m"] / a["peak_force_N_per_m"] - 1
                 for k, (a, b) in pairs.items()}
        ratio_moves = {k: b["peak_over_local"] - a["peak_over_local"]
                       for k, (a, b) in pairs.items()}
        effective_moves = {k: b["peak_over_lefm_effective"] - a["peak_over_lefm_effective"]
                           for k, (a, b) in pairs.items()}
        resolution = _resolution([r for pair in pairs.values() for r in pair]
                                 + list(local.values()))
        kernel_fixed = max(abs(v) for v in ratio_moves.values()) <= resolution
        like_local = max(abs(v) for v in effective_moves.values()) <= resolution
        text = (
            f"*Refinement* (δ = {_ells(d)}, {_mesh(coarse)} → ℓ/{round(1 / fine)}, δ/h = "
            f"{d / coarse:g} → {d / fine:g}). The nonlocal peaks move by "
            + ", ".join(f"{R.pct(v, 1)} ({k})" for k, v in moves.items())
            + f", the local one by {R.pct(local_move, 1)}. The nonlocal change against the "
            "local run on the same mesh moves by "
            + ", ".join(f"{100 * v:+.1f}" for v in ratio_moves.values())
            + " points, the ratio to the effective-G_c LEFM peak by "
            + ", ".join(f"{100 * v:+.1f}" for v in effective_moves.values())
            + f" points (same order), against a resolution of the peaks involved of "
            f"{R.pct(resolution, 1)}. ")
        if kernel_fixed and like_local:
            text += ("So on these two meshes the effect of the kernel does not depend on the "
                     "mesh, and what the mesh changes in a nonlocal peak is what it changes "
                     "in the local one: the effective G_c of the AT1 band, G_c (1 + 3h/(8ℓ)).")
        elif kernel_fixed:
            text += ("So on these two meshes the effect of the kernel does not depend on the "
                     "mesh, to the peaks' resolution.")
        else:
            text += (f"So the effect of the kernel depends on the mesh by up to "
                     f"{100 * max(abs(v) for v in ratio_moves.values()):.1f} points, more "
                     "than the peaks' resolution.")
        text += (" Two meshes give a change, not an order of convergence (h = ℓ/4 with "
                 "δ = 2ℓ would need ~14 million kernel weights, see "
                 "hfcoupled/nonlocal_damage.py). The kernel sums themselves are midpoint "
                 "rules that converge to the integrals (tests/test_nonlocal.py); δ is fixed "
                 "in metres here, whereas a δ tied to h (δ = m h, the peridynamic habit) "
                 "would change the model with the mesh.")
        lines.append(text)
    return "\n\n".join(lines)


def _dissipation(res) -> str:
    s = res["setup"]
    meshes = s["meshes_h_over_ell"]
    coarse = max(meshes)
    local = [_local(res, h) for h in meshes]
    unbroken = [r for r in res["runs"] if r["break_step"] is None]
    broken_local = [r for r in local if r["break_step"] is not None]
    broken_nonlocal = [r for r in _nonlocal(res) if r["break_step"] is not None]

    def ratio(r, key):
        return r[key] / r["dissipation_reference_J_per_m"]

    def growth(r):
        return r["dissipated_energy_J_per_m"] / r["dissipated_energy_at_break_J_per_m"] - 1

    forces = [r["final_force_over_peak"] for r in local]
    text = (
        "*Dissipated energy.* At the break the local runs have dissipated "
        + ", ".join(f"{ratio(r, 'dissipated_energy_at_break_J_per_m'):.2f} "
                    f"({_mesh(r['h_over_ell'])})" for r in broken_local)
        + " times G_c (1 + 3h/(8ℓ)) × the new crack, by the end "
        + ", ".join(f"{ratio(r, 'dissipated_energy_J_per_m'):.2f}" for r in local)
        + ", and they still carry "
        + ", ".join(f"{x:.3f}" for x in forces) + " × the peak"
        + (" (less on the finer mesh)" if forces == sorted(forces, reverse=True) else "")
        + ": after the break the damage is 1 along the whole crack line, but the P1 band "
        "reaches 1 only on that line's nodes, so the row of elements beside it keeps a "
        "little stiffness and passes some force across the crack. ")
    if broken_nonlocal:
        nonlocal_forces = [r["final_force_over_peak"] for r in broken_nonlocal]
        by_reach = sorted((r for r in broken_nonlocal if r["h_over_ell"] == coarse),
                          key=lambda r: _rms_radius(r, res))
        with_reach = all(ratio(b, "dissipated_energy_at_break_J_per_m")
                         > ratio(a, "dissipated_energy_at_break_J_per_m")
                         for a, b in zip(by_reach, by_reach[1:]))
        end_over_peak = s["end_displacement_m"] / _local(res, coarse)["peak_displacement_m"]
        text += (
            "The nonlocal runs have dissipated "
            f"{R.span([ratio(r, 'dissipated_energy_at_break_J_per_m') for r in broken_nonlocal])}"
            " times it at the break"
            + (f" (on {_mesh(coarse)} the more, the larger the kernel's rms radius)"
               if with_reach else "")
            + f", and {R.pct(min(growth(r) for r in broken_nonlocal), 0)} to "
            f"{R.pct(max(growth(r) for r in broken_nonlocal), 0)} more by the end (local: "
            f"{', '.join(R.pct(growth(r), 0) for r in broken_local)}), while they carry "
            f"{R.f(min(nonlocal_forces), 3)}–{R.f(max(nonlocal_forces), 3)} × the peak: "
            "averaging widens the band. Once the crack is open, its band holds a ψ⁺ that "
            "grows with the opening, and the average hands it to the rock within δ of the "
            "band, which goes on damaging without a load to speak of; the dissipated energy "
            "of a nonlocal run therefore depends on how far it is loaded past the break, and "
            f"the loading ends at {end_over_peak:.2f} × the local peak displacement. Further "
            "on, the staggered iterations of that widening can cycle without converging "
            "(δ = ℓ on h = ℓ/2, see benchmarks/nonlocal_kernels.py).")
    if unbroken:
        text += (" **Not broken by the end:** "
                 + ", ".join(f"{_mesh(r['h_over_ell'])} {r['kernel'] or 'local'}"
                             + ("" if r["kernel"] is None
                                else f" δ/ℓ = {r['horizon_over_ell']:g}")
                             for r in unbroken) + ".")
    return text


def _findings(res) -> str:
    parts = [_local_limit(res), _horizon_and_kernel(res), _refinement(res), _dissipation(res)]
    return "\n\n".join(p for p in parts if p) + "\n"


def performance_section(res) -> str:
    out = ["## Nonlocal damage: cost of the kernel average (benchmarks/nonlocal_kernels.py)\n"]
    if res is None:
        return "\n".join(out) + R.missing(NAME)
    m = res["machine"]
    out.append(
        f"The runs of the validation section *Nonlocal damage* (`{res['setup']['case']}`), one "
        f"MPI rank each, {res['jobs']} run(s) at a time on {m['nproc']} cores{R.code(m)}, "
        f"measured {m['date']} (load average "
        f"{', '.join(f'{x:g}' for x in m.get('load_average_1_5_15min') or [])}): the times are "
        "indicative (shared machine), the step and iteration counts exact. Wall time = the "
        "whole `hfcoupled.run`, including the k-d tree and the kernel matrix (built once).\n")
    out.append(f"**Command.** `{res['command']}`; the benchmark took {res['wall_s']:.0f} s.\n")
    rows = []
    for h in res["setup"]["meshes_h_over_ell"]:
        local = _local(res, h)
        for r in [local] + sorted(_nonlocal(res, h), key=lambda r: (
                r["kernel"], r["horizon_over_ell"])):
            rows.append([f"ℓ/{round(1 / h)}", str(r["cells"]), r["kernel"] or "local",
                         "—" if r["kernel"] is None else f"{r['horizon_over_ell']:g}",
                         str(r["steps"]), str(r["staggered_iterations"]),
                         str(r["damage_iterations"]), f"{r['wall_s']:.1f}",
                         f"{r['wall_s'] / local['wall_s']:.2f}"])
    out.append(R.table(["h", "cells", "kernel", "δ/ℓ", "steps", "staggered its",
                        "damage SNES its", "wall [s]", "wall / local"], rows,
                       "lrllrrrrr") + "\n")
    return "\n".join(out)
