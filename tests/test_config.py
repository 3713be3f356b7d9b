"""Tests of the case schema (hfcoupled.config): defaults, validation messages, overrides, TOML.

Pure Python: no MPI collectives, no dolfinx, only per-rank temporary files. Every test is
marked ``serial`` (``make test`` also runs them on one rank).
"""

import copy
import math
import re
import tomllib
from pathlib import Path

import pytest

from hfcoupled import config
from hfcoupled.config import (SCHEMA, SIDES, CaseError, from_dict, griffith_crack, load,
                              parse_overrides)

pytestmark = pytest.mark.serial

ROOT = Path(__file__).resolve().parents[1]
DEMOS = ROOT / "demos"

# The smallest valid case: every key but one at its default (some side must hold the body).
MINIMAL = {"boundary": {"bottom": {"mechanical": "fixed"}}}


def merged(*tables: dict) -> dict:
    """Deep merge of nested tables, later ones winning."""
    out: dict = {}
    for table in tables:
        for name, value in table.items():
            if isinstance(value, dict) and isinstance(out.get(name), dict):
                out[name] = merged(out[name], value)
            else:
                out[name] = copy.deepcopy(value)
    return out


def error_of(table: dict) -> str:
    with pytest.raises(CaseError) as info:
        from_dict(table)
    return str(info.value)


def terzaghi_table() -> dict:
    return tomllib.loads((DEMOS / "terzaghi.toml").read_text())


# ---------------------------------------------------------------------------
# defaults
# ---------------------------------------------------------------------------


def test_defaults_resolve_every_key_in_schema_order():
    case = from_dict(MINIMAL)
    assert list(case.values) == list(SCHEMA)
    assert case.explicit == {"boundary.bottom.mechanical"}
    for name, key in SCHEMA.items():
        if key.derived is None and name != "boundary.bottom.mechanical":
            assert case[name] == key.default, name
    assert case["boundary.bottom.mechanical"] == "fixed"
    # typed access by attribute as well as by dotted name
    assert case.rock.young_modulus == 30e9
    assert case.boundary.bottom.mechanical == "fixed"
    assert case.boundary.top.mechanical == "free"


def test_derived_defaults_follow_the_keys_they_depend_on():
    plain = from_dict(MINIMAL)
    assert plain["domain.mesh_size"] == pytest.approx(1.0 / 20)
    assert plain["time.dt"] == pytest.approx(1.0 / 100)
    assert plain["time.dt_max"] == 1.0
    assert all(plain[f"boundary.{s}.pressure"] == 0.0 for s in SIDES)

    case = from_dict(merged(MINIMAL, {"domain": {"width": 2.0, "height": 0.5},
                                      "time": {"end": 50.0},
                                      "insitu": {"pore_pressure": 1.0e6}}))
    assert case["domain.mesh_size"] == pytest.approx(0.5 / 20)
    assert case["time.dt"] == pytest.approx(0.5)
    assert case["time.dt_max"] == 50.0
    assert all(case[f"boundary.{s}.pressure"] == 1.0e6 for s in SIDES)
    # derived keys are defaults: not explicit, shown as such by describe()
    assert not {"domain.mesh_size", "time.dt", "time.dt_max"} & case.explicit
    line = next(l for l in case.describe().splitlines() if l.startswith("time.dt "))
    assert line.endswith("(default)") and "0.5 s" in line


def test_explicit_values_win_over_derived_defaults():
    case = from_dict(merged(MINIMAL, {"time": {"end": 50.0, "dt": 2.0, "dt_max": 10.0},
                                      "domain": {"mesh_size": 0.1},
                                      "insitu": {"pore_pressure": 1.0e6},
                                      "boundary": {"top": {"pressure": 2.0e6}}}))
    assert (case["time.dt"], case["time.dt_max"], case["domain.mesh_size"]) == (2.0, 10.0, 0.1)
    assert case["boundary.top.pressure"] == 2.0e6
    assert case["boundary.left.pressure"] == 1.0e6
    assert {"time.dt", "time.dt_max", "domain.mesh_size", "boundary.top.pressure"} <= \
        case.explicit


def test_integers_are_accepted_for_float_keys_and_converted():
    case = from_dict(merged(MINIMAL, {"rock": {"young_modulus": 10}}))
    assert case["rock.young_modulus"] == 10.0 and isinstance(case["rock.young_modulus"], float)


def test_all_free_sides_are_rejected_even_though_every_key_is_defaulted():
    message = error_of({})
    assert "boundary.*.mechanical" in message
    assert "fixed, roller, rigid_plate or displacement" in message


def test_every_default_satisfies_its_own_key():
    for name, key in SCHEMA.items():
        assert key.doc and key.unit and key.allowed, name
        if key.derived is None:
            assert key.validate(copy.deepcopy(key.default)) == key.default, name
        for choice in key.choices:  # the allowed text lists every choice
            assert choice in key.allowed, name


def test_demo_cases_are_valid():
    terzaghi = load(DEMOS / "terzaghi.toml")
    mandel = load(DEMOS / "mandel.toml")
    assert terzaghi["case.benchmark"] == "terzaghi" and terzaghi.source == DEMOS / "terzaghi.toml"
    assert mandel["boundary.top.mechanical"] == "rigid_plate"
    assert terzaghi["output.profiles"][0]["points"] == 81


# ---------------------------------------------------------------------------
# one key at a time: key, offending value and what is allowed in the message
# ---------------------------------------------------------------------------

