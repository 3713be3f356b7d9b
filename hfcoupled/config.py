"""Case files: the schema, validation and the resolved case.

A case is a TOML file. Every key the simulator understands is declared once in :data:`SCHEMA`
with its type, unit, default and allowed range; docs/case-format.md is generated from it
(``hfcoupled schema --markdown``), so the documentation cannot drift from the code.

Validation happens before any computation: an unknown key, a wrong type or a non-physical value
raises :class:`CaseError` whose message names the key, the value and what is allowed.

Conventions (SI units throughout): plane strain in the x–y plane; in-situ stresses and applied
boundary loads are *compressive magnitudes* (positive = compression); pressures are absolute.
"""

from __future__ import annotations

import copy
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import tomli_w

SIDES = ("left", "right", "bottom", "top")
MECHANICAL_CONDITIONS = ("free", "roller", "fixed", "traction", "rigid_plate", "displacement")
DAMAGE_MODELS = ("none", "local", "nonlocal")
DAMAGE_KERNELS = ("constant", "conical", "cubic")
DAMAGE_FUNCTIONALS = ("AT1", "AT2")
DAMAGE_SPLITS = ("volumetric_deviatoric", "spectral")
#: damage.staggering: alternate minimisation to convergence, or one damage solve per step
STAGGERINGS = ("iterated", "one_pass")
#: heterogeneous properties; the i-th of them is drawn with seed heterogeneity.seed + i
HETEROGENEOUS_FIELDS = ("G_c", "T", "E")
HYDRAULIC_CONDITIONS = ("no_flow", "drained")
BENCHMARKS = ("none", "terzaghi", "mandel", "griffith", "kgd")
FRACTURE_FLOWS = ("none", "pressure", "lubrication")
TIP_LOADS = ("faces", "caps")  # coupling.TIP_LOADS
RHEOLOGIES = ("newtonian", "power_law")
LEAKOFF_MODELS = ("none", "carter", "coupled")
WELL_KEYS = {"position", "rate", "schedule"}
NATURAL_FRACTURE_SEEDS = ("damage", "weak")
NATURAL_FRACTURE_KEYS = {"points", "seed", "damage", "toughness_factor"}


class CaseError(ValueError):
    """Invalid case input. ``str(error)`` is the message shown to the user."""


_REQUIRED = object()


@dataclass(frozen=True)
class Key:
    """One case-file key: dotted name, type, default, unit, allowed values and meaning."""

    name: str
    kind: type  # float, int, str, bool or list
    default: Any
    unit: str
    allowed: str
    doc: str
    check: Callable[[Any], bool] = lambda value: True
    choices: tuple = ()
    derived: Callable[["Case"], Any] | None = None  # default computed from other keys

    def validate(self, value: Any) -> Any:
        """Return the value converted to the key's type, or raise CaseError."""
        if self.kind is float:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise CaseError(self.message(value, f"must be a number ({self.allowed})"))
            value = float(value)
            if not math.isfinite(value):
                raise CaseError(self.message(value, "must be finite"))
        elif self.kind is int:
            if isinstance(value, bool) or not isinstance(value, int):
                raise CaseError(self.message(value, f"must be an integer ({self.allowed})"))
        elif self.kind is bool:
            if not isinstance(value, bool):
                raise CaseError(self.message(value, "must be true or false"))
        elif self.kind is str:
            if not isinstance(value, str):
                raise CaseError(self.message(value, "must be a string"))
            if self.choices and value not in self.choices:
                raise CaseError(self.message(value, f"must be one of {', '.join(self.choices)}"))
        elif self.kind is list:
            if not isinstance(value, list):
                raise CaseError(self.message(value, f"must be an {self.allowed}"))
        if not self.check(value):
            raise CaseError(self.message(value, f"allowed: {self.allowed}"))
        return value

    def message(self, value: Any, what: str) -> str:
        unit = f" {self.unit}" if self.unit and self.unit != "-" else ""
        return f"{self.name} = {value!r}{unit} is not allowed: {what}"


def _positive(v):
    return v > 0


def _nonnegative(v):
    return v >= 0


def _is_profile(value) -> bool:
    """[[distance (m), pressure (Pa)], ...]: finite numbers, distances >= 0 increasing."""
    pairs = isinstance(value, list) and all(
        isinstance(e, list) and len(e) == 2 and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
            for x in e) for e in value)
    distances = [e[0] for e in value] if pairs else []
    return pairs and all(x >= 0 for x in distances) and all(
        b > a for a, b in zip(distances, distances[1:]))


