"""Checkpoint and restart (hfcoupled.checkpoint, ``hfcoupled run --restart``).

A restarted run must continue as if it had never stopped. The fluid-driven plate of
test_hydraulic with coupled leak-off and BDF2, so that a restart has to carry the two previous
states, Γ_h with its pressures, fluid volumes, BDF2 increments and arrival times, the booked
volumes and the last step's leak into the matrix: stopped and restarted (a finished run carried
on to a later time.end, a run interrupted mid-way, a run written on one rank restarted on two),
its time series matches the uninterrupted run's. On the same partition they are the same
computation, so to round-off (1e-10); on another, to the Newton tolerance (1e-9 relative: the
1 vs 2 rank comparisons elsewhere). Terzaghi restarted mid-way gives the same verification
summary (its accumulated errors and profiles). Bad restarts fail before anything is written.
"""

import json
import pickle
import tomllib
from pathlib import Path

import numpy as np
import pytest
from mpi4py import MPI

import hfcoupled
from hfcoupled import checkpoint, cli, config, coupling, simulation
from hfcoupled.io import OutputError, read_table
from hfcoupled.poroelasticity import Poroelasticity
from test_hydraulic import plate
from test_poroelasticity import DEMOS, TERZAGHI_COARSE

END = 4e-3  # s: four steps of 1 ms


def leaky_plate(end=END, **extra):
    """test_hydraulic's plate with h = ℓ/2 = 2 cm (5.6k dofs)."""
    return config.from_dict(plate(ell=0.04, leakoff__model="coupled", time__scheme="bdf2",
                                  time__end=end, **extra))


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    """A directory shared by all ranks (rank 0's)."""
    return Path(MPI.COMM_WORLD.bcast(str(tmp_path_factory.mktemp("restart")), root=0))


@pytest.fixture(scope="module")
def uninterrupted(base):
    return hfcoupled.run(leaky_plate(), output_dir=base / "uninterrupted", quiet=True)


@pytest.fixture(scope="module")
def carried_on(base):
    """The plate run to 1 ms, then carried on to END by a restart of the finished run."""
    hfcoupled.run(leaky_plate(end=1e-3), output_dir=base / "carried_on", quiet=True)
    return hfcoupled.run(leaky_plate(), output_dir=base / "carried_on", quiet=True,
                         restart=True)


def run_killed(case, output_dir, monkeypatch, after):
    """Run ``case`` into ``output_dir``, killed (KeyboardInterrupt, as a job killed by its
    scheduler) at the start of the first step after ``after`` s; returns the problem as it
    was then (the last accepted step's state)."""
    cls = coupling.HydraulicFracture if case["fracture.flow"] != "none" else Poroelasticity
    step, killed_problem = cls.step, []

    def killed(self, dt):
        if self.time > after:
            killed_problem.append(self)
            raise KeyboardInterrupt("killed")
        return step(self, dt)

    with monkeypatch.context() as patch:
        patch.setattr(cls, "step", killed)
        with pytest.raises(KeyboardInterrupt):
            hfcoupled.run(case, output_dir=output_dir, quiet=True)
    return killed_problem[0]


def assert_restores(case, staging, killed):
    """A problem built afresh and restored from the checkpoint in ``staging``, written at the
    step ``killed`` (a problem) had accepted last, holds the same state (same partition)."""
    stored = checkpoint.read(staging / checkpoint.FILE_NAME)
    problem, field = simulation.build_problem(case)
    if field is not None:
        field.restore_checkpoint(stored["damage"])
        assert np.array_equal(field.d.x.array, killed.damage.x.array)
    problem.restore_checkpoint(stored["problem"])
    for mine, theirs in zip((problem.state, *problem._history),
                            (killed.state, *killed._history)):
        assert np.array_equal(mine.x.array, theirs.x.array)
    if killed.tension is not None:
        assert np.array_equal(problem.tension.x.array, killed.tension.x.array)
    assert problem.time == killed.time and problem._previous_dt == killed._previous_dt
    if isinstance(killed, coupling.HydraulicFracture):
        mine, theirs = problem.fracture_state(), killed.fracture_state()
        assert mine.keys() == theirs.keys()
        for name in mine:
            assert np.allclose(mine[name], theirs[name], rtol=1e-12, atol=0), name
        for name in ("previous_volume", "previous_increment"):
            a, b = problem.gamma.gathered(getattr(problem.flow, name))[1], \
                killed.gamma.gathered(getattr(killed.flow, name))[1]
            assert np.allclose(a, b, rtol=1e-12, atol=1e-30), name
        for name in ("injected_volume", "leaked_volume", "initial_volume"):
            assert getattr(problem, name) == getattr(killed, name), name


