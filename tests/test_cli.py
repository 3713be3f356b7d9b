"""Tests of the command line (hfcoupled.cli.main), in-process on every rank.

Each test works in ``shared_tmp_path`` (the same directory on all ranks). Files are written by
rank 0 only, followed by a barrier. Only rank 0 prints: :func:`call` returns rank 0's output
to every rank (and what the other ranks printed, which must be nothing), so every assertion
has the same outcome on all ranks.
"""

import json
import os
from pathlib import Path

import pytest
import tomli_w
from mpi4py import MPI

from hfcoupled import __version__, cli, config
from hfcoupled.io import read_table

COMM = MPI.COMM_WORLD
DEMOS = Path(__file__).resolve().parents[1] / "demos"

# A tiny case: 2 x 2 structured cells, two time steps; no benchmark, so no plots.
TINY = {
    "case": {"name": "tiny"},
    "domain": {"width": 1.0, "height": 1.0, "mesh_size": 0.5, "structured": True},
    "time": {"end": 1.0, "dt": 0.5},
    "boundary": {"bottom": {"mechanical": "fixed"},
                 "top": {"mechanical": "traction", "normal_stress": 1.0e5,
                         "hydraulic": "drained"}},
}
# demos/terzaghi.toml coarsened to about 15 steps on 20 cells
FAST_TERZAGHI = ["--set", "domain.mesh_size=1.0", "--set", "domain.structured=true",
                 "--set", "time.dt=200.0", "--set", "time.dt_growth=1.5"]


def merged(base: dict, patch: dict) -> dict:
    out = dict(base)
    for name, value in patch.items():
        out[name] = merged(base[name], value) if isinstance(value, dict) and isinstance(
            base.get(name), dict) else value
    return out


def write(path: Path, text: str) -> Path:
    """Write a file on rank 0; every rank returns once it exists."""
    if COMM.rank == 0:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    COMM.barrier()
    return path


def call(argv, capsys):
    """Run ``cli.main(argv)`` on every rank.

    Returns (exit status, rank 0's stdout, rank 0's stderr, all the other ranks printed).
    """
    status = cli.main([str(a) for a in argv])
    COMM.barrier()  # rank 0 may still be writing (e.g. error.txt of a failed run)
    captured = capsys.readouterr()
    printed = COMM.allgather((captured.out, captured.err))
    statuses = COMM.allgather(status)
    assert len(set(statuses)) == 1, f"ranks disagree on the exit status: {statuses}"
    return status, printed[0][0], printed[0][1], "".join(o + e for o, e in printed[1:])


def tree(root: Path) -> list[str]:
    """Every file and folder below root (hidden ones included), relative, sorted."""
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


@pytest.fixture
def tiny(shared_tmp_path):
    """The tiny case file, in an otherwise empty shared directory."""
    return write(shared_tmp_path / "tiny.toml", tomli_w.dumps(TINY))


def assert_bad_input(status, out, err, others, fragments, root, case_files=("tiny.toml",)):
    """Exit status 2, one error message naming everything in fragments, nothing written."""
    assert status == 2
    assert err.startswith("hfcoupled: error: ")
    for fragment in fragments:
        assert fragment in err
    assert out == ""
    assert others == ""  # only rank 0 prints
    assert tree(root) == sorted(case_files)  # no output dir, no .NAME.partial, nothing


# ---------------------------------------------------------------------------
# bad input: exit status 2, a message naming key, value and what is allowed, nothing written
# ---------------------------------------------------------------------------

