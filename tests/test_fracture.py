"""The lubrication mesh Γ_h and the aperture operator (hfcoupled.fracture).

Coarse bands drawn with the AT1 profile on gmsh meshes whose crack lines are mesh edges. The
graph extraction must give the crack line itself (not the band), with its junctions and tips;
the aperture operator must reproduce an opening it can be computed for by hand; both the same
on 1 and 2 ranks (a mesh built on one rank, compared with the distributed one).
"""

import basix.ufl
import numpy as np
import pytest
import ufl
from mpi4py import MPI
from petsc4py import PETSc
from scipy.spatial import cKDTree

from dolfinx import fem

from hfcoupled import damage, fracture, lubrication, meshing
from hfcoupled.metrics import PointSampler

ELL, H = 0.02, 0.01   # m: ℓ and h in the band
THRESHOLD = 0.8       # d_c
MODEL = damage.DamageModel(model="AT1", energy_release_rate=100.0, length_scale=ELL,
                           residual_stiffness=1e-6, split="volumetric_deviatoric",
                           compression_factor=0.0)
#: how far the ridge d >= d_c reaches beyond a drawn tip: (1 − sqrt(d_c)) 2ℓ
OVERSHOOT = (1 - np.sqrt(THRESHOLD)) * 2 * ELL


def banded(comm, segments, drawn=None):
    """A unit square refined around the segments, the AT1 bands of ``drawn`` (default: all
    of them) drawn."""
    bands = tuple(meshing.Refinement(a, b, H, 3 * ELL) for a, b in segments)
    domain = meshing.rectangle(comm, 1.0, 1.0, 0.1, False, bands, tuple(segments))
    field = damage.DamageField(domain.mesh)
    field.model = MODEL
    field.add_cracks(segments if drawn is None else drawn)
    return field


def extract(comm, segments, sources):
    field = banded(comm, segments)
    return field, fracture.ridge_network(field.d, np.array(sources), THRESHOLD, 2 * ELL,
                                         2 * ELL)


def degrees(network):
    return np.bincount(network.edges.ravel(), minlength=len(network.vertices))


def test_a_straight_band_gives_its_centre_line(comm):
    segment = ((0.4, 0.5), (0.6, 0.5))
    _, network = extract(comm, [segment], [(0.5, 0.5)])
    assert np.allclose(network.points[:, 1], 0.5, atol=1e-9)  # on the drawn line, not the band
    deg = degrees(network)
    assert deg.max() == 2 and (deg == 1).sum() == 2
    assert 0.2 - 1e-12 <= network.length <= 0.2 + 2 * OVERSHOOT + 2 * H
    well = network.points[network.sources[0]]
    assert np.linalg.norm(well - (0.5, 0.5)) < H


def test_a_branched_band_gives_a_junction_and_three_tips(comm):
    centre = (0.5, 0.5)
    arms = [((0.3, 0.5), centre), (centre, (0.65, 0.65)), (centre, (0.65, 0.35))]
    _, network = extract(comm, arms, [(0.35, 0.5)])
    deg = degrees(network)
    assert (deg == 1).sum() == 3
    junctions = network.points[deg >= 3]
    assert len(junctions) >= 1 and np.linalg.norm(junctions - centre, axis=1).max() < 2 * ELL
    drawn = 0.2 + 2 * 0.15 * np.sqrt(2)
    assert drawn - 4 * H <= network.length <= drawn + 3 * OVERSHOOT + 4 * H


def test_two_wells_on_two_cracks_give_two_fractures(comm):
    cracks = [((0.2, 0.3), (0.4, 0.3)), ((0.5, 0.7), (0.8, 0.7))]
    _, network = extract(comm, cracks, [(0.3, 0.3), (0.65, 0.7)])
    assert (network.sources >= 0).all()
    assert (degrees(network) == 1).sum() == 4
    assert 0.5 <= network.length <= 0.5 + 4 * OVERSHOOT + 4 * H