BAD_VALUES = [
    # (patch, fragments the message must contain)
    ({"rock": {"poisson_ratio": 0.5}}, ["rock.poisson_ratio = 0.5 ", "-1 < value < 0.5"]),
    ({"rock": {"poisson_ratio": 0.6}}, ["rock.poisson_ratio = 0.6 ", "-1 < value < 0.5"]),
    ({"rock": {"poisson_ratio": -1.0}}, ["rock.poisson_ratio = -1.0 ", "-1 < value < 0.5"]),
    ({"rock": {"permeability": -1e-15}}, ["rock.permeability = -1e-15 m^2", ">= 0"]),
    ({"rock": {"biot_coefficient": 1.2}}, ["rock.biot_coefficient = 1.2", "0 <= value <= 1"]),
    ({"rock": {"porosity": 1.0}}, ["rock.porosity = 1.0", "0 <= value < 1"]),
    ({"rock": {"young_modulus": 0.0}}, ["rock.young_modulus = 0.0 Pa", "> 0"]),
    ({"time": {"end": 0}}, ["time.end = 0.0 s", "> 0"]),
    ({"time": {"end": -1}}, ["time.end = -1.0 s", "> 0"]),
    ({"time": {"dt": 0.0}}, ["time.dt = 0.0 s", "0 < value <= time.end"]),
    ({"time": {"dt_growth": 3.0}}, ["time.dt_growth = 3.0", "1 <= value <= 2"]),
    ({"fluid": {"viscosity": -1e-3}}, ["fluid.viscosity = -0.001 Pa s", "> 0"]),
    ({"insitu": {"pore_pressure": -1.0}}, ["insitu.pore_pressure = -1.0 Pa", ">= 0"]),
    ({"boundary": {"top": {"pressure": -5.0}}}, ["boundary.top.pressure = -5.0 Pa", ">= 0"]),
    ({"solver": {"rtol": 1.0}}, ["solver.rtol = 1.0", "0 < value < 1"]),
    ({"solver": {"max_iterations": 0}}, ["solver.max_iterations = 0", ">= 1"]),
    ({"solver": {"newton_max_iterations": 0}}, ["solver.newton_max_iterations = 0", ">= 1"]),
    ({"damage": {"relaxation": 0.0}}, ["damage.relaxation = 0.0", "0 < value <= 1"]),
    ({"damage": {"relaxation": 1.5}}, ["damage.relaxation = 1.5", "0 < value <= 1"]),
    ({"output": {"fields_every": -1}}, ["output.fields_every = -1", ">= 0"]),
    # wrong types
    ({"rock": {"young_modulus": "hard"}}, ["rock.young_modulus = 'hard'", "must be a number",
                                           "> 0"]),
    ({"rock": {"young_modulus": True}}, ["rock.young_modulus = True", "must be a number",
                                         "> 0"]),
    ({"rock": {"young_modulus": [1.0]}}, ["rock.young_modulus = [1.0]", "must be a number"]),
    ({"rock": {"young_modulus": {"value": 1.0}}}, ["rock.young_modulus = {'value': 1.0}",
                                                  "must be a number"]),
    ({"rock": {"young_modulus": math.inf}}, ["rock.young_modulus = inf", "finite"]),
    ({"rock": {"young_modulus": math.nan}}, ["rock.young_modulus = nan", "finite"]),
    ({"solver": {"max_iterations": 1.5}}, ["solver.max_iterations = 1.5", "must be an integer",
                                           ">= 1"]),
    ({"solver": {"max_iterations": True}}, ["solver.max_iterations = True", "integer"]),
    ({"domain": {"structured": "yes"}}, ["domain.structured = 'yes'", "true or false"]),
    ({"domain": {"structured": 1}}, ["domain.structured = 1", "true or false"]),
    ({"case": {"name": 5}}, ["case.name = 5", "must be a string"]),
    ({"output": {"times": 10.0}}, ["output.times = 10.0 s", "array of times in (0, time.end]"]),
    ({"output": {"times": [0.0]}}, ["output.times = [0.0] s", "(0, time.end]"]),
    ({"output": {"times": [0.5, "end"]}}, ["output.times = [0.5, 'end'] s", "(0, time.end]"]),
    ({"output": {"times": [True]}}, ["output.times = [True]", "(0, time.end]"]),
    ({"output": {"profiles": {"name": "a"}}}, ["output.profiles = {'name': 'a'}",
                                               "array of tables {name, start, end, points}"]),
    # bad choices
    ({"time": {"scheme": "crank_nicolson"}}, ["time.scheme = 'crank_nicolson'",
                                              "backward_euler, bdf2"]),
    ({"solver": {"linear": "gmres"}}, ["solver.linear = 'gmres'", "mumps, fieldsplit"]),
    ({"solver": {"fracture_linear": "gamg"}}, ["solver.fracture_linear = 'gamg'",
                                                "mumps, fieldsplit"]),
    ({"case": {"benchmark": "lame"}}, ["case.benchmark = 'lame'", "none, terzaghi, mandel"]),
    ({"insitu": {"s_hmax_direction": "z"}}, ["insitu.s_hmax_direction = 'z'", "x, y"]),
    ({"boundary": {"left": {"mechanical": "glued"}}},
     ["boundary.left.mechanical = 'glued'", "free, roller, fixed, traction, rigid_plate"]),
    ({"boundary": {"left": {"hydraulic": "open"}}},
     ["boundary.left.hydraulic = 'open'", "no_flow, drained"]),
]


@pytest.mark.parametrize("patch, fragments", BAD_VALUES,
                         ids=[re.sub(r"\W+", "_", repr(p))[:60] for p, _ in BAD_VALUES])
def test_bad_value_message_names_key_value_and_allowed(patch, fragments):
    message = error_of(merged(MINIMAL, patch))
    assert message.startswith("invalid case:\n")
    for fragment in fragments:
        assert fragment in message
    assert "is not allowed" in message


def test_every_error_is_reported_in_one_message():
    message = error_of(merged(MINIMAL, {"rock": {"poisson_ratio": 0.6, "permeability": -1.0},
                                        "time": {"scheme": "cn"}, "rock_typo": {"x": 1}}))
    lines = message.splitlines()
    assert lines[0] == "invalid case:"
    assert len(lines) == 5
    assert any(l.startswith("rock.poisson_ratio = 0.6") for l in lines)
    assert any(l.startswith("rock.permeability = -1.0") for l in lines)
    assert any(l.startswith("time.scheme = 'cn'") for l in lines)
    assert any(l.startswith("rock_typo.x is not a known key") for l in lines)