BAD_CASES = {
    "poisson_0.5": ({"rock": {"poisson_ratio": 0.5}},
                    ["rock.poisson_ratio = 0.5 is not allowed", "-1 < value < 0.5"]),
    "poisson_0.6": ({"rock": {"poisson_ratio": 0.6}},
                    ["rock.poisson_ratio = 0.6 is not allowed", "-1 < value < 0.5"]),
    "negative_permeability": ({"rock": {"permeability": -1e-15}},
                              ["rock.permeability = -1e-15 m^2 is not allowed", ">= 0"]),
    "end_zero": ({"time": {"end": 0.0, "dt": 0.5}}, ["time.end = 0.0 s is not allowed", "> 0"]),
    "end_negative": ({"time": {"end": -1.0}}, ["time.end = -1.0 s is not allowed", "> 0"]),
    "type_string": ({"rock": {"young_modulus": "hard"}},
                    ["rock.young_modulus = 'hard' Pa is not allowed", "must be a number",
                     "> 0"]),
    "type_bool": ({"rock": {"young_modulus": True}},
                  ["rock.young_modulus = True Pa is not allowed", "must be a number"]),
    "unknown_key": ({"rock": {"youngs_modulus": 1e9}},
                    ["rock.youngs_modulus is not a known key",
                     "did you mean rock.young_modulus?"]),
    "unknown_section": ({"reservoir": {"length": 1.0}},
                        ["reservoir.length is not a known key", "known sections: boundary"]),
    "bad_scheme": ({"time": {"scheme": "rk4"}},
                   ["time.scheme = 'rk4' is not allowed", "backward_euler, bdf2"]),
    "s_hmin_over_s_hmax": ({"insitu": {"s_hmin": 2.0e6, "s_hmax": 1.0e6}},
                           ["insitu.s_hmin = 2000000.0 Pa", "<= insitu.s_hmax = 1000000.0 Pa"]),
    "dt_over_end": ({"time": {"dt": 2.0}}, ["time.dt = 2.0 s", "<= time.end = 1.0 s"]),
    "times_beyond_end": ({"output": {"times": [0.5, 3.0]}},
                         ["output.times contains 3.0 s", "(0, time.end = 1.0 s]"]),
    "bad_profile": ({"output": {"profiles": [{"name": "mid", "start": [0.0, 0.5],
                                              "end": [2.0, 0.5], "points": 1}]}},
                    ["output.profiles[0].end = [2.0, 0.5] m is not allowed",
                     "must lie in the domain", "output.profiles[0].points = 1",
                     "integer >= 2"]),
    "terzaghi_wrong_top": ({"case": {"benchmark": "terzaghi"},
                            "boundary": {"top": {"mechanical": "fixed"},
                                         "left": {"mechanical": "roller"},
                                         "right": {"mechanical": "roller"}}},
                           ["boundary.top.mechanical = 'fixed' is not allowed with "
                            "case.benchmark = 'terzaghi': the analytical solution needs "
                            "'traction'"]),
}


@pytest.mark.serial
@pytest.mark.parametrize("name", BAD_CASES)
def test_bad_case_file(name, shared_tmp_path, capsys):
    patch, fragments = BAD_CASES[name]
    case = write(shared_tmp_path / "tiny.toml", tomli_w.dumps(merged(TINY, patch)))
    result = call(["run", case, "-o", shared_tmp_path / "out", "--quiet"], capsys)
    assert_bad_input(*result, fragments, shared_tmp_path)
    assert f"invalid case {case}:" in result[2]


@pytest.mark.serial
@pytest.mark.parametrize("name", ["poisson_0.6", "unknown_key", "dt_over_end"])
def test_bad_case_file_check(name, shared_tmp_path, capsys):
    patch, fragments = BAD_CASES[name]
    case = write(shared_tmp_path / "tiny.toml", tomli_w.dumps(merged(TINY, patch)))
    assert_bad_input(*call(["check", case], capsys), fragments, shared_tmp_path)


BAD_SETS = {
    "no_equals": (["--set", "rock.permeability"],
                  ["--set 'rock.permeability' is malformed", "expected KEY=VALUE"]),
    "empty_value": (["--set", "rock.permeability="],
                    ["--set 'rock.permeability=' is malformed", "expected KEY=VALUE"]),
    "empty_key": (["--set", "=1e-17"], ["--set '=1e-17' is malformed"]),
    "unknown_key": (["--set", "rock.permeabilty=1e-17"],
                    ["rock.permeabilty is not a known key", "did you mean rock.permeability?"]),
    "not_toml_for_float": (["--set", "rock.young_modulus=hard"],
                           ["'hard' is not a valid value for rock.young_modulus",
                            "float", "> 0"]),
    "out_of_range": (["--set", "rock.poisson_ratio=0.5"],
                     ["rock.poisson_ratio = 0.5 is not allowed", "-1 < value < 0.5"]),
    "wrong_type": (["--set", 'rock.young_modulus="hard"'],
                   ["rock.young_modulus = 'hard' Pa is not allowed", "must be a number"]),
    "bad_choice": (["--set", "solver.linear=gmres"],
                   ["solver.linear = 'gmres' is not allowed", "mumps, fieldsplit"]),
}