def _keys() -> list[Key]:
    K = Key
    keys = [
        K("case.name", str, "case", "-", "any string", "Name used in plots and summary.json."),
        K("case.benchmark", str, "none", "-", " | ".join(BENCHMARKS),
          "Analytical solution to compare against; the case must match its assumptions.",
          choices=BENCHMARKS),
        # --- domain and mesh
        K("domain.width", float, 1.0, "m", "> 0", "Extent of the rectangle in x.", _positive),
        K("domain.height", float, 1.0, "m", "> 0", "Extent of the rectangle in y.", _positive),
        K("domain.mesh_size", float, _REQUIRED, "m", "> 0",
          "Target triangle size (gmsh). Default: min(width, height)/20.", _positive,
          derived=lambda c: min(c["domain.width"], c["domain.height"]) / 20),
        K("domain.structured", bool, False, "-", "true | false",
          "Structured (right-diagonal) triangles instead of gmsh's unstructured ones."),
        K("domain.refinements", list, [], "m",
          "array of tables {start = [x, y], end = [x, y], mesh_size, width, embed = false}",
          "Local refinement (unstructured meshes): triangles of size mesh_size (m) within width "
          "(m) of the segment start–end, growing by 0.2 m per m of distance to "
          "domain.mesh_size beyond; e.g. along the expected path of a fracture, where damage "
          "needs h of a fraction of damage.length_scale. embed = true also makes the segment "
          "a line of mesh edges, for a benchmark whose crack path is known (KGD): the grown "
          "crack's ridge, and the lubrication mesh along it, are then straight instead of "
          "zig-zagging between the vertices of an unstructured band."),
        # --- rock
        K("rock.young_modulus", float, 30e9, "Pa", "> 0", "Drained Young's modulus E.", _positive),
        K("rock.poisson_ratio", float, 0.25, "-", "-1 < value < 0.5",
          "Drained Poisson ratio ν.", lambda v: -1 < v < 0.5),
        K("rock.biot_coefficient", float, 1.0, "-", "0 <= value <= 1", "Biot coefficient α.",
          lambda v: 0 <= v <= 1),
        K("rock.biot_modulus", float, 10e9, "Pa", "> 0",
          "Biot modulus M (1/M is the storage coefficient at constant strain).", _positive),
        K("rock.permeability", float, 1e-18, "m^2", ">= 0", "Intrinsic permeability k.",
          _nonnegative),
        K("rock.porosity", float, 0.01, "-", "0 <= value < 1", "Porosity φ.",
          lambda v: 0 <= v < 1),
        K("rock.tensile_strength", float, 10e6, "Pa", "> 0", "Tensile strength T.", _positive),
        K("rock.fracture_toughness", float, _REQUIRED, "Pa m^0.5", "> 0",
          "Mode-I fracture toughness K_IC. Default: sqrt(G_c E/(1 − ν²)) when "
          "rock.critical_energy_release_rate is given, else 1.5e6.", _positive,
          derived=lambda c: math.sqrt(c["rock.critical_energy_release_rate"] * c[
              "rock.young_modulus"] / (1 - c["rock.poisson_ratio"] ** 2))
          if "rock.critical_energy_release_rate" in c.explicit else 1.5e6),
        K("rock.critical_energy_release_rate", float, _REQUIRED, "J/m^2", "> 0",
          "Fracture energy G_c. Default: K_IC² (1 − ν²)/E (Irwin, plane strain); give one of "
          "it and rock.fracture_toughness (both only if they agree).", _positive,
          derived=lambda c: c["rock.fracture_toughness"] ** 2 * (1 - c["rock.poisson_ratio"] ** 2)
          / c["rock.young_modulus"]),
        K("rock.compressive_strength", float, _REQUIRED, "Pa", "> rock.tensile_strength",
          "Uniaxial compressive strength: sets the star-convex correction of the "
          "volumetric-deviatoric split. Default: 10 × rock.tensile_strength.", _positive,
          derived=lambda c: 10 * c["rock.tensile_strength"]),
        # --- fluid
        K("fluid.viscosity", float, 1e-3, "Pa s", "> 0", "Dynamic viscosity μ.", _positive),
        K("fluid.bulk_modulus", float, 2.2e9, "Pa", "> 0", "Fluid bulk modulus K_f.", _positive),
        K("fluid.rheology", str, "newtonian", "-", " | ".join(RHEOLOGIES),
          "Fracture flow: Newtonian (μ' = 12 μ) or power law τ = K γ̇ⁿ (M' = 2^{n+1}(2n+1)ⁿ K/nⁿ).",
          choices=RHEOLOGIES),
        K("fluid.power_law_index", float, 1.0, "-", "0 < value <= 1",
          "power_law: flow index n (shear thinning below 1).", lambda v: 0 < v <= 1),
        K("fluid.consistency", float, _REQUIRED, "Pa s^n", "> 0",
          "power_law: consistency K. Default: fluid.viscosity.", _positive,
          derived=lambda c: c["fluid.viscosity"]),
        # --- in-situ state
        K("insitu.s_hmax", float, 0.0, "Pa", ">= 0 and >= insitu.s_hmin",
          "Maximum horizontal in-situ stress (compressive magnitude).", _nonnegative),
        K("insitu.s_hmin", float, 0.0, "Pa", ">= 0 and <= insitu.s_hmax",
          "Minimum horizontal in-situ stress (compressive magnitude).", _nonnegative),
        K("insitu.s_hmax_direction", str, "x", "-", "x | y", "Axis along which s_hmax acts.",
          choices=("x", "y")),
        K("insitu.pore_pressure", float, 0.0, "Pa", ">= 0", "Initial pore pressure p_0.",
          _nonnegative),
        # --- damage
        K("damage.model", str, "none", "-", " | ".join(DAMAGE_MODELS),
          "none: intact rock (linear Biot); local: gradient (phase-field) damage; nonlocal: "
          "the same, its damage driven by the kernel average of ψ⁺ over damage.horizon.",
          choices=DAMAGE_MODELS),
        K("damage.functional", str, "AT1", "-", "AT1 | AT2",
          "AT1 (elastic stage, strength sqrt(3 G_c E'/(8 ℓ))) or AT2.",
          choices=DAMAGE_FUNCTIONALS),
        K("damage.split", str, "volumetric_deviatoric", "-", " | ".join(DAMAGE_SPLITS),
          "Tension–compression split of the strain energy (docs: hfcoupled/damage.py).",
          choices=DAMAGE_SPLITS),
        K("damage.length_scale", float, _REQUIRED, "m", "> 0",
          "Regularisation length ℓ. Default: from the strength, AT1 ℓ = 3 G_c E'/(8 T²), "
          "AT2 ℓ = 27 G_c E'/(256 T²), E' = E/(1 − ν²).", _positive,
          derived=lambda c: _strength_length_scale(c)),
        K("damage.kernel", str, "conical", "-", " | ".join(DAMAGE_KERNELS),
          "nonlocal: influence function ω(ρ), ρ = r/δ < 1 (0 beyond): constant ω = 1, conical "
          "ω = 1 − ρ, cubic ω = 1 − 3ρ² + 2ρ³ (docs: hfcoupled/nonlocal_damage.py).",
          choices=DAMAGE_KERNELS),
        K("damage.horizon", float, _REQUIRED, "m", "> 0",
          "nonlocal: horizon δ of the kernel average. Default: damage.length_scale (averages "
          "within the damage band, half-width 2ℓ in AT1, without widening it). A δ below the "
          "largest cell is warned about: the average is then the local driving force.",
          _positive, derived=lambda c: c["damage.length_scale"]),
        K("damage.residual_stiffness", float, 1e-6, "-", "0 <= value < 0.1",
          "k_res in g(d) = (1 − d)² + k_res.", lambda v: 0 <= v < 0.1),
        K("damage.staggering", str, "iterated", "-", " | ".join(STAGGERINGS),
          "How each step couples d to (u, p_m[, p_f]). iterated: alternate minimisation, "
          "the staggered iterations run until max |Δd| < damage.tolerance. one_pass: one "
          "damage solve per step from the (u, p_m[, p_f]) of the step's starting damage, "
          "then (u, p_m[, p_f]) once more with the new d (so each step still ends in "
          "equilibrium with its damage); the damage lags the load by up to a step, a "
          "first-order splitting error in Δt: keep the steps small (time.dt_max, "
          "damage.max_crack_growth) and check a run at half the step. For fractures whose "
          "staggered iterations do not converge: a viscous fluid's tip (docs: "
          "hfcoupled/coupling.py).", choices=STAGGERINGS),
        K("damage.tolerance", float, 1e-4, "-", "0 < value < 1",
          "Staggered iterations stop when max |Δd| falls below this.", lambda v: 0 < v < 1),
        K("damage.max_iterations", int, 200, "-", ">= 1",
          "Most staggered (u, p_m) ↔ d iterations per step, counted afresh after each "
          "rebuild or move of the lubrication mesh within the step; more is a failed step "
          "(cut back).", lambda v: v >= 1),
        K("damage.acceleration_depth", int, _REQUIRED, "-", "0 <= value <= 10",
          "Anderson acceleration of the staggered iterations: the number of previous "
          "iterates combined (0: plain alternate minimisation). The convergence test "
          "(damage.tolerance) is the same either way. 3 halves the iterations of the Griffith "
          "and notched-bar demos, but can steer a breaking bar into a state its Newton "
          "solve cannot leave. Default: 0, or 2 with fracture.flow = 'lubrication': there the "
          "fluid volume of the tip vertices is all but fixed within a step, more damage "
          "opens them more and drops their pressure, and the plain iterations can cycle "
          "with period 2 (seen in a KGD trial: d 0.23 ↔ 0.69 at the tip, without end).",
          lambda v: 0 <= v <= 10,
          derived=lambda c: 2 if c["fracture.flow"] == "lubrication"
          and c["damage.staggering"] == "iterated" else 0),
        K("damage.relaxation", float, 1.0, "-", "0 < value <= 1",
          "ω of the plain staggered iterations (damage.acceleration_depth = 0): each damage "
          "iterate moves ω of the way to the damage solve's result. 1: alternate "
          "minimisation; below 1 a cycling iteration (period 2) can converge.",
          lambda v: 0 < v <= 1),
        K("damage.linear_solver", str, "lu", "-", "lu | iterative",
          "Damage linear solves: MUMPS LU, or CG + GAMG for large meshes.",
          choices=("lu", "iterative")),
        K("damage.initial_cracks", list, [], "m", "array of tables {start = [x, y], end = [x, y]}",
          "Cracks present at t = 0: straight segments given fully damaged, with the optimal "
          "damage profile of the functional across them (AT1: (1 − r/2ℓ)² for r < 2ℓ, AT2: "
          "exp(−r/ℓ)), also as the irreversibility bound."),
        K("damage.crack_pressure", float, 0.0, "Pa", "any number",
          "Uniform fluid pressure on the faces of the damaged band from t = 0+, as the work "
          "−p ∫ u·∇d dx of the opening (Bourdin, Chukwudozie & Yoshioka 2012): a pressurised "
          "crack without flow (Sneddon, Griffith)."),
        K("damage.crack_pressure_rate", float, 0.0, "Pa/s", "any number",
          "Rate of the crack pressure: p = crack_pressure + crack_pressure_rate · t."),
        K("damage.max_crack_growth", float, 0.0, "m", ">= 0",
          "Cap on the growth of the crack length in one step (0: none): a step that grows "
          "more is cut back, down to time.dt_min. Resolves the load at which an unstable "
          "crack runs to within a step of time.dt_min. The crack length is that of the "
          "domain's damage: a band along a symmetry side counts half.", _nonnegative),
        K("damage.stop_crack_length", float, 0.0, "m", ">= 0",
          "End the run as soon as the crack length (damage functional) exceeds this, even "
          "within the staggered iterations of a step (0: never). For load-controlled "
          "propagation, which is unstable: the run stops at the load where the crack runs.",
          _nonnegative),
        # --- fluid-driven fractures
        K("fracture.flow", str, "none", "-", " | ".join(FRACTURE_FLOWS),
          "none: no fluid in the cracks; pressure: the initial cracks' lubrication mesh held at "
          "fracture.initial_pressure, no flow (Sneddon); lubrication: Reynolds flow on the "
          "lubrication mesh extracted from the damage, injected by the wells, solved with "
          "(u, p_m) in one Newton (docs: hfcoupled/coupling.py).", choices=FRACTURE_FLOWS),
        K("damage.initial_crack_core", float, _REQUIRED, "m", ">= 0",
          "Half-width of the fully damaged core of the initial cracks (d = 1 within it, the "
          "optimal profile beyond). On a mesh, d = 1 only on the crack line leaves the cells "
          "next to it partly intact, and they hold the crack shut until the damage grows there "
          "(under a pressure below breakdown it does not: the opening of a pressurised crack is "
          "then about half of Sneddon's). Default: 0, or the damage mesh size h when "
          "fracture.flow is not none (one broken cell on each side).", _nonnegative,
          derived=lambda c: damage_mesh_size(c) if c["fracture.flow"] != "none" else 0.0),
        K("fracture.min_aperture", float, 1e-7, "m", "> 0",
          "w_0: the cubic law uses w_0 + max(w, 0) (w taken as 0 at the tips), so that "
          "closed parts and the tips still conduct a little.", _positive),
        K("fracture.initial_pressure", float, _REQUIRED, "Pa", ">= 0",
          "Fluid pressure in the initial cracks at t = 0 (absolute; their fluid volume is "
          "the opening it gives). Default: insitu.pore_pressure. A crack held closed has no "
          "fluid to conduct: give a pressure that opens it (below its breakdown).",
          _nonnegative, derived=lambda c: c["insitu.pore_pressure"]),
        K("fracture.initial_pressure_profile", list, [], "m, Pa",
          "array of [distance, pressure] pairs, distances >= 0 increasing",
          "Fluid pressure in the initial cracks at t = 0 as a function of the distance from "
          "the nearest well (absolute; linear in between, the last pressure beyond): an "
          "initial crack that already holds a flowing fluid (e.g. a self-similar solution's "
          "pressure, whose near-tip suction may be below zero). Give it instead of "
          "fracture.initial_pressure; fracture.flow = 'lubrication' only. [] (default): the "
          "uniform fracture.initial_pressure.",
          lambda v: _is_profile(v)),
        K("fracture.pressure_stabilization", float, 1.0, "-", ">= 0",
          "β of the fracture-pressure stabilisation ∫ β h² ℓ/E' ∂(p_f − p_f^n) ∂q ds "
          "(hfcoupled/lubrication.py): it damps the vertex-to-vertex pressure modes that a "
          "damage band about 4ℓ wide cannot open, leaves the fluid mass unchanged and changes "
          "the crack's compliance by (β/4)(h/ℓ)²(kℓ)³ at wavenumber k. 0: none.",
          _nonnegative),
        K("fracture.ridge_threshold", float, 0.8, "-", "0 < value < 1",
          "d_c: the lubrication mesh runs along mesh edges whose vertices have d >= d_c.",
          lambda v: 0 < v < 1),
        K("fracture.reach", float, _REQUIRED, "m", "> 0",
          "Bulk points within this distance of the lubrication mesh carry its pressure and "
          "give its aperture. Default: 2 damage.length_scale + 2 h (the AT1 band half-width "
          "plus two cells).", _positive,
          derived=lambda c: 2 * c["damage.length_scale"] + 2 * damage_mesh_size(c)),
        K("fracture.smoothing", float, _REQUIRED, "m", ">= 0",
          "σ of the Gaussian window of the lubrication mesh's smoothing: each vertex goes "
          "onto the line fitted to its neighbours along it, the tips too (wells at a crack's "
          "end and junctions stay; hfcoupled/fracture.py, smoothed_points): "
          "the extracted ridge zig-zags between rows of vertices, and where it steps from one "
          "row to the next the aperture pinched. 0: none. Default: damage.length_scale.",
          _nonnegative, derived=lambda c: c["damage.length_scale"]),
        K("fracture.broken_core", float, 0.0, "m", ">= 0",
          "Half-width of a fully broken core (d = 1, the optimal profile beyond, as for "
          "damage.initial_cracks) imposed along the lubrication mesh whenever it grows, except "
          "within broken_core + damage.length_scale of its tips, where the damage evolves "
          "freely (hfcoupled/coupling.py, HydraulicFracture.broken_segments). 0: none, the "
          "grown band keeps the damage it grew. With an earlier aperture operator the band, "
          "broken along its ridge only, held shut against the fluid at h = ℓ/2; now it opens "
          "as the reference does (KGD 500 cP, h = ℓ/2, t = 16 s: l +2.3 %, w(0) −1.7 %, p(0) "
          "−3.3 % without a core), and a core of h made the KGD cracks tougher (h = ℓ, "
          "500/100/0.06 cP: l 4.6/8.6/15.9 % off with it, 4.1/7.5/14.7 % without; but the "
          "100 cP w(0) and p(0) 10.1/23.7 % without, 7.7/17.9 % with).",
          _nonnegative),
        K("fracture.tip_load", str, "caps", "-", " | ".join(TIP_LOADS),
          "Where the fluid's volume and pressure end at a tip of the lubrication mesh. caps: "
          "over the damage band's cap ahead of its end vertex too, as in the variational "
          "phase-field formulation (the cap's opening volume is stored fluid and the pressure "
          "works on it; the flow's aperture stays without it: hfcoupled/fracture.py, Caps). "
          "faces: at its end vertex (the band's d_c point). With faces the KGD cracks grow at "
          "a stress intensity 16-24 % above the band's toughness, with caps within 2 % of it "
          "(benchmarks/kgd.py, docs/validation.md).",
          choices=TIP_LOADS),
        K("leakoff.model", str, _REQUIRED, "-", " | ".join(LEAKOFF_MODELS),
          "Fluid loss from the fracture (per unit length, both faces): none; "
          "carter: 2 C_L/sqrt(t − t_0) (t_0: when the fracture reached the point), lost, but "
          "never more in a step than 1/1.1 of the fluid that reaches a point of the fracture "
          "(a limiter, acting where the fracture holds less than a fifth of the step's Carter "
          "volume: at the vertices it has just reached; hfcoupled/lubrication.py); "
          "coupled: λ_L (p_f − p_m), p_m the matrix pore pressure next to the fracture, into "
          "the matrix as a source of its mass balance (docs: hfcoupled/coupling.py). "
          "Default: coupled where the fluid flows (fracture.flow = lubrication), else none.",
          choices=LEAKOFF_MODELS,
          derived=lambda c: "coupled" if c["fracture.flow"] == "lubrication" else "none"),
        K("leakoff.carter_coefficient", float, 0.0, "m/s^0.5", ">= 0",
          "carter: C_L (per face).", _nonnegative),
        K("leakoff.initial_crack_age", float, 0.0, "s", ">= 0",
          "carter: how long the initial cracks have leaked at t = 0, as if grown from the "
          "wells at the leak-off-dominated rate (l ∝ sqrt(t)): a point at the distance s from "
          "the nearest well was reached at t_0 = −T (1 − (s/s_max)²), s_max that distance of "
          "the initial fractures' farthest point (one s_max for all of them). With T = 0 the "
          "whole initial crack is reached at t = 0 and leaks 2 C_L/sqrt(t) per face, without "
          "bound at the start (the limiter keeps it from losing more than it holds). The "
          "leak-off vertex's l(T) = Q0 sqrt(T)/(2π C_L) = s_max makes the history that vertex's.", _nonnegative),
        K("leakoff.coefficient", float, _REQUIRED, "m/(Pa s)", ">= 0",
          "coupled: λ_L, the flux out of both faces together (m²/s per m of fracture) per Pa "
          "of p_f − p_m; p_m is the mean of the matrix pore pressure over the fracture's "
          "damage band weighted by |∇d|, i.e. on the band's flanks. Default: 2 k/(μ b), the "
          "Darcy conductance of two matrix layers (rock.permeability k, fluid.viscosity μ) as "
          "thick as the distance b from the crack line to where p_m is read: "
          "b = damage.initial_crack_core + 2ℓ/3 (AT1) or + ℓ (AT2), the |∇d|-weighted mean "
          "distance across the optimal damage profile.", _nonnegative,
          derived=lambda c: default_leakoff_coefficient(c)),
        K("wells", list, [], "-",
          "array of tables {position = [x, y], rate, schedule = [[t, rate], ...]}",
          "Injection wells: position (m); rate (m²/s: the total rate per unit thickness, both "
          "wings), or a schedule of [time (s), rate (m²/s)] pairs, piecewise constant from "
          "each time (0 before the first). Each well must sit on an initial crack."),
        # --- natural fractures
        K("natural_fractures", list, [], "m",
          "array of tables {points = [[x, y], ...], seed = 'damage' | 'weak', damage, "
          "toughness_factor}",
          "Pre-existing flaws as polylines of >= 2 points (m) inside the domain, their segments "
          "embedded as mesh edges (unstructured meshes). seed = 'damage': initial damage "
          "d_0 × the optimal profile across the polyline (as damage.initial_cracks, no core), "
          "kept by irreversibility; damage = d_0 in (0, 1], default 1 (an open flaw; < 1 a "
          "partly damaged band). seed = 'weak': G_c × toughness_factor (in (0, 1]) in the cells "
          "within 2 damage.length_scale of the polyline (the AT1 band half-width), times any "
          "heterogeneous G_c; ℓ is kept, so the band's strength and K_IC are sqrt(factor) times "
          "the rock's (docs: hfcoupled/natural_fractures.py). A crack pressure "
          "(damage.crack_pressure) acts on every damaged band, a natural fracture's seeded as "
          "damage too."),
        # --- heterogeneity
        K("heterogeneity.fields", list, [], "-", "array of names from G_c, T, E",
          "Properties drawn from a Weibull law around their nominal value (mean preserved): "
          "G_c (rock.critical_energy_release_rate), T (rock.tensile_strength), E "
          "(rock.young_modulus). Each gets its own field (seeds seed, seed + 1, seed + 2). "
          "With any of them varying, ℓ follows the AT1/AT2 strength relation cell by cell "
          "unless damage.length_scale is given. G_c and T need damage.model = 'local'; E also "
          "acts without damage (drained stiffness; ν, α, M stay uniform).",
          lambda v: all(isinstance(x, str) and x in HETEROGENEOUS_FIELDS for x in v)
          and len(set(v)) == len(v)),
        K("heterogeneity.weibull_shape", float, 5.0, "-", "> 0",
          "Weibull modulus m; heterogeneity index h = sqrt(Γ(1+2/m) − Γ(1+1/m)²)/Γ(1+1/m) "
          "(m = 2, 3, 5, 15 → h = 0.52, 0.36, 0.23, 0.08).", _positive),
        K("heterogeneity.seed", int, 0, "-", ">= 0", "Random seed (same seed, same field on "
          "any number of ranks).", lambda v: v >= 0),
        K("heterogeneity.correlation_length", float, 0.0, "m", ">= 0",
          "0: independent cell values; > 0: Gaussian-copula field with covariance "
          "exp(−r²/ℓ_c²).", _nonnegative),
        # --- time
        K("time.end", float, 1.0, "s", "> 0", "End time.", _positive),
        K("time.dt", float, _REQUIRED, "s", "0 < value <= time.end",
          "First time step. Default: time.end/100.", _positive, derived=lambda c: c["time.end"] / 100),
        K("time.dt_growth", float, 1.0, "-", "1 <= value <= 2",
          "Factor by which Δt grows each step (geometric stepping for consolidation).",
          lambda v: 1 <= v <= 2),
        K("time.dt_min", float, _REQUIRED, "s", "> 0",
          "Smallest step the cap on crack growth (damage.max_crack_growth) may cut back to; "
          "a step of this size is accepted whatever the growth. Default: time.dt/256.",
          _positive, derived=lambda c: c["time.dt"] / 256),
        K("time.dt_max", float, _REQUIRED, "s", "> 0", "Largest time step. Default: time.end.",
          _positive, derived=lambda c: c["time.end"]),
        K("time.scheme", str, "bdf2", "-", "backward_euler | bdf2",
          "Time integrator: first-order backward Euler or second-order variable-step BDF2 "
          "(its first step is backward Euler).", choices=("backward_euler", "bdf2")),
        # --- solver
        K("solver.linear", str, "mumps", "-", "mumps | fieldsplit",
          "Linear solver: MUMPS LU, or GMRES with a fieldsplit preconditioner (GAMG on u with "
          "the rigid-body near-nullspace, GAMG on the pressure Schur complement).",
          choices=("mumps", "fieldsplit")),
        K("solver.fracture_linear", str, "mumps", "-", "mumps | fieldsplit | fieldsplit_amg",
          "Linear solver of the monolithic (u, p_m, p_f) Newton of a fluid-driven fracture "
          "(fracture.flow = lubrication): MUMPS LU, or GMRES (solver.rtol, "
          "solver.max_iterations) with a block-triangular Schur fieldsplit preconditioner of "
          "u and (p_m, p_f), MUMPS LU on the Schur complement approximation "
          "A_pp − A_pu diag(A_uu)⁻¹ A_up and on the u block (fieldsplit: its GMRES "
          "iterations grow with the mesh, about 16, 20, 50 per Newton iteration at 17k, 44k, "
          "140k dofs) or, on the u block, GAMG (rigid-body near-nullspace) combined with "
          "MUMPS on the crack band's rows only (fieldsplit_amg: GAMG alone does not converge "
          "for a cracked body; hfcoupled/coupling.py, BandedAMG). Measured on the one-wing KGD "
          "case at h = ℓ, ℓ/2, ℓ/4 (12k, 30k, 83k dofs): fieldsplit 6.6, 6.4, 51 and "
          "fieldsplit_amg 17, 20, 47 GMRES iterations per Newton iteration (the u block alone "
          "15, 15, 18: what grows is the Schur complement's approximation), on one core 2.6, "
          "1.7, 3.0 times the wall time of mumps.",
          choices=("mumps", "fieldsplit", "fieldsplit_amg")),
        K("solver.rtol", float, 1e-10, "-", "0 < value < 1",
          "Relative residual tolerance of the iterative linear solver.", lambda v: 0 < v < 1),
        K("solver.max_iterations", int, 500, "-", ">= 1",
          "Iteration limit of the iterative linear solver.", lambda v: v >= 1),
        K("solver.newton_max_iterations", int, 50, "-", ">= 1",
          "Most Newton iterations of a (u, p_m[, p_f]) solve; more is a failed step (cut "
          "back). A cored crack band under pressure can take some 30 at its first load "
          "(its split switches as the band opens).", lambda v: v >= 1),
        K("solver.split_active_set", bool, False, "-", "true | false",
          "Solve the (u, p_m[, p_f]) Newton with the volumetric-deviatoric split's state "
          "frozen per cell (tension where tr ε >= 0, else compression), update the states "
          "from the solution and solve again until none switches; a cell that switches "
          "3 times in one solve is held in tension (open; counted in timeseries.csv, "
          "split_frozen_cells), and damage is driven by the frozen states' ψ⁺. The "
          "stress is then linear in u for a fixed d: the split's kink cannot make Newton "
          "cycle, as it did at the tip of a viscosity-dominated crack whose fluid suction "
          "closes the band (docs/validation.md, KGD M vertex). On the KGD demo's first 8 s: 142 Newton "
          "iterations against 247, l(t) and p_well(t) within 0.1 %. Needs damage.split = "
          "'volumetric_deviatoric'."),
        K("solver.monitor", bool, False, "-", "true | false",
          "Print a line per iteration of the (u, p_m, p_f) Newton (rank 0, before the "
          "step's own line): the residual's norm by field (u, p_m, p_f), the "
          "lubrication-mesh vertex with the largest fracture-pressure residual (position, "
          "aperture, pressure), how many vertices have a negative aperture and the largest "
          "pressure change of the iteration; and a line per staggered iteration with its "
          "max |Δd|: to see which field and where a failing step struggles. "
          "fracture.flow = 'lubrication' only."),
        # --- output
        K("output.times", list, [], "s", "array of times in (0, time.end]",
          "Times the stepper lands on exactly; fields and profiles are written there.",
          lambda v: all(isinstance(t, (int, float)) and not isinstance(t, bool) and t > 0
                        for t in v)),
        K("output.fields_every", int, 0, "-", ">= 0",
          "Also write fields every N steps (0: only at output.times and the end).",
          lambda v: v >= 0),
        K("output.profiles", list, [], "-", "array of tables {name, start, end, points}",
          "Line profiles written to profiles/NAME.csv at output times: name (string), start "
          "and end ([x, y] in m), points (integer >= 2, default 101)."),
        K("output.plots", bool, True, "-", "true | false", "Write PNG plots."),
        K("output.checkpoint_every", int, 10, "-", ">= 0",
          "Write checkpoint.pkl (the whole state, to continue with `hfcoupled run --restart`) "
          "every N steps, besides at every field output (0: only there).",
          lambda v: v >= 0),
    ]
    for side in SIDES:
        keys += [
            K(f"boundary.{side}.mechanical", str, "free", "-", " | ".join(MECHANICAL_CONDITIONS),
              "free: in-situ traction kept; roller: zero normal displacement; fixed: u = 0; "
              "traction: in-situ traction plus normal_stress (and shear_stress); rigid_plate: "
              "uniform normal displacement carrying the total normal force `force`; "
              "displacement: normal displacement displacement_rate · t, tangential free.",
              choices=MECHANICAL_CONDITIONS),
            K(f"boundary.{side}.normal_stress", float, 0.0, "Pa", "any number",
              "traction: normal load added to the in-situ traction at t = 0+, compression "
              "positive."),
            K(f"boundary.{side}.normal_stress_rate", float, 0.0, "Pa/s", "any number",
              "traction: rate of the normal load, which is normal_stress + "
              "normal_stress_rate · t."),
            K(f"boundary.{side}.shear_stress", float, 0.0, "Pa", "any number",
              "traction: tangential load, positive along the counter-clockwise tangent."),
            K(f"boundary.{side}.force", float, 0.0, "N/m", "any number",
              "rigid_plate: total normal force per unit thickness applied at t = 0+, "
              "compression positive."),
            K(f"boundary.{side}.displacement_rate", float, 0.0, "m/s", "any number",
              "displacement: normal displacement rate, outward positive (u_n = rate · t)."),
            K(f"boundary.{side}.hydraulic", str, "no_flow", "-", " | ".join(HYDRAULIC_CONDITIONS),
              "no_flow: zero flux; drained: p_m = pressure.", choices=HYDRAULIC_CONDITIONS),
            K(f"boundary.{side}.pressure", float, _REQUIRED, "Pa", ">= 0",
              "drained: boundary pore pressure. Default: insitu.pore_pressure.", _nonnegative,
              derived=lambda c: c["insitu.pore_pressure"]),
        ]
    return keys


