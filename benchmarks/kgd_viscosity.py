"""KGD M vertex: the viscosity-dominated fracture, its path prescribed by a weak band.

benchmarks/cases/kgd_m_vertex.toml (one wing; E' = 56 GPa, μ = 500 cP, Q0 = 2.7e-5 m²/s
total, the crack in a weak band of K_IC = 1.70 MPa m^0.5 on its line, the rock around it
twice as tough; K_m = 0.42, 0.49 at K_eff; h = ℓ = 1 cm; an initial crack of 2 m, l/ℓ = 200,
holding 0.56 times the vertex's own pressure; damage.staggering = "one_pass", Δt <= 0.5 s;
100 s), and benchmarks/cases/kgd_power_law_m_vertex.toml, the same with a power-law fluid
(n = 0.8, K = 1.84 Pa s^n: its K_m 0.42–0.40). The case files say why each of these is so.

References (hfcoupled/analytical.py, through hfcoupled/verification.py): the M vertex
(Adachi & Detournay 2002; zero toughness, its K_m < 0.5 so no transition solution is used)
and the power-law M vertex, at the same fluid volume, over the second half of the run.
Tolerances from issue #4: M vertex (K_m <= 0.5, impermeable) l within 5 %, w(0) within 5 %,
p(0) within 10 %; power law (n = 0.8) l within 5 %.

    .venv/bin/python benchmarks/kgd_viscosity.py   --jobs 2   # ~1 h on 2 cores; progress in
                                                   # out/.kgd_*.partial/timeseries.csv
"""

from __future__ import annotations

import sys
import time

import _common as C
from kgd import COLUMNS, digest, plot_run

NAME = "kgd_viscosity"
#: (run name, case file, output directory)
CASES = [("M vertex, 500 cP", "benchmarks/cases/kgd_m_vertex.toml", "out/kgd_m_vertex"),
         ("power-law M vertex, n = 0.8", "benchmarks/cases/kgd_power_law_m_vertex.toml",
          "out/kgd_power_law_m_vertex")]


def compute(jobs: int) -> dict:
    started = time.perf_counter()
    outs = C.run_specs([{"name": name, "case": case, "columns": COLUMNS, "fracture": True,
                         "set": {}, "output": output} for name, case, output in CASES],
                       jobs, label=NAME)
    runs = [digest(out) for out in outs]
    for run, (_, case, _) in zip(runs, CASES):
        run["case"] = case
    return {"benchmark": NAME, "machine": C.machine(), "versions": runs[0]["versions"],
            "wall_s": time.perf_counter() - started, "runs": runs,
            "passed": all(r["passed"] for r in runs),
            "command": f".venv/bin/python benchmarks/{NAME}.py --jobs 2"}


def plot(res: dict) -> None:
    """One row per run: l, w(0), p(0) against its own vertex."""
    plt = C.pyplot()
    runs = res["runs"]
    fig, axes = plt.subplots(len(runs), 3, figsize=(13, 3.4 * len(runs)), squeeze=False)
    for row, run in zip(axes, runs):
        plot_run(row, run, 0, f"{run['solution']} vertex", run["name"], "t + V0/Q0 [s]")
        row[0].legend(fontsize=7)
        row[0].set_title(run["name"], fontsize=9)
    fig.suptitle("KGD M vertices in a weak band, h = ℓ = 1 cm")
    fig.tight_layout()
    C.save_figure(fig, f"{NAME}.png")


def main(argv=None) -> int:
    return C.benchmark_main(NAME, __doc__.splitlines()[0], compute, plot, argv, jobs_default=2)


if __name__ == "__main__":
    sys.exit(main())