def test_the_network_does_not_depend_on_the_partition(comm):
    segment = ((0.35, 0.5), (0.65, 0.5))
    _, distributed = extract(comm, [segment], [(0.5, 0.5)])
    _, alone = extract(MPI.COMM_SELF, [segment], [(0.5, 0.5)])
    assert len(distributed.vertices) == len(alone.vertices)
    assert np.isclose(distributed.length, alone.length, rtol=1e-12)
    def ordered(points):  # by x, then y (rounded: the same vertex on both meshes)
        return points[np.lexsort(np.round(points, 9).T[::-1])]

    assert np.allclose(ordered(distributed.points), ordered(alone.points), atol=1e-12)


def lubrication_mesh(comm, segments, sources):
    """Γ_h of the banded segments and its network."""
    field, network = extract(comm, segments, sources)
    shares = fem.functionspace(field.space.mesh, ("Lagrange", 1))
    return fracture.LubricationMesh(network, field.space, 2 * ELL + 2 * H, shares), network


def tip_dof_points(comm, segments, sources):
    """Points of Γ_h's tip dofs (gathered from their owners, sorted by x) and the network."""
    gamma, network = lubrication_mesh(comm, segments, sources)
    owned = gamma.tip_dofs[gamma.tip_dofs < gamma.num_owned]
    points = np.concatenate(comm.allgather(gamma.points[owned])).reshape(-1, 2)
    return points[np.argsort(points[:, 0])], network


STRAIGHT = [((0.3, 0.5), (0.7, 0.5))]
BRANCHED = [((0.3, 0.5), (0.5, 0.5)), ((0.5, 0.5), (0.65, 0.65)), ((0.5, 0.5), (0.65, 0.35))]


@pytest.mark.parametrize("segments, sources, ends", [
    (STRAIGHT, [(0.5, 0.5)], [(0.3, 0.5), (0.7, 0.5)]),   # a well in the middle: two tips
    (STRAIGHT, [(0.3, 0.5)], [(0.7, 0.5)]),               # a well at one end: one
    (BRANCHED, [(0.35, 0.5)], [(0.3, 0.5), (0.65, 0.35), (0.65, 0.65)])])
def test_the_tips_are_the_ends_of_the_fracture_that_are_not_sources(comm, segments, sources,
                                                                      ends):
    """The mobility's aperture vanishes at these (lubrication.ReynoldsFlow): the ends of Γ_h
    (ridge vertices of one edge) near the drawn ends, not a well at an end; each once."""
    points, network = tip_dof_points(comm, segments, sources)
    assert len(points) == len(ends)
    ridge_ends = network.points[degrees(network) == 1]
    for point in points:
        assert np.linalg.norm(ridge_ends - point, axis=1).min() < 1e-9
    nearest = np.linalg.norm(points[:, None, :] - np.array(ends)[None], axis=2)
    assert sorted(nearest.argmin(axis=1)) == list(range(len(ends)))
    assert nearest.min(axis=1).max() <= 2 * (OVERSHOOT + H)


def test_the_flow_sees_no_aperture_at_the_tips(comm):
    """The mobility's aperture (lubrication.ReynoldsFlow.mobility_aperture) is the P1
    interpolant of the vertex apertures with the tips' set to 0: for an aperture w = 1 + x
    (m, any values would do) its integral over Γ_h is that of w less, on each tip edge from a
    to the tip, h_e (w_a + w_tip)/2 − h_e w_a/2 = h_e w_tip/2."""
    gamma, _ = lubrication_mesh(comm, STRAIGHT, [(0.5, 0.5)])
    flow = lubrication.ReynoldsFlow(gamma, lubrication.Fluid(), lubrication.Leakoff(), 1e-7)
    flow.aperture.interpolate(lambda x: 1.0 + x[0])
    dx = ufl.dx(domain=gamma.mesh)

    def integral(expression):
        return comm.allreduce(fem.assemble_scalar(fem.form(expression * dx)), op=MPI.SUM)

    points = np.concatenate(comm.allgather(gamma.points[: gamma.num_owned])).reshape(-1, 2)
    ordered = np.sort(points[:, 0])   # a straight Γ_h along y = 0.5: its vertices by x
    tip_edges = ((ordered[1] - ordered[0], ordered[0]), (ordered[-1] - ordered[-2], ordered[-1]))
    removed = sum(h_e * (1.0 + x_tip) / 2 for h_e, x_tip in tip_edges)
    assert integral(flow.mobility_aperture()) == pytest.approx(
        integral(flow.aperture) - removed, rel=1e-12)
    assert integral(flow.mobility()) > 0  # w_0 keeps it conducting at the tips