SCHEMA: dict[str, Key] = {key.name: key for key in _keys()}
PROFILE_KEYS = {"name": str, "start": list, "end": list, "points": int}


def _flatten(table: dict, prefix: str = "") -> dict[str, Any]:
    flat = {}
    for name, value in table.items():
        dotted = f"{prefix}{name}"
        if isinstance(value, dict) and dotted not in SCHEMA:  # a key given a table: type error
            flat.update(_flatten(value, dotted + "."))
        else:
            flat[dotted] = value
    return flat


def _unflatten(flat: dict[str, Any]) -> dict:
    nested: dict = {}
    for dotted, value in flat.items():
        *parents, leaf = dotted.split(".")
        node = nested
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = value
    return nested


@dataclass
class Case:
    """A validated case: every key of :data:`SCHEMA` resolved to a value.

    Index with the dotted name (``case["rock.young_modulus"]``) or by attribute
    (``case.rock.young_modulus``). ``case.source`` is the file it came from, if any.
    """

    values: dict[str, Any]
    source: Path | None = None
    explicit: set[str] = field(default_factory=set)

    def __getitem__(self, name: str) -> Any:
        return self.values[name]

    def __getattr__(self, section: str):
        if section.startswith("_") or section in ("values", "source", "explicit"):
            raise AttributeError(section)
        prefix = section + "."
        sub = {k[len(prefix):]: v for k, v in self.values.items() if k.startswith(prefix)}
        if not sub:
            raise AttributeError(section)
        return _Section(sub)

    def to_dict(self) -> dict:
        """The nested table of all resolved values (what case.toml holds)."""
        return _unflatten(self.values)

    def to_toml(self) -> str:
        return tomli_w.dumps(self.to_dict())

    def given_toml(self) -> str:
        """Only the keys that were given (not defaults or derived values): the case file that
        :func:`from_dict` reads back to this case, defaults, derivations and checks alike."""
        return tomli_w.dumps(_unflatten({k: self.values[k] for k in self.explicit}))

    def describe(self) -> str:
        """Human-readable listing: every key with its value, unit and whether it is a default."""
        lines = []
        width = max(len(k) for k in self.values)
        for name, value in self.values.items():
            key = SCHEMA[name]
            unit = "" if key.unit == "-" else key.unit
            origin = "" if name in self.explicit else "  (default)"
            lines.append(f"{name:<{width}}  {value!r} {unit}{origin}".rstrip())
        return "\n".join(lines)

    def with_overrides(self, overrides: dict[str, Any]) -> "Case":
        """A new validated case with some dotted keys replaced."""
        raw = _unflatten({k: self.values[k] for k in self.explicit})
        for name, value in overrides.items():
            node = raw
            *parents, leaf = name.split(".")
            for part in parents:
                node = node.setdefault(part, {})
            node[leaf] = value
        return from_dict(raw, source=self.source)


