"""Report section of benchmarks/griffith.py (results/griffith.json), used by report.py."""

from __future__ import annotations

import math

from report import figure, measured, missing, pct, table

NAME = "griffith"
SECTION = "6"
VERIFIED_A_OVER_ELL = 20  #: the a/ℓ of the issue's check over several h/ℓ


def _frac(x: float) -> str:
    return "1" if x == 1 else f"1/{1 / x:g}"


def _met(r, tol) -> bool:
    return r.get("propagated") is True and r["bracket_error"] < tol


def _collinear_factor(a: float, b: float) -> float:
    """F of a row of collinear cracks 2a with period 2b (Irwin 1957; Tada, Paris & Irwin)."""
    return math.sqrt(2 * b / (math.pi * a) * math.tan(math.pi * a / (2 * b)))


def _runs(res, model="quarter", **fixed):
    return [r for r in res["runs"] if r["model"] == model
            and all(r[k] == v for k, v in fixed.items())]


def _error(r) -> str:
    return pct(r["error"], 1) if r.get("propagated") is True else "no onset"


def summary_rows(res) -> list[list[str]]:
    if res is None:
        return []
    tol = res["setup"]["tolerance"]
    rows = []
    for loading in ("tension", "pressure"):
        rs = sorted(_runs(res, loading=loading, a_over_ell=VERIFIED_A_OVER_ELL),
                    key=lambda r: -r["h_over_ell"])
        if not rs:
            continue
        fine = [r for r in rs if r["h_over_ell"] <= 0.5]
        label = "remote tension" if loading == "tension" else "crack pressure"
        rows.append([f"Griffith onset, {label}, a/ℓ = {VERIFIED_A_OVER_ELL}, h/ℓ ≤ 1/2",
                     f"within {tol:.0%} of sqrt(E' G_c,eff/(π a))/F",
                     "; ".join(f"h/ℓ = {_frac(r['h_over_ell'])}: {_error(r)}" for r in fine),
                     "yes" if fine and all(_met(r, tol) for r in fine) else "**no**", SECTION])
        ends = {r["h_over_ell"]: r for r in rs if r.get("propagated") is True}
        if 0.5 in ends and 0.25 in ends:
            rows.append([f"Griffith onset, {label}, a/ℓ = {VERIFIED_A_OVER_ELL}, extrapolated "
                         "to h → 0 (linear in h from h/ℓ = 1/2, 1/4)", "study",
                         pct(2 * ends[0.25]["error"] - ends[0.5]["error"], 1), "—", SECTION])
        coarse = [r for r in rs if r["h_over_ell"] > 0.5]
        for r in coarse:
            rows.append([f"Griffith onset, {label}, a/ℓ = {VERIFIED_A_OVER_ELL}, "
                         f"h/ℓ = {_frac(r['h_over_ell'])}", f"within {tol:.0%}", _error(r),
                         "yes" if _met(r, tol) else "**no**", SECTION])
    return rows


