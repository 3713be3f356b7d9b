"""Report section of benchmarks/griffith.py (results/griffith.json), used by report.py."""

from __future__ import annotations

from report import figure, measured, missing, pct, table

NAME = "griffith"
SECTION = "6"


def _frac(x: float) -> str:
    return "1" if x == 1 else f"1/{1 / x:g}"


def _finest(res):
    """The runs at the finest a/ℓ (the verification runs of the issue's 5 %)."""
    top = max(r["a_over_ell"] for r in res["runs"])
    return [r for r in res["runs"] if r["a_over_ell"] == top]


def _met(r, tol) -> bool:
    return r.get("propagated") is True and r["bracket_error"] < tol


def summary_rows(res) -> list[list[str]]:
    if res is None:
        return []
    tol = res["setup"]["tolerance"]
    rows = []
    for loading in ("tension", "pressure"):
        rs = sorted([r for r in _finest(res) if r["loading"] == loading],
                    key=lambda r: -r["h_over_ell"])
        if not rs:
            continue
        rows.append([f"Griffith onset, {'remote tension' if loading == 'tension' else 'crack pressure'}"
                     f", a/ℓ = {rs[0]['a_over_ell']:g}",
                     f"within {tol:.0%} of sqrt(E' G_c,eff/(π a))/F",
                     "; ".join(f"h/ℓ = {_frac(r['h_over_ell'])}: "
                               + (f"{pct(r['error'], 1)} (plain {pct(r['error_plain'], 1)})"
                                  if r.get("propagated") is True else "no onset")
                               for r in rs),
                     "yes" if all(_met(r, tol) for r in rs) else "**no**", SECTION])
    return rows


