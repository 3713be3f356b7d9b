"""Band compliance: the fluid a static pressurised crack band holds against a sharp crack.

benchmarks/cases/band_compliance.toml: one wing of a crack band drawn from the symmetry line
x = 0 to a = 0.35 m on the KGD demo's 8 m × 16 m half plane and mesh, held at a uniform
fracture pressure p = 1 MPa (below breakdown: it does not grow), dry rock, E' = 56 GPa.
Reference: Sneddon's sharp crack of the drawn half-length, one wing's area
∫_0^a w dx = π p a²/E' (hfcoupled/analytical.py, sneddon_opening, integrated). The band's area
is the fluid it holds at the end (summary.json, fracture_volume_m2).

ℓ is refined at fixed h/ℓ = 1 and 1/2 (ℓ = 1 cm, 5 mm, 2.5 mm; the band's refinement:
h within 3ℓ of the crack line). The band overshoots the drawn tip by about ℓ, which adds
compliance ∝ ℓ/a, so per h/ℓ the area ratio is fitted (least squares) as 1 − D + c ℓ/a: D is
the band's stiffness at fixed h/ℓ, what remains as ℓ → 0. A study, no tolerance.

The ratio on one unstructured mesh changes by up to a few per cent with the mesh away from
the band (the far field, where the band's refinement ends), as much as the trend in ℓ. So
each (ℓ, h/ℓ) runs on four meshes of the same h and ℓ (MESHES, the KGD demo's first), and
the fit takes them all.

    .venv/bin/python benchmarks/band_compliance.py --jobs 1    # ~4 min on a busy machine
"""

from __future__ import annotations

import math
import sys
import time
import tomllib

import numpy as np

import _common as C

NAME = "band_compliance"
CASE = "benchmarks/cases/band_compliance.toml"
ELLS = [0.01, 0.005, 0.0025]      # m
H_OVER_ELL = [1.0, 0.5]
BAND_WIDTH_OVER_ELL = 3           # the refinement: h within 3ℓ of the crack line
#: the meshes of each (ℓ, h): the KGD demo's, then three that differ only away from the band:
#: domain.mesh_size; the x where the band's refinement (and its embedded line) ends; a far field
#: refined to 0.02 m within 0.5 m of the drawn crack
MESHES = {"KGD mesh": {}, "far field 0.6 m": {"mesh_size": 0.6},
          "refinement ending at x = 0.45 m": {"band_end": 0.45},
          "0.02 m within 0.5 m of the crack": {"around": {"mesh_size": 0.02, "width": 0.5}}}


def setup() -> dict:
    t = tomllib.loads((C.ROOT / CASE).read_text())
    crack = t["damage"]["initial_cracks"][0]
    return {"case": CASE, "half_length_m": crack["end"][0] - crack["start"][0], "crack": crack,
            "band": t["domain"]["refinements"][0], "pressure_Pa": t["fracture"]["initial_pressure"],
            "width_m": t["domain"]["width"], "height_m": t["domain"]["height"],
            "far_mesh_size_m": t["domain"]["mesh_size"], "ells_m": ELLS,
            "h_over_ell": H_OVER_ELL, "band_width_over_ell": BAND_WIDTH_OVER_ELL,
            "meshes": MESHES}


def spec(s: dict, ell: float, h_over_ell: float, mesh: str) -> dict:
    m = MESHES[mesh]
    band = dict(s["band"], mesh_size=h_over_ell * ell, width=BAND_WIDTH_OVER_ELL * ell)
    if "band_end" in m:
        band["end"] = [m["band_end"], band["end"][1]]
    refinements = [band]
    if "around" in m:
        refinements.append({"start": s["crack"]["start"], "end": s["crack"]["end"], **m["around"]})
    overrides = {"damage.length_scale": ell, "domain.refinements": refinements}
    if "mesh_size" in m:
        overrides["domain.mesh_size"] = m["mesh_size"]
    return {"name": f"l = {ell * 1e3:g} mm, h/l = {h_over_ell:g}, {mesh}", "case": CASE,
            "set": overrides}


def reference(s: dict) -> dict:
    """E' of the case and Sneddon's one-wing area ∫_0^a w dx (m²), integrated over x = a sin θ
    (a smooth integrand: w has a square-root tip)."""
    from scipy.integrate import quad

    from hfcoupled import analytical, config
    from hfcoupled.damage import plane_strain_modulus

    case = config.load(C.ROOT / CASE)
    e_prime = plane_strain_modulus(case["rock.young_modulus"], case["rock.poisson_ratio"])
    a, p = s["half_length_m"], s["pressure_Pa"]
    area = quad(lambda t: float(analytical.sneddon_opening(a * math.sin(t), a, p, e_prime))
                * a * math.cos(t), 0.0, math.pi / 2)[0]
    return {"plane_strain_modulus_Pa": e_prime, "sneddon_area_m2": area}


