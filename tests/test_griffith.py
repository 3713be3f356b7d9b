"""Griffith on a coarse mesh: a crack band starts to grow under tension and under pressure.

The coarse version of benchmarks/griffith.py: a/ℓ = 5, h/ℓ = 1/2 (12k dofs). At this ℓ/a the
phase-field onset lies below Griffith's σ_c = sqrt(E' G_c,eff/(π a))/F — the benchmark
measures −15.5 % under remote tension (−8.7 % at a/ℓ = 10, −5.2 % at a/ℓ = 20: the band’s
damage reaches 2ℓ beyond the drawn tips, so the crack acts as one about 2ℓ longer) and −7 %
under crack pressure at a/ℓ = 5 — so the issue's 5 % is checked there, at resolution; here the
onset must lie within 20 % below σ_c, which a wrong load, pressure work or toughness would
leave (a factor 2 in G_c moves σ_c by 41 %), and the crack must have grown from both tips
along its line.
"""

import math

import numpy as np
import pytest

import hfcoupled
from hfcoupled import analytical, config
from hfcoupled.metrics import PointSampler

A, ELL, H = 0.1, 0.02, 0.01          # m: half-length, ℓ, h in the band
E_PRIME = 1e10 / (1 - 0.2**2)
PLAIN = analytical.griffith_critical_stress(E_PRIME, 100.0, A)


def griffith(loading):
    table = {
        "case": {"benchmark": "griffith"},
        "domain": {"width": 1.0, "height": 1.0, "mesh_size": 0.1,
                   "refinements": [{"start": [0.3, 0.5], "end": [0.7, 0.5], "mesh_size": H,
                                    "width": 2 * ELL}]},
        "rock": {"young_modulus": 1e10, "poisson_ratio": 0.2, "biot_coefficient": 0.0,
                 "critical_energy_release_rate": 100.0, "tensile_strength": 5e6},
        "damage": {"model": "local", "length_scale": ELL, "acceleration_depth": 3,
                   "initial_cracks": [{"start": [0.5 - A, 0.5], "end": [0.5 + A, 0.5]}],
                   "max_crack_growth": A / 4,
                   "stop_crack_length": 2 * A + math.pi * ELL / 2 + A},
        "time": {"end": 20.0, "dt": 1.0, "dt_min": 1 / 16},
        "boundary": {"bottom": {"mechanical": "roller"}, "left": {"mechanical": "roller"},
                     "top": {"mechanical": "traction"}},
        "output": {"plots": False},
    }
    if loading == "tension":
        table["boundary"]["top"].update(normal_stress=-0.4 * PLAIN,
                                        normal_stress_rate=-0.05 * PLAIN)
    else:
        table["boundary"]["top"]["mechanical"] = "free"
        table["damage"].update(crack_pressure=0.4 * PLAIN, crack_pressure_rate=0.05 * PLAIN)
    return hfcoupled.run(config.from_dict(table), quiet=True)


@pytest.mark.parametrize("loading", ["tension", "pressure"])
def test_crack_band_grows_near_the_griffith_load(loading):
    result = griffith(loading)
    v = result.summary["verification"]
    assert v["propagated"] is True
    assert result.summary["stopped_at_crack_length"]
    lower, upper = v["onset_load_lower_Pa"], v["onset_load_upper_Pa"]
    assert upper - lower < 0.0035 * PLAIN  # bracketed by the growth cap: 1/16 of a 5 % step
    critical = v["critical_stress_Pa"]
    assert 0.8 * critical < lower < upper < critical
    assert v["relative_error_plain"] == pytest.approx(
        (lower + upper) / 2 / PLAIN - 1, rel=1e-12)
    # grown from both tips along the line: fully damaged a quarter of a beyond them
    sampler = PointSampler(result.problem.domain.mesh,
                           [[0.5 - 1.25 * A, 0.5], [0.5 + 1.25 * A, 0.5], [0.5, 0.5 + 4 * ELL]])
    d = sampler(result.problem.damage)
    assert np.all(d[:2] > 0.9), d
    assert d[2] < 0.01, d  # and not across it
