"""Plumbing shared by the benchmark scripts (not a benchmark itself).

The scripts never run a simulation in their own process except where they must compare fields
(terzaghi_time_order.py): every run is a subprocess ``python benchmarks/_worker.py SPEC OUT``,
so that runs are isolated from each other (PETSc's options database is global), independent
runs can use both cores (``--jobs``), and the parent process never initialises MPI (it may
then start ``mpiexec`` itself, see solver_performance.py).

Results are JSON files in benchmarks/results/, figures PNG files in docs/figures/; report.py
turns the JSON files into docs/validation.md and docs/performance.md.

Every finished run is also kept in .cache/bench-runs/, keyed by its spec and the source of the
code it ran (hfcoupled/, the worker, the case file): a benchmark interrupted or failed part-way
re-runs only the runs that did not finish; any change to the code runs everything again.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BENCH = ROOT / "benchmarks"
RESULTS = BENCH / "results"
FIGURES = ROOT / "docs" / "figures"
DEMOS = ROOT / "demos"
WORKER = BENCH / "_worker.py"
PYTHON = sys.executable
RUN_CACHE = ROOT / ".cache" / "bench-runs"

#: environment variables that MPICH (hydra), Open MPI or PMIx set in the processes they start
MPI_LAUNCH_VARIABLES = ("PMI_RANK", "PMI_SIZE", "PMI_FD", "PMIX_RANK", "OMPI_COMM_WORLD_SIZE",
                        "OMPI_COMM_WORLD_RANK", "MPI_LOCALNRANKS", "HYDI_CONTROL_FD")


def under_mpiexec() -> bool:
    """True when this process was started by mpiexec/mpirun (then it must not start another)."""
    return any(name in os.environ for name in MPI_LAUNCH_VARIABLES)


def mpiexec() -> list[str] | None:
    """The mpiexec that goes with this Python: the venv's (PyPI mpich) if any, else PATH's."""
    local = Path(PYTHON).parent / "mpiexec"
    if local.exists():
        return [str(local)]
    found = shutil.which("mpiexec")
    return [found] if found else None


def worker_environment(single_thread: bool) -> dict:
    """The environment for a worker: ours, plus one BLAS/OpenMP thread per process if asked
    (never overriding a value the user set)."""
    env = dict(os.environ)
    if single_thread:
        for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
            env.setdefault(name, "1")
    return env


def _run_key(spec: dict, launcher: list[str] | None) -> str:
    """A hash of the spec, the launcher and every source file the run depends on."""
    digest = hashlib.sha256(json.dumps([spec, launcher or []], sort_keys=True).encode())
    sources = [WORKER] + ([ROOT / spec["case"]] if "case" in spec else [])
    return _hashed(digest, sorted((ROOT / "hfcoupled").glob("*.py")) + sources)


def _hashed(digest, paths) -> str:
    """``digest`` updated with the name and bytes of each file in ``paths``, as 24 hex digits."""
    for path in paths:
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:24]


def run_specs(specs: list[dict], jobs: int = 1, launcher: list[str] | None = None,
              label: str = "") -> list[dict]:
    """Run each spec in its own worker subprocess, ``jobs`` at a time; results in spec order.

    A spec is a dict understood by _worker.py. ``launcher`` prefixes the command (e.g.
    ``["mpiexec", "-n", "2"]``). A failed worker raises RuntimeError with its stderr's tail.
    """
    results: list[dict | None] = [None] * len(specs)
    keys = [_run_key(spec, launcher) for spec in specs]
    RUN_CACHE.mkdir(parents=True, exist_ok=True)
    for index, key in enumerate(keys):
        cached = RUN_CACHE / f"{key}.json"
        if cached.exists():
            results[index] = json.loads(cached.read_text())
            print(f"  [{label}] {specs[index].get('name', '')}: finished before, from "
                  f"{cached.relative_to(ROOT)}", flush=True)
    with tempfile.TemporaryDirectory(prefix="hfcoupled-bench-") as tmp:
        pending = [(i, spec) for i, spec in enumerate(specs) if results[i] is None]
        running: list[tuple[int, subprocess.Popen, Path, float, object]] = []
        done = sum(r is not None for r in results)
        while pending or running:
            while pending and len(running) < max(1, jobs):
                index, spec = pending.pop(0)
                spec_path = Path(tmp) / f"spec{index}.json"
                out_path = Path(tmp) / f"out{index}.json"
                spec_path.write_text(json.dumps(spec))
                err = open(Path(tmp) / f"err{index}.txt", "w+")
                command = (launcher or []) + [PYTHON, str(WORKER), str(spec_path), str(out_path)]
                process = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.DEVNULL,
                                           stderr=err, env=worker_environment(jobs > 1))
                running.append((index, process, out_path, time.perf_counter(), err))
            time.sleep(0.05)
            for entry in list(running):
                index, process, out_path, started, err = entry
                if process.poll() is None:
                    continue
                running.remove(entry)
                err.seek(0)
                stderr = err.read()
                err.close()
                if process.returncode != 0 or not out_path.exists():
                    for _, other, *_ in running:
                        other.kill()
                    raise RuntimeError(f"{label} run {index} ({specs[index].get('name', '')}) "
                                       f"failed with exit status {process.returncode}:\n"
                                       + "\n".join(stderr.splitlines()[-25:]))
                results[index] = json.loads(out_path.read_text())
                results[index]["process_wall_s"] = time.perf_counter() - started
                partial = RUN_CACHE / f"{keys[index]}.json.part"
                partial.write_text(json.dumps(results[index]))
                partial.replace(RUN_CACHE / f"{keys[index]}.json")
                done += 1
                print(f"  [{label}] {done}/{len(specs)} {specs[index].get('name', '')}: "
                      f"{time.perf_counter() - started:.1f} s", flush=True)
    return results  # type: ignore[return-value]


def write_result(name: str, data: dict) -> Path:
    """benchmarks/results/NAME.json (with when, where and how long)."""
    RESULTS.mkdir(parents=True, exist_ok=True)
    path = RESULTS / f"{name}.json"
    path.write_text(json.dumps(_clean(data), indent=1, allow_nan=False) + "\n")
    print(f"wrote {path.relative_to(ROOT)}", flush=True)
    return path


def read_result(name: str) -> dict | None:
    path = RESULTS / f"{name}.json"
    return json.loads(path.read_text()) if path.exists() else None


def _clean(value):
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):  # numpy scalars
        return _clean(value.item())
    return value


def machine() -> dict:
    """Where and when the numbers were measured."""
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    # the cores this process may run on, as `nproc` counts them without its environment:
    # `nproc` itself answers OMP_NUM_THREADS (1 when the runs are kept single-threaded)
    try:
        nproc = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        nproc = os.cpu_count()
    try:
        load = [round(x, 2) for x in os.getloadavg()]
    except OSError:
        load = None
    return {"date": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "git": {**STARTED_WITH, **({"package_changed_during_run": True}
                                        if package_digest() != STARTED_PACKAGE else {})},
            "nproc": nproc, "cpu": cpu, "python": platform.python_version(),
            "platform": platform.platform(), "load_average_1_5_15min": load}


def source_version() -> dict:
    """The commit of the code under test, and whether hfcoupled/ differs from it."""
    def git(*args):
        try:
            return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True,
                                  timeout=20).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""
    return {"commit": git("rev-parse", "--short", "HEAD") or "unknown",
            "package_modified": bool(git("status", "--porcelain", "--", "hfcoupled"))}


def package_digest() -> str:
    """A hash of hfcoupled/'s source."""
    return _hashed(hashlib.sha256(), sorted((ROOT / "hfcoupled").glob("*.py")))