class _Section:
    def __init__(self, values: dict[str, Any]):
        self._values = values

    def __getattr__(self, name: str):
        if name in self._values:
            return self._values[name]
        prefix = name + "."
        sub = {k[len(prefix):]: v for k, v in self._values.items() if k.startswith(prefix)}
        if not sub:
            raise AttributeError(name)
        return _Section(sub)


def from_dict(table: dict, source: Path | None = None) -> Case:
    """Validate a nested table (as parsed from TOML) into a :class:`Case`."""
    flat = _flatten(copy.deepcopy(table))
    errors = []
    values: dict[str, Any] = {}
    for name, value in flat.items():
        key = SCHEMA.get(name)
        if key is None and any(k.startswith(name + ".") for k in SCHEMA):
            errors.append(f"{name} = {value!r} is not allowed: [{name}] is a table of keys")
            continue
        if key is None:
            errors.append(f"{name} is not a known key ({_suggest(name)})")
            continue
        try:
            values[name] = key.validate(value)
        except CaseError as err:
            errors.append(str(err))
    if errors:
        raise CaseError(_header(source) + "\n".join(errors))
    explicit = set(values)
    for name, key in SCHEMA.items():
        if name not in values and key.derived is None:
            values[name] = copy.deepcopy(key.default)
    case = Case({}, source, explicit)
    case.values = values
    for name, key in SCHEMA.items():  # derived defaults, in schema order
        if name not in values:
            values[name] = key.derived(case)
    case.values = {name: values[name] for name in SCHEMA}
    errors = _cross_checks(case)
    if errors:
        raise CaseError(_header(source) + "\n".join(errors))
    return case


def _header(source: Path | None) -> str:
    return f"invalid case {source}:\n" if source else "invalid case:\n"


def _suggest(name: str) -> str:
    import difflib

    close = difflib.get_close_matches(name, SCHEMA, n=1)
    section = name.split(".")[0]
    if close:
        return f"did you mean {close[0]}?"
    known = sorted({k.split(".")[0] for k in SCHEMA})
    if section not in known:
        return f"known sections: {', '.join(known)}"
    return "see docs/case-format.md"