def validation_section(res) -> str:
    out = [f"## {SECTION}. Damage: Griffith — onset of growth of a crack band\n"]
    if res is None:
        return "\n".join(out) + missing(NAME)
    s = res["setup"]
    tol = s["tolerance"]
    out.append(
        f"**Set-up.** `{s['case']}`: a damage band of half-length a = {s['half_length_m']:g} m "
        f"(`damage.initial_cracks`, drawn with the AT1 optimal profile) in the middle of a "
        f"1 m × 1 m plate of dry rock, E' = {s['plane_strain_modulus_Pa'] / 1e9:.4g} GPa, "
        f"G_c = {s['critical_energy_release_rate_J_per_m2']:g} J/m². By symmetry the quarter "
        f"x, y ≥ 0 is modelled: rollers on its left and bottom sides, the crack along the "
        f"bottom one (half its band in the domain). Loaded either by a rising remote tension "
        f"on the top side or, with the top free, by a rising pressure on the crack faces "
        f"(`damage.crack_pressure`, the potential p ∫ u·∇d dx). ℓ and the mesh size h within "
        f"3ℓ of the crack line (`domain.refinements`) vary; the load starts at 0.4 σ₀ and "
        f"rises by {s['load_step']:.0%} of σ₀ = sqrt(E' G_c/(π a)) = "
        f"{s['plain_critical_Pa'] / 1e6:.4g} MPa per step; a step in which the crack length "
        f"(damage functional) grows by more than a/4 is cut back (`damage.max_crack_growth`) "
        f"down to 1/16 of a step, so that the onset is bracketed within "
        f"{pct(s['load_resolution'], 2)} of σ₀. The onset is the first step in which the tip "
        f"(the farthest vertex on the crack's line with d ≥ 0.95) moves by more than a/8. "
        f"One run models the whole plate instead (bottom and left sides on rollers, the "
        f"crack in its middle, inside the mesh).\n")
    out.append(
        f"**Reference.** Griffith–Irwin: σ_c = sqrt(E' G_c,eff/(π a))/F, with the effective "
        f"toughness of the AT1 band on a mesh of size h, G_c,eff = G_c(1 + 3h/(8ℓ)) (Bourdin, "
        f"Francfort & Marigo 2008), and F = sqrt(sec(π a/W)) = "
        f"{res['runs'][0]['width_factor']:.4f}, the width factor of a centre crack (Tada, "
        f"Paris & Irwin 2000). By superposition the critical crack pressure is the same σ_c. "
        f"**Tolerance {tol:.0%}** (issue #3), applied to the whole load bracket of the onset "
        f"step. The error against the plain σ₀ (nominal G_c, F = 1) is given too.\n")
    out.append(f"**Command.** `{res['command']}`\n")
    out.append(measured(res))
    rows = []
    for r in sorted(res["runs"], key=lambda r: (r["model"] != "quarter",
                                                r["loading"] != "tension",
                                                r["a_over_ell"], -r["h_over_ell"])):
        ok = r.get("propagated") is True
        rows.append([r["model"], r["loading"], f"{r['a_over_ell']:g}", _frac(r["h_over_ell"]),
                     str(r["dofs"]), f"{r['critical'] / 1e6:.4f}",
                     f"{r['lower'] / 1e6:.4f}–{r['upper'] / 1e6:.4f}" if ok else "—",
                     pct(r["error"], 1) if ok else "—",
                     pct(r["bracket_error"], 1) if ok else "—",
                     pct(r["error_plain"], 1) if ok else "—",
                     f"{r['tip_advance_before_onset'] / s['half_length_m']:.3f}",
                     f"{r['functional_growth_before_onset'] / s['half_length_m']:.3f}",
                     str(r["steps"]), str(r["staggered_iterations"]), f"{r['wall_s']:.0f}",
                     "yes" if _met(r, tol) else "no"])
    out.append(table(["model", "loading", "a/ℓ", "h/ℓ", "dofs", "σ_c [MPa]",
                      "onset bracket [MPa]", "error (midpoint)", "error (bracket)",
                      "error vs plain σ₀", "tip advance before onset / a",
                      "functional growth before onset / a", "steps", "staggered its",
                      "wall [s]", f"within {tol:.0%}"], rows, "lllrrrrrrrrrrrrl") + "\n")
    out.append(figure(NAME, "Tip against load, onset error against h/ℓ and against ℓ/a"))
    out.append(_reading(res))
    return "\n".join(out)