#: the code the runs start with: read when a benchmark starts, not when it ends (a commit
#: made while it runs is not the code its workers imported)
STARTED_WITH = source_version()
STARTED_PACKAGE = package_digest()


def busy_cores(seconds: float = 3.0) -> float | None:
    """How many cores were busy (not idle) over the next ``seconds``, from /proc/stat: a
    measure of the other jobs on the machine just before a timing (the load average lags)."""
    def sample():
        with open("/proc/stat") as handle:
            values = [int(x) for x in handle.readline().split()[1:]]
        return values[3] + values[4], sum(values)  # idle + iowait, total
    try:
        idle1, total1 = sample()
        time.sleep(seconds)
        idle2, total2 = sample()
    except (OSError, ValueError, IndexError):
        return None
    if total2 == total1:
        return None
    return round((1 - (idle2 - idle1) / (total2 - total1)) * (os.cpu_count() or 1), 2)


def save_figure(fig, name: str) -> Path:
    import matplotlib.pyplot as plt

    FIGURES.mkdir(parents=True, exist_ok=True)
    path = FIGURES / name
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"wrote {path.relative_to(ROOT)}", flush=True)
    return path


def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({"font.size": 9, "axes.grid": True, "grid.alpha": 0.3,
                         "legend.fontsize": 8})
    return plt


def rates(h: list[float], e: list[float]) -> list[float | None]:
    """Observed orders log(e_i/e_{i+1}) / log(h_i/h_{i+1}) between consecutive entries."""
    out = []
    for (h1, e1), (h2, e2) in zip(zip(h, e), zip(h[1:], e[1:])):
        if e1 and e2 and e1 > 0 and e2 > 0:
            out.append(math.log(e1 / e2) / math.log(h1 / h2))
        else:
            out.append(None)
    return out


def standard_arguments(description: str, jobs_default: int = 2):
    import argparse

    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--jobs", type=int, default=jobs_default,
                        help=f"runs at a time (default {jobs_default}; this machine has "
                        f"{os.cpu_count()} cores)")
    parser.add_argument("--plot-only", action="store_true",
                        help="no runs: redraw the figures and docs from the stored JSON")
    return parser


def benchmark_main(name: str, description: str, compute, plot, argv=None,
                   jobs_default: int = 2) -> int:
    """The command line of a benchmark script: run (``compute(jobs)``) and store, or with
    --plot-only reuse the stored results; then draw the figure and regenerate the docs."""
    args = standard_arguments(description, jobs_default).parse_args(argv)
    if args.plot_only:
        res = read_result(name)
        if res is None:
            print(f"no results yet: run benchmarks/{name}.py without --plot-only",
                  file=sys.stderr)
            return 1
    else:
        res = compute(args.jobs)
        write_result(name, res)
    plot(res)
    finish()
    return 0


def finish(update_docs: bool = True) -> None:
    """Regenerate the docs from whatever results exist."""
    if update_docs:
        sys.path.insert(0, str(BENCH))
        import report

        report.write_all()


def elapsed(started: float) -> str:
    return f"{time.perf_counter() - started:.0f} s"