@pytest.mark.serial
@pytest.mark.parametrize("name", BAD_SETS)
def test_bad_set(name, tiny, capsys):
    argv, fragments = BAD_SETS[name]
    root = tiny.parent
    assert_bad_input(*call(["run", tiny, "-o", root / "out", "--quiet", *argv], capsys),
                     fragments, root)


@pytest.mark.serial
def test_set_without_value_is_a_usage_error(tiny, capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["run", str(tiny), "-o", str(tiny.parent / "out"), "--set"])
    COMM.barrier()
    captured = capsys.readouterr()
    printed = COMM.allgather(captured.out + captured.err)
    assert info.value.code == 2
    assert "--set: expected one argument" in printed[0]
    assert "".join(printed[1:]) == ""
    assert tree(tiny.parent) == ["tiny.toml"]


@pytest.mark.serial
def test_case_file_that_is_not_toml(shared_tmp_path, capsys):
    case = write(shared_tmp_path / "broken.toml", "[rock]\nyoung_modulus = 1e9\npoisson 0.2\n")
    result = call(["run", case, "-o", shared_tmp_path / "out"], capsys)
    assert_bad_input(*result, [f"case file {case} is not valid TOML", "line 3"], shared_tmp_path,
                     case_files=["broken.toml"])


@pytest.mark.serial
def test_missing_case_file(shared_tmp_path, capsys):
    case = shared_tmp_path / "nothere.toml"
    result = call(["run", case, "-o", shared_tmp_path / "out"], capsys)
    assert_bad_input(*result, [f"cannot read case file {case}", "No such file"],
                     shared_tmp_path, case_files=[])


def test_benchmark_precondition_checked_at_run_time(shared_tmp_path, capsys):
    # Terzaghi: time.end must reach 80% consolidation; only known once the material is built.
    result = call(["run", DEMOS / "terzaghi.toml", "-o", shared_tmp_path / "out", "--quiet",
                   *FAST_TERZAGHI, "--set", "time.end=1000.0", "--set", "output.times=[]"],
                  capsys)
    assert_bad_input(*result, ["time.end = 1000.0 s is not allowed with case.benchmark = "
                               "'terzaghi'", "80% consolidation"], shared_tmp_path, case_files=[])


# ---------------------------------------------------------------------------
# check, schema, --version
# ---------------------------------------------------------------------------


@pytest.mark.serial
def test_check_prints_the_resolved_case(tiny, capsys):
    status, out, err, others = call(["check", tiny, "--set", "time.dt=0.25"], capsys)
    assert status == 0
    assert err == "" and others == ""
    lines = out.splitlines()
    assert lines[0] == f"# {tiny}: valid"
    by_key = {line.split()[0]: line for line in lines[1:]}
    assert list(by_key) == list(config.SCHEMA)
    assert by_key["time.dt"].split()[1:] == ["0.25", "s"]  # from --set: no marker
    assert by_key["domain.mesh_size"].split()[1:] == ["0.5", "m"]  # from the file
    assert by_key["rock.young_modulus"].split()[1:] == ["30000000000.0", "Pa", "(default)"]
    assert by_key["time.dt_max"].split()[1:] == ["1.0", "s", "(default)"]  # derived
    assert by_key["boundary.top.pressure"].split()[1:] == ["0.0", "Pa", "(default)"]
    assert by_key["fluid.viscosity"].split()[1:] == ["0.001", "Pa", "s", "(default)"]
    assert by_key["time.scheme"].split()[1:] == ["'bdf2'", "(default)"]
    assert tree(tiny.parent) == ["tiny.toml"]  # check writes nothing


