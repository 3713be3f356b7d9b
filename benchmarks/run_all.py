"""Run every benchmark, then regenerate docs/validation.md, docs/performance.md and the figures.

    .venv/bin/python benchmarks/run_all.py            # what `make bench` runs (~5-6 h on 2 cores)
    .venv/bin/python benchmarks/run_all.py --only mandel_convergence early_time_oscillation
    .venv/bin/python benchmarks/run_all.py --docs-only  # no runs: figures + docs from the JSON

Each benchmark runs as its own process (``python benchmarks/NAME.py``), so one failing does not
stop the others; the exit status is 1 if any failed. solver_performance runs last and alone,
so that its timings are not disturbed by the other benchmarks.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time

import _common as C

BENCHMARKS = ["terzaghi_convergence", "terzaghi_time_order", "mandel_convergence",
              "early_time_oscillation", "damage_bar", "griffith", "nonlocal_kernels",
              "heterogeneity_statistics", "sneddon", "band_compliance", "kgd", "kgd_toughness",
              "kgd_viscosity", "kgd_leakoff", "kgd_cost", "solver_performance"]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="+", choices=BENCHMARKS, metavar="NAME",
                        help=f"run only these ({', '.join(BENCHMARKS)})")
    parser.add_argument("--docs-only", action="store_true",
                        help="no runs: redraw the figures and regenerate the docs")
    parser.add_argument("--jobs", type=int, default=2,
                        help="concurrent runs inside a benchmark (default 2)")
    args = parser.parse_args(argv)
    if C.under_mpiexec():
        print("run_all.py starts mpiexec itself (solver_performance): run it without mpiexec",
              file=sys.stderr)
        return 2
    names = args.only or BENCHMARKS
    started = time.perf_counter()
    failed = []
    for name in names:
        command = [C.PYTHON, str(C.BENCH / f"{name}.py")]
        if args.docs_only:
            command.append("--plot-only")
            if C.read_result(name) is None:
                print(f"== {name}: no results yet, skipped", flush=True)
                continue
        elif name != "terzaghi_time_order" and name != "solver_performance":
            command += ["--jobs", str(args.jobs)]
        print(f"== {name}", flush=True)
        t0 = time.perf_counter()
        status = subprocess.run(command, cwd=C.ROOT).returncode
        print(f"== {name}: {'ok' if status == 0 else f'FAILED (exit {status})'} in "
              f"{time.perf_counter() - t0:.0f} s", flush=True)
        if status:
            failed.append(name)
    sys.path.insert(0, str(C.BENCH))
    import report

    report.write_all()
    print(f"== all done in {time.perf_counter() - started:.0f} s"
          + (f"; failed: {', '.join(failed)}" if failed else ""), flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