COMPARED = ("time", "dt", "newton_iterations", "well_pressure_0", "well_aperture_0",
            "fracture_volume", "leaked_volume", "injected_volume", "pore_pressure_max",
            "fracture_length", "damage_max")


def assert_same_series(result, reference, rtol):
    # the mass balance is booked exactly (test_hydraulic): its error is round-off
    assert np.abs(result.timeseries.column("mass_balance_error")).max() < 1e-10
    for name in COMPARED:
        a, b = result.timeseries.column(name), reference.timeseries.column(name)
        assert a.shape == b.shape, name
        scale = np.abs(b).max()
        assert np.allclose(a, b, rtol=rtol, atol=rtol * scale), (name, a, b)


def test_a_finished_run_carried_on_matches_the_uninterrupted_run(uninterrupted, carried_on):
    assert_same_series(carried_on, uninterrupted, 1e-10)
    assert carried_on.summary["restarts"] == 1 and carried_on.summary["steps"] == 4
    assert carried_on.summary["fracture"]["leaked_volume_m2"] > 0  # the leak-off is on
    final = carried_on.output_dir
    assert len(read_table(final / "timeseries.csv")["step"]) == 5
    assert (final / "fields" / "displacement.bp").is_dir()          # t = 0 .. 1 ms
    assert (final / "fields" / "displacement.restart1.bp").is_dir()  # 1 ms .. END
    index = json.loads((final / "fracture" / "index.json").read_text())["outputs"]
    assert [entry["time_s"] for entry in index] == pytest.approx([0.0, 1e-3, END])
    assert (final / checkpoint.FILE_NAME).is_file()


def test_an_interrupted_run_restarts_from_its_last_checkpoint(base, uninterrupted,
                                                               monkeypatch):
    """Killed at the start of step 4 (checkpoints every 2 steps: the last at step 2; fields
    only at t = 0 and the end), the run leaves its staging directory with step 3 recorded
    past its checkpoint; the restart does steps 3 and 4 again and finishes it."""
    case = leaky_plate(output__checkpoint_every=2)
    run_killed(case, base / "interrupted", monkeypatch, after=2.5e-3)
    staging = base / ".interrupted.partial"
    assert not (base / "interrupted").exists() and (staging / "error.txt").is_file()
    assert len(read_table(staging / "timeseries.csv")["step"]) == 4  # steps 0-3 recorded
    assert checkpoint.read(staging / checkpoint.FILE_NAME)["loop"]["step"] == 2
    result = hfcoupled.run(case, output_dir=base / "interrupted", quiet=True, restart=True)
    assert_same_series(result, uninterrupted, 1e-10)
    assert not staging.exists() and not (result.output_dir / "error.txt").exists()


def test_a_restored_fracture_is_the_checkpointed_one(shared_tmp_path, monkeypatch):
    """Carter leak-off from an aged initial crack (its arrival times vary along Γ_h): the
    state, Γ_h and every value on it read back as they were when the checkpoint was
    written."""
    case = config.from_dict(plate(ell=0.04, leakoff__model="carter",
                                  leakoff__carter_coefficient=1e-6,
                                  leakoff__initial_crack_age=1e-3, time__end=END,
                                  output__checkpoint_every=1))
    killed = run_killed(case, shared_tmp_path / "carter", monkeypatch, after=1.5e-3)
    arrival = np.asarray(killed.fracture_state()["arrival_time"])
    assert np.ptp(arrival) > 0.5e-3
    assert_restores(case, shared_tmp_path / ".carter.partial", killed)


def test_a_run_written_on_one_rank_restarts_on_all(base, uninterrupted):
    """Rank 0 alone runs to 1 ms; all ranks carry it on (on 2 ranks, a new partition)."""
    world = MPI.COMM_WORLD
    if world.rank == 0:
        hfcoupled.run(leaky_plate(end=1e-3), output_dir=base / "one_rank", quiet=True,
                      comm=MPI.COMM_SELF)
    world.barrier()
    result = hfcoupled.run(leaky_plate(), output_dir=base / "one_rank", quiet=True,
                           restart=True)
    written = pickle.loads((result.output_dir / checkpoint.FILE_NAME).read_bytes())
    assert written["ranks"] == world.size and written["restarts"] == 1
    assert_same_series(result, uninterrupted, 1e-9)