def straight_band(comm):
    """A band along y = 0.5 from x = 0.3 to 0.7 with its well at the middle: (the damage
    field, its Γ_h, the bulk P1 space of the shares, the (P2 displacement, P1 pressure)
    state space)."""
    field, network = extract(comm, [((0.3, 0.5), (0.7, 0.5))], [(0.5, 0.5)])
    msh = field.space.mesh
    shares = fem.functionspace(msh, ("Lagrange", 1))
    gamma = fracture.LubricationMesh(network, field.space, 2 * ELL + 2 * H, shares)
    P2 = basix.ufl.element("Lagrange", "triangle", 2, shape=(2,))
    P1 = basix.ufl.element("Lagrange", "triangle", 1)
    return field, gamma, shares, fem.functionspace(msh, basix.ufl.mixed_element([P2, P1]))


def test_aperture_of_a_uniform_stretch_is_its_band_integral(comm):
    """u = (0, c (y − y_0)) on a band along y = y_0, plus any translation: −∫ ω_i u·∇d dx =
    c ∫ ω_i d dx by parts, so w_i = c ∫ d dn = c 4ℓ/3 for the AT1 profile at every vertex
    2ℓ away from the drawn tips; a translation must not change it (to round-off)."""
    field, gamma, shares, W = straight_band(comm)
    opening = gamma.opening_matrix(fracture.BandForms(field.d, shares, W), THRESHOLD)
    owned = gamma.num_owned
    L = gamma.lumped_mass.array_r[:owned]
    interior = np.abs(gamma.points[:owned, 0] - 0.5) < 0.2 - 2 * ELL
    c, shift = 1e-4, (3e-3, -7e-3)
    for translation in ((0.0, 0.0), shift):
        state = fem.Function(W)
        state.sub(0).interpolate(lambda x: np.vstack([
            np.full(x.shape[1], translation[0]), c * (x[1] - 0.5) + translation[1]]))
        volumes = fem.Function(gamma.space)
        opening.mult(state.x.petsc_vec, volumes.x.petsc_vec)
        w = volumes.x.array[:owned] / L
        values = np.concatenate(comm.allgather(w[interior]))
        assert values.size > 10
        # The shares ω_i, interpolated in P1 on an unstructured mesh, vary a little across the
        # band; dividing by the band's own length of each share, ∫ ω_i |∇d| / 2, rather than
        # L_i, cancels most of it (measured: 3.0 % at most, against 6 % with L_i); on average
        # the AT1 profile at h = ℓ/2 integrates to 4ℓ/3 within 3 % (measured +2.1 %).
        ratio = values / (c * 4 * ELL / 3)
        assert np.abs(ratio - 1).max() < 0.045 and abs(ratio.mean() - 1) < 0.03
        if translation == (0.0, 0.0):
            untranslated = w
    assert np.allclose(w, untranslated, rtol=1e-9, atol=0)


def test_the_aperture_operator_reassembled_in_place_is_a_fresh_one(comm):
    """BandForms keeps its compiled forms and assembles into the same matrices at every
    build: after d changes, the operator it gives must equal one from new forms (a stale
    entry left from the previous d, or a pattern too small for the new one, would
    differ)."""
    field, gamma, shares, W = straight_band(comm)
    forms = fracture.BandForms(field.d, shares, W)
    first = gamma.opening_matrix(forms, THRESHOLD)
    x = field.space.tabulate_dof_coordinates()
    field.d.x.array[:] *= 1.0 + 0.5 * np.sin(7 * x[:, 0]) ** 2  # another d, same support
    field.d.x.array[:] = np.minimum(field.d.x.array, 1.0)
    reused = gamma.opening_matrix(forms, THRESHOLD)
    fresh = gamma.opening_matrix(fracture.BandForms(field.d, shares, W), THRESHOLD)
    state = fem.Function(W)
    state.x.array[:] = np.cos(3 * np.arange(state.x.array.size))
    results = []
    for matrix in (first, reused, fresh):
        out = matrix.createVecLeft()
        matrix.mult(state.x.petsc_vec, out)
        results.append(out)
    scale = fresh.norm()
    assert scale > 0
    reused.axpy(-1.0, fresh, structure=PETSc.Mat.Structure.DIFFERENT_NONZERO_PATTERN)
    assert reused.norm() <= 1e-13 * scale
    results[0].axpy(-1.0, results[2])
    assert results[0].norm() > 1e-3 * results[2].norm()  # d's change did change it


