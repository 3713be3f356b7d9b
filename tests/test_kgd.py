"""The KGD verification, coarse (hfcoupled.verification.KGDVerification and LEFM): the short
version of `make demo`'s case, whose full run benchmarks/kgd.py verifies at its tolerances.

demos/kgd.toml: one wing (the well on the symmetry line x = 0), the seed's 500 cP transition
case (E' = 56 GPa, K_IC = 1.70 MPa m^0.5, Q0 = 2e-7 m²/s total, K_m = 1.42), h = ℓ = 1 cm along
the embedded crack line, here over 20 s instead of the demo's 120 s (13 steps): l grows from
0.06 to 0.11 m, l/ℓ <= 11. Two checks:

* LEFM: the stress intensity of the final computed pressure on a crack of the measured l
  (analytical.crack_stress_intensity) is the band's toughness K_eff = K_IC sqrt(1 + 3h/(8ℓ))
  within 3 %: the crack grows at the right toughness (measured 1.023 K_eff; with
  fracture.tip_load = "faces", the face load ending at Γ_h's tips, 1.24 K_eff over 40 s).
* Against the transition solution at K_eff, over the second half: l, w(0) and p(0) within
  10 % (measured 3.6, 5.6, 1.6 %, 1 rank, the 8 m x 16 m half plane, the aperture at the tips
  taken as 0 in the flow: hfcoupled/lubrication.py; over the demo's 120 s 3.5, 4.0, 0.8 %).
  Before that change 6.7, 7.6, 5.0 %. Not the issue's tolerances: at l/ℓ <= 11 the band's tip
  region is as large as the viscous tip's, where the reference's pressure drops to suction;
  benchmarks/kgd.py measures the demo's case and the same case at ℓ = h = 5 mm at the
  issue's tolerances (docs/validation.md, KGD).
"""

from pathlib import Path

import numpy as np
import pytest

import hfcoupled
from hfcoupled import analytical, config

DEMO = Path(__file__).resolve().parents[1] / "demos" / "kgd.toml"
#: its 20 s of the demo take longer than pytest-timeout's default (pyproject.toml)
pytestmark = pytest.mark.timeout(600)


@pytest.fixture(scope="module")
def transition():
    return hfcoupled.run(config.load(DEMO, ["output.plots=false", "time.end=20"]), quiet=True)


def test_the_kgd_demo_grows_at_the_bands_toughness(transition):
    summary = transition.summary["verification"]
    fracture = transition.fracture
    length = summary["final"]["half_length"]
    along = np.clip([x for x, _ in fracture["vertices"]], 0.0, length)  # the well at x = 0
    k_i = analytical.crack_stress_intensity(along, fracture["fracture_pressure"], length)
    k_eff = 1.70e6 * summary["toughness_factor"]
    assert summary["toughness_factor"] == pytest.approx((1 + 3 / 8) ** 0.5, rel=1e-12)
    assert k_i == pytest.approx(k_eff, rel=0.03)


def test_the_kgd_demo_follows_the_transition_solution(transition):
    summary = transition.summary["verification"]
    assert summary["regime"] == "toughness-viscosity transition"
    assert summary["dimensionless_toughness_K_m"] == pytest.approx(1.424, abs=1e-3)
    assert summary["total_rate_m2_per_s"] == pytest.approx(2e-7, rel=1e-12)  # 2 × the wing's
    errors = summary["max_relative_errors"]
    assert max(errors.values()) < 0.10, errors       # l, w(0), p(0): coarse (docstring)
    assert summary["final"]["half_length"] > 0.09  # it grew: from 0.06 m (the cored crack)


def test_the_kgd_demo_conserves_the_fluid_and_grows_steadily(transition):
    ts = transition.timeseries
    assert np.abs(ts.column("mass_balance_error")).max() < 1e-3   # issue #4: every step
    length = ts.column("half_length")
    assert np.all(np.diff(length) >= -0.01 * length[1:])          # l(t) does not shrink
    assert np.array_equal(ts.column("cutbacks"), np.zeros(len(length)))


@pytest.fixture(scope="module")
def toughness_dominated():
    return hfcoupled.run(config.load(DEMO, ["output.plots=false", "time.end=20",
                                            "fluid.viscosity=6e-5"]), quiet=True)