def test_terzaghi_restarted_midway_gives_the_same_verification(shared_tmp_path, monkeypatch):
    case = config.load(DEMOS / "terzaghi.toml", TERZAGHI_COARSE + ["output.plots=false"])
    reference = hfcoupled.run(case, quiet=True)
    # killed between U = 0.5 (1.8e3 s) and U = 0.8 (5.3e3 s)
    run_killed(case, shared_tmp_path / "terzaghi", monkeypatch, after=2000.0)
    result = hfcoupled.run(case, output_dir=shared_tmp_path / "terzaghi", quiet=True,
                           restart=True)
    assert result.summary["restarts"] == 1
    errors = result.summary["verification"]["errors"]
    expected = reference.summary["verification"]["errors"]
    assert errors.keys() == expected.keys()
    for name, error in errors.items():  # the U = 0.2, 0.5 profiles' were before the restart
        assert error["value"] == pytest.approx(expected[name]["value"], rel=1e-10), name
    for name in ("settlement", "pressure_error_l2"):
        assert np.allclose(result.timeseries.column(name), reference.timeseries.column(name),
                           rtol=1e-10, atol=0)


def bar_case(rate, **extra):
    """test_damage's bar pulled (rate > 0) or pushed at ``rate`` (m/s) to 1.2 u_c in 30
    steps, with solver.split_active_set and a checkpoint at every step."""
    from test_damage import E, GC, HEIGHT, NU, T, WIDTH, critical_displacement

    end = 1.2 * critical_displacement() / abs(rate)
    return config.from_dict({
        "domain": {"width": WIDTH, "height": HEIGHT, "mesh_size": 0.004, "structured": True},
        "rock": {"young_modulus": E, "poisson_ratio": NU, "biot_coefficient": 0.0,
                 "tensile_strength": T, "critical_energy_release_rate": GC},
        "damage": {"model": "local", **extra}, "solver": {"split_active_set": True},
        "time": {"end": end, "dt": end / 30},
        "boundary": {"left": {"mechanical": "roller"}, "bottom": {"mechanical": "roller"},
                     "right": {"mechanical": "displacement", "displacement_rate": rate}},
        "output": {"plots": False, "checkpoint_every": 1}})


@pytest.mark.parametrize("rate", [1.3e-4, -1e-4])
def test_a_bar_restarted_late_continues_alike(shared_tmp_path, monkeypatch, rate):
    """The damage and the split's cell states carried over: killed at step 29, past the peak
    while it softens (tension) or with its cells held in compression (χ = 0)."""
    case = bar_case(rate)
    reference = hfcoupled.run(case, quiet=True)
    if rate > 0:
        force = reference.timeseries.column("force_right")
        assert int(np.argmax(np.abs(force))) < 27
        assert reference.timeseries.column("damage_max")[28] > 0.1  # softening
    killed = run_killed(case, shared_tmp_path / "bar", monkeypatch,
                        after=28.5 * case["time.dt"])
    assert_restores(case, shared_tmp_path / ".bar.partial", killed)
    assert (killed.tension.x.array == (1.0 if rate > 0 else 0.0)).all()
    result = hfcoupled.run(case, output_dir=shared_tmp_path / "bar", quiet=True,
                           restart=True)
    # (not the Newton iterations: past the peak their count is at the mercy of round-off on
    # 2 ranks: two uninterrupted runs of this case took 2, 2, 3 and 2, 3, 4 at steps 28-30)
    for name in ("force_right", "damage_max", "dissipated_energy"):
        a, b = result.timeseries.column(name), reference.timeseries.column(name)
        assert np.allclose(a, b, rtol=1e-10, atol=1e-10 * np.abs(b).max()), name


def test_a_run_stopped_at_its_crack_length_stays_stopped(shared_tmp_path):
    """damage.stop_crack_length: restarted as it was, the stopped run takes no step; with the
    limit raised it goes on."""
    free = hfcoupled.run(bar_case(1.3e-4), quiet=True).timeseries.column("crack_length")
    stop = 0.5 * (free.max() + free[0])
    first = hfcoupled.run(bar_case(1.3e-4, stop_crack_length=stop),
                          output_dir=shared_tmp_path / "stopped", quiet=True)
    steps = first.summary["steps"]
    assert first.summary["stopped_at_crack_length"] and steps < 30
    again = hfcoupled.run(bar_case(1.3e-4, stop_crack_length=stop),
                          output_dir=shared_tmp_path / "stopped", quiet=True, restart=True)
    assert again.summary["steps"] == steps
    on = hfcoupled.run(bar_case(1.3e-4, stop_crack_length=2 * free.max()),
                       output_dir=shared_tmp_path / "stopped", quiet=True, restart=True)
    assert on.summary["steps"] == 30 and on.summary["restarts"] == 2