def test_the_network_only_grows_from_a_previous_one(comm):
    """Γ_h keeps its vertices and edges when the damage at them dips below d_c (a staggered
    iterate) and grows when the band grows: rebuilding it back and forth stalled the staggered
    iterations of a KGD run (hfcoupled/fracture.py, ridge_network)."""
    segment = ((0.4, 0.5), (0.6, 0.5))
    field, first = extract(comm, [segment], [(0.5, 0.5)])
    d = field.d.x.array
    x = field.d.function_space.tabulate_dof_coordinates()
    dipped = (x[:, 0] > 0.55) & (np.abs(x[:, 1] - 0.5) < 1e-9)
    d[dipped] = 0.5                       # the right part of the crack line below d_c
    field.d.x.scatter_forward()
    fresh = fracture.ridge_network(field.d, np.array([(0.5, 0.5)]), THRESHOLD, 2 * ELL, 2 * ELL)
    assert fresh.length < first.length - 0.04          # without the previous: it shrinks
    kept = fracture.ridge_network(field.d, np.array([(0.5, 0.5)]), THRESHOLD, 2 * ELL, 2 * ELL,
                                  previous=first)
    assert kept.same_edges(first)
    ahead = (x[:, 0] > 0.6) & (x[:, 0] < 0.68) & (np.abs(x[:, 1] - 0.5) < 1.5 * H)
    d[ahead] = 1.0                        # the band grown ahead of the right tip
    field.d.x.scatter_forward()
    grown = fracture.ridge_network(field.d, np.array([(0.5, 0.5)]), THRESHOLD, 2 * ELL,
                                   2 * ELL, previous=first)
    keys = fracture._edge_keys
    assert keys(first) <= keys(grown)
    assert grown.length > first.length + 0.04



def test_a_grown_network_drops_the_old_tip_it_passed_by(comm):
    """The tip of a growing Γ_h moves to a vertex beside the old one (another row of the
    band): the old tip's path goes, and every end of Γ_h is a tip or a source. Kept (the
    network only grew), it stood as a spur beside the new path, the two shared the band's
    opening, each read an aperture of ~0 (3e-7 against 1e-5 m), the fluid could not reach the
    tip and a K-vertex crack's growth stalled while its pressure rose 13 %."""
    line, jog = ((0.3, 0.5), (0.5, 0.5)), ((0.5, 0.5), (0.53, 0.53))
    extension = ((0.5, 0.5), (0.7, 0.5))
    field = banded(comm, [line, jog, extension], drawn=[line, jog])  # turned up at its end ...
    sources = np.array([(0.35, 0.5)])
    first = fracture.ridge_network(field.d, sources, THRESHOLD, 2 * ELL, 2 * ELL)
    assert first.points[:, 1].max() > 0.52            # its tip at the jog's end
    field.add_cracks([extension])          # ... then grew on along its line
    grown = fracture.ridge_network(field.d, sources, THRESHOLD, 2 * ELL, 2 * ELL,
                                   previous=first)
    ends = np.flatnonzero(degrees(grown) == 1)
    assert len(ends) == 2                              # the two tips: no spur
    assert grown.points[ends, 0].max() > 0.7 - H / 2
    assert grown.points[:, 1].max() < 0.5 + H          # the jog's path is gone