def _reading(res) -> str:
    tol = res["setup"]["tolerance"]
    text = []
    for loading in ("tension", "pressure"):
        rs = sorted([r for r in _runs(res, loading=loading, a_over_ell=VERIFIED_A_OVER_ELL)
                     if r.get("propagated") is True], key=lambda r: -r["h_over_ell"])
        if len(rs) >= 2:
            text.append(
                f"*{loading.capitalize()}, a/ℓ = {VERIFIED_A_OVER_ELL}.* Against σ_c(G_c,eff) the "
                "onset is " + ", ".join(f"{pct(r['error'], 1)} off at h/ℓ = "
                                         f"{_frac(r['h_over_ell'])}" for r in rs)
                + "; against the plain σ₀ " + ", ".join(pct(r["error_plain"], 1) for r in rs)
                + f": the mesh enters the onset through G_c,eff, and the correction takes out "
                "most of it. Within the {:.0%}: ".format(tol)
                + (", ".join(_frac(r["h_over_ell"]) for r in rs if _met(r, tol)) or "none")
                + ".")
    drift, limits = [], {}
    for loading, a_over_ell in (("tension", 20), ("pressure", 20), ("tension", 40)):
        ends = {r["h_over_ell"]: r for r in _runs(res, loading=loading, a_over_ell=a_over_ell)
                if r.get("propagated") is True}
        if 0.5 in ends and 0.25 in ends:
            # e(h) = e_0 + c h through h/ℓ = 1/2 and 1/4
            limit = 2 * ends[0.25]["error"] - ends[0.5]["error"]
            limits[(loading, a_over_ell)] = limit
            drift.append(f"{pct(ends[0.5]['error'], 1)} → {pct(ends[0.25]['error'], 1)} "
                         f"({loading}, a/ℓ = {a_over_ell}; linear in h to h → 0: "
                         f"{pct(limit, 1)})")
    if drift:
        outside = [f"{loading}, a/ℓ = {a}" for (loading, a), e in limits.items()
                   if abs(e) >= tol]
        tension = [(a, limits[("tension", a)]) for a in (20, 40) if ("tension", a) in limits]
        text.append(
            "*Mesh trend.* From h/ℓ = 1/2 to 1/4 the onset error moves " + "; ".join(drift)
            + ". G_c,eff takes out most of the mesh's effect on the onset (the plain errors "
            "spread much more), not all of it: the onset still falls as h does. "
            + (f"Extrapolated to h → 0 it lies outside the {tol:.0%} for "
               + ", ".join(outside) + ": there the check holds on the meshes run, not in the "
               "limit. " if outside else
               f"Extrapolated to h → 0 it stays within the {tol:.0%} for every series. ")
            + (f"Halving ℓ/a moves the tension limit from {pct(tension[0][1], 1)} to "
               f"{pct(tension[1][1], 1)} only, so that deficit is not mainly the short crack's "
               "(ℓ/a): on the meshes run the correction 1 + 3h/(8ℓ) and the rest of the mesh's "
               "effect on the onset partly cancel." if len(tension) == 2 else ""))
    series = sorted([r for r in _runs(res, h_over_ell=0.5) if r.get("propagated") is True],
                    key=lambda r: (r["loading"], r["a_over_ell"]))
    for loading in ("tension", "pressure"):
        sub = [r for r in series if r["loading"] == loading]
        if len(sub) >= 2:
            text.append(
                f"*ℓ/a, {loading}, h/ℓ = 1/2.* "
                + ", ".join(f"{pct(r['error'], 1)} at a/ℓ = {r['a_over_ell']:g}" for r in sub)
                + (": a crack a few ℓ long starts to grow below Griffith's load (the band's "
                   "process zone, of size ℓ, is not small against a); LEFM is the a ≫ ℓ limit."
                   if loading == "tension" else "."))
    pairs = {}
    for r in series:
        pairs.setdefault(r["a_over_ell"], {})[r["loading"]] = r["error"]
    gaps = [(a, e["pressure"] - e["tension"]) for a, e in sorted(pairs.items()) if len(e) == 2]
    if len(gaps) >= 2:
        text.append(
            "*Tension against pressure.* The pressurised crack starts to grow later than the "
            "pulled one, by " + ", ".join(f"{100 * g:.1f}" for _, g in gaps)
            + " points at a/ℓ = " + ", ".join(f"{a:g}" for a, _ in gaps) + " (h/ℓ = 1/2): "
            # in proportion to ℓ/a: the gap times a/ℓ the same to within 50 %
            + ("about in proportion to ℓ/a. " if min(g * a for a, g in gaps) > 0 and max(
                g * a for a, g in gaps) < 1.5 * min(g * a for a, g in gaps) else "")
            + "The two loadings differ only in how the load enters the band: the pressure "
            "through the smeared work p∫u·∇d dx over a band about 4ℓ wide, which equals the "
            "sharp crack's p × (opened area) only as ℓ/a → 0.")
    quarter = [r for r in res["runs"] if r["model"] == "quarter" and r.get("propagated") is True]
    if quarter:
        tips = [abs(r["tip_advance_before_onset"]) for r in quarter]
        grown = [r["functional_growth_before_onset"] for r in quarter]
        by_h = sorted(_runs(res, loading="tension", a_over_ell=VERIFIED_A_OVER_ELL),
                      key=lambda r: -r["h_over_ell"])
        text.append(
            "*Before the onset* the tip does not move (at most "
            f"{max(tips) / res['setup']['half_length_m']:.3f} a in any quarter-plate run), "
            "while the damage functional grows by "
            f"{min(grown) / res['setup']['half_length_m']:.2f}–"
            f"{max(grown) / res['setup']['half_length_m']:.2f} a: the band widens, the more the "
            "coarser the mesh ("
            + ", ".join(f"{r['functional_growth_before_onset'] / res['setup']['half_length_m']:.2f}"
                        f" a on h/ℓ = {_frac(r['h_over_ell'])}" for r in by_h)
            + f", tension, a/ℓ = {VERIFIED_A_OVER_ELL}). That is why the onset is read from the "
            "tip and not from the functional: in a trial under pressure on h = ℓ (stop length: "
            "the crack grown by a) the functional grew steadily to the stop length with no "
            "single step above the threshold of a/4 that an earlier version used.")
    whole = [r for r in res["runs"] if r["model"] == "whole" and r.get("propagated") is True]
    for r in whole:
        twin = [q for q in quarter if q["loading"] == r["loading"]
                and q["a_over_ell"] == r["a_over_ell"] and q["h_over_ell"] == r["h_over_ell"]]
        if twin:
            q = twin[0]
            text.append(
                f"*The whole plate* (the crack inside the mesh, a/ℓ = {r['a_over_ell']:g}, "
                f"h/ℓ = {_frac(r['h_over_ell'])}, {r['loading']}) starts to grow at "
                f"{pct(r['error'], 1)}, against {pct(q['error'], 1)} for the quarter; before "
                "the onset its tip does not move either, and its damage functional grows by "
                f"{r['functional_growth_before_onset'] / res['setup']['half_length_m']:.2f} a "
                "(quarter: "
                f"{q['functional_growth_before_onset'] / res['setup']['half_length_m']:.2f} a). "
                "Inside an unstructured mesh nothing holds the band symmetric about the crack "
                "line, and it is not: in a trial (half plate, the crack inside the mesh, h = ℓ) "
                "the damage on one flank grew along the whole crack in one step at 0.7 of the "
                "load, the other flank's hardly. The quarter plate is the symmetric solution. "
                "That this asymmetry is what brings the whole plate's onset forward is likely "
                "but not shown here. The rollers of the whole plate mirror its crack into a "
                "row of collinear cracks 1 m apart, whose factor F = sqrt((2b/(πa)) tan(πa/(2b)))"
                f" = {_collinear_factor(res['setup']['half_length_m'], 0.5):.4f} (Irwin; "
                f"2b = 1 m) is within {pct(abs(r['width_factor'] / _collinear_factor(res['setup']['half_length_m'], 0.5) - 1), 1)} "
                "of the strip's: not the difference.")
    return "\n\n".join(text) + "\n" if text else ""
