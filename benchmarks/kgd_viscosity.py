"""KGD M vertex: the viscosity-dominated fracture, its path prescribed by a weak band.

benchmarks/cases/kgd_m_vertex.toml (one wing; E' = 56 GPa, μ = 500 cP, Q0 = 2.7e-5 m²/s
total, the crack in a weak band of K_IC = 1.70 MPa m^0.5 on its line, the rock around it
twice as tough; K_m = 0.42, 0.49 at K_eff; h = ℓ = 1 cm; an initial crack of 2 m, l/ℓ = 200,
holding 0.56 times the vertex's own pressure; damage.staggering = "one_pass", Δt <= 0.5 s;
100 s). The case file says why each of these is so.

Reference (hfcoupled/analytical.py, through hfcoupled/verification.py): the M vertex
(Adachi & Detournay 2002; zero toughness, its K_m < 0.5 so no transition solution is used),
at the same fluid volume, over the second half of the run. Tolerances from issue #4 (M
vertex, K_m <= 0.5, impermeable): l within 5 %, w(0) within 5 %, p(0) within 10 %.

    .venv/bin/python benchmarks/kgd_viscosity.py   # ~1 h on one core; progress in
                                                   # out/.kgd_viscosity.partial/timeseries.csv
"""

from __future__ import annotations

import sys
import time

import _common as C
from kgd import COLUMNS, digest, plot_runs

NAME = "kgd_viscosity"
CASE = "benchmarks/cases/kgd_m_vertex.toml"


def compute(jobs: int) -> dict:
    started = time.perf_counter()
    out, = C.run_specs([{"name": "M vertex, h = ℓ = 1 cm", "case": CASE, "columns": COLUMNS,
                         "fracture": True, "set": {}, "output": f"out/{NAME}"}], jobs,
                       label=NAME)
    run = digest(out)
    return {"benchmark": NAME, "machine": C.machine(), "versions": run["versions"],
            "wall_s": time.perf_counter() - started, "case": CASE, "runs": [run],
            "passed": run["passed"], "command": f".venv/bin/python benchmarks/{NAME}.py"}


def plot(res: dict) -> None:
    """l, w(0), p(0) against the M vertex."""
    run = res["runs"][0]
    plot_runs(NAME, res["runs"], lambda r: r["solution"], "t + V0/Q0 [s]",
              f"KGD M vertex (500 cP, K_m = {run['K_m']:.2f}, {run['K_m_effective']:.2f} at "
              "K_eff) in a weak band, h = ℓ = 1 cm")


def main(argv=None) -> int:
    return C.benchmark_main(NAME, __doc__.splitlines()[0], compute, plot, argv, jobs_default=1)


if __name__ == "__main__":
    sys.exit(main())