def test_a_cored_band_gives_its_centre_line(comm):
    """A fluid-driven crack's band is broken through (d = 1) within a core of half-width h,
    so the rows of vertices beside its line have d = 1 too: a plateau of d on which every row
    is equally short. The edge weights use the patch mean d̃ = ∫ φ_i d / ∫ φ_i, which is
    highest on the plateau's middle row: without it a KGD run drew Γ_h along the upper row,
    where the aperture's shares see half the band, and the flow pinched (85 MPa at the well
    against 8 MPa). d̃ must be strictly highest on the line, the same on 1 and 2 ranks, and
    Γ_h must follow the line."""
    line = ((0.3, 0.5), (0.7, 0.5))
    bands = (meshing.Refinement(*line, H, 3 * ELL),)
    def cored(communicator):
        domain = meshing.rectangle(communicator, 1.0, 1.0, 0.1, False, bands, (line,))
        field = damage.DamageField(domain.mesh)
        field.model = MODEL
        field.add_cracks([line], core=H)
        return field

    field = cored(comm)
    owned = field.space.dofmap.index_map.size_local
    x = field.space.tabulate_dof_coordinates()[:owned, :2]
    d, ridge = field.d.x.array[:owned], fracture.patch_mean(field.d)[:owned]
    interior = np.abs(x[:, 0] - 0.5) < 0.2 - 2 * H
    on_line = interior & (np.abs(x[:, 1] - 0.5) < 1e-9)
    beside = interior & ~on_line & (d == 1.0)          # the plateau's other rows
    assert comm.allreduce(int(beside.sum())) > 10
    lowest_on_line = comm.allreduce(ridge[on_line].min(initial=np.inf), op=MPI.MIN)
    highest_beside = comm.allreduce(ridge[beside].max(initial=-np.inf), op=MPI.MAX)
    # measured: 0.9905 against 0.9865 (the rows beside lie at up to about h from the line,
    # their patches reach into the optimal profile beyond the core); a preference of
    # 7 % in the weights (1 − d̃ + ε)
    assert lowest_on_line > highest_beside + 1e-3
    alone = cored(MPI.COMM_SELF)                       # the same mesh on one rank
    y = alone.space.tabulate_dof_coordinates()[:, :2]
    ridge_alone = fracture.patch_mean(alone.d)
    _, nearest = cKDTree(y).query(x)
    assert np.allclose(ridge, ridge_alone[nearest], rtol=0, atol=1e-12)
    network = fracture.ridge_network(field.d, np.array([(0.5, 0.5)]), THRESHOLD, 2 * ELL,
                                     2 * ELL)
    inside = network.points[np.abs(network.points[:, 0] - 0.5) < 0.2 - 2 * H]
    assert len(inside) > 10 and np.allclose(inside[:, 1], 0.5, atol=1e-9)


def chain(points, edges=None):
    points = np.asarray(points, float)
    if edges is None:
        edges = np.column_stack([np.arange(len(points) - 1), np.arange(1, len(points))])
    return fracture.Network(np.arange(len(points)), points, np.asarray(edges), np.array([0]))


def test_smoothing_keeps_a_straight_line_and_evens_out_a_step():
    """fracture.smoothed_points: a straight chain of equal edges stays where it is (the window
    is symmetric), ends and junctions stay, and a step of 0.4 σ between two rows of vertices
    becomes a ramp over about 2σ on each side (each vertex moved by less than the step)."""
    h, sigma = 0.005, 0.01
    x = np.arange(0, 0.1 + h / 2, h)
    straight = np.column_stack([x, np.zeros_like(x)])
    assert np.allclose(fracture.smoothed_points(chain(straight), sigma), straight,
                       rtol=0, atol=1e-15)
    step = 0.4 * sigma
    stepped = np.column_stack([x, np.where(x > 0.05, step, 0.0)])
    smooth = fracture.smoothed_points(chain(stepped), sigma)
    assert np.array_equal(smooth[[0, -1]], stepped[[0, -1]])           # the ends stay
    assert np.all(np.diff(smooth[:, 1]) >= -1e-15)                        # a monotone ramp
    assert np.abs(smooth - stepped).max() < 0.5 * step + 1e-15
    near = np.abs(x - 0.0525) < h                        # the two vertices of the step
    assert np.all(np.abs(smooth[near, 1] - step / 2) < 0.25 * step)
    far = np.abs(x - 0.0525) > 2 * sigma + h
    assert np.allclose(smooth[far], stepped[far], rtol=0, atol=1e-15)
    # a junction (three arms meeting at the origin) stays
    arms = [np.column_stack([np.cos(a) * x[1:], np.sin(a) * x[1:]]) for a in (0, 2, 4)]
    points = np.vstack([[0.0, 0.0]] + arms)
    n = len(x) - 1
    edges = [(0, 1 + k * n) for k in range(3)] + [
        (1 + k * n + i, 2 + k * n + i) for k in range(3) for i in range(n - 1)]
    smooth = fracture.smoothed_points(chain(points, edges), sigma)
    assert np.array_equal(smooth[0], points[0])
    assert np.allclose(smooth, points, rtol=0, atol=1e-15)   # straight arms: unchanged


