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
from pathlib import Path

import numpy as np
import pytest
from mpi4py import MPI

import hfcoupled
from hfcoupled import checkpoint, cli, config
from hfcoupled.io import OutputError, read_table
from hfcoupled.poroelasticity import Poroelasticity
from test_hydraulic import plate
from test_poroelasticity import DEMOS, TERZAGHI_COARSE

END = 3e-3  # s: three steps of 1 ms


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
    scheduler) at the start of the first step after ``after`` s."""
    step = Poroelasticity.step

    def killed(self, dt):
        if self.time > after:
            raise KeyboardInterrupt("killed")
        return step(self, dt)

    with monkeypatch.context() as patch:
        patch.setattr(Poroelasticity, "step", killed)
        with pytest.raises(KeyboardInterrupt):
            hfcoupled.run(case, output_dir=output_dir, quiet=True)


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
    assert carried_on.summary["restarts"] == 1 and carried_on.summary["steps"] == 3
    assert carried_on.summary["fracture"]["leaked_volume_m2"] > 0  # the leak-off is on
    final = carried_on.output_dir
    assert len(read_table(final / "timeseries.csv")["step"]) == 4
    assert (final / "fields" / "displacement.bp").is_dir()          # t = 0 .. 1 ms
    assert (final / "fields" / "displacement.restart1.bp").is_dir()  # 1 ms .. END
    index = json.loads((final / "fracture" / "index.json").read_text())["outputs"]
    assert [entry["time_s"] for entry in index] == pytest.approx([0.0, 1e-3, END])
    assert (final / checkpoint.FILE_NAME).is_file()


def test_an_interrupted_run_restarts_from_its_last_checkpoint(base, uninterrupted,
                                                               monkeypatch):
    """Killed at the start of step 3 (checkpoints every 2 steps: the last at step 2; fields
    only at t = 0 and the end), the run leaves its staging directory; the restart does step 3
    and finishes it."""
    case = leaky_plate(output__checkpoint_every=2)
    run_killed(case, base / "interrupted", monkeypatch, after=1.5e-3)
    staging = base / ".interrupted.partial"
    assert not (base / "interrupted").exists() and (staging / "error.txt").is_file()
    assert len(read_table(staging / "timeseries.csv")["step"]) == 3  # steps 0-2 recorded
    result = hfcoupled.run(case, output_dir=base / "interrupted", quiet=True, restart=True)
    assert_same_series(result, uninterrupted, 1e-10)
    assert not staging.exists() and not (result.output_dir / "error.txt").exists()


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


def test_a_softening_bar_restarted_past_its_peak_continues_alike(shared_tmp_path,
                                                                   monkeypatch):
    """test_damage's bar in tension with solver.split_active_set: the damage and the split's
    cell states carried over; killed past the peak, while it softens."""
    from test_damage import E, GC, HEIGHT, NU, T, WIDTH, critical_displacement

    rate = 1.3e-4
    end = 1.2 * critical_displacement() / rate
    case = config.from_dict({
        "domain": {"width": WIDTH, "height": HEIGHT, "mesh_size": 0.004, "structured": True},
        "rock": {"young_modulus": E, "poisson_ratio": NU, "biot_coefficient": 0.0,
                 "tensile_strength": T, "critical_energy_release_rate": GC},
        "damage": {"model": "local"}, "solver": {"split_active_set": True},
        "time": {"end": end, "dt": end / 30},
        "boundary": {"left": {"mechanical": "roller"}, "bottom": {"mechanical": "roller"},
                     "right": {"mechanical": "displacement", "displacement_rate": rate}},
        "output": {"plots": False, "checkpoint_every": 1}})
    reference = hfcoupled.run(case, quiet=True)
    force = reference.timeseries.column("force_right")
    peak = int(np.argmax(np.abs(force)))
    assert peak < 27 and reference.timeseries.column("damage_max")[28] > 0.1  # softening
    run_killed(case, shared_tmp_path / "bar", monkeypatch, after=28.5 * end / 30)
    result = hfcoupled.run(case, output_dir=shared_tmp_path / "bar", quiet=True,
                           restart=True)
    # (not the Newton iterations: past the peak their count is at the mercy of round-off on
    # 2 ranks: two uninterrupted runs of this case took 2, 2, 3 and 2, 3, 4 at steps 28-30)
    for name in ("force_right", "damage_max", "dissipated_energy"):
        a, b = result.timeseries.column(name), reference.timeseries.column(name)
        assert np.allclose(a, b, rtol=1e-10, atol=1e-10 * np.abs(b).max()), name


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