def digest(out: dict, s: dict, ell: float, h_over_ell: float, mesh: str) -> dict:
    fr = out["summary"]["fracture"]
    a = s["half_length_m"]
    return {"ell_m": ell, "h_over_ell": h_over_ell, "h_m": h_over_ell * ell, "ell_over_a": ell / a,
            "mesh": mesh, "dofs": out["summary"]["dofs"], "cells": out["summary"]["cells"],
            "area_m2": fr["fracture_volume_m2"],
            "area_ratio": fr["fracture_volume_m2"] / s["sneddon_area_m2"],
            "gamma_length_m": fr["fracture_length_m"],
            "overshoot_over_ell": (fr["fracture_length_m"] - a) / ell, "wall_s": out["wall_s"]}


def fit(runs: list[dict]) -> dict:
    """ratio = 1 − D + c ℓ/a, least squares over the runs (all meshes) of one h/ℓ, with the
    standard errors of D and c from the residuals."""
    x = np.array([r["ell_over_a"] for r in runs])
    y = np.array([r["area_ratio"] for r in runs])
    design = np.column_stack([np.ones_like(x), x])
    (intercept, c), rss, *_ = np.linalg.lstsq(design, y, rcond=None)
    covariance = rss[0] / (len(y) - 2) * np.linalg.inv(design.T @ design)
    return {"D": 1 - intercept, "c": c, "D_standard_error": math.sqrt(covariance[0, 0]),
            "c_standard_error": math.sqrt(covariance[1, 1]),
            "rms_residual": math.sqrt(rss[0] / len(y))}


def compute(jobs: int) -> dict:
    started = time.perf_counter()
    s = setup()
    # the costliest first (the smallest h), so that with --jobs 2 no long run starts last
    series = sorted(((ell, h, mesh) for h in H_OVER_ELL for ell in ELLS for mesh in MESHES),
                    key=lambda r: r[0] * r[1])
    outs = C.run_specs([spec(s, *r) for r in series], jobs, label=NAME)
    s.update(reference(s))
    runs = sorted((digest(o, s, *r) for o, r in zip(outs, series)),
                  key=lambda r: (-r["h_over_ell"], -r["ell_m"], list(MESHES).index(r["mesh"])))
    fits = {f"{h:g}": fit([r for r in runs if r["h_over_ell"] == h]) for h in H_OVER_ELL}
    kgd = {f"{h:g}": fit([r for r in runs if r["h_over_ell"] == h and r["mesh"] == "KGD mesh"])
           for h in H_OVER_ELL}
    return {"benchmark": NAME, "machine": C.machine(), "versions": outs[0]["versions"],
            "wall_s": time.perf_counter() - started, "setup": s, "runs": runs, "fits": fits,
            "fits_kgd_mesh": kgd, "command": f".venv/bin/python benchmarks/{NAME}.py --jobs 1"}


def plot(res: dict) -> None:
    plt = C.pyplot()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10.5, 4.2))
    x_max = max(r["ell_over_a"] for r in res["runs"]) * 1.1
    xs = np.linspace(0.0, x_max, 2)
    for i, h in enumerate(res["setup"]["h_over_ell"]):
        rs = [r for r in res["runs"] if r["h_over_ell"] == h]
        kgd = [r for r in rs if r["mesh"] == "KGD mesh"]
        other = [r for r in rs if r["mesh"] != "KGD mesh"]
        fitted = res["fits"][f"{h:g}"]
        for ax, key in ((ax1, "area_ratio"), (ax2, "overshoot_over_ell")):
            ax.plot([r["ell_over_a"] for r in kgd], [r[key] for r in kgd], "o", color=f"C{i}",
                    label=f"h/ℓ = {h:g}, the KGD mesh")
            ax.plot([r["ell_over_a"] for r in other], [r[key] for r in other], "o", mfc="none",
                    ms=4, color=f"C{i}", label=f"h/ℓ = {h:g}, {len(MESHES) - 1} other meshes")
        ax1.plot(xs, 1 - fitted["D"] + fitted["c"] * xs, "-", lw=0.8, color=f"C{i}",
                 label=f"1 − D + c ℓ/a: D = {100 * fitted['D']:.1f} %, c = {fitted['c']:.2f}")
        ax1.axhline(1 - fitted["D"], color=f"C{i}", lw=0.8, ls="--")
    ax1.axhline(1.0, color="k", lw=0.8)
    ax1.set_ylabel("band area / Sneddon's π p a²/E'")
    ax1.set_title("fluid held, against a sharp crack of the drawn length")
    ax2.set_ylabel("(Γ_h length − a) / ℓ")
    ax2.set_title("Γ_h past the drawn tip")
    for ax in (ax1, ax2):
        ax.set_xlim(0.0, x_max)
        ax.set_xlabel("ℓ / a")
        ax.legend(fontsize=7)
    fig.suptitle("Static pressurised crack band on the KGD half plane (one wing, a = "
                 f"{res['setup']['half_length_m']:g} m)")
    fig.tight_layout()
    C.save_figure(fig, f"{NAME}.png")


def main(argv=None) -> int:
    return C.benchmark_main(NAME, __doc__.splitlines()[0], compute, plot, argv)


if __name__ == "__main__":
    sys.exit(main())