@pytest.mark.serial
def test_the_checkpoint_keeps_the_case_as_given():
    """The checkpoint holds the keys the user gave (Case.given_toml), which read back to the
    same case: the resolved values would count every key as given and fail the checks that
    ask which keys were given (a heterogeneous strength with a derived ℓ; an initial pressure
    profile beside the default uniform pressure). A restart may change time.dt (only the
    first step's) but not whether a key such as damage.length_scale is given."""
    def written(case):
        return config.from_dict(tomllib.loads(case.given_toml()))

    strong = {"domain": {"width": 1.0, "height": 1.0, "mesh_size": 0.1},
              "rock": {"young_modulus": 1e10, "poisson_ratio": 0.2, "tensile_strength": 5e6,
                       "critical_energy_release_rate": 100.0},
              "damage": {"model": "local"}, "time": {"end": 1.0},
              "heterogeneity": {"fields": ["T"], "weibull_shape": 5.0},
              "boundary": {"bottom": {"mechanical": "fixed"}}}
    profiled = plate(ell=0.04)
    profiled["fracture"]["initial_pressure_profile"] = [[0.0, 2e6], [0.1, 1e6]]
    profiled["fracture"].pop("initial_pressure")
    for table in (strong, profiled):
        case = config.from_dict(table)
        with pytest.raises(config.CaseError):  # what reading the resolved values did
            config.from_dict(tomllib.loads(case.to_toml()))
        again = written(case)
        assert again.values == case.values and again.explicit == case.explicit
    case = config.from_dict(strong)   # time.dt derived: time.end/100
    strong["time"]["end"] = 2.0
    assert config.restart_changes(written(case), config.from_dict(strong)) == []
    strong["damage"]["length_scale"] = case["damage.length_scale"]
    strong["heterogeneity"]["fields"] = ["E"]
    assert config.restart_changes(written(case), config.from_dict(strong)) == [
        "damage.length_scale: default -> given", "heterogeneity.fields: ['T'] -> ['E']"]


# ------------------------------------------------------------------------ bad restarts
def test_a_restart_with_a_changed_model_key_is_refused(carried_on):
    before = (carried_on.output_dir / "timeseries.csv").read_text()
    with pytest.raises(config.CaseError, match=r"rock.young_modulus: 19200000000.0 -> "):
        hfcoupled.run(leaky_plate(end=6e-3, rock__young_modulus=20e9),
                      output_dir=carried_on.output_dir, quiet=True, restart=True)
    with pytest.raises(config.CaseError, match="before the checkpoint's time"):
        hfcoupled.run(leaky_plate(end=2e-3), output_dir=carried_on.output_dir, quiet=True,
                      restart=True)
    assert (carried_on.output_dir / "timeseries.csv").read_text() == before


def test_a_restart_without_a_checkpoint_is_refused(shared_tmp_path):
    with pytest.raises(OutputError, match="nothing to restart from: no checkpoint.pkl"):
        hfcoupled.run(leaky_plate(), output_dir=shared_tmp_path / "never_run", quiet=True,
                      restart=True)


@pytest.mark.serial
def test_restart_and_overwrite_together_are_refused(tmp_path, capsys):
    case = tmp_path / "case.toml"
    case.write_text(leaky_plate().to_toml())
    assert cli.main(["run", str(case), "-o", str(tmp_path / "out"), "--restart",
                     "--overwrite"]) == 2
    if MPI.COMM_WORLD.rank == 0:
        assert "cannot be combined with --overwrite" in capsys.readouterr().err


@pytest.mark.serial
def test_a_checkpoint_of_another_format_or_mesh_is_refused(tmp_path):
    path = tmp_path / checkpoint.FILE_NAME
    path.write_bytes(pickle.dumps({"format": checkpoint.FORMAT + 1}))
    with pytest.raises(checkpoint.CheckpointError, match="has format 2"):
        checkpoint.read(path)
    stored = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    index = checkpoint.match_points(stored, stored[::-1] + 1e-12, MPI.COMM_SELF, "d")
    assert index.tolist() == [2, 1, 0]
    with pytest.raises(checkpoint.CheckpointError, match="'d': a node of this case's mesh is "
                                                         "0.001 m from every stored one"):
        checkpoint.match_points(stored, stored + [1e-3, 0.0], MPI.COMM_SELF, "d")