def _cross_checks(case: Case) -> list[str]:
    """Checks that involve more than one key."""
    errors = []
    c = case
    if c["insitu.s_hmin"] > c["insitu.s_hmax"]:
        errors.append(f"insitu.s_hmin = {c['insitu.s_hmin']!r} Pa is not allowed: must be <= "
                      f"insitu.s_hmax = {c['insitu.s_hmax']!r} Pa")
    irwin = c["rock.fracture_toughness"] ** 2 * (1 - c["rock.poisson_ratio"] ** 2) / c[
        "rock.young_modulus"]
    if ({"rock.fracture_toughness", "rock.critical_energy_release_rate"} <= case.explicit
            and not math.isclose(c["rock.critical_energy_release_rate"], irwin, rel_tol=1e-9)):
        errors.append(f"rock.critical_energy_release_rate = "
                      f"{c['rock.critical_energy_release_rate']!r} J/m^2 is not allowed together "
                      f"with rock.fracture_toughness = {c['rock.fracture_toughness']!r} Pa m^0.5: "
                      f"they must agree, G_c = K_IC² (1 − ν²)/E = {irwin:.6g} J/m^2; give one")
    damage_only = [x for x in c["heterogeneity.fields"] if x in ("G_c", "T")]
    if damage_only and c["damage.model"] == "none":
        errors.append(f"heterogeneity.fields = {c['heterogeneity.fields']!r} is not allowed with "
                      "damage.model = 'none': G_c and T only act through the damage field "
                      "(E alone is allowed)")
    if c["heterogeneity.fields"] and c["case.benchmark"] != "none":
        errors.append(f"heterogeneity.fields = {c['heterogeneity.fields']!r} is not allowed with "
                      f"case.benchmark = {c['case.benchmark']!r}: the analytical solution is "
                      "for uniform rock")
    if "T" in c["heterogeneity.fields"] and "damage.length_scale" in case.explicit:
        errors.append("heterogeneity.fields contains 'T' while damage.length_scale is given: a "
                      "fixed ℓ cannot honour a varying strength; leave damage.length_scale out")
    if c["rock.compressive_strength"] <= c["rock.tensile_strength"]:
        errors.append(f"rock.compressive_strength = {c['rock.compressive_strength']!r} Pa is not "
                      f"allowed: must be > rock.tensile_strength = {c['rock.tensile_strength']!r} Pa")
    if c["time.dt_min"] > c["time.dt"]:
        errors.append(f"time.dt_min = {c['time.dt_min']!r} s is not allowed: must be <= "
                      f"time.dt = {c['time.dt']!r} s")
    if c["time.dt"] > c["time.end"]:
        errors.append(f"time.dt = {c['time.dt']!r} s is not allowed: must be <= time.end = "
                      f"{c['time.end']!r} s")
    for t in c["output.times"]:
        if t > c["time.end"]:
            errors.append(f"output.times contains {t!r} s: times must lie in (0, time.end = "
                          f"{c['time.end']!r} s]")
    if c["domain.mesh_size"] > min(c["domain.width"], c["domain.height"]):
        errors.append(f"domain.mesh_size = {c['domain.mesh_size']!r} m is not allowed: must be "
                      f"<= min(domain.width, domain.height)")
    errors += _check_profiles(c["output.profiles"], c["domain.width"], c["domain.height"])
    errors += _check_cracks(c["damage.initial_cracks"], c["domain.width"], c["domain.height"])
    errors += _check_natural_fractures(case)
    errors += _check_refinements(c)
    for side in SIDES:
        name = f"boundary.{side}.normal_stress_rate"
        if c[name] != 0 and c[f"boundary.{side}.mechanical"] != "traction":
            errors.append(f"{name} = {c[name]!r} Pa/s is not allowed with boundary.{side}."
                          f"mechanical = {c[f'boundary.{side}.mechanical']!r}: only traction "
                          "sides take a normal load")
    for name in ("damage.crack_pressure", "damage.crack_pressure_rate",
                 "damage.stop_crack_length", "damage.max_crack_growth"):
        if c[name] != 0 and c["damage.model"] == "none":
            errors.append(f"{name} = {c[name]!r} is not allowed with damage.model = 'none': "
                          "it acts on the damage field")
    if (c["damage.initial_cracks"] and c["heterogeneity.fields"]
            and "damage.length_scale" not in case.explicit):
        errors.append("damage.initial_cracks with heterogeneity.fields needs damage.length_scale "
                      "(the crack profile is drawn with one ℓ; without it ℓ varies per cell)")
    if c["damage.initial_cracks"] and c["damage.model"] == "none":
        errors.append("damage.initial_cracks is not allowed with damage.model = 'none'")
    if c["damage.staggering"] == "one_pass":
        for name, plain in (("damage.acceleration_depth", 0), ("damage.relaxation", 1.0)):
            if c[name] != plain:
                errors.append(f"{name} = {c[name]!r} is not allowed with damage.staggering = "
                              f"'one_pass' (allowed: {plain!r}): it acts on the staggered "
                              "iterations, which one_pass does not run")
        if c["damage.model"] == "none":
            errors.append("damage.staggering = 'one_pass' is not allowed with damage.model = "
                          "'none': it stages the damage solve")
    if c["solver.monitor"] and c["fracture.flow"] != "lubrication":
        errors.append(f"solver.monitor = true is not allowed with fracture.flow = "
                      f"{c['fracture.flow']!r}: it reports the (u, p_m, p_f) Newton of "
                      "fracture.flow = 'lubrication'")
    if c["solver.split_active_set"] and c["damage.model"] == "none":
        errors.append("solver.split_active_set = true is not allowed with damage.model = "
                      "'none': it acts on the damage split")
    elif c["solver.split_active_set"] and c["damage.split"] != "volumetric_deviatoric":
        errors.append(f"solver.split_active_set = true is not allowed with damage.split = "
                      f"{c['damage.split']!r}: it needs 'volumetric_deviatoric'")
    constrained = [s for s in SIDES if c[f"boundary.{s}.mechanical"] in (
        "fixed", "roller", "rigid_plate", "displacement")]
    if not constrained:
        errors.append("boundary.*.mechanical: at least one side must be fixed, roller, "
                      "rigid_plate or displacement, otherwise rigid-body motion is free")
    plates = [s for s in SIDES if c[f"boundary.{s}.mechanical"] == "rigid_plate"]
    if len(plates) > 1:
        errors.append(f"boundary.*.mechanical: at most one rigid_plate side is supported, got "
                      f"{', '.join(plates)}")
    errors += _fracture_checks(case)
    errors += _benchmark_checks(c)
    return errors


def _fracture_checks(case: "Case") -> list[str]:
    """fracture.*, wells, leakoff.* and fluid.* of the fracture flow."""
    c, errors = case, []
    flow = c["fracture.flow"]
    newtonian = {"fluid.power_law_index": 1.0, "fluid.consistency": c["fluid.viscosity"]}
    for name, value in newtonian.items():
        if c[name] != value and c["fluid.rheology"] != "power_law":
            errors.append(f"{name} = {c[name]!r} is not allowed with fluid.rheology = "
                          f"{c['fluid.rheology']!r}: it belongs to the power-law fluid")
    if c["leakoff.model"] != "coupled" and c["leakoff.coefficient"] != \
            default_leakoff_coefficient(c):  # (a written-out case repeats the default)
        errors.append(f"leakoff.coefficient = {c['leakoff.coefficient']!r} m/(Pa s) is not "
                      f"allowed with leakoff.model = {c['leakoff.model']!r}: it belongs to the "
                      "coupled leak-off (leakoff.model = 'coupled')")
    for name in ("leakoff.carter_coefficient", "leakoff.initial_crack_age"):
        if c[name] != 0 and c["leakoff.model"] != "carter":
            errors.append(f"{name} = {c[name]!r} is not allowed with leakoff.model = "
                          f"{c['leakoff.model']!r}: it belongs to the Carter leak-off "
                          "(leakoff.model = 'carter')")
    if flow == "pressure" and c["leakoff.model"] == "coupled":
        errors.append("leakoff.model = 'coupled' is not allowed with fracture.flow = "
                      "'pressure': the leak-off needs the fluid balance of fracture.flow = "
                      "'lubrication'")
    if flow == "none":
        for name in ("wells", "leakoff.model", "fracture.initial_pressure_profile"):
            if name in case.explicit and c[name] not in ([], "none"):
                errors.append(f"{name} = {c[name]!r} is not allowed with fracture.flow = 'none': "
                              "set fracture.flow = 'lubrication' for fluid in the fractures")
        return errors
    if c["damage.model"] == "none":
        errors.append(f"fracture.flow = {flow!r} is not allowed with damage.model = 'none': "
                      "the fractures are the damage field's")
    if not c["wells"] and flow == "lubrication":
        errors.append("fracture.flow = 'lubrication' needs at least one entry in wells")
    if c["fracture.initial_pressure_profile"] and "fracture.initial_pressure" in case.explicit:
        errors.append("fracture.initial_pressure and fracture.initial_pressure_profile are both "
                      "given: give one (the profile replaces the uniform pressure)")
    if flow == "pressure" and c["fracture.initial_pressure_profile"]:
        errors.append("fracture.initial_pressure_profile is not allowed with fracture.flow = "
                      "'pressure': its distances are from the nearest well (fracture.flow = "
                      "'lubrication')")
    if c["wells"] and flow == "pressure":
        errors.append("wells is not allowed with fracture.flow = 'pressure' (no flow): use "
                      "fracture.flow = 'lubrication'")
    if not c["damage.initial_cracks"]:
        errors.append(f"fracture.flow = {flow!r} needs damage.initial_cracks: each well "
                      "must sit on an initial crack")
    for name in ("insitu.s_hmax", "insitu.s_hmin"):
        if c[name] != 0:
            errors.append(f"{name} = {c[name]!r} Pa is not allowed with fracture.flow = "
                          f"{flow!r} yet: must be 0. The face load p_f is spread over the "
                          "damage band by ∇d while the in-situ stress the band releases is "
                          "spread by its degradation; the mismatch puts the band's flanks in "
                          "tension of order σ_0 and they break (a trial with 10 MPa in situ "
                          "and 10.5 MPa in the crack widened its band from 0.38 to 0.60 m "
                          "of crack length at the first load). Give net pressures instead "
                          "(fracture.initial_pressure above σ_0 as p_f − σ_0); issue #4")
            break
    if c["damage.crack_pressure"] != 0 or c["damage.crack_pressure_rate"] != 0:
        errors.append(f"damage.crack_pressure is not allowed with fracture.flow = {flow!r}: "
                      "the fluid in the fractures sets the pressure on their faces")
    if any(c[f"boundary.{s}.mechanical"] == "rigid_plate" for s in SIDES):
        errors.append(f"boundary.*.mechanical = 'rigid_plate' is not allowed with "
                      f"fracture.flow = {flow!r}")
    width, height = c["domain.width"], c["domain.height"]
    for i, well in enumerate(c["wells"]):
        where = f"wells[{i}]"
        if not isinstance(well, dict) or "position" not in well or not set(well) <= WELL_KEYS:
            errors.append(f"{where} = {well!r} is not allowed: must be a table {{position = "
                          "[x, y], rate}} or {position = [x, y], schedule = [[t, rate], ...]}")
            continue
        if e := _point_error(f"{where}.position", well["position"], width, height):
            errors.append(e)
        if ("rate" in well) == ("schedule" in well):
            errors.append(f"{where}: give exactly one of rate (m²/s) and schedule")
        rate = well.get("rate", 0.0)
        if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not rate >= 0:
            errors.append(f"{where}.rate = {rate!r} m²/s is not allowed: must be a number >= 0")
        schedule = well.get("schedule", [])
        valid = isinstance(schedule, list) and all(
            isinstance(e, list) and len(e) == 2 and all(
                isinstance(x, (int, float)) and not isinstance(x, bool) and x >= 0 for x in e)
            for e in schedule)
        times = [e[0] for e in schedule] if valid else []
        if not valid or any(b <= a for a, b in zip(times, times[1:])):
            errors.append(f"{where}.schedule = {schedule!r} is not allowed: must be [[t, rate], "
                          "...] with times (s) increasing and rates (m²/s) >= 0")
    return errors