def test_a_water_kgd_crack_follows_the_toughness_vertex(toughness_dominated):
    """The demo's case with water (0.06 cP: K_m = 13.6, the K vertex's side) over 20 s, no
    leak-off into the matrix (demos/kgd.toml: leakoff.model = "none"; with the default coupled
    leak-off water lost 5.5 % of its fluid into this rock by 30 s and the crack ran short).
    It grows at the band's toughness (LEFM of its final pressure, 3 %; measured 0.991 K_eff);
    over the second half l and w(0) stay within 10 % of the solution at K_eff (measured 6.9
    and 6.4 %, 1 rank: coarse, l/ℓ <= 13, not the issue's 3 and 5 % of the whole run), p(0) on
    average within 5 % (measured −3.7 %, at most 6.9 % off): the crack advances in bursts,
    and while its tip sticks the pressure builds up. benchmarks/kgd.py measures the whole
    120 s run at the issue's tolerances."""
    run = toughness_dominated
    summary = run.summary["verification"]
    assert summary["regime"].startswith("toughness-dominated")
    assert summary["dimensionless_toughness_K_m"] == pytest.approx(13.61, abs=0.01)
    errors = summary["max_relative_errors"]
    assert errors["half_length"] < 0.10 and errors["inlet_opening"] < 0.10, errors
    ts = run.timeseries
    time = ts.column("time")
    late = time >= 0.5 * time[-1]
    pressure = ts.column("well_pressure_0")[late] / ts.column("inlet_net_pressure_reference")[late]
    assert abs(np.mean(pressure) - 1) < 0.05
    length = summary["final"]["half_length"]
    along = np.clip([x for x, _ in run.fracture["vertices"]], 0.0, length)
    k_i = analytical.crack_stress_intensity(along, run.fracture["fracture_pressure"], length)
    assert k_i == pytest.approx(1.70e6 * summary["toughness_factor"], rel=0.03)
    assert np.abs(ts.column("mass_balance_error")).max() < 1e-3
    assert ts.column("leaked_volume")[-1] == 0.0
    assert length > 0.11  # it grew: from 0.06 m


LEAKOFF = DEMO.with_name("kgd_leakoff.toml")


def test_a_carter_crack_reaches_breakdown_and_grows():
    """demos/kgd_leakoff.toml over its first 1.6 s: the initial crack, losing most of its
    fluid to Carter's leak-off, is pressurised to breakdown and starts to grow. Before the
    leak was limited by the volume a vertex holds (hfcoupled/lubrication.py), the first
    vertex Γ_h reached lost more than it held and every step failed: Δt fell to 1e-3 s and
    the run stood at t = 0.017 s after 15 min (measured by hand, 1 rank, also with
    μ = 1e-3 Pa s). Now the run reaches its end with Γ_h grown from 0.0627 m to 0.0647 m
    (2 ranks): the bound below is half that. (Γ_h reached 0.0713 m here while its front could
    only advance within a step, into damage that then fell back below d_c: coupling's
    HydraulicFracture._front.) The full 60 s run is benchmarks/kgd_leakoff.py's."""
    run = hfcoupled.run(config.load(LEAKOFF, ["output.plots=false", "time.end=1.6"]),
                        quiet=True)
    ts = run.timeseries
    assert ts.column("time")[-1] == pytest.approx(1.6, rel=1e-9)
    assert np.abs(ts.column("mass_balance_error")).max() < 1e-3   # issue #4: every step
    length = ts.column("fracture_length")
    assert length[-1] > length[0] + 0.001                          # past breakdown
    leaked, injected = ts.column("leaked_volume"), ts.column("injected_volume")
    assert leaked[-1] > 0.8 * injected[-1]                          # leak-off dominated


def test_one_pass_staggering_converges_to_the_iterated(transition):
    """damage.staggering = "one_pass" over the module's 20 s with Δt <= 0.5 s (the iterated
    run takes up to 2 s): one damage solve per step, the fluid conserved, the crack growing at
    the band's toughness (the LEFM check of the iterated run, which measures 1.023 K_eff;
    one_pass 1.023) and ending within 1.5 % of the iterated run's l (measured 0.7 %, 1 rank;
    with the iterated run's own steps one_pass lags: 4.2 % short, 1.155 K_eff, the splitting
    error of first order in Δt, coupling._one_pass)."""
    run = hfcoupled.run(config.load(DEMO, ["output.plots=false", "time.end=20",
                                           "damage.staggering=one_pass", "time.dt_max=0.5"]),
                        quiet=True)
    ts, summary = run.timeseries, run.summary["verification"]
    assert set(ts.column("staggered_iterations")[1:]) == {1}
    assert len(ts.column("time")) > 40  # 0.5 s steps
    assert np.abs(ts.column("mass_balance_error")).max() < 1e-3
    length = summary["final"]["half_length"]
    along = np.clip([x for x, _ in run.fracture["vertices"]], 0.0, length)
    k_i = analytical.crack_stress_intensity(along, run.fracture["fracture_pressure"], length)
    assert k_i == pytest.approx(1.70e6 * summary["toughness_factor"], rel=0.03)
    iterated = transition.summary["verification"]["final"]["half_length"]
    assert length == pytest.approx(iterated, rel=0.015)


M_VERTEX = Path(__file__).resolve().parents[1] / "benchmarks" / "cases" / "kgd_m_vertex.toml"


