"""KGD K vertex at h = ℓ/2: the toughness-dominated fracture on four meshes of its band.

demos/kgd.toml's set-up (one wing, E' = 56 GPa, K_IC = 1.70 MPa m^0.5, Q0 = 2e-7 m²/s total,
an initial crack of 0.05 m at 3 MPa, dry impermeable rock, 120 s) with water (0.06 cP), ℓ = 2
cm and h = ℓ/2 along the embedded crack line (refined within 3ℓ of it): K_m = 13.6 (14.8 at
K_eff), l/ℓ about 12–18 over the compared second half. At h = ℓ/2 the band is stiffer than a
sharp crack by D = 0.9 % only (benchmarks/band_compliance.py; 3.2 % at h = ℓ, which is what
keeps kgd.py's water runs at h = ℓ about 3 % long). Until git ea3b1a6 its growth stalled for
several steps on some meshes (Γ_h's tip read ~0 aperture: a spur left by the old tip beside
the new one, or a kink at the tip; docs/validation.md). So the case runs on four meshes of
the band, h = 9.8, 9.9, 10.0 and 10.1 mm (h/ℓ = 0.49–0.505: K_eff = K_IC
sqrt(1 + 3h/(8ℓ)) within 0.1 % of each other), and each is judged alone: a mesh that stalls
fails, no averaging.

Reference (hfcoupled/analytical.py, through hfcoupled/verification.py): the transition
solution of the run's K_m at K_eff (Garagash's K vertex for K_m >= 4, the regime here), at
the same fluid volume, over the second half of the run. Tolerances from issue #4 (K vertex):
l within 3 %, w(0) and p(0) within 5 %.

    .venv/bin/python benchmarks/kgd_toughness.py --jobs 2   # ~17 min on 2 cores (1028 s measured, git ea3b1a6)
"""

from __future__ import annotations

import sys
import time
import tomllib

import numpy as np

import _common as C
from kgd import COLUMNS, digest, plot_runs

NAME = "kgd_toughness"
CASE = "demos/kgd.toml"
VISCOSITY = 6e-5         # Pa s: water, 0.06 cP
LENGTH_SCALE = 0.02      # m: ℓ
BAND_WIDTH_OVER_ELL = 3  # the refinement: h within 3ℓ of the crack line
MESH_SIZES = [0.0098, 0.0099, 0.0100, 0.0101]  # m: h, four meshes of the band
_BAND = tomllib.loads((C.ROOT / CASE).read_text())["domain"]["refinements"][0]


def spec(h: float) -> dict:
    band = {**_BAND, "mesh_size": h, "width": BAND_WIDTH_OVER_ELL * LENGTH_SCALE}
    return {"name": f"h = {h * 1e3:.1f} mm", "case": CASE, "columns": COLUMNS, "fracture": True,
            "set": {"fluid.viscosity": VISCOSITY, "damage.length_scale": LENGTH_SCALE,
                    "domain.refinements": [band]}}


def longest_stall(run: dict, growth: float) -> float:
    """The longest time (s) over the compared second half in which l grew by less than
    ``growth`` (m): how long the band's growth stalled."""
    t = np.array(run["columns"]["time"], dtype=float)
    length = np.array(run["columns"]["half_length"], dtype=float)
    late = np.flatnonzero(t >= 0.5 * t[-1])
    t, length = t[late], length[late]
    longest, start = 0.0, 0
    for end in range(len(t)):
        while length[end] - length[start] >= growth:
            start += 1
        longest = max(longest, t[end] - t[start])
    return float(longest)


def compute(jobs: int) -> dict:
    started = time.perf_counter()
    outs = C.run_specs([spec(h) for h in MESH_SIZES], jobs, label=NAME)
    runs = []
    for h, out in zip(MESH_SIZES, outs):
        run = digest(out)
        run.update(mesh_size_m=h, h_over_ell=h / LENGTH_SCALE,
                   longest_stall_s=longest_stall(run, 0.1 * LENGTH_SCALE))
        runs.append(run)
    return {"benchmark": NAME, "machine": C.machine(), "versions": runs[0]["versions"],
            "wall_s": time.perf_counter() - started, "case": CASE, "viscosity_Pa_s": VISCOSITY,
            "length_scale_m": LENGTH_SCALE, "band_width_over_ell": BAND_WIDTH_OVER_ELL,
            "runs": runs, "passed": all(r["passed"] for r in runs),
            "command": f".venv/bin/python benchmarks/{NAME}.py --jobs 2"}


def plot(res: dict) -> None:
    """l, w(0), p(0) of each mesh against the K vertex."""
    plot_runs(NAME, res["runs"], lambda r: f"{r['solution']}, K_eff", "t + V0/Q0 [s]",
              f"KGD K vertex (water, K_m = {res['runs'][0]['K_m']:.1f}) at h = ℓ/2, ℓ = "
              f"{res['length_scale_m'] * 1e2:g} cm, on {len(res['runs'])} meshes")


def main(argv=None) -> int:
    return C.benchmark_main(NAME, __doc__.splitlines()[0], compute, plot, argv, jobs_default=2)


if __name__ == "__main__":
    sys.exit(main())