def test_message_names_the_case_file(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[boundary.bottom]\nmechanical = "fixed"\n[rock]\npoisson_ratio = 0.5\n')
    with pytest.raises(CaseError, match=r"^invalid case .*bad\.toml:\nrock\.poisson_ratio = 0\.5"):
        load(path)


# ---------------------------------------------------------------------------
# unknown keys and sections
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("table, fragments", [
    ({"rock": {"youngs_modulus": 1e9}},
     ["rock.youngs_modulus is not a known key", "did you mean rock.young_modulus?"]),
    ({"time": {"dt_mx": 1.0}}, ["time.dt_mx is not a known key", "did you mean time.dt_max?"]),
    ({"boundary": {"top": {"mechanic": "fixed"}}},
     ["boundary.top.mechanic is not a known key", "did you mean boundary.top.mechanical?"]),
    ({"reservoir": {"length": 1.0}},
     ["reservoir.length is not a known key",
      "known sections: boundary, case, damage, domain, fluid, fracture, heterogeneity, "
      "insitu, leakoff, natural_fractures, output, rock, solver, time, wells"]),
    ({"verbose": True}, ["verbose is not a known key", "known sections:"]),
    ({"rock": 5}, ["rock = 5 is not allowed", "[rock] is a table of keys"]),
    ({"boundary": {"top": "fixed"}},
     ["boundary.top = 'fixed' is not allowed", "[boundary.top] is a table of keys"]),
])
def test_unknown_keys_are_named_with_a_suggestion(table, fragments):
    message = error_of(merged(MINIMAL, table))
    for fragment in fragments:
        assert fragment in message


# ---------------------------------------------------------------------------
# checks across keys
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("patch, fragments", [
    ({"insitu": {"s_hmin": 2.0e6, "s_hmax": 1.0e6}},
     ["insitu.s_hmin = 2000000.0 Pa is not allowed", "<= insitu.s_hmax = 1000000.0 Pa"]),
    ({"time": {"end": 1.0, "dt": 2.0}},
     ["time.dt = 2.0 s is not allowed", "<= time.end = 1.0 s"]),
    ({"time": {"end": 10.0}, "output": {"times": [5.0, 20.0]}},
     ["output.times contains 20.0 s", "(0, time.end = 10.0 s]"]),
    ({"domain": {"width": 1.0, "height": 0.5, "mesh_size": 0.6}},
     ["domain.mesh_size = 0.6 m is not allowed", "<= min(domain.width, domain.height)"]),
    ({"boundary": {"top": {"mechanical": "rigid_plate"}, "left": {"mechanical": "rigid_plate"}}},
     ["at most one rigid_plate", "left, top"]),
])
def test_cross_key_checks(patch, fragments):
    message = error_of(merged(MINIMAL, patch))
    for fragment in fragments:
        assert fragment in message


def test_times_at_the_end_are_allowed():
    case = from_dict(merged(MINIMAL, {"time": {"end": 10.0, "dt": 10.0},
                                      "output": {"times": [5, 10.0]}}))
    assert case["output.times"] == [5, 10.0]


GOOD_PROFILE = {"name": "mid", "start": [0.0, 0.5], "end": [1.0, 0.5], "points": 11}


@pytest.mark.parametrize("profile, fragments", [
    (5, ["output.profiles[0] = 5 is not allowed", "must be a table"]),
    ({**GOOD_PROFILE, "npoints": 3},
     ["output.profiles[0].npoints is not a known key", "name, start, end, points"]),
    ({**GOOD_PROFILE, "name": "mid line"},
     ["output.profiles[0].name = 'mid line' is not allowed", "letters, digits and underscores"]),
    ({k: v for k, v in GOOD_PROFILE.items() if k != "name"},
     ["output.profiles[0].name = None is not allowed"]),
    ({k: v for k, v in GOOD_PROFILE.items() if k != "end"},
     ["output.profiles[0].end = None m is not allowed", "must be [x, y]"]),
    ({**GOOD_PROFILE, "start": [0.0]}, ["output.profiles[0].start = [0.0] m", "[x, y]"]),
    ({**GOOD_PROFILE, "start": [0.0, "a"]}, ["output.profiles[0].start = [0.0, 'a'] m"]),
    ({**GOOD_PROFILE, "points": 1},
     ["output.profiles[0].points = 1 is not allowed", "integer >= 2"]),
    ({**GOOD_PROFILE, "points": 10.0}, ["output.profiles[0].points = 10.0", "integer >= 2"]),
    ({**GOOD_PROFILE, "end": [2.0, 0.5]},
     ["output.profiles[0].end = [2.0, 0.5] m is not allowed", "[0, 1.0] x [0, 1.0] m"]),
    ({**GOOD_PROFILE, "start": [0.5, -0.1]}, ["output.profiles[0].start = [0.5, -0.1] m",
                                             "must lie in the domain"]),
])
def test_bad_profile_tables(profile, fragments):
    # the bad table second: the message must point at it, not at the good first one
    message = error_of(merged(MINIMAL, {"output": {"profiles": [GOOD_PROFILE, profile]}}))
    for fragment in fragments:
        assert fragment.replace("profiles[0]", "profiles[1]") in message
    assert "output.profiles[0]" not in message


def test_good_profile_gets_its_default_point_count():
    profile = {k: v for k, v in GOOD_PROFILE.items() if k != "points"}
    case = from_dict(merged(MINIMAL, {"output": {"profiles": [profile]}}))
    assert case["output.profiles"] == [{**profile, "points": 101}]
    assert "points" not in profile  # the input table is not modified


@pytest.mark.parametrize("patch, fragments", [
    ({"boundary": {"top": {"mechanical": "fixed"}}},
     ["boundary.top.mechanical = 'fixed' is not allowed with case.benchmark = 'terzaghi'",
      "needs 'traction'"]),
    ({"boundary": {"top": {"hydraulic": "no_flow"}}},
     ["boundary.top.hydraulic = 'no_flow' is not allowed with case.benchmark = 'terzaghi'",
      "needs 'drained'"]),
    ({"boundary": {"left": {"hydraulic": "drained"}}},
     ["boundary.left.hydraulic = 'drained'", "needs 'no_flow'"]),
    ({"boundary": {"top": {"shear_stress": 1.0e3}}},
     ["boundary.top.shear_stress = 1000.0", "needs 0.0"]),
    ({"insitu": {"s_hmax": 2.0e6, "s_hmin": 1.0e6}},
     ["insitu.s_hmax", "needs an isotropic in-situ stress"]),
    ({"insitu": {"pore_pressure": 1.0e5}, "boundary": {"top": {"pressure": 0.0}}},
     ["boundary.top.pressure = 0.0 Pa is not allowed with case.benchmark = 'terzaghi'",
      "must equal insitu.pore_pressure"]),
])
def test_terzaghi_benchmark_preconditions(patch, fragments):
    message = error_of(merged(terzaghi_table(), patch))
    for fragment in fragments:
        assert fragment in message


def test_mandel_benchmark_preconditions():
    table = tomllib.loads((DEMOS / "mandel.toml").read_text())
    message = error_of(merged(table, {"boundary": {"right": {"hydraulic": "no_flow"},
                                                   "top": {"mechanical": "traction"}}}))
    assert "boundary.top.mechanical = 'traction' is not allowed with case.benchmark = " \
        "'mandel': the analytical solution needs 'rigid_plate'" in message
    assert "boundary.right.hydraulic = 'no_flow'" in message and "needs 'drained'" in message
    # the same boundaries are fine without the benchmark
    from_dict(merged(table, {"case": {"benchmark": "none"}}))


# ---------------------------------------------------------------------------
# load
# ---------------------------------------------------------------------------


def test_load_missing_file(tmp_path):
    with pytest.raises(CaseError, match=r"cannot read case file .*nothere\.toml: No such file"):
        load(tmp_path / "nothere.toml")


def test_load_directory(tmp_path):
    with pytest.raises(CaseError, match=r"cannot read case file .*: Is a directory"):
        load(tmp_path)


def test_load_invalid_toml(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[rock]\nyoung_modulus = 1e9\npoisson_ratio 0.2\n")
    with pytest.raises(CaseError, match=r"case file .*broken\.toml is not valid TOML: .*line 3"):
        load(path)


def test_load_applies_overrides_over_the_file():
    case = load(DEMOS / "terzaghi.toml", ["time.dt=2.5", "case.name=short run",
                                          "rock.permeability=2e-13"])
    assert case["time.dt"] == 2.5
    assert case["case.name"] == "short run"
    assert case["rock.permeability"] == 2e-13
    assert {"time.dt", "case.name", "rock.permeability"} <= case.explicit
    assert case["domain.height"] == 10.0  # the rest from the file


def test_load_validates_overrides_like_file_values():
    with pytest.raises(CaseError, match=r"rock\.poisson_ratio = 0\.5 is not allowed.*"
                                        r"-1 < value < 0\.5"):
        load(DEMOS / "terzaghi.toml", ["rock.poisson_ratio=0.5"])
    with pytest.raises(CaseError, match=r"time\.dt = 20000\.0 s is not allowed: must be <= "
                                        r"time\.end = 10000\.0 s"):
        load(DEMOS / "terzaghi.toml", ["time.dt=2e4"])


def test_override_into_a_value_that_is_not_a_table(tmp_path):
    path = tmp_path / "case.toml"
    path.write_text('rock = 5\n[boundary.bottom]\nmechanical = "fixed"\n')
    with pytest.raises(CaseError, match=r"--set rock\.young_modulus: rock is not a table"):
        load(path, ["rock.young_modulus=1e9"])


# ---------------------------------------------------------------------------
# parse_overrides (--set KEY=VALUE)
# ---------------------------------------------------------------------------


def test_parse_overrides_values():
    parsed = parse_overrides([
        "rock.young_modulus=1e9", "time.end = 100", "solver.max_iterations=20",
        "domain.structured=true", "time.scheme=backward_euler", 'case.name="two words"',
        "case.name=2024", "output.times=[1, 2.5]",
        'output.profiles=[{name = "a", start = [0, 0], end = [1, 1]}]',
        "rock.permeability=1e-17  # comment",
    ])
    assert parsed == {
        "rock.young_modulus": 1e9, "time.end": 100, "solver.max_iterations": 20,
        "domain.structured": True, "time.scheme": "backward_euler",
        "case.name": "2024",  # the later one wins; a bare number is a string for string keys
        "output.times": [1, 2.5],
        "output.profiles": [{"name": "a", "start": [0, 0], "end": [1, 1]}],
        "rock.permeability": 1e-17,
    }
    assert parse_overrides(['case.name="two words"']) == {"case.name": "two words"}
    assert parse_overrides(["case.name=two words"]) == {"case.name": "two words"}
    assert parse_overrides([]) == {}


@pytest.mark.parametrize("item", ["rock.young_modulus", "rock.young_modulus=",
                                  "rock.young_modulus= ", "=1e9", " = 1e9", ""])
def test_parse_overrides_malformed(item):
    with pytest.raises(CaseError) as info:
        parse_overrides([item])
    message = str(info.value)
    assert f"--set {item!r} is malformed" in message
    assert "expected KEY=VALUE" in message


def test_parse_overrides_unknown_key():
    with pytest.raises(CaseError) as info:
        parse_overrides(["rock.youngs_modulus=1e9"])
    assert "rock.youngs_modulus is not a known key" in str(info.value)
    assert "did you mean rock.young_modulus?" in str(info.value)
    with pytest.raises(CaseError, match="known sections"):
        parse_overrides(["reservoir.length=1"])


@pytest.mark.parametrize("item, fragments", [
    ("rock.young_modulus=hard", ["'hard'", "rock.young_modulus", "float", "> 0"]),
    ("rock.young_modulus=1e9 Pa", ["'1e9 Pa'", "rock.young_modulus"]),
    ("solver.max_iterations=many", ["'many'", "solver.max_iterations", "int", ">= 1"]),
    ("output.times=1, 2", ["'1, 2'", "output.times", "list"]),
    ("domain.structured=yes", ["'yes'", "domain.structured", "bool", "true | false"]),
])
def test_parse_overrides_value_that_is_not_toml(item, fragments):
    with pytest.raises(CaseError) as info:
        parse_overrides([item])
    message = str(info.value)
    assert message.startswith(f"--set {item!r}: ")
    for fragment in fragments:
        assert fragment in message


# ---------------------------------------------------------------------------
# Case.with_overrides and to_toml
# ---------------------------------------------------------------------------


def test_with_overrides_returns_a_new_validated_case():
    case = load(DEMOS / "terzaghi.toml")
    other = case.with_overrides({"time.end": 2.0e4, "rock.poisson_ratio": 0.3})
    assert other["time.end"] == 2.0e4 and other["rock.poisson_ratio"] == 0.3
    assert case["time.end"] == 1.0e4 and case["rock.poisson_ratio"] == 0.25  # untouched
    assert other["time.dt_max"] == 2.0e4  # derived default follows the new end time
    assert other["time.dt"] == 1.0  # explicit in the file: kept
    assert other.explicit == case.explicit | {"time.end", "rock.poisson_ratio"}
    assert other.source == case.source
    with pytest.raises(CaseError, match=r"rock\.poisson_ratio = 0\.5 is not allowed"):
        case.with_overrides({"rock.poisson_ratio": 0.5})
    with pytest.raises(CaseError, match=r"rock\.youngs is not a known key"):
        case.with_overrides({"rock.youngs": 1.0})


def test_with_overrides_recomputes_derived_defaults():
    case = from_dict(MINIMAL)
    longer = case.with_overrides({"time.end": 10.0, "domain.width": 4.0, "domain.height": 2.0})
    assert longer["time.dt"] == pytest.approx(0.1)
    assert longer["domain.mesh_size"] == pytest.approx(0.1)
    assert "time.dt" not in longer.explicit


@pytest.mark.parametrize("source", ["terzaghi.toml", "mandel.toml", None])
def test_to_toml_round_trip(tmp_path, source):
    if source is None:
        case = from_dict(merged(MINIMAL, {"output": {"times": [0.5], "profiles": [GOOD_PROFILE]},
                                          "insitu": {"pore_pressure": 3.0}}))
    else:
        case = load(DEMOS / source)
    path = tmp_path / "case.toml"
    path.write_text(case.to_toml())
    again = load(path)
    assert again.values == case.values
    assert list(again.values) == list(SCHEMA)
    assert again.explicit == set(SCHEMA)  # the written file holds every key
    raw = tomllib.loads(path.read_text())
    assert raw == case.to_dict()


def test_describe_lists_every_key_with_units_and_defaults():
    case = load(DEMOS / "terzaghi.toml")
    lines = case.describe().splitlines()
    assert [line.split()[0] for line in lines] == list(SCHEMA)
    by_key = {line.split()[0]: line for line in lines}
    assert re.fullmatch(r"rock\.young_modulus +100000000\.0 Pa", by_key["rock.young_modulus"])
    assert by_key["rock.porosity"].endswith("0.01   (default)")
    assert by_key["time.dt_max"].endswith("10000.0 s  (default)")
    assert by_key["rock.tensile_strength"].endswith("Pa  (default)")
    assert "(default)" not in by_key["time.dt"]


# ---------------------------------------------------------------------------
# the documentation is the schema
# ---------------------------------------------------------------------------


def test_docs_case_format_is_generated_from_the_schema():
    docs = (ROOT / "docs" / "case-format.md").read_text()
    assert docs == config.schema_markdown(), (
        "docs/case-format.md is out of date: run `make docs` "
        "(hfcoupled schema --markdown > docs/case-format.md)")


def test_schema_markdown_documents_every_key():
    text = config.schema_markdown()
    for name, key in SCHEMA.items():
        shown = re.sub(r"^boundary\.\w+\.", "boundary.SIDE.", name)
        row = next(l for l in text.splitlines() if l.startswith(f"| `{shown}` |"))
        assert f"| {key.unit} |" in row, name
        assert ("| derived |" in row) == (key.derived is not None), name


def test_docs_example_is_a_valid_excerpt_of_the_terzaghi_demo():
    text = config.schema_markdown()
    example = re.search(r"```toml\n(.*?)```", text, re.S).group(1)
    table = tomllib.loads(example)
    case = from_dict(table)
    demo = load(DEMOS / "terzaghi.toml")
    for name in case.explicit:
        assert case[name] == demo[name], name


# ---------------------------------------------------------------------------
# damage and heterogeneity
# ---------------------------------------------------------------------------

DAMAGED = merged(MINIMAL, {"damage": {"model": "local"}})


@pytest.mark.parametrize("patch, fragments", [
    ({"damage": {"length_scale": 0.0}}, ["damage.length_scale = 0.0 m", "> 0"]),
    ({"damage": {"length_scale": -0.01}}, ["damage.length_scale = -0.01 m", "> 0"]),
    ({"damage": {"functional": "AT3"}}, ["damage.functional = 'AT3'", "AT1, AT2"]),
    ({"damage": {"split": "miehe"}},
     ["damage.split = 'miehe'", "volumetric_deviatoric, spectral"]),
    ({"damage": {"model": "peridynamic"}}, ["damage.model = 'peridynamic'", "none, local"]),
    ({"damage": {"residual_stiffness": 0.5}}, ["damage.residual_stiffness = 0.5",
                                               "0 <= value < 0.1"]),
    ({"damage": {"model": "nonlocal", "kernel": "gaussian"}},
     ["damage.kernel = 'gaussian'", "constant, conical, cubic"]),
    ({"damage": {"model": "nonlocal", "horizon": 0.0}}, ["damage.horizon = 0.0 m", "> 0"]),
    ({"damage": {"model": "nonlocal", "horizon": -0.02}}, ["damage.horizon = -0.02 m", "> 0"]),
    ({"heterogeneity": {"fields": ["T"], "weibull_shape": 0.0}},
     ["heterogeneity.weibull_shape = 0.0", "> 0"]),
    ({"heterogeneity": {"fields": ["T"], "weibull_shape": -2.0}},
     ["heterogeneity.weibull_shape = -2.0", "> 0"]),
    ({"heterogeneity": {"fields": ["E_modulus"]}},
     ["heterogeneity.fields = ['E_modulus']", "G_c, T"]),
    ({"heterogeneity": {"fields": ["T", "T"]}}, ["heterogeneity.fields = ['T', 'T']"]),
    ({"heterogeneity": {"seed": -1}}, ["heterogeneity.seed = -1", ">= 0"]),
    ({"heterogeneity": {"correlation_length": -1.0}},
     ["heterogeneity.correlation_length = -1.0 m", ">= 0"]),
])
def test_bad_damage_parameters(patch, fragments):
    message = error_of(merged(DAMAGED, patch))
    for fragment in fragments:
        assert fragment in message


@pytest.mark.parametrize("patch, fragments", [
    ({"damage": {"model": "none"}, "heterogeneity": {"fields": ["G_c"]}},
     ["heterogeneity.fields = ['G_c'] is not allowed with damage.model = 'none'"]),
    ({"damage": {"length_scale": 0.01}, "heterogeneity": {"fields": ["T"]}},
     ["contains 'T' while damage.length_scale is given"]),
    ({"rock": {"fracture_toughness": 1.0e6, "critical_energy_release_rate": 500.0}},
     ["rock.critical_energy_release_rate = 500.0 J/m^2 is not allowed together with "
      "rock.fracture_toughness = 1000000.0 Pa m^0.5", "they must agree"]),
    ({"rock": {"tensile_strength": 10e6, "compressive_strength": 5e6}},
     ["rock.compressive_strength = 5000000.0 Pa is not allowed",
      "> rock.tensile_strength = 10000000.0 Pa"]),
    ({"damage": {"model": "none"}, "solver": {"split_active_set": True}},
     ["solver.split_active_set = true is not allowed with damage.model = 'none'"]),
    ({"damage": {"split": "spectral"}, "solver": {"split_active_set": True}},
     ["solver.split_active_set = true is not allowed with damage.split = 'spectral'",
      "it needs 'volumetric_deviatoric'"]),
    ({"solver": {"monitor": True}},
     ["solver.monitor = true is not allowed with fracture.flow = 'none'",
      "fracture.flow = 'lubrication'"]),
    ({"damage": {"staggering": "one_pass", "acceleration_depth": 2}},
     ["damage.acceleration_depth = 2 is not allowed with damage.staggering = 'one_pass' "
      "(allowed: 0)"]),
    ({"damage": {"staggering": "one_pass", "relaxation": 0.5}},
     ["damage.relaxation = 0.5 is not allowed with damage.staggering = 'one_pass' "
      "(allowed: 1.0)"]),
    ({"damage": {"staggering": "alternate"}},
     ["damage.staggering = 'alternate'", "iterated, one_pass"]),
])
def test_damage_cross_checks(patch, fragments):
    message = error_of(merged(DAMAGED, patch))
    for fragment in fragments:
        assert fragment in message


def test_heterogeneous_young_modulus_needs_no_damage_but_no_benchmark():
    # E acts on the Biot stiffness itself; G_c and T only through the damage field
    case = from_dict(merged(MINIMAL, {"heterogeneity": {"fields": ["E"]}}))
    assert case["heterogeneity.fields"] == ["E"] and case["damage.model"] == "none"
    message = error_of(merged(MINIMAL, {"heterogeneity": {"fields": ["E", "T"]}}))
    assert "heterogeneity.fields = ['E', 'T'] is not allowed with damage.model = 'none'" in message
    message = error_of(merged(terzaghi_table(), {"heterogeneity": {"fields": ["E"]}}))
    assert ("heterogeneity.fields = ['E'] is not allowed with case.benchmark = 'terzaghi'"
            in message)


def test_toughness_and_energy_release_rate_derive_each_other():
    from_gc = from_dict(merged(DAMAGED, {"rock": {"critical_energy_release_rate": 100.0}}))
    E, nu = from_gc["rock.young_modulus"], from_gc["rock.poisson_ratio"]
    assert from_gc["rock.fracture_toughness"] == pytest.approx(math.sqrt(100.0 * E / (1 - nu**2)))
    from_k = from_dict(merged(DAMAGED, {"rock": {"fracture_toughness": 2.0e6}}))
    assert from_k["rock.critical_energy_release_rate"] == pytest.approx(
        4.0e12 * (1 - nu**2) / E)
    # the resolved case (both written) loads back
    again = from_dict(from_gc.to_dict())
    assert again["rock.critical_energy_release_rate"] == from_gc["rock.critical_energy_release_rate"]


def test_length_scale_follows_the_strength_relation():
    case = from_dict(merged(DAMAGED, {"rock": {"critical_energy_release_rate": 100.0,
                                               "tensile_strength": 5e6}}))
    E, nu = case["rock.young_modulus"], case["rock.poisson_ratio"]
    assert case["damage.length_scale"] == pytest.approx(3 * 100.0 * E / (1 - nu**2) / (8 * 25e12))


def test_one_pass_staggering_drops_the_acceleration_default():
    """Anderson acceleration (default 2 with lubrication) acts on the staggered iterations,
    which damage.staggering = "one_pass" does not run: its default is then 0."""
    case = config.load(DEMOS / "kgd.toml", ["damage.staggering=one_pass"])
    assert case["damage.acceleration_depth"] == 0 and case["damage.relaxation"] == 1.0
    assert config.load(DEMOS / "kgd.toml")["damage.acceleration_depth"] == 2


def test_horizon_defaults_to_the_length_scale():
    case = from_dict(merged(DAMAGED, {"damage": {"model": "nonlocal", "length_scale": 0.03}}))
    assert case["damage.horizon"] == 0.03
    assert case["damage.kernel"] == "conical"


@pytest.mark.parametrize("crack, fragments", [
    ({"start": [0.1, 0.1]}, ["damage.initial_cracks[0] = {'start': [0.1, 0.1]} is not allowed"]),
    ({"start": [0.1, 0.1], "end": [2.0, 0.1]},
     ["damage.initial_cracks[0].end = [2.0, 0.1] m is not allowed", "inside [0, 1.0] x [0, 1.0]"]),
    ({"start": [0.1, 0.1], "end": [0.1, 0.1]}, ["start and end are the same point"]),
])
def test_bad_initial_cracks(crack, fragments):
    message = error_of(merged(DAMAGED, {"damage": {"initial_cracks": [crack]}}))
    for fragment in fragments:
        assert fragment in message


# ---------------------------------------------------------------------------
# local refinement, load ramps, crack pressure, the Griffith benchmark
# ---------------------------------------------------------------------------

BAND = {"start": [0.2, 0.5], "end": [0.8, 0.5], "mesh_size": 0.01, "width": 0.02}


@pytest.mark.parametrize("band, fragments", [
    ({"start": [0.2, 0.5], "end": [0.8, 0.5]}, ["domain.refinements[0] = ", "is not allowed",
                                                "{start = [x, y], end = [x, y], mesh_size, "
                                                "width[, embed]}"]),
    ({**BAND, "embed": "yes"}, ["domain.refinements[0].embed = 'yes' is not allowed",
                                "true or false"]),
    ({**BAND, "spacing": 1.0}, ["domain.refinements[0] = ", "is not allowed"]),
    ({**BAND, "end": [1.5, 0.5]}, ["domain.refinements[0].end = [1.5, 0.5] m is not allowed",
                                   "inside [0, 1.0] x [0, 1.0]"]),
    ({**BAND, "mesh_size": 0.0}, ["domain.refinements[0].mesh_size = 0.0 m is not allowed",
                                  "(0, domain.mesh_size = 0.05]"]),
    ({**BAND, "mesh_size": 0.5}, ["domain.refinements[0].mesh_size = 0.5 m is not allowed"]),
    ({**BAND, "width": -1.0}, ["domain.refinements[0].width = -1.0 m is not allowed", ">= 0"]),
])
def test_bad_refinements(band, fragments):
    message = error_of(merged(MINIMAL, {"domain": {"refinements": [band]}}))
    for fragment in fragments:
        assert fragment in message


def test_refinement_needs_an_unstructured_mesh():
    message = error_of(merged(MINIMAL, {"domain": {"refinements": [BAND], "structured": True}}))
    assert "domain.refinements is not allowed with domain.structured = true" in message


@pytest.mark.parametrize("patch, fragments", [
    ({"boundary": {"top": {"mechanical": "roller", "normal_stress_rate": 1e5}}},
     ["boundary.top.normal_stress_rate = 100000.0 Pa/s is not allowed with "
      "boundary.top.mechanical = 'roller'", "only traction sides"]),
    ({"damage": {"crack_pressure": 1e6}},
     ["damage.crack_pressure = 1000000.0 is not allowed with damage.model = 'none'"]),
    ({"damage": {"stop_crack_length": 0.1}},
     ["damage.stop_crack_length = 0.1 is not allowed with damage.model = 'none'"]),
    ({"damage": {"model": "local", "stop_crack_length": -1.0}},
     ["damage.stop_crack_length = -1.0 m is not allowed", ">= 0"]),
])
def test_load_ramp_and_crack_pressure_checks(patch, fragments):
    message = error_of(merged(MINIMAL, patch))
    for fragment in fragments:
        assert fragment in message


def griffith_table() -> dict:
    return tomllib.loads((DEMOS / "griffith.toml").read_text())


def test_griffith_demo_with_crack_pressure_is_valid():
    """The pressurised variant given in the demo's header."""
    case = from_dict(merged(griffith_table(), {
        "boundary": {"top": {"mechanical": "free", "normal_stress": 0.0,
                             "normal_stress_rate": 0.0}},
        "damage": {"crack_pressure": 1.5e6, "crack_pressure_rate": 2e5}}))
    assert case["damage.crack_pressure_rate"] == 2e5


WHOLE = {"domain": {"width": 1.0, "height": 1.0, "refinements": []},     # the demo: a quarter
         "damage": {"initial_cracks": [{"start": [0.4, 0.5], "end": [0.6, 0.5]}]}}


@pytest.mark.parametrize("patch, half_length, width, copies, centre", [
    (WHOLE, 0.1, 1.0, 1, (0.5, 0.5)),
    ({}, 0.1, 1.0, 4, (0.0, 0.0)),               # on both symmetry lines
    ({"domain": {"height": 1.0},
      "damage": {"initial_cracks": [{"start": [0.0, 0.5], "end": [0.1, 0.5]}]}},
     0.1, 1.0, 2, (0.0, 0.5)),                   # the right half of the plate
    ({"domain": {"width": 1.0, "refinements": []},
      "damage": {"initial_cracks": [{"start": [0.4, 0.0], "end": [0.6, 0.0]}]}},
     0.1, 1.0, 2, (0.5, 0.0)),                   # the upper half
])
def test_griffith_crack_in_a_half_or_quarter_plate(patch, half_length, width, copies,
                                                     centre):
    crack = griffith_crack(from_dict(merged(griffith_table(), patch)))
    assert crack.half_length == pytest.approx(half_length, rel=1e-12)
    assert (crack.plate_width, crack.copies) == (width, copies)
    assert crack.centre == pytest.approx(centre, abs=1e-12)


@pytest.mark.parametrize("patch, fragments", [
    ({"damage": {"initial_cracks": [{"start": [0.0, 0.0], "end": [0.4, 0.0]}]}},
     ["a/W = 0.4 is not allowed"]),               # a/W of the whole plate, 2 x 0.5 wide
    ({"damage": {"initial_cracks": []}}, ["damage.initial_cracks has 0 cracks",
                                          "needs exactly one"]),
    ({"damage": {"initial_cracks": [{"start": [0.0, 0.0], "end": [0.2, 0.05]}]}},
     ["the crack must be horizontal"]),
    (merged(WHOLE, {"damage": {"initial_cracks": [{"start": [0.3, 0.5], "end": [0.6, 0.5]}]}}),
     ["it must be centred at x = 0.5", "or start at x = 0"]),
    (merged(WHOLE, {"damage": {"initial_cracks": [{"start": [0.1, 0.5], "end": [0.9, 0.5]}]}}),
     ["a/W = 0.4 is not allowed", "must be < 0.35"]),
    ({"boundary": {"top": {"normal_stress_rate": 0.0}}}, ["needs one rising load"]),
    ({"damage": {"crack_pressure_rate": 1e5}},
     ["boundary.top.mechanical = 'traction' is not allowed with case.benchmark = 'griffith'",
      "needs 'free'"]),
    ({"boundary": {"left": {"mechanical": "free"}}},
     ["boundary.left.mechanical = 'free' is not allowed with case.benchmark = 'griffith'"]),
])
def test_griffith_benchmark_preconditions(patch, fragments):
    message = error_of(merged(griffith_table(), patch))
    for fragment in fragments:
        assert fragment in message


# ---------------------------------------------------------------------------
# fluid-driven fractures: fracture.*, wells, leakoff.*, fluid rheology
# ---------------------------------------------------------------------------

HYDRAULIC = merged(MINIMAL, {
    "damage": {"model": "local", "length_scale": 0.02,
               "initial_cracks": [{"start": [0.4, 0.5], "end": [0.6, 0.5]}]},
    "fracture": {"flow": "lubrication"},
    "wells": [{"position": [0.5, 0.5], "rate": 1e-4}],
    "time": {"scheme": "backward_euler"}})


def test_a_hydraulic_case_is_valid_and_derives_its_defaults():
    case = from_dict(HYDRAULIC)
    h = case["domain.mesh_size"]
    assert case["fracture.reach"] == pytest.approx(2 * 0.02 + 2 * h)
    assert case["damage.initial_crack_core"] == pytest.approx(h)
    assert from_dict(MINIMAL)["damage.initial_crack_core"] == 0.0
    assert case["fluid.consistency"] == case["fluid.viscosity"]
    assert case["damage.acceleration_depth"] == 2
    assert from_dict(MINIMAL)["damage.acceleration_depth"] == 0
    # λ_L = 2 k/(μ b), b = core + 2ℓ/3 (AT1) or + ℓ (AT2)
    k, mu = case["rock.permeability"], case["fluid.viscosity"]
    assert case["leakoff.coefficient"] == pytest.approx(2 * k / (mu * (h + 2 * 0.02 / 3)))
    at2 = from_dict(merged(HYDRAULIC, {"damage": {"functional": "AT2"}}))
    assert at2["leakoff.coefficient"] == pytest.approx(2 * k / (mu * (h + 0.02)))


@pytest.mark.parametrize("patch, fragments", [
    ({"damage": {"model": "none", "initial_cracks": []}},
     ["fracture.flow = 'lubrication' is not allowed with damage.model = 'none'"]),
    ({"wells": []}, ["fracture.flow = 'lubrication' needs at least one entry in wells"]),
    ({"damage": {"initial_cracks": []}}, ["needs damage.initial_cracks"]),
    ({"wells": [{"position": [1.5, 0.5], "rate": 1e-4}]},
     ["wells[0].position = [1.5, 0.5] m is not allowed", "inside [0, 1.0] x [0, 1.0]"]),
    ({"wells": [{"position": [0.5, 0.5], "rate": -1.0}]},
     ["wells[0].rate = -1.0 m²/s is not allowed", ">= 0"]),
    ({"wells": [{"position": [0.5, 0.5], "rate": 1.0, "schedule": [[0.0, 1.0]]}]},
     ["wells[0]: give exactly one of rate (m²/s) and schedule"]),
    ({"wells": [{"position": [0.5, 0.5], "schedule": [[1.0, 1e-4], [0.5, 0.0]]}]},
     ["wells[0].schedule = [[1.0, 0.0001], [0.5, 0.0]] is not allowed", "increasing"]),
    ({"fracture": {"flow": "lubrication", "initial_pressure_profile": [[0.1, 1e6], [0.05, 0.0]]}},
     ["fracture.initial_pressure_profile = [[0.1, 1000000.0], [0.05, 0.0]] m, Pa is not allowed",
      "distances >= 0 increasing"]),
    ({"fracture": {"flow": "pressure", "initial_pressure_profile": [[0.0, 1e6]]}, "wells": []},
     ["fracture.initial_pressure_profile is not allowed with fracture.flow = 'pressure'"]),
    ({"fracture": {"flow": "lubrication", "initial_pressure": 1e6,
                   "initial_pressure_profile": [[0.0, 1e6], [0.1, 0.0]]}},
     ["fracture.initial_pressure and fracture.initial_pressure_profile are both given"]),
    ({"wells": [{"position": [0.5, 0.5], "pressure": 1e6}]},
     ["wells[0] = ", "is not allowed: must be a table"]),
    ({"fluid": {"power_law_index": 0.8}},
     ["fluid.power_law_index = 0.8 is not allowed with fluid.rheology = 'newtonian'"]),
    ({"fluid": {"rheology": "power_law", "power_law_index": 1.5}},
     ["fluid.power_law_index = 1.5", "0 < value <= 1"]),
    ({"leakoff": {"model": "cake"}},
     ["leakoff.model = 'cake'", "must be one of none, carter, coupled"]),
    ({"leakoff": {"model": "coupled", "coefficient": -1e-12}},
     ["leakoff.coefficient = -1e-12 m/(Pa s)", ">= 0"]),
    ({"leakoff": {"model": "carter", "initial_crack_age": -1.0}},
     ["leakoff.initial_crack_age = -1.0 s", ">= 0"]),
    ({"leakoff": {"model": "coupled", "initial_crack_age": 2.0}},
     ["leakoff.initial_crack_age = 2.0 is not allowed with leakoff.model = 'coupled'"]),
    ({"leakoff": {"model": "none", "carter_coefficient": 1e-6}},
     ["leakoff.carter_coefficient = 1e-06 is not allowed with leakoff.model = 'none'"]),
    ({"leakoff": {"model": "carter", "coefficient": 1e-12}},
     ["leakoff.coefficient = 1e-12 m/(Pa s) is not allowed with leakoff.model = 'carter'"]),
    ({"fracture": {"flow": "pressure"}, "wells": [], "leakoff": {"model": "coupled"}},
     ["leakoff.model = 'coupled' is not allowed with fracture.flow = 'pressure'"]),
    ({"fracture": {"flow": "reynolds"}},
     ["fracture.flow = 'reynolds'", "must be one of none, pressure, lubrication"]),
    ({"fracture": {"ridge_threshold": 1.5}}, ["fracture.ridge_threshold = 1.5", "0 < value < 1"]),
    ({"fracture": {"min_aperture": 0.0}}, ["fracture.min_aperture = 0.0 m", "> 0"]),
    ({"fracture": {"pressure_stabilization": -1.0}},
     ["fracture.pressure_stabilization = -1.0", ">= 0"]),
    ({"fracture": {"flow": "pressure"}},
     ["wells is not allowed with fracture.flow = 'pressure'"]),
    ({"damage": {"crack_pressure": 1e6}},
     ["damage.crack_pressure is not allowed with fracture.flow = 'lubrication'"]),
    ({"boundary": {"top": {"mechanical": "rigid_plate", "force": 1.0}}},
     ["'rigid_plate' is not allowed with fracture.flow = 'lubrication'"]),
])
def test_bad_fracture_input_is_named(patch, fragments):
    message = error_of(merged(HYDRAULIC, patch))
    for fragment in fragments:
        assert fragment in message


def test_wells_need_fracture_flow():
    message = error_of(merged(MINIMAL, {"wells": [{"position": [0.5, 0.5], "rate": 1.0}]}))
    assert "wells = " in message and "fracture.flow = 'none'" in message


def test_in_situ_stress_with_fluid_in_the_fractures_is_refused_for_now():
    message = error_of(merged(HYDRAULIC, {"insitu": {"s_hmax": 10e6, "s_hmin": 5e6}}))
    assert "insitu.s_hmax = 10000000.0 Pa is not allowed with fracture.flow = 'lubrication'" \
        in message and "must be 0" in message


KGD = merged(HYDRAULIC, {"case": {"benchmark": "kgd"}, "leakoff": {"model": "none"}})


def test_a_kgd_case_is_valid():
    assert from_dict(KGD)["case.benchmark"] == "kgd"
    carter = merged(KGD, {"leakoff": {"model": "carter", "carter_coefficient": 1e-5}})
    assert from_dict(carter)["leakoff.model"] == "carter"


@pytest.mark.parametrize("patch, fragments", [
    ({"fracture": {"flow": "pressure"}, "wells": []},
     ["fracture.flow = 'pressure' is not allowed with case.benchmark = 'kgd'",
      "needs 'lubrication'"]),
    ({"wells": [{"position": [0.5, 0.5], "schedule": [[0.0, 1e-4], [1.0, 2e-4]]}]},
     ["is not allowed with case.benchmark = 'kgd'", "exactly one well with a constant rate"]),
    ({"wells": [{"position": [0.5, 0.5], "rate": 1e-4}, {"position": [0.45, 0.5],
                                                         "rate": 1e-4}]},
     ["exactly one well with a constant rate"]),
    ({"damage": {"initial_cracks": [{"start": [0.4, 0.5], "end": [0.6, 0.5]},
                                    {"start": [0.4, 0.3], "end": [0.6, 0.3]}]}},
     ["damage.initial_cracks has 2 cracks", "needs exactly one"]),
    # the default with lubrication, coupled, loses fluid the references do not
    ({"leakoff": {"model": "coupled"}},
     ["leakoff.model = 'coupled' is not allowed with case.benchmark = 'kgd'",
      "no fluid lost into the matrix", "leakoff.model = 'none'"]),
])
def test_kgd_benchmark_preconditions(patch, fragments):
    message = error_of(merged(KGD, patch))
    for fragment in fragments:
        assert fragment in message


ONE_WING = merged(KGD, {
    "wells": [{"position": [0.0, 0.5], "rate": 1e-4}],
    "damage": {"initial_cracks": [{"start": [0.0, 0.5], "end": [0.1, 0.5]}]},
    "boundary": {"left": {"mechanical": "roller"}, "bottom": {"mechanical": "roller"}}})


def test_a_kgd_well_on_the_left_side_models_one_wing():
    case = from_dict(ONE_WING)
    assert config.kgd_mirrored(case) and not config.kgd_mirrored(from_dict(KGD))
    demo = load(ROOT / "demos" / "kgd.toml")
    assert demo["case.benchmark"] == "kgd" and config.kgd_mirrored(demo)


@pytest.mark.parametrize("patch, fragments", [
    ({"boundary": {"left": {"mechanical": "free"}}},
     ["wells[0].position = [0.0, 0.5] is on the left side", "one wing",
      "needs boundary.left.mechanical = 'roller' (not 'free')"]),
    ({"damage": {"initial_cracks": [{"start": [0.0, 0.45], "end": [0.1, 0.45]}]}},
     ["damage.initial_cracks[0] = ", "must start at the well and run along +x"]),
])
def test_a_one_wing_kgd_needs_its_symmetry_line(patch, fragments):
    message = error_of(merged(ONE_WING, patch))
    for fragment in fragments:
        assert fragment in message


def test_a_kgd_crack_may_run_in_a_weak_band_on_its_line():
    """A weak band on the initial crack's line, covering it, prescribes the KGD crack's path;
    the crack's toughness is then the band's, sqrt(factor) x the rock's."""
    band = {"points": [[0.0, 0.5], [0.5, 0.5]], "seed": "weak", "toughness_factor": 0.25}
    case = from_dict(merged(ONE_WING, {"natural_fractures": [band]}))
    assert config.kgd_path_band(case) == band
    assert config.kgd_toughness(case) == pytest.approx(0.5 * case["rock.fracture_toughness"])
    assert config.kgd_path_band(from_dict(ONE_WING)) is None
    assert config.kgd_toughness(from_dict(ONE_WING)) == from_dict(ONE_WING)[
        "rock.fracture_toughness"]
    for other in ({**band, "points": [[0.0, 0.51], [0.5, 0.51]]},   # off the line
                  {**band, "points": [[0.05, 0.5], [0.5, 0.5]]},    # not covering the crack
                  {"points": [[0.0, 0.5], [0.5, 0.5]], "seed": "damage"}):
        message = error_of(merged(ONE_WING, {"natural_fractures": [other]}))
        assert "is not allowed with case.benchmark = 'kgd' but as the crack's path" in message


# ---------------------------------------------------------------------------
# natural fractures
# ---------------------------------------------------------------------------

LOCAL_DAMAGE = {"damage": {"model": "local"}}
FLAW = {"points": [[0.2, 0.2], [0.5, 0.4], [0.8, 0.4]], "seed": "damage"}


def test_natural_fractures_resolve_as_given():
    weak = {"points": [[0.1, 0.9], [0.9, 0.9]], "seed": "weak", "toughness_factor": 0.3}
    case = from_dict(merged(MINIMAL, LOCAL_DAMAGE, {"natural_fractures": [FLAW, weak]}))
    assert case["natural_fractures"] == [FLAW, weak]
    assert "damage" not in case["natural_fractures"][0]  # d_0 defaults to 1 where it is used


@pytest.mark.parametrize("flaw, fragments", [
    (5, ["natural_fractures[1] = 5 is not allowed", "must be a table {points = [[x, y], ...]"]),
    ({"points": [[0.1, 0.1], [0.2, 0.2]]}, ["natural_fractures[1] = {'points'",
                                             "seed = 'damage', damage}"]),
    ({**FLAW, "width": 0.1}, ["natural_fractures[1] = {", "must be a table"]),
    ({**FLAW, "points": [[0.1, 0.1]]},
     ["natural_fractures[1].points = [[0.1, 0.1]] m is not allowed", ">= 2 points"]),
    ({**FLAW, "points": "a line"}, ["natural_fractures[1].points = 'a line' m"]),
    ({**FLAW, "points": [[0.1, 0.1], [1.2, 0.5]]},
     ["natural_fractures[1].points[1] = [1.2, 0.5] m is not allowed", "[0, 1.0] x [0, 1.0]"]),
    ({**FLAW, "points": [[0.1, 0.1], [0.3, "y"]]}, ["natural_fractures[1].points[1] = [0.3, 'y']"]),
    ({**FLAW, "points": [[0.1, 0.1], [0.3, 0.3], [0.3, 0.3]]},
     ["natural_fractures[1].points[2] = [0.3, 0.3] m is not allowed", "segment of zero length"]),
    ({**FLAW, "seed": "fault"},
     ["natural_fractures[1].seed = 'fault' is not allowed", "one of damage, weak"]),
    ({**FLAW, "damage": 0.0}, ["natural_fractures[1].damage = 0.0 is not allowed", "(0, 1]"]),
    ({**FLAW, "damage": 1.5}, ["natural_fractures[1].damage = 1.5 is not allowed", "(0, 1]"]),
    ({**FLAW, "damage": True}, ["natural_fractures[1].damage = True is not allowed"]),
    ({**FLAW, "toughness_factor": 0.5},
     ["natural_fractures[1].toughness_factor = 0.5 is not allowed with seed = 'damage'",
      "give damage"]),
    ({**FLAW, "seed": "weak"}, ["natural_fractures[1]: seed = 'weak' needs toughness_factor",
                                "(0, 1]"]),
    ({**FLAW, "seed": "weak", "toughness_factor": -0.2},
     ["natural_fractures[1].toughness_factor = -0.2 is not allowed", "(0, 1]"]),
    ({**FLAW, "seed": "weak", "toughness_factor": 0.5, "damage": 0.5},
     ["natural_fractures[1].damage = 0.5 is not allowed with seed = 'weak'"]),
])
def test_bad_natural_fracture_tables(flaw, fragments):
    # the bad table second: the message must point at it, not at the good first one
    message = error_of(merged(MINIMAL, LOCAL_DAMAGE, {"natural_fractures": [FLAW, flaw]}))
    for fragment in fragments:
        assert fragment in message
    assert "natural_fractures[0]" not in message


@pytest.mark.parametrize("patch, fragments", [
    ({"damage": {"model": "none"}},
     ["natural_fractures is not allowed with damage.model = 'none'"]),
    ({"heterogeneity": {"fields": ["G_c"]}},
     ["natural_fractures seeded as damage with heterogeneity.fields needs damage.length_scale"]),
    ({"fracture": {"flow": "lubrication"},
      "damage": {"initial_cracks": [{"start": [0.4, 0.5], "end": [0.6, 0.5]}]},
      "wells": [{"position": [0.5, 0.5], "rate": 1e-4}]},
     ["natural_fractures seeded as damage are not allowed with fracture.flow = 'lubrication'",
      "seed it as 'weak'"]),
])
def test_natural_fracture_cross_checks(patch, fragments):
    message = error_of(merged(MINIMAL, LOCAL_DAMAGE, {"natural_fractures": [FLAW]}, patch))
    for fragment in fragments:
        assert fragment in message


def test_weak_natural_fractures_go_with_heterogeneity_and_fracture_flow():
    """A weak band is a G_c factor only: no single-ℓ profile to draw, no damage for Γ_h."""
    weak = {**FLAW, "seed": "weak", "toughness_factor": 0.5}
    from_dict(merged(MINIMAL, LOCAL_DAMAGE, {"natural_fractures": [weak],
                                        "heterogeneity": {"fields": ["G_c", "T"]}}))
    from_dict(merged(MINIMAL, LOCAL_DAMAGE, {
        "natural_fractures": [weak], "fracture": {"flow": "lubrication"},
        "damage": {"initial_cracks": [{"start": [0.4, 0.5], "end": [0.6, 0.5]}]},
        "wells": [{"position": [0.5, 0.5], "rate": 1e-4}]}))


def test_natural_fracture_demo_crosses_the_crack_path_beyond_its_tip():
    case = load(DEMOS / "natural_fracture.toml")
    (flaw,), (crack,) = case["natural_fractures"], case["damage.initial_cracks"]
    (x0, y0), (x1, y1) = flaw["points"]
    assert flaw["seed"] == "weak" and x0 == x1 and y0 == crack["start"][1] == 0.0
    assert x0 - crack["end"][0] > 2 * case["damage.length_scale"]  # not in the tip's band