def test_smoothing_straightens_a_step_at_a_tip():
    """fracture.smoothed_points: where the ridge steps onto the next row of vertices within
    the last few vertices (0.75 h, at 1–4 vertices from the tip), Γ_h turns by at most 10°
    between two edges (a weighted mean kept the tip and the vertices beside it where they
    were: turns of 13–20°; Γ_h then ended in a kink, its last apertures read half their
    neighbours', and a K-vertex crack's growth stalled); a straight chain keeps its vertices,
    its tip included, and so does a tilted one."""
    h, sigma = 0.01, 0.02
    x = np.arange(0, 0.3 + h / 2, h)
    straight = np.column_stack([x, np.zeros_like(x)])
    for stepped_vertices in (1, 2, 3, 4):
        stepped = straight.copy()
        stepped[-stepped_vertices:, 1] = 0.75 * h
        smooth = fracture.smoothed_points(chain(stepped), sigma)
        edges = np.diff(smooth, axis=0)
        turns = np.abs(np.diff(np.arctan2(edges[:, 1], edges[:, 0])))
        assert np.degrees(turns).max() <= 10.0, stepped_vertices
        assert np.array_equal(smooth[0], stepped[0])             # the well stays
    turned = np.array([[np.cos(0.3), -np.sin(0.3)], [np.sin(0.3), np.cos(0.3)]])
    for line in (straight, straight @ turned.T):
        assert np.allclose(fracture.smoothed_points(chain(line), sigma), line,
                           rtol=0, atol=1e-14)


def test_tips_move_on_to_where_the_damage_falls_to_the_threshold(comm):
    """fracture.tip_points: Γ_h's vertices have d >= d_c, so its tip vertex lies up to an edge
    short of the d_c point of the band's cap (here OVERSHOOT beyond the drawn end, between
    two mesh vertices). The tip moves on along the line to where the P1 damage is d_c; a well
    at the crack's other end stays, and so does every other vertex (the same on 1 and 2
    ranks: the network is the same on every rank)."""
    start, end = (0.4, 0.5), (0.6, 0.5)
    field, network = extract(comm, [(start, end)], [start])
    well = network.sources[0]
    assert np.linalg.norm(network.points[well] - start) < 1e-9   # the well at the crack's end
    degree = degrees(network)
    tip = next(i for i in np.flatnonzero(degree == 1) if i != well)
    assert network.points[tip, 0] < end[0] + OVERSHOOT          # short of the d_c point
    moved = fracture.tip_points(network, network.points, field.d, THRESHOLD, 2 * ELL, ELL)
    others = np.arange(len(moved)) != tip
    assert np.array_equal(moved[others], network.points[others])
    assert abs(moved[tip, 1] - 0.5) < 1e-12                     # on along the crack's line
    assert network.points[tip, 0] < moved[tip, 0] < end[0] + OVERSHOOT + H
    value = PointSampler(field.space.mesh, moved[tip][None, :])(field.d)[0]
    assert abs(value - THRESHOLD) < 1e-9