@pytest.mark.serial
def test_schema_markdown_and_listing(capsys):
    status, out, err, others = call(["schema", "--markdown"], capsys)
    assert status == 0 and out == config.schema_markdown() and err == others == ""
    status, out, err, others = call(["schema"], capsys)
    assert status == 0 and others == ""
    lines = out.splitlines()
    assert [line.split()[0] for line in lines] == list(config.SCHEMA)
    assert "rock.permeability  [m^2]  default 1e-18  allowed >= 0" in lines
    assert "time.dt  [s]  default derived  allowed 0 < value <= time.end" in lines


@pytest.mark.serial
def test_version(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["--version"])
    captured = capsys.readouterr()
    printed = COMM.allgather(captured.out)
    assert info.value.code == 0
    assert printed[0] == f"hfcoupled {__version__}\n"
    assert __version__ and __version__[0].isdigit()
    assert "".join(printed[1:]) == ""  # only rank 0 prints


# ---------------------------------------------------------------------------
# runs
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def terzaghi_run(tmp_path_factory):
    """The coarse Terzaghi demo, run once for the tests that read its output."""
    root = Path(COMM.bcast(str(tmp_path_factory.mktemp("terzaghi")), root=0))
    argv = ["run", str(DEMOS / "terzaghi.toml"), "-o", str(root / "out"), *FAST_TERZAGHI]
    status = cli.main(argv)
    COMM.barrier()
    return {"status": status, "out": root / "out", "root": root,
            "case": config.load(DEMOS / "terzaghi.toml", FAST_TERZAGHI[1::2])}


