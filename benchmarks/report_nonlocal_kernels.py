"""docs/validation.md section of benchmarks/nonlocal_kernels.py (see report.py SECTION_MODULES)."""

from __future__ import annotations

import report as R

NAME = "nonlocal_kernels"
#: The local AT1 peak against LEFM: the crack is only a = 4ℓ long, and the AT1 process zone at
#: its tip (the damage profile reaches 2ℓ beyond it) is not small against a; 15% is the size of
#: that ℓ/a effect (the effective-G_c correction alone is +6% to +9% on the force).
LEFM_TOLERANCE = 0.15


def _local(res, h):
    return next(r for r in res["runs"] if r["kernel"] is None and r["h_over_ell"] == h)


def _nonlocal(res, h=None):
    return [r for r in res["runs"] if r["kernel"] is not None
            and (h is None or r["h_over_ell"] == h)]


def summary_rows(res) -> list[list[str]]:
    worst = max(abs(_local(res, h)["peak_over_lefm"] - 1) for h in res["setup"][
        "meshes_h_over_ell"])
    changes = [r["peak_over_local"] - 1 for r in _nonlocal(res)]
    return [
        ["centre crack, local AT1 peak force vs LEFM (Tada)", f"within {R.pct(LEFM_TOLERANCE, 0)}",
         ", ".join(f"h = ℓ/{round(1 / h)}: {R.pct(_local(res, h)['peak_over_lefm'] - 1, 1)}"
                   for h in res["setup"]["meshes_h_over_ell"]),
         "yes" if worst < LEFM_TOLERANCE else "**no**", "nonlocal kernels"],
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
        f"AT1), modelled as its quarter ({R.code(res['machine'])[1:] or 'code version unknown'})"
        f", pulled by a uniform displacement of its ends in steps of {s['step_m'] * 1e6:g} µm. "
        "The driving force of the damage is the local ψ⁺ (local) or its kernel average over a "
        "horizon δ (nonlocal: `damage.model = \"nonlocal\"`, hfcoupled/nonlocal_damage.py), "
        "kernels ω(ρ) = 1 (constant), 1 − ρ (conical), 1 − 3ρ² + 2ρ³ (cubic), ρ = r/δ. "
        f"References: LEFM, K_I = σ sqrt(πa) F(a/b) = K_IC (Tada's centre-crack F, "
        f"{s['lefm_peak_force_N_per_m'] / 1e3:.1f} kN/m on the quarter's top), with the nominal "
        "G_c and with the mesh's G_c (1 + 3h/(8ℓ)); and for the nonlocal runs the local run on "
        "the same mesh. The peak is the largest force of the steps, so it is resolved to about "
        "one step (≈ 3% of the local peak displacement).\n")
    rows = []
    for h in s["meshes_h_over_ell"]:
        for r in [_local(res, h)] + sorted(_nonlocal(res, h), key=lambda r: (
                r["kernel"], r["horizon_over_ell"])):
            rows.append([f"ℓ/{round(1 / h)}", r["kernel"] or "local",
                         "—" if r["kernel"] is None else f"{r['horizon_over_ell']:g}",
                         f"{r['peak_force_N_per_m'] / 1e3:.1f}",
                         R.pct(r["peak_over_lefm"] - 1, 1),
                         R.pct(r["peak_over_lefm_effective"] - 1, 1),
                         "—" if r["kernel"] is None else R.pct(r["peak_over_local"] - 1, 1),
                         f"{r['dissipated_energy_J_per_m']:.2f}",
                         f"{r['dissipated_energy_J_per_m'] / r['dissipation_reference_J_per_m']:.2f}",
                         f"{r['final_force_over_peak']:.2f}",
                         f"{r['staggered_iterations']} ({r['staggered_iterations_peak_step']})"])
    out.append(R.table(["h", "kernel", "δ/ℓ", "peak force (kN/m)", "vs LEFM", "vs LEFM, G_c eff",
                        "vs local", "dissipated (J/m)", "/ G_c,eff × new crack",
                        "final / peak force", "staggered its (worst step)"], rows,
                       "lllrrrrrrrr") + "\n")
    out.append(R.figure(NAME, "peak force and dissipated energy against δ/ℓ per kernel"))
    out.append(_findings(res))
    return "\n".join(out)