def test_a_tip_whose_damage_fell_back_moves_back_to_where_it_is_the_threshold(comm):
    """fracture.tip_points: within a step Γ_h only grows, so its tip vertex can be one whose
    d rose past d_c in a staggered iterate and then fell back (a KGD Carter run: to 0.46-0.63).
    The tip then goes back along the crack towards its neighbour, to where the P1 damage is
    d_c again (as the next step's fresh extraction, which drops that vertex and moves its
    neighbour on, puts it), but keeps MIN_TIP_EDGE of its edge; on 1 and 2 ranks."""
    start, end = (0.4, 0.5), (0.6, 0.5)
    field, network = extract(comm, [(start, end)], [start])
    well = network.sources[0]
    tip = next(i for i in np.flatnonzero(degrees(network) == 1) if i != well)
    neighbour = network.edges[np.any(network.edges == tip, axis=1)][0].sum() - tip
    imap = field.space.dofmap.index_map
    ids = imap.local_to_global(np.arange(imap.size_local + imap.num_ghosts, dtype=np.int32))
    edge = network.points[tip, 0] - network.points[neighbour, 0]
    for fallen in (0.5, 0.0):
        field.d.x.array[ids == network.vertices[tip]] = fallen
        moved = fracture.tip_points(network, network.points, field.d, THRESHOLD, 2 * ELL, ELL)
        others = np.arange(len(moved)) != tip
        assert np.array_equal(moved[others], network.points[others])
        assert abs(moved[tip, 1] - 0.5) < 1e-12                 # back along the crack's line
        x = moved[tip, 0]
        assert network.points[neighbour, 0] + fracture.MIN_TIP_EDGE * edge - 1e-12 <= x
        assert x < network.points[tip, 0]
        value = PointSampler(field.space.mesh, moved[tip][None, :])(field.d)[0]
        # where d is d_c between the two (d of the neighbour >= d_c), by the P1 interpolation
        d_neighbour = PointSampler(field.space.mesh, network.points[neighbour][None, :])(
            field.d)[0]
        expected = network.points[neighbour, 0] + edge * (d_neighbour - THRESHOLD) / (
            d_neighbour - fallen)
        assert abs(x - max(expected, network.points[neighbour, 0]
                           + fracture.MIN_TIP_EDGE * edge)) < 1e-3 * edge
        if expected > network.points[neighbour, 0] + fracture.MIN_TIP_EDGE * edge:
            assert abs(value - THRESHOLD) < 1e-6


def test_pruning_keeps_one_vertex_past_the_threshold_at_each_tip():
    """fracture.pruned: of a chain whose last vertices have d < d_c, all but the first of
    them go (repeatedly, from the tip); a source at a chain's end stays whatever its d, and
    so does a tip with d >= d_c or whose neighbour has d >= d_c."""
    points = np.array([[0.01 * i, 0.0] for i in range(6)])
    edges = np.array([[i, i + 1] for i in range(5)])
    network = fracture.Network(np.arange(10, 16), points, edges, np.array([0]))
    d = np.array([0.1, 1.0, 0.9, 0.5, 0.3, 0.2])  # the source (0) below d_c: it stays
    kept = fracture.pruned(network, d, THRESHOLD)
    assert kept.vertices.tolist() == [10, 11, 12, 13]   # one past the last d >= d_c
    assert kept.edges.tolist() == [[0, 1], [1, 2], [2, 3]]
    assert kept.sources.tolist() == [0]
    assert np.array_equal(kept.points, points[:4])
    d[3] = 0.85                                          # all of it at or past one
    assert fracture.pruned(network, d, THRESHOLD).vertices.tolist() == [10, 11, 12, 13, 14]
    d[3:] = 1.0
    assert fracture.pruned(network, d, THRESHOLD) is network