def test_a_viscous_crack_in_a_weak_band_approaches_the_m_vertex():
    """benchmarks/cases/kgd_m_vertex.toml coarse: ℓ = h = 4 cm (l/ℓ = 50 to 60), 30 s of its
    100, Δt <= 2 s; K_m = 0.42, 500 cP, the crack in a weak band on its line,
    damage.staggering = "one_pass" (benchmarks/kgd_viscosity.py runs the case at h = ℓ = 1 cm
    at the issue's tolerances). Its initial crack is 50 % longer than the M vertex at its
    fluid volume, and the run approaches the vertex: at t = 30 s l, w(0) and p(0) are within
    10 % of it (measured 8.7, 6.1, 4.6 %, 1 rank; 7.5, 6.4, 5.2 % at ℓ = h = 3 cm) and l's
    error has fallen over the second half (from 15.4 %); the crack stays on its line (Γ_h's
    length is l at every step: no branch, which without the band grew from its tip under
    the suction, docs/validation.md); the fluid is conserved."""
    run = hfcoupled.run(config.load(M_VERTEX, [
        "damage.length_scale=0.04", "time.end=30", "time.dt_max=2", "output.plots=false",
        "domain.refinements=[{start = [0.0, 64.0], end = [4.2, 64.0], mesh_size = 0.04, "
        "width = 0.12, embed = true}]"]), quiet=True)
    ts, summary = run.timeseries, run.summary["verification"]
    assert summary["regime"] == "M vertex"
    assert summary["dimensionless_toughness_K_m"] == pytest.approx(0.418, abs=1e-3)
    final, reference = summary["final"], summary["final_reference"]
    for key in ("half_length", "inlet_opening", "inlet_net_pressure"):
        assert final[key] == pytest.approx(reference[key], rel=0.10), key
    t = np.asarray(ts.column("time"))
    error = np.asarray(ts.column("half_length")) / np.asarray(
        ts.column("half_length_reference")) - 1
    late = t >= 0.5 * t[-1]
    assert error[late][-1] < error[late][0]
    assert np.allclose(ts.column("fracture_length"), ts.column("half_length"), rtol=0.01)
    assert np.abs(ts.column("mass_balance_error")).max() < 1e-3


def test_split_active_set_follows_the_plain_newton(transition):
    """solver.split_active_set over the demo's first 8 s: its Newton solves with the split's
    cell states frozen reach the plain Newton's (the module's run) l(t) and p_well(t) within
    1 % at the steps both take (measured 0.09 % and 0.08 %, 1 rank: the difference is the
    cell or two held open at some steps, split_frozen_cells) and conserve the fluid as well."""
    frozen = hfcoupled.run(config.load(DEMO, [
        "output.plots=false", "time.end=8", "solver.split_active_set=true"]), quiet=True)
    plain, frozen = transition.timeseries, frozen.timeseries
    shared = np.isin(plain.column("time"), frozen.column("time"))  # before the landing on 8 s
    assert shared.sum() >= 6
    mine = np.isin(frozen.column("time"), plain.column("time"))
    for name in ("fracture_length", "well_pressure_0"):
        assert np.allclose(np.asarray(frozen.column(name))[mine],
                           np.asarray(plain.column(name))[shared], rtol=0.01, atol=0), name
    assert np.abs(frozen.column("mass_balance_error")).max() < 1e-3
    assert max(frozen.column("split_frozen_cells")) <= 5


def test_a_growing_fracture_restarts_as_it_was(transition, shared_tmp_path, monkeypatch):
    """The demo's case over 10 s killed at the start of its step 5, with checkpoints every 3
    steps (the last at step 3; step 4 was recorded past it), then restarted: Γ_h grows from
    0.063 to 0.075 m after the restart, rebuilt as the damage advances, and l(t), p_well(t),
    w(0, t) are the module's uninterrupted run's at the steps both take (those before the
    steps that land on 10 s), to round-off: the same computation (tests/test_checkpoint.py
    for the rest of the restart)."""
    from test_checkpoint import run_killed

    case = config.load(DEMO, ["output.plots=false", "time.end=10",
                              "output.checkpoint_every=3"])
    run_killed(case, shared_tmp_path / "kgd", monkeypatch, after=4.0)
    restarted = hfcoupled.run(case, output_dir=shared_tmp_path / "kgd", quiet=True,
                              restart=True).timeseries
    plain = transition.timeseries
    shared = np.isin(plain.column("time"), restarted.column("time"))
    mine = np.isin(restarted.column("time"), plain.column("time"))
    assert shared.sum() >= 6 and mine[:7].all()
    length = restarted.column("fracture_length")
    assert length[-1] > length[3] + 0.01 and restarted.column("lubrication_vertices")[-1] > \
        restarted.column("lubrication_vertices")[3]
    for name in ("fracture_length", "well_pressure_0", "well_aperture_0", "crack_length"):
        assert np.allclose(np.asarray(restarted.column(name))[mine],
                           np.asarray(plain.column(name))[shared], rtol=1e-9, atol=0), name
