"""KGD with Carter leak-off: the leak-off-dominated fracture against its limit solution.

demos/kgd_leakoff.toml (one wing; E' = 56 GPa, K_IC = 1.70 MPa m^0.5, Q0 = 1e-5 m²/s total,
μ = 0.06 cP, C_L = 7.7e-5 m/s^0.5 per face, the initial crack aged T = 9.4 s, 60 s) on its
mesh (h = ℓ = 1 cm along the embedded crack line) and with ℓ and h halved. Reference: the
leak-off vertex l = Q0 sqrt(t_eff)/(2π C_L) (hfcoupled/analytical.py, kgd_leakoff_vertex: all
of the injected fluid leaked, Carter's law along the whole crack; Q0 the total rate), t_eff =
t + T + V_0/Q0, over the second half of the run. Tolerance from issue #4: l within 5 %. The
inlet opening and pressure of the toughness-dominated leak-off vertex K̃ at K_eff are shown
for information (no tolerance in the issue). The fluid efficiency (stored/injected) says how
close the run is to the limit (0: all leaked).

    .venv/bin/python benchmarks/kgd_leakoff.py --jobs 2     # ~55 min on 2 cores (the 5 mm run)
"""

from __future__ import annotations

import sys
import time

import numpy as np

import _common as C
from kgd import COLUMNS, RESOLUTIONS, digest, plot_runs

NAME = "kgd_leakoff"
CASE = "demos/kgd_leakoff.toml"
TOLERANCE = 0.05  # issue #4: l within 5 % of the leak-off limit


def spec(resolution: str, overrides: dict) -> dict:
    return {"name": resolution, "case": CASE, "fracture": True, "set": dict(overrides),
            "columns": COLUMNS + ["fracture_volume", "injected_volume", "leaked_volume"]}


def efficiency(run: dict) -> list[float]:
    c = run["columns"]
    injected = np.array(c["injected_volume"])
    stored = np.array(c["fracture_volume"])
    return (stored[1:] / np.maximum(injected[1:] + stored[0], 1e-300)).tolist()


def compute(jobs: int) -> dict:
    started = time.perf_counter()
    outs = C.run_specs([spec(r, o) for r, o in RESOLUTIONS], jobs, label=NAME)
    runs = []
    for out in outs:
        run = digest(out)
        late = np.array(run["columns"]["time"][1:]) >= 0.5 * run["columns"]["time"][-1]
        compared = np.array(efficiency(run))[late]
        run["efficiency_second_half"] = [float(compared.min()), float(compared.max())]
        runs.append(run)
    return {"benchmark": NAME, "machine": C.machine(), "versions": runs[0]["versions"],
            "wall_s": time.perf_counter() - started, "case": CASE, "runs": runs,
            "tolerance": TOLERANCE, "command": f".venv/bin/python benchmarks/{NAME}.py --jobs 2"}


def plot(res: dict) -> None:
    """l, w(0), p(0) of each resolution against the references."""
    plot_runs(NAME, res["runs"], lambda r: f"leak-off vertex ({r['solution']}, K_eff)",
              "t + T + V0/Q0 [s]", "KGD with Carter leak-off against the leak-off-dominated "
              "limit")


def main(argv=None) -> int:
    return C.benchmark_main(NAME, __doc__.splitlines()[0], compute, plot, argv, jobs_default=2)


if __name__ == "__main__":
    sys.exit(main())