def test_carried_amounts_keep_their_sum_and_their_vertices(comm):
    """A per-vertex amount (the last step's volume increments of BDF2) moved onto a grown Γ_h:
    the same value at the same parent vertex, nothing at the new ones, and the sum kept
    exactly (hfcoupled.fracture.LubricationMesh.carried), on 1 and 2 ranks."""
    long = ((0.3, 0.5), (0.7, 0.5))
    field = banded(comm, [long])                          # refined along the long crack
    field.d.x.array[:] = 0.0
    field.add_cracks([((0.4, 0.5), (0.6, 0.5))])          # drawn short first
    sources = np.array([(0.5, 0.5)])
    short = fracture.ridge_network(field.d, sources, THRESHOLD, 2 * ELL, 2 * ELL)
    shares = fem.functionspace(field.space.mesh, ("Lagrange", 1))
    old = fracture.LubricationMesh(short, field.space, 2 * ELL + 2 * H, shares)
    field.add_cracks([long])                              # the band grows both ways
    grown = fracture.ridge_network(field.d, sources, THRESHOLD, 2 * ELL, 2 * ELL, short)
    new = fracture.LubricationMesh(grown, field.space, 2 * ELL + 2 * H, shares)
    assert grown.length > short.length + 0.15
    values = np.sin(50 * old.points[:, 0]) + 2.0            # any amount, one per vertex
    moved = new.carried(old, values)
    total = lambda mesh, v: comm.allreduce(float(v[: mesh.num_owned].sum()), op=MPI.SUM)
    assert np.isclose(total(new, moved), total(old, values), rtol=1e-14, atol=0)
    kept = dict(zip(*[np.concatenate(comm.allgather(a[: old.num_owned]))
                      for a in (old.parent_ids, values)]))
    mine = new.parent_ids[: new.num_owned]
    same = np.array([i in kept for i in mine])
    assert np.allclose(moved[: new.num_owned][same], [kept[i] for i in mine[same]], rtol=0,
                       atol=1e-14)
    assert np.all(moved[: new.num_owned][~same] == 0.0)
    assert comm.allreduce(int((~same).sum()), op=MPI.SUM) > 10   # the grown part's vertices


def test_what_a_fracture_covered_before_is_told_from_where_it_grew(comm):
    """LubricationMesh.reached, which keeps a rebuilt Γ_h's arrival times (Carter's clock)
    where its path only moved to the next row of mesh vertices: a point one row off the line
    and one on it are covered; one ahead of a tip, one on an end edge (what the last step
    reached) and one far off the line (a new branch) are not. The same on 1 and 2 ranks."""
    field = banded(comm, [((0.4, 0.5), (0.6, 0.5))])
    network = fracture.ridge_network(field.d, np.array([(0.5, 0.5)]), THRESHOLD, 2 * ELL,
                                     2 * ELL)
    shares = fem.functionspace(field.space.mesh, ("Lagrange", 1))
    gamma = fracture.LubricationMesh(network, field.space, 2 * ELL + 2 * H, shares)
    tip = gamma.all_points[:, 0].max()   # the right tip vertex, one mesh edge from the next
    assert abs(tip - 0.6) < H
    points = [(0.5, 0.5 + 0.9 * H), (0.45, 0.5), (tip + 2 * H, 0.5), (tip - 0.5 * H, 0.5),
              (0.5, 0.5 + 5 * H)]
    assert gamma.reached(np.array(points)).tolist() == [True, True, False, False, False]


def test_the_tip_is_the_vertex_farthest_from_the_source_not_the_longest_path():
    """A ridge along a row of vertices 1 cm apart, and one vertex a row off it, short of the
    end (the band stepping between rows, seen in a KGD run): the path to it is longer
    (0.0617 m against 0.06 m) but it lies nearer the well. The tip, and so Γ_h's end, is the
    row's last vertex; taking the longest path cut Γ_h a cell short at every fresh extraction."""
    points = np.array([[0.01 * k, 0.0] for k in range(7)] + [[0.0562, -0.0099]])
    pairs = np.array([[k, k + 1] for k in range(6)] + [[5, 7]])
    ridge = np.ones(len(points))
    network = fracture._shortest_path_tree([(np.arange(len(points)), points, ridge, pairs)],
                                           np.array([[0.0, 0.0]]), 0.02, 0.02)
    ends = np.flatnonzero(degrees(network) == 1)
    assert sorted(map(tuple, np.round(network.points[ends], 4))) == [(0.0, 0.0), (0.06, 0.0)]