def default_leakoff_coefficient(case: "Case") -> float:
    """λ_L = 2 k/(μ b) (m/(Pa s)): the leakoff.coefficient default (see its entry)."""
    profile = 2 / 3 if case["damage.functional"] == "AT1" else 1.0
    distance = case["damage.initial_crack_core"] + profile * case["damage.length_scale"]
    return 2 * case["rock.permeability"] / (case["fluid.viscosity"] * distance)


def damage_mesh_size(case: "Case") -> float:
    """h where damage is resolved (m): the finest refinement's size, else domain.mesh_size.
    (Used by derived defaults, before the refinements are checked: malformed ones are
    skipped here and reported by the checks.)"""
    sizes = [r["mesh_size"] for r in case["domain.refinements"] if isinstance(r, dict)
             and isinstance(r.get("mesh_size"), (int, float)) and r["mesh_size"] > 0]
    return min(sizes) if sizes else case["domain.mesh_size"]


def _strength_length_scale(c: "Case") -> float:
    from .damage import length_scale_from_strength

    return length_scale_from_strength(
        c["damage.functional"], c["rock.critical_energy_release_rate"], c["rock.young_modulus"],
        c["rock.poisson_ratio"], c["rock.tensile_strength"])


def _point_error(where: str, point, width: float, height: float) -> str:
    """The message for a point that is not [x, y] (m) inside the domain, else ''."""
    if (isinstance(point, list) and len(point) == 2 and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in point)
            and 0 <= point[0] <= width and 0 <= point[1] <= height):
        return ""
    return (f"{where} = {point!r} m is not allowed: must be [x, y] inside [0, {width!r}] x "
            f"[0, {height!r}]")


def _check_cracks(cracks: list, width: float, height: float) -> list[str]:
    errors = []
    for i, crack in enumerate(cracks):
        where = f"damage.initial_cracks[{i}]"
        if not isinstance(crack, dict) or set(crack) != {"start", "end"}:
            errors.append(f"{where} = {crack!r} is not allowed: must be a table "
                          "{start = [x, y], end = [x, y]}")
            continue
        errors += [e for end in ("start", "end")
                   if (e := _point_error(f"{where}.{end}", crack[end], width, height))]
        if crack["start"] == crack["end"]:
            errors.append(f"{where}: start and end are the same point {crack['start']!r}")
    return errors


def _check_natural_fractures(case: "Case") -> list[str]:
    """natural_fractures: the tables, their points and factors, and what they may be used with."""
    c, errors = case, []
    fractures = c["natural_fractures"]
    width, height = c["domain.width"], c["domain.height"]
    form = ("{points = [[x, y], ...], seed = 'damage', damage} or {points = [[x, y], ...], "
            "seed = 'weak', toughness_factor}")
    for i, fracture in enumerate(fractures):
        where = f"natural_fractures[{i}]"
        if not isinstance(fracture, dict) or not {"points", "seed"} <= set(fracture) \
                or not set(fracture) <= NATURAL_FRACTURE_KEYS:
            errors.append(f"{where} = {fracture!r} is not allowed: must be a table {form}")
            continue
        points, seed = fracture["points"], fracture["seed"]
        if not isinstance(points, list) or len(points) < 2:
            errors.append(f"{where}.points = {points!r} m is not allowed: must be a list of "
                          ">= 2 points [x, y]")
        else:
            point_errors = [e for j, p in enumerate(points)
                            if (e := _point_error(f"{where}.points[{j}]", p, width, height))]
            errors += point_errors
            if not point_errors:
                errors += [f"{where}.points[{j + 1}] = {b!r} m is not allowed: the same point "
                           f"as points[{j}] (a segment of zero length)"
                           for j, (a, b) in enumerate(zip(points, points[1:])) if a == b]
        if seed not in NATURAL_FRACTURE_SEEDS:
            errors.append(f"{where}.seed = {seed!r} is not allowed: must be one of "
                          f"{', '.join(NATURAL_FRACTURE_SEEDS)}")
            continue
        value_key, other = (("damage", "toughness_factor") if seed == "damage"
                            else ("toughness_factor", "damage"))
        if other in fracture:
            errors.append(f"{where}.{other} = {fracture[other]!r} is not allowed with seed = "
                          f"{seed!r}: give {value_key}")
        if seed == "weak" and value_key not in fracture:
            errors.append(f"{where}: seed = 'weak' needs toughness_factor in (0, 1] (G_c of "
                          "the band = factor × G_c)")
        value = fracture.get(value_key, 1.0)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value <= 1:
            errors.append(f"{where}.{value_key} = {value!r} is not allowed: must be a number "
                          "in (0, 1]")
    if not fractures:
        return errors
    if c["damage.model"] == "none":
        errors.append("natural_fractures is not allowed with damage.model = 'none': they are "
                      "seeded in the damage field or its G_c")
    if c["case.benchmark"] == "kgd":
        if kgd_path_band(c) is None:
            errors.append(f"natural_fractures = {fractures!r} is not allowed with "
                          "case.benchmark = 'kgd' but as "
                          "the crack's path: one table with seed = 'weak' whose polyline runs "
                          "along damage.initial_cracks[0]'s line and covers it (the KGD "
                          "solutions have a straight crack and no other flaw)")
    elif c["case.benchmark"] != "none":
        errors.append(f"natural_fractures is not allowed with case.benchmark = "
                      f"{c['case.benchmark']!r}: the analytical solution has no natural "
                      "fracture")
    seeds = {f.get("seed") for f in fractures if isinstance(f, dict)}
    if ("damage" in seeds and c["heterogeneity.fields"]
            and "damage.length_scale" not in case.explicit):
        errors.append("natural_fractures seeded as damage with heterogeneity.fields needs "
                      "damage.length_scale (the damage profile is drawn with one ℓ; without it "
                      "ℓ varies per cell)")
    if "damage" in seeds and c["fracture.flow"] != "none":
        errors.append(f"natural_fractures seeded as damage are not allowed with fracture.flow "
                      f"= {c['fracture.flow']!r} yet: a damaged natural fracture would join "
                      "the lubrication mesh when the fracture reaches it, which is not tested; "
                      "seed it as 'weak'")
    return errors


def _check_refinements(c: "Case") -> list[str]:
    errors = []
    width, height = c["domain.width"], c["domain.height"]
    if c["domain.refinements"] and c["domain.structured"]:
        errors.append("domain.refinements is not allowed with domain.structured = true: local "
                      "refinement needs an unstructured (gmsh) mesh")
    for i, band in enumerate(c["domain.refinements"]):
        where = f"domain.refinements[{i}]"
        if not isinstance(band, dict) or not (
                {"start", "end", "mesh_size", "width"} <= set(band)
                <= {"start", "end", "mesh_size", "width", "embed"}):
            errors.append(f"{where} = {band!r} is not allowed: must be a table "
                          "{start = [x, y], end = [x, y], mesh_size, width[, embed]}")
            continue
        if not isinstance(band.get("embed", False), bool):
            errors.append(f"{where}.embed = {band['embed']!r} is not allowed: must be true or "
                          "false")
        errors += [e for end in ("start", "end")
                   if (e := _point_error(f"{where}.{end}", band[end], width, height))]
        size = band["mesh_size"]
        if (isinstance(size, bool) or not isinstance(size, (int, float))
                or not 0 < size <= c["domain.mesh_size"]):
            errors.append(f"{where}.mesh_size = {size!r} m is not allowed: must be a number in "
                          f"(0, domain.mesh_size = {c['domain.mesh_size']!r}]")
        if isinstance(band["width"], bool) or not isinstance(band["width"], (int, float)) \
                or band["width"] < 0:
            errors.append(f"{where}.width = {band['width']!r} m is not allowed: must be a "
                          "number >= 0")
    return errors