def _findings(res) -> str:
    s = res["setup"]
    meshes = s["meshes_h_over_ell"]
    fine = min(meshes)
    by = {(r["h_over_ell"], r["kernel"], r["horizon_over_ell"]): r for r in _nonlocal(res)}
    local = {h: _local(res, h) for h in meshes}
    lines = []
    lefm = ", ".join(f"{R.pct(local[h]['peak_over_lefm'] - 1, 1)} (h = ℓ/{round(1 / h)})"
                     for h in meshes)
    lines.append(
        f"*Local limit.* The local AT1 peak is {lefm} off LEFM with the nominal G_c. The crack "
        "is short against ℓ (a = 4ℓ): the damage profile of the initial crack reaches 2ℓ past "
        "its tip and the process zone in front of it is of size ℓ, so the plate behaves as "
        "if the crack were longer, which lowers the peak, while the mesh's effective G_c "
        "raises it; LEFM is met only for a ≫ ℓ.")
    per_kernel = "; ".join(
        f"{k}: " + ", ".join(f"{R.pct(by[(fine, k, d)]['peak_over_local'] - 1, 1)}"
                             for d in s["horizons_over_ell"]) for k in s["kernels"])
    lines.append(
        f"*Horizon and kernel.* Against the local run on the finer mesh (h = ℓ/{round(1 / fine)}),"
        f" the peak force changes by, for δ/ℓ = "
        f"{', '.join(f'{d:g}' for d in s['horizons_over_ell'])}: {per_kernel}. The average "
        "takes in ψ⁺ from inside the initial crack's damage band, where the strain of the open "
        "crack concentrates and ψ⁺ is large, and hands it to the material within δ of the "
        "band: ahead of the tip the damage starts earlier (the peak falls as δ grows), and "
        "beside the band it spreads "
        "(the dissipated energy rises). For one δ the kernels differ in how far they reach: "
        "their mean squared radius, δ² ∫ω ρ³ dρ / ∫ω ρ dρ, is 0.50 δ² (constant), 0.30 δ² "
        "(conical) and 0.24 δ² (cubic), so the constant kernel changes the result most and "
        "the cubic one least.")
    coarse = max(meshes)
    mesh_change = ", ".join(
        f"{k} {R.pct(by[(fine, k, 1.0)]['peak_over_local'] - by[(coarse, k, 1.0)]['peak_over_local'], 1)}"
        for k in s["kernels"]) if 1.0 in s["horizons_over_ell"] else ""
    lines.append(
        f"*Refinement.* From h = ℓ/{round(1 / coarse)} to ℓ/{round(1 / fine)} the local peak "
        f"moves by {R.pct(local[fine]['peak_force_N_per_m'] / local[coarse]['peak_force_N_per_m'] - 1, 1)}"
        f"; the nonlocal change relative to the local run moves by {mesh_change} "
        "(δ = ℓ). A horizon of a few cells is resolved: with δ fixed in metres the average "
        "converges as the mesh is refined (the kernel sums are midpoint rules, see "
        "tests/test_nonlocal.py), while δ below the cell size (warned about) is just the "
        "local model. The peridynamic habit of tying δ to h (δ = m h, the poster's RF = δ/h) "
        "would instead make the model change with the mesh.")
    dissipation = ", ".join(
        f"{local[h]['dissipated_energy_J_per_m'] / local[h]['dissipation_reference_J_per_m']:.2f}"
        f" (h = ℓ/{round(1 / h)})" for h in meshes)
    lines.append(
        f"*Dissipated energy.* The local runs dissipate {dissipation} times G_c (1 + 3h/(8ℓ)) "
        "× the new crack length of a straight crack through the ligament; the excess, and the "
        "force left at the end of the run, say that the ligament's last part near the free "
        "edge breaks progressively rather than as a straight band (the reference assumes one "
        "straight band with the optimal profile). The nonlocal runs' ratios in the table show "
        "how averaging widens the damaged band: ψ⁺ of the open crack, large, is spread over δ "
        "and drives damage beside the band.")
    return "\n\n".join(lines) + "\n"