def test_run_writes_a_complete_output_directory(terzaghi_run):
    out = terzaghi_run["out"]
    summary = json.loads((out / "summary.json").read_text())
    # exit status 0 when the verification passes, 1 when it does not (this mesh is coarse)
    assert terzaghi_run["status"] == (0 if summary["verification"]["passed"] else 1)
    assert tree(terzaghi_run["root"]) == ["out"] + [f"out/{p}" for p in tree(out)]
    assert {"case.toml", "timeseries.csv", "summary.json", "terzaghi.png", "fields",
            "profiles"} <= set(os.listdir(out))
    assert not any(name.endswith(".partial") for name in os.listdir(terzaghi_run["root"]))
    assert (out / "terzaghi.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    for name in ("displacement", "pore_pressure"):
        assert (out / "fields" / f"{name}.bp").is_dir()
        assert any((out / "fields" / f"{name}.bp").iterdir())


def test_run_case_toml_is_the_resolved_case(terzaghi_run):
    written = config.load(terzaghi_run["out"] / "case.toml")
    assert written.values == terzaghi_run["case"].values
    assert written["domain.mesh_size"] == 1.0 and written["time.dt_growth"] == 1.5


def test_run_timeseries_and_summary(terzaghi_run):
    out = terzaghi_run["out"]
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["step [-]", "time [s]", "dt [s]"]
    assert "pore_pressure_max [Pa]" in header and "settlement [m]" in header
    table = read_table(out / "timeseries.csv")
    summary = json.loads((out / "summary.json").read_text())
    steps = summary["steps"]
    assert steps >= 5
    assert list(table["step"]) == list(range(steps + 1))  # one row per step, and step 0
    assert table["time"][0] == 0.0 and table["time"][-1] == pytest.approx(1.0e4, rel=1e-12)
    assert summary["final_time_s"] == pytest.approx(1.0e4, rel=1e-12)
    assert summary["ranks"] == COMM.size and summary["case"] == "terzaghi"
    errors = summary["verification"]["errors"]
    assert {"pressure_l2_error_U20", "pressure_l2_error_U50", "pressure_l2_error_U80",
            "settlement_max_relative_error"} <= set(errors)
    for check in errors.values():
        assert check["passed"] == (check["value"] < check["tolerance"])


def test_run_profiles(terzaghi_run):
    path = terzaghi_run["out"] / "profiles" / "centreline.csv"
    header = path.read_text().splitlines()[0]
    assert header == "time [s],x [m],y [m],u_x [m],u_y [m],p_m [Pa]"
    profile = read_table(path)
    assert list(profile) == ["time", "x", "y", "u_x", "u_y", "p_m"]
    times = sorted(set(profile["time"]))
    assert times == pytest.approx([0.0, 100.0, 1000.0, 1.0e4])  # t = 0, output.times, end
    assert len(profile["time"]) == 81 * len(times)
    assert set(profile["x"]) == {0.5}
    assert profile["y"].min() == 0.0 and profile["y"].max() == 10.0


def test_existing_output_directory_refused_then_replaced(tiny, capsys):
    root = tiny.parent
    out = root / "out"
    write(out / "old.txt", "previous results\n")
    before = tree(root)

    refused = call(["run", tiny, "-o", out, "--quiet"], capsys)
    after_refusal = tree(root)
    old_text = (out / "old.txt").read_text()
    replaced = call(["run", tiny, "-o", out, "--quiet", "--overwrite"], capsys)
    after_overwrite = tree(root)

    status, stdout, err, others = refused
    assert status == 2 and others == "" and stdout == ""
    assert f"output directory {out} exists" in err and "--overwrite" in err
    assert after_refusal == before and old_text == "previous results\n"

    status, stdout, err, others = replaced
    assert status == 0, err
    assert stdout == "" and others == ""  # --quiet: not even "results in"
    assert "out/old.txt" not in after_overwrite
    assert {"out/case.toml", "out/timeseries.csv", "out/summary.json"} <= set(after_overwrite)
    assert not any(".partial" in p or ".old" in p for p in after_overwrite)
    assert config.load(out / "case.toml").values == config.load(tiny).values


def test_failed_initial_state_is_a_simulation_error(tiny, capsys, monkeypatch):
    """A solver failure at t = 0 (no step to cut back) ends the run as one of the time
    loop's: a message, exit status 1, error.txt in the staging directory, no traceback."""
    from hfcoupled.poroelasticity import Poroelasticity

    def failing_load(self):
        raise RuntimeError("injected solver failure")

    monkeypatch.setattr(Poroelasticity, "apply_load", failing_load)
    out = tiny.parent / "out"
    status, stdout, err, others = call(["run", tiny, "-o", out, "--quiet", "--overwrite"],
                                       capsys)
    assert status == 1
    assert err.startswith("hfcoupled: simulation failed: the initial state (step 0, t = 0 s")
    assert err.rstrip().endswith("failed: injected solver failure")
    assert stdout == "" and others == ""
    assert not out.exists()
    error = (tiny.parent / ".out.partial" / "error.txt").read_text()
    assert error.startswith("SimulationError: the initial state")


def test_failed_run_leaves_final_directory_and_staging_with_error(tiny, capsys, monkeypatch):
    from hfcoupled.poroelasticity import Poroelasticity

    calls = []

    def failing_step(self, dt):
        calls.append(dt)
        raise RuntimeError("injected solver failure")

    monkeypatch.setattr(Poroelasticity, "step", failing_step)
    root = tiny.parent
    out = root / "out"
    write(out / "old.txt", "previous results\n")
    status, stdout, err, others = call(["run", tiny, "-o", out, "--quiet", "--overwrite"],
                                       capsys)
    staging = root / ".out.partial"

    assert status == 1
    assert err.startswith("hfcoupled: simulation failed: step 1 at t = 0 s failed after 8 "
                          "cut-backs: injected solver failure")
    assert stdout == "" and others == ""
    assert len(calls) == 9 and calls[-1] == pytest.approx(0.5 / 2**8)  # halved each time
    assert tree(out) == ["old.txt"] and (out / "old.txt").read_text() == "previous results\n"
    error = (staging / "error.txt").read_text()
    assert error.startswith("SimulationError: step 1") and "injected solver failure" in error
    # the partial results so far are readable: the resolved case and the initial state
    assert config.load(staging / "case.toml").values == config.load(tiny).values
    assert list(read_table(staging / "timeseries.csv")["step"]) == [0.0]