def _check_profiles(profiles: list, width: float, height: float) -> list[str]:
    errors = []
    for i, profile in enumerate(profiles):
        where = f"output.profiles[{i}]"
        if not isinstance(profile, dict):
            errors.append(f"{where} = {profile!r} is not allowed: must be a table "
                          "{name, start, end, points}")
            continue
        for name in profile:
            if name not in PROFILE_KEYS:
                errors.append(f"{where}.{name} is not a known key (allowed: "
                              f"{', '.join(PROFILE_KEYS)})")
        if not isinstance(profile.get("name"), str) or not profile.get("name", "").isidentifier():
            errors.append(f"{where}.name = {profile.get('name')!r} is not allowed: must be a "
                          "string of letters, digits and underscores")
        for end in ("start", "end"):
            point = profile.get(end)
            if not (isinstance(point, list) and len(point) == 2 and all(
                    isinstance(x, (int, float)) and not isinstance(x, bool) for x in point)):
                errors.append(f"{where}.{end} = {point!r} m is not allowed: must be [x, y]")
            elif not (0 <= point[0] <= width and 0 <= point[1] <= height):
                errors.append(f"{where}.{end} = {point!r} m is not allowed: must lie in the "
                              f"domain [0, {width!r}] x [0, {height!r}] m")
        points = profile.setdefault("points", 101)
        if isinstance(points, bool) or not isinstance(points, int) or points < 2:
            errors.append(f"{where}.points = {points!r} is not allowed: must be an integer >= 2")
    return errors


def _benchmark_checks(c: Case) -> list[str]:
    """The analytical solutions hold only for their own set-up: say so before running."""
    bench = c["case.benchmark"]
    want: dict[str, Any] = {}
    if bench == "terzaghi":
        want = {"boundary.top.mechanical": "traction", "boundary.top.hydraulic": "drained",
                "boundary.bottom.mechanical": "fixed", "boundary.bottom.hydraulic": "no_flow",
                "boundary.left.mechanical": "roller", "boundary.left.hydraulic": "no_flow",
                "boundary.right.mechanical": "roller", "boundary.right.hydraulic": "no_flow",
                "boundary.top.shear_stress": 0.0}
    elif bench == "mandel":
        want = {"boundary.top.mechanical": "rigid_plate", "boundary.top.hydraulic": "no_flow",
                "boundary.bottom.mechanical": "roller", "boundary.bottom.hydraulic": "no_flow",
                "boundary.left.mechanical": "roller", "boundary.left.hydraulic": "no_flow",
                "boundary.right.mechanical": "free", "boundary.right.hydraulic": "drained"}
    elif bench == "griffith":
        want = {"boundary.bottom.mechanical": "roller", "boundary.left.mechanical": "roller",
                "boundary.right.mechanical": "free",
                "boundary.top.mechanical": "free" if c["damage.crack_pressure_rate"] > 0
                else "traction"}
    errors = [f"{name} = {c[name]!r} is not allowed with case.benchmark = {bench!r}: "
              f"the analytical solution needs {value!r}" for name, value in want.items()
              if c[name] != value]
    if bench == "griffith":
        errors += _griffith_checks(c)
    if bench == "kgd":
        errors += _kgd_checks(c)
    if bench != "none":
        for name in ("insitu.s_hmax", "insitu.s_hmin"):
            if c[name] != c["insitu.s_hmin"]:
                errors.append(f"{name}: case.benchmark = {bench!r} needs an isotropic in-situ "
                              "stress (s_hmax = s_hmin)")
                break
        drained = [s for s in SIDES if c[f"boundary.{s}.hydraulic"] == "drained"]
        for side in drained:
            if c[f"boundary.{side}.pressure"] != c["insitu.pore_pressure"]:
                errors.append(f"boundary.{side}.pressure = {c[f'boundary.{side}.pressure']!r} Pa "
                              f"is not allowed with case.benchmark = {bench!r}: must equal "
                              "insitu.pore_pressure")
    return errors


def _kgd_checks(c: Case) -> list[str]:
    """One well at a constant rate on one initial crack, fluid flow in the fracture, and no
    leak-off into the matrix (none, or Carter's: the references have no matrix)."""
    errors = []
    if c["fracture.flow"] != "lubrication":
        errors.append(f"fracture.flow = {c['fracture.flow']!r} is not allowed with "
                      "case.benchmark = 'kgd': the solution needs 'lubrication'")
    if c["leakoff.model"] == "coupled":
        # the default with lubrication: a 'permeability = 1e-20' rock is no impermeable rock
        # for water (demos/kgd.toml at 0.06 cP lost 5.5 % of its fluid into the matrix by
        # t = 30 s, more with ℓ halved: λ_L ∝ 1/ℓ), and the comparison went wrong silently
        errors.append("leakoff.model = 'coupled' is not allowed with case.benchmark = 'kgd': "
                      "its references have no fluid lost into the matrix (the impermeable "
                      "toughness–viscosity solution, or the leak-off vertex with 'carter'); "
                      "set leakoff.model = 'none' for an impermeable rock, or 'carter'")
    wells = c["wells"]
    if len(wells) != 1 or "rate" not in wells[0]:
        errors.append(f"wells = {wells!r} is not allowed with case.benchmark = 'kgd': it "
                      "needs exactly one well with a constant rate (no schedule)")
    if len(c["damage.initial_cracks"]) != 1:
        errors.append(f"damage.initial_cracks has {len(c['damage.initial_cracks'])} cracks: "
                      "case.benchmark = 'kgd' needs exactly one, through the well")
    elif len(wells) == 1 and "position" in wells[0] and kgd_mirrored(c):
        crack = c["damage.initial_cracks"][0]
        if c["boundary.left.mechanical"] != "roller":
            errors.append(f"wells[0].position = {wells[0]['position']!r} is on the left side: "
                          "case.benchmark = 'kgd' then models one wing of the fracture, the "
                          "left side its symmetry line, which needs boundary.left.mechanical = "
                          f"'roller' (not {c['boundary.left.mechanical']!r})")
        if crack["start"] != wells[0]["position"] or crack["end"][1] != crack["start"][1] \
                or crack["end"][0] <= crack["start"][0]:
            errors.append(f"damage.initial_cracks[0] = {crack!r} is not allowed with the well "
                          "on the left side (one wing of a KGD fracture): it must start at "
                          "the well and run along +x")
    return errors


def kgd_path_band(c: "Case") -> dict | None:
    """The weak band (natural_fractures' only table, seed = 'weak') that a KGD crack runs in,
    or None if there is no such band: its polyline lies on the line of
    damage.initial_cracks[0] (within 1e-9 of the domain's size) and covers that crack.

    It prescribes the crack's path, as the KGD solutions do (a straight crack): where the
    band's G_c is a fraction of the rock's around it, the crack cannot leave it. (Without it
    the M-vertex trial's crack branched at its tip under the suction the viscous fluid holds
    there, docs/validation.md.) The crack's toughness is then the band's, sqrt(factor) ×
    rock.fracture_toughness (:func:`kgd_toughness`)."""
    fractures, cracks = c["natural_fractures"], c["damage.initial_cracks"]
    if len(fractures) != 1 or len(cracks) != 1 or fractures[0].get("seed") != "weak":
        return None
    (x0, y0), (x1, y1) = cracks[0]["start"], cracks[0]["end"]
    length = math.hypot(x1 - x0, y1 - y0)
    ax, ay = (x1 - x0) / length, (y1 - y0) / length
    tolerance = 1e-9 * max(c["domain.width"], c["domain.height"])
    offsets = [((x - x0) * ax + (y - y0) * ay, (y - y0) * ax - (x - x0) * ay)
               for x, y in fractures[0]["points"]]
    if max(abs(normal) for _, normal in offsets) > tolerance:
        return None
    along = [s for s, _ in offsets]
    if min(along) > tolerance or max(along) < length - tolerance:
        return None
    return fractures[0]


def kgd_toughness(c: "Case") -> float:
    """K_IC (Pa m^0.5) of the KGD crack: rock.fracture_toughness, or that of the weak band
    it runs in (:func:`kgd_path_band`), sqrt(toughness_factor) times it."""
    band = kgd_path_band(c)
    factor = 1.0 if band is None else float(band["toughness_factor"])
    return c["rock.fracture_toughness"] * factor ** 0.5


def kgd_mirrored(c: "Case") -> bool:
    """A KGD case whose well lies on the left side (x = 0): the domain is the right half of
    the plane, its left side the symmetry line, and the run models one wing (its well rate
    is half the total)."""
    return float(c["wells"][0]["position"][0]) == 0.0


@dataclass(frozen=True)
class GriffithCrack:
    """The Griffith benchmark's crack, in the plate it is a part of.

    The domain may be the whole plate or, using its symmetry, a half or a quarter of it: a crack
    drawn along the bottom side (a roller, its symmetry line) has half its damage band in the
    domain; a crack starting at x = 0 (the left side, a roller) is the right half of a centre
    crack of a plate twice as wide.
    """

    half_length: float   #: a (m), of the whole crack
    plate_width: float   #: W (m), of the whole plate
    mirrored_x: bool     #: the domain is the right half (x >= 0) of the plate
    mirrored_y: bool     #: the domain is the upper half (y >= 0): the crack lies on y = 0
    centre: tuple[float, float]  #: the whole crack's centre (m), in the domain's coordinates

    @property
    def copies(self) -> int:
        """How many times the domain's part of the band makes the whole crack's: 1, 2 or 4."""
        return (2 if self.mirrored_x else 1) * (2 if self.mirrored_y else 1)


def griffith_crack(c: "Case") -> GriffithCrack:
    """The crack of a Griffith case (call after :func:`_griffith_checks` found no error)."""
    crack = c["damage.initial_cracks"][0]
    (x0, y0), (x1, y1) = crack["start"], crack["end"]
    mirrored_x = min(x0, x1) == 0.0
    length = abs(x1 - x0)
    return GriffithCrack(half_length=length if mirrored_x else length / 2,
                         plate_width=c["domain.width"] * (2 if mirrored_x else 1),
                         mirrored_x=mirrored_x, mirrored_y=y0 == y1 == 0.0,
                         centre=(0.0 if mirrored_x else (x0 + x1) / 2, y0))