def validation_section(res) -> str:
    out = [f"## {SECTION}. Damage: Griffith — onset of growth of a crack band\n"]
    if res is None:
        return "\n".join(out) + missing(NAME)
    s = res["setup"]
    tol = s["tolerance"]
    out.append(
        f"**Set-up.** `{s['case']}`: a damage band of half-length a = {s['half_length_m']:g} m "
        f"(`damage.initial_cracks`, an edge line of the mesh, drawn with the AT1 optimal "
        f"profile) in the middle of a 1 m × 1 m plate of dry rock, E' = "
        f"{s['plane_strain_modulus_Pa'] / 1e9:.4g} GPa, G_c = "
        f"{s['critical_energy_release_rate_J_per_m2']:g} J/m²; bottom and left sides on "
        f"rollers. Loaded either by a rising remote tension on the top side or, with the top "
        f"free, by a rising pressure on the crack faces (`damage.crack_pressure`, the "
        f"potential p ∫ u·∇d dx). ℓ and the mesh size h within 3ℓ of the crack line "
        f"(`domain.refinements`) vary; the load starts at 0.4 σ₀ and rises by "
        f"{s['load_step']:.0%} of σ₀ = sqrt(E' G_c/(π a)) = {s['plain_critical_Pa'] / 1e6:.4g} "
        f"MPa per step; a step in which the crack grows by more than a/4 is cut back "
        f"(`damage.max_crack_growth`) down to 1/16 of a step, so that the onset is bracketed "
        f"within {pct(s['load_resolution'], 2)} of σ₀. The onset is the first step in which "
        f"the crack length (damage functional) grows by more than a/4.\n")
    out.append(
        f"**Reference.** Griffith–Irwin: σ_c = sqrt(E' G_c,eff/(π a))/F, with the effective "
        f"toughness of the AT1 band on a mesh of size h, G_c,eff = G_c(1 + 3h/(8ℓ)) (Bourdin, "
        f"Francfort & Marigo 2008), and F = sqrt(sec(π a/W)) = {res['runs'][0]['width_factor']:.4f}, "
        f"the width factor of a centre crack (Tada, Paris & Irwin 2000; the roller on the left "
        f"side, a mirror, instead of a free side changes it by < 0.3 %). By superposition the "
        f"critical crack pressure is the same σ_c. **Tolerance {tol:.0%}** (issue #3), "
        f"applied to the whole load bracket of the onset step. The error against the plain "
        f"σ₀ (nominal G_c, F = 1) is given too.\n")
    out.append(f"**Command.** `{res['command']}`\n")
    out.append(measured(res))
    rows = []
    for r in sorted(res["runs"], key=lambda r: (r["loading"] != "tension", r["a_over_ell"],
                                                -r["h_over_ell"])):
        ok = r.get("propagated") is True
        rows.append([r["loading"], f"{r['a_over_ell']:g}", _frac(r["h_over_ell"]),
                     str(r["dofs"]), f"{r['critical'] / 1e6:.4f}",
                     f"{r['lower'] / 1e6:.4f}–{r['upper'] / 1e6:.4f}" if ok else "—",
                     pct(r["error"], 1) if ok else "—",
                     pct(r["bracket_error"], 1) if ok else "—",
                     pct(r["error_plain"], 1) if ok else "—",
                     str(r["steps"]), str(r["staggered_iterations"]), f"{r['wall_s']:.0f}",
                     "yes" if _met(r, tol) else "no"])
    out.append(table(["loading", "a/ℓ", "h/ℓ", "dofs", "σ_c [MPa]", "onset bracket [MPa]",
                      "error (midpoint)", "error (bracket)", "error vs plain σ₀", "steps",
                      "staggered its", "wall [s]", f"within {tol:.0%}"], rows,
                     "llrrrrrrrrrrl") + "\n")
    out.append(figure(NAME, "Crack growth vs load, and the onset error vs l/a"))
    tension = sorted([r for r in res["runs"] if r["loading"] == "tension"
                      and r["h_over_ell"] == 0.5 and r.get("propagated") is True],
                     key=lambda r: r["a_over_ell"])
    finest = [r for r in _finest(res) if r.get("propagated") is True]
    text = []
    if len(tension) >= 2:
        text.append(
            "**Reading.** Under remote tension the onset error against σ_c shrinks as ℓ/a does: "
            + ", ".join(f"{pct(r['error'], 1)} at a/ℓ = {r['a_over_ell']:g}" for r in tension)
            + " (h/ℓ = 1/2), about in proportion to ℓ/a. The onset is early because the band's "
            "damage reaches 2ℓ beyond the drawn tips and softens the rock there: the crack acts "
            "as a longer one; with σ ∝ a^(−1/2) these errors correspond to a + "
            + ", ".join(f"{((1 + r['error']) ** -2 - 1) * r['a_over_ell']:.1f}ℓ" for r in tension)
            + " respectively.")
    by_h = sorted([r for r in finest if r["loading"] == "tension"], key=lambda r: -r["h_over_ell"])
    if len(by_h) >= 2:
        text.append(
            "At a/ℓ = " + f"{by_h[0]['a_over_ell']:g}" + " the effective-G_c correction removes "
            "the mesh dependence: against the plain σ₀ the errors are "
            + ", ".join(f"{pct(r['error_plain'], 1)} (h/ℓ = {_frac(r['h_over_ell'])})" for r in by_h)
            + ", against σ_c(G_c,eff) " + ", ".join(pct(r["error"], 1) for r in by_h) + ".")
    pressure = [r for r in finest if r["loading"] == "pressure"]
    if pressure:
        text.append(
            "Under crack pressure the onset is closer to σ_c ("
            + ", ".join(f"{pct(r['error'], 1)} at h/ℓ = {_frac(r['h_over_ell'])}" for r in pressure)
            + "): the smeared pressure work −p∫u·∇d dx measures less opening than the sharp "
            "crack has (u varies across the band), which delays the onset and partly offsets "
            "the longer effective crack.")
    if text:
        out.append(" ".join(text) + "\n")
    return "\n".join(out)