def _griffith_checks(c: Case) -> list[str]:
    """One straight horizontal crack centred in the plate (or on its symmetry lines), under a
    rising tension or crack pressure."""
    errors = []
    if c["damage.model"] == "none":
        errors.append("damage.model = 'none' is not allowed with case.benchmark = 'griffith': "
                      "the crack is a damage band")
    cracks = c["damage.initial_cracks"]
    if len(cracks) != 1:
        errors.append(f"damage.initial_cracks has {len(cracks)} cracks: case.benchmark = "
                      "'griffith' needs exactly one")
        return errors
    width = c["domain.width"]
    if cracks[0]["start"][1] != cracks[0]["end"][1]:
        errors.append(f"damage.initial_cracks[0] = {cracks[0]!r} is not allowed with "
                      "case.benchmark = 'griffith': the crack must be horizontal (normal to "
                      "the top load)")
        return errors
    crack = griffith_crack(c)
    if not crack.mirrored_x and not math.isclose(crack.centre[0], width / 2, rel_tol=1e-9):
        errors.append(f"damage.initial_cracks[0] = {cracks[0]!r} is not allowed with "
                      f"case.benchmark = 'griffith': it must be centred at x = {width / 2!r} "
                      "(the width factor is that of a centre crack), or start at x = 0 (the "
                      "left roller as its symmetry line)")
        return errors
    if crack.half_length / crack.plate_width >= 0.35:
        errors.append(f"damage.initial_cracks[0]: a/W = "
                      f"{crack.half_length / crack.plate_width:.3g} is not allowed with "
                      "case.benchmark = 'griffith': must be < 0.35 (range of the width factor)")
    pressure = c["damage.crack_pressure_rate"] > 0
    tension = c["boundary.top.normal_stress_rate"] < 0
    if pressure == tension or (tension and c["boundary.top.normal_stress"] > 0) or (
            pressure and c["damage.crack_pressure"] < 0):
        errors.append("case.benchmark = 'griffith' needs one rising load: either a tensile "
                      "top traction (boundary.top.normal_stress_rate < 0, normal_stress <= 0) "
                      "or a crack pressure (damage.crack_pressure_rate > 0, crack_pressure >= "
                      "0), not both")
    return errors


#: the keys a restart (``hfcoupled run --restart``) may change: what is written and when, how
#: the steps are chosen and solved, when to stop; the model and its state must stay the same
RESTART_MUTABLE = ("case.name", "time.end", "time.dt", "time.dt_growth", "time.dt_min",
                   "time.dt_max",
                   "output.times", "output.fields_every", "output.plots",
                   "output.checkpoint_every", "solver.linear", "solver.fracture_linear",
                   "solver.monitor",
                   "solver.rtol", "solver.max_iterations", "solver.newton_max_iterations",
                   "damage.staggering", "damage.tolerance", "damage.max_iterations",
                   "damage.acceleration_depth",
                   "damage.relaxation", "damage.linear_solver", "damage.max_crack_growth",
                   "damage.stop_crack_length")


def restart_changes(written: Case, now: Case) -> list[str]:
    """The keys other than :data:`RESTART_MUTABLE` whose values differ between the case a
    checkpoint was written with and the one restarting from it, as ``key: old -> new``, or
    that were given in one and not in the other (``given -> default``: whether a key is given
    can matter, e.g. damage.length_scale with a heterogeneous strength). (time.dt only sets
    the first step; a restart goes on with the step size it had reached.)"""
    def given(case, name):
        return "given" if name in case.explicit else "default"

    changes = []
    for name, value in now.values.items():
        if name in RESTART_MUTABLE:
            continue
        if written.values.get(name) != value:
            changes.append(f"{name}: {written.values.get(name)!r} -> {value!r}")
        elif given(written, name) != given(now, name):
            changes.append(f"{name}: {given(written, name)} -> {given(now, name)}")
    return changes


def load(path: str | Path, overrides: list[str] | None = None) -> Case:
    """Read and validate a TOML case file, applying ``KEY=VALUE`` overrides (``--set``)."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise CaseError(f"cannot read case file {path}: {err.strerror}") from None
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise CaseError(f"case file {path} is not valid TOML: {err}") from None
    for name, value in parse_overrides(overrides or []).items():
        node = table
        *parents, leaf = name.split(".")
        for part in parents:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise CaseError(f"--set {name}: {part} is not a table")
        node[leaf] = value
    return from_dict(table, source=path)


def parse_overrides(items: list[str]) -> dict[str, Any]:
    """Parse ``KEY=VALUE`` strings; VALUE is a TOML value, or a bare string for string keys."""
    parsed = {}
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name or not text.strip():
            raise CaseError(f"--set {item!r} is malformed: expected KEY=VALUE, e.g. "
                            "--set rock.permeability=1e-17")
        if name not in SCHEMA:
            raise CaseError(f"--set {item!r}: {name} is not a known key ({_suggest(name)})")
        try:
            parsed[name] = tomllib.loads(f"value = {text.strip()}")["value"]
        except tomllib.TOMLDecodeError:
            if SCHEMA[name].kind is not str:
                raise CaseError(f"--set {item!r}: {text.strip()!r} is not a valid value for "
                                f"{name} (expected a TOML {SCHEMA[name].kind.__name__}; "
                                f"allowed: {SCHEMA[name].allowed})") from None
            parsed[name] = text.strip()
        if SCHEMA[name].kind is str and not isinstance(parsed[name], str):
            parsed[name] = text.strip()  # --set case.name=2024 means the string "2024"
    return parsed


def _toml_literal(value: Any) -> str:
    """A default as it is written in a case file: 3e10, true, "bdf2", []."""
    if isinstance(value, float) and len(repr(value)) > 8:
        mantissa, _, exponent = f"{value:.6g}".partition("e")
        return f"{mantissa}e{int(exponent)}" if exponent else mantissa
    return tomli_w.dumps({"v": value}).partition("=")[2].strip()


def schema_markdown() -> str:
    """docs/case-format.md: every key with its unit, default and allowed values."""
    out = ["# Case-file format", "",
           "<!-- generated by `hfcoupled schema --markdown`; do not edit by hand -->", "",
           "A case is a TOML file. Every key below is optional and takes its default when "
           "absent; \"derived\" defaults are computed from other keys, as the meaning column "
           "says. SI units. Stresses and loads are compressive magnitudes (positive = "
           "compression); pressures are absolute. The domain is the rectangle "
           "[0, domain.width] x [0, domain.height] in plane strain.", "",
           "`hfcoupled check CASE.toml` validates a case and prints it resolved, every key "
           "with its unit and `(default)` where the file does not set it. Any key can be "
           "overridden on the command line with `--set KEY=VALUE` (VALUE in TOML syntax; a "
           "bare word is taken as a string for string keys), e.g. "
           "`hfcoupled run case.toml --set rock.permeability=1e-17 --set time.scheme=bdf2`.", "",
           "Bad input (an unknown key, a wrong type, a value outside the allowed range, a "
           "malformed `--set`) stops `hfcoupled` before anything is computed or written, with "
           "one message naming the key, the value and what is allowed, and exit status 2.", "",
           "Example (an excerpt of demos/terzaghi.toml, Terzaghi's consolidation):", "", "```toml",
           "[case]", 'name = "terzaghi"', 'benchmark = "terzaghi"', "", "[domain]",
           "width = 1.0", "height = 10.0", "mesh_size = 0.25", "", "[rock]",
           "young_modulus = 1.0e8", "permeability = 1.0e-13", "", "[time]", "end = 1.0e4",
           "dt = 1.0", "dt_growth = 1.15", "", "[boundary.top]", 'mechanical = "traction"',
           "normal_stress = 1.0e5", 'hydraulic = "drained"', "", "[boundary.bottom]",
           'mechanical = "fixed"', "", "[boundary.left]", 'mechanical = "roller"', "",
           "[boundary.right]", 'mechanical = "roller"', "", "[output]",
           "times = [100.0, 1000.0]",
           'profiles = [{ name = "centreline", start = [0.5, 0.0], end = [0.5, 10.0], '
           "points = 81 }]", "```", ""]
    sections: dict[str, list[str]] = {}  # one table per section, in order of first key
    for name, key in SCHEMA.items():
        parts = name.split(".")
        if parts[0] == "boundary":
            if parts[1] != SIDES[0]:
                continue  # the four sides share their keys: listed once as boundary.SIDE
            top = "boundary.SIDE"
            name = ".".join(["boundary", "SIDE", *parts[2:]])
        else:
            top = parts[0]
        default = "derived" if key.derived else f"`{_toml_literal(key.default)}`"
        doc = key.doc.replace("|", "\\|")
        allowed = key.allowed.replace("|", "\\|")
        sections.setdefault(top, []).append(
            f"| `{name}` | {key.unit} | {default} | {allowed} | {doc} |")
    for section, rows in sections.items():
        out += ["", f"## [{section}]", ""]
        if section == "boundary.SIDE":
            out += [f"One table per side: SIDE is {', '.join(SIDES)} "
                    f"(`[boundary.{SIDES[0]}]`, ...).", ""]
        out += ["| key | unit | default | allowed | meaning |",
                "| --- | --- | --- | --- | --- |", *rows]
    out += ["", "## Checks across keys", "",
            "- `insitu.s_hmin <= insitu.s_hmax`; `time.dt <= time.end`; every "
            "`output.times` entry in (0, `time.end`]; `domain.mesh_size <= min(domain.width, "
            "domain.height)`.",
            "- Profile `start` and `end` points lie in the domain.",
            "- At least one side is `fixed`, `roller` or `rigid_plate`, otherwise rigid-body "
            "motion is free (so every case sets at least one `boundary.SIDE.mechanical`: the "
            "defaults alone are not a valid case); at most one side is a `rigid_plate`.",
            "- `case.benchmark = \"terzaghi\"`: top traction (no shear) and drained, bottom "
            "fixed, left and right rollers, all three impermeable; a compressive "
            "`boundary.top.normal_stress`, `rock.permeability > 0`, and a `time.end` that "
            "reaches 80% consolidation.",
            "- `case.benchmark = \"mandel\"`: top `rigid_plate` with a compressive `force`, "
            "bottom and left rollers, right free and drained, all others impermeable.",
            "- Any benchmark: isotropic in-situ stress (`s_hmax = s_hmin`) and drained "
            "boundaries at `insitu.pore_pressure`."]
    return "\n".join(out) + "\n"
