"""The lubrication mesh Γ_h and the aperture operator that ties it to the displacement.

Extraction (DESIGN.md §4)
-------------------------
The damaged band is several cells wide, so thresholding d gives a band of facets, not a line.
The vertices with d ≥ d_c and the mesh edges between them form a graph; the fracture is the
union of the shortest paths from the sources (the wells, and points such as the initial
cracks' midpoints) to the tips of that graph, with edge weights
(1 − d̃ + ε) × length, so that the paths run along the ridge of the band (where d is largest).
d̃ is the patch mean of d, ∫ φ_i d dx / ∫ φ_i dx: the fully broken core of a fluid-driven
crack (d = 1 on the rows of vertices next to its line too) is a plateau of d on which every
row is equally short, and a path drawn along its edge row, where the aperture's shares see
half the band, pinched the flow (seen in a KGD run: 85 MPa at the well against 8 MPa);
d̃ is highest on the plateau's middle row.
A tip is a vertex that lies farther from the source its path starts at than any other within a
radius r_tip (a local maximum of the distance from the source: the far ends of the band and of
its branches). The straight distance, not the path's length: a path that zig-zags across the
band's rows is longer than one along a row, so with the path length a vertex a row off the line,
short of the crack's end, was taken for the tip where the band steps (a KGD run: the tip at
x = 0.0562 m, 1 cm off the line, path 0.0617 m, rather than the vertex at x = 0.06 m on it, d = 1,
path 0.06 m); Γ_h, grown past it within each time step, lost that end at every step's fresh
extraction, and the crack's measured length, its inlet pressure and opening jumped by a cell
from step to step (one cause of those jumps; the other was the fluid's front: coupling's
HydraulicFracture._front). Paths from several wells, branches and junctions (a vertex shared
by three edges) follow from the union. The damaged set is small; it is gathered on rank 0
(scipy.sparse.csgraph), and the chosen edges (pairs of global damage-dof numbers, one per mesh
vertex) are broadcast.

Γ_h is then a codimension-1 submesh of those facets (``dolfinx.mesh.create_submesh``) with a P1
space for the fracture pressure. Its vertices are then moved (the topology stays): smoothed
along the graph (:func:`smoothed_points`), and each tip on along the crack to the point where
d falls to d_c (:func:`tip_points`), so that the fluid fills the fracture to its tip: the last
vertex with d ≥ d_c lies up to an edge short of it (or back, behind a vertex Γ_h grew into
within a time step whose d has fallen back below d_c).

Aperture (DESIGN.md §6)
-----------------------
The opening volume of a damage band is V = −∫ u·∇d dx (Bourdin, Chukwudozie & Yoshioka 2012).
It is shared out among the Γ_h vertices with a partition of unity ω_i: the hat function φ_i of
Γ_h carried across the band (a bulk vertex within ``reach`` of Γ_h is projected onto its
nearest Γ_h edge, at the fraction θ from its vertex a to b, and gets ω_a = 1 − θ, ω_b = θ;
ω is P1 in the bulk). The aperture at vertex i is its share of the opening per unit length,
measured from the local mean displacement ū_i of the band:

    ℓ_i w_i = −∫ ω_i (u − ū_i)·∇d dx,   ū_i = ∫ ω_i |∇d| u dx / ∫ ω_i |∇d| dx,

ℓ_i = m̄_i/2 = ∫ ω_i |∇d| dx / 2, the length of the band that ω_i covers (a normal line
through a fully broken band crosses |∇d| twice from 0 to 1). A displacement jump ±w/2 across
the ridge then reads as w exactly, whatever the footprint of ω_i: with L_i = ∫_Γ φ_i ds
(lumped mass) in place of ℓ_i, the P1-interpolated ω_i, whose integral over an unstructured
band is a few per cent off L_i's, read an even opening 12 % higher at a well on a symmetry
line (Γ_h's end) than at its neighbours (h = ℓ/2; the KGD w(0) 8 % high). On a band whose
ridge is damaged to d_max < 1, ℓ_i = d_max L_i; Γ_h's vertices have d >= d_c, so
L_i/ℓ_i is bounded by 1/d_c (its footprint cut short at a tip would exceed it).

Without ū_i, the interpolated ω_i, which varies a little across the band on an unstructured
mesh, turns a rigid translation U of the band into an
"opening" U·∫ ω_i ∇d dx (tens of per cent of w where U ≫ w); with it a translation opens
nothing, exactly, and Σ_i ℓ_i w_i is the band's opening volume up to Σ_i ū_i·∫ω_i∇d dx (the
part of −∫ u·∇d that a translation would give); the fluid's volume is Σ_i L_i w̃_i (below,
with the caps). For
fixed d and Γ_h, w = A u with

    M_Γ A = diag(s) (Pᵀ B + Σ_c diag(ḡ_c/m̄) Pᵀ C_c),   s_i = L_i/ℓ_i,

B, C_c the (bulk P1 × displacement) matrices of ∫ ψ_k (−u·∇d) dx and ∫ ψ_k |∇d| u_c dx,
ḡ_c = Pᵀ ∫ ψ ∂_c d dx, m̄ = Pᵀ ∫ ψ |∇d| dx and P the (bulk P1 × Γ_h) matrix of the ω_i.

Caps: stored volume and load (``caps``, config fracture.tip_load = "caps")
--------------------------------------------------------------------------
Past a tip (an end vertex of Γ_h) the band goes on: its cap, where d falls from d_c to 0.
The diffuse crack's opening volume −∫ u·∇d counts the cap too (∇d runs along the crack there,
and (u − ū)·∇d is the stretch along it), and so does the pressure's work in the variational
formulation (Bourdin, Chukwudozie & Yoshioka 2012). Loaded only up to their end vertices
(``faces``), the KGD cracks grew at a stress intensity of their own pressure 16–24 % above the
band's toughness (h = ℓ), with ``caps`` (the default) within 2 % of it, from water to
500 cP (benchmarks/kgd.py, lefm_check). With ``caps`` the shares P̃ give the bulk ahead of a tip (within
``reach``) all to the tip vertex, and with them the same construction gives Ã: the stored
volume L_i w̃_i = (M_Γ Ã u)_i (the fluid's, so that it fills the cap too). The mobility keeps
w = A u (shares P, without the caps): at a tip vertex w̃ also holds the cap's stretch (about
twice w there), volume but not a channel the fluid flows along. A and Ã differ only at the
tip vertices, where Ã's scale s_i is 1 (the cap's volume is the band's own; s_i there, up to
1/d_c, corrects the share of a band that ends). Without ``caps``, Ã = A: the stored volume,
the load and the damage's drive end at the tip vertex. (With caps a viscous KGD crack still
runs about 5 % long, its pressure 5–7 % low, until l/ℓ ≳ 20–30: the band's tip region is
not the viscous tip's, whose pressure drops to suction within the last few per cent of l.
docs/validation.md, KGD.)

The pressure on the crack faces is the transpose: the virtual work Σ_i L_i p_i δw̃_i is the
nodal force (M_Γ Ã)ᵀ p on u, a smooth distribution of ∫ p_ext (−δu·∇d) dx kind (p_ext = P̃ (s̃
p), p_f carried across the band and, with caps, over them; s̃ Ã's scale) plus the ū_i terms, so
the load is the work conjugate of the stored volume: the (u, p_f) coupling blocks of the
Jacobian are Ã's transpose and, for the storage, Ã itself, and the coupling is
energy-consistent. The damage feels the pressure through the potential ∫ p_ext u·∇d dx
(:meth:`LubricationMesh.extension`): the crack-pressure potential of
:mod:`hfcoupled.poroelasticity` with a pressure that varies along the crack. (Sampling u on
normal lines instead gives point forces along them, with which the damaged band's Newton
iterations stall.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import ufl
from mpi4py import MPI
from petsc4py import PETSc
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

from dolfinx import fem, la
from dolfinx import mesh as dmesh
from dolfinx.fem import petsc as fem_petsc

from .metrics import PointSampler

#: ε in the edge weights (1 − d̃ + ε) × length: how much a shorter path is preferred over one
#: through higher damage
WEIGHT_FLOOR = 0.05
#: how far (a fraction of the end edge's length) a bulk vertex must project beyond an end
#: of Γ_h to be "ahead" of it (:meth:`LubricationMesh._attribution`)
AHEAD = 1e-3
#: factor on the weights of the edges already in Γ_h: the paths stay where they were when
#: another one through the band is about as short
PERSISTENCE = 0.5
#: the least length of a tip's edge, a fraction of its length on the ridge, when the tip is
#: moved back towards its neighbour (:func:`tip_points`)
MIN_TIP_EDGE = 0.2


@dataclass
class Network:
    """The fracture graph, identical on every rank.

    ``vertices``: global damage-dof numbers (one per mesh vertex) of its vertices; ``points``
    their coordinates (m); ``edges``: index pairs into ``vertices``; ``sources``: for each
    source point, the index of its vertex or −1 (no damaged vertex near it).
    """

    vertices: np.ndarray
    points: np.ndarray
    edges: np.ndarray
    sources: np.ndarray

    @property
    def length(self) -> float:
        """Total length of Γ_h (m)."""
        if len(self.edges) == 0:
            return 0.0
        p = self.points[self.edges]
        return float(np.linalg.norm(p[:, 1] - p[:, 0], axis=1).sum())

    def same_edges(self, other: "Network") -> bool:
        return _edge_keys(self) == _edge_keys(other)


def _edge_keys(network: Network) -> set:
    ids = network.vertices[network.edges] if len(network.edges) else np.zeros((0, 2), int)
    return {tuple(sorted(e)) for e in ids.tolist()}


def vertex_dofs(space: fem.FunctionSpace) -> np.ndarray:
    """For a P1 space: the local dof of each local mesh vertex."""
    msh = space.mesh
    tdim = msh.topology.dim
    msh.topology.create_connectivity(tdim, 0)
    cells_to_vertices = msh.topology.connectivity(tdim, 0).array.reshape(-1, tdim + 1)
    dofs = space.dofmap.list
    out = np.full(msh.topology.index_map(0).size_local + msh.topology.index_map(0).num_ghosts,
                  -1, dtype=np.int64)
    out[cells_to_vertices.ravel()] = dofs[: len(cells_to_vertices)].ravel()
    return out


def _facet_dof_pairs(space: fem.FunctionSpace, owned_only: bool) -> np.ndarray:
    """(facets, 2) local P1 dofs at the two vertices of each local facet (2D: edges)."""
    msh = space.mesh
    fdim = msh.topology.dim - 1
    msh.topology.create_connectivity(fdim, 0)
    imap = msh.topology.index_map(fdim)
    count = imap.size_local + (0 if owned_only else imap.num_ghosts)
    facet_vertices = msh.topology.connectivity(fdim, 0).array.reshape(-1, 2)[:count]
    return vertex_dofs(space)[facet_vertices]


def patch_mean(damage: fem.Function) -> np.ndarray:
    """d̃_i = ∫ φ_i d dx / ∫ φ_i dx (P1, owned and ghost dofs): the mean of d over the
    patch of each vertex, independent of the partition. The compiled forms are kept on the
    function itself, so that they live and die with it (a module-level cache keyed by the
    function kept every run's mesh, and its MPI communicators, alive: the 2-rank suite then
    aborted in a later test's mesh creation)."""
    forms = getattr(damage, "_patch_mean_forms", None)
    if forms is None:
        test = ufl.TestFunction(damage.function_space)
        forms = (fem.form(test * damage * ufl.dx), fem.form(test * ufl.dx))
        damage._patch_mean_forms = forms
    values = []
    for form in forms:
        vector = fem.assemble_vector(form)
        vector.scatter_reverse(la.InsertMode.add)
        vector.scatter_forward()
        values.append(vector.array.copy())
    return values[0] / values[1]


def ridge_network(damage: fem.Function, sources: np.ndarray, threshold: float,
                  tip_radius: float, capture_radius: float,
                  previous: Network | None = None) -> Network:
    """The fracture graph of the damage field ``damage`` (P1) — see the module docstring.

    ``sources`` (k, 2) the wells' and other source points (m); ``threshold`` d_c;
    ``tip_radius`` r_tip (m); a source without a vertex of d ≥ d_c within ``capture_radius``
    (m) has no fracture. With ``previous`` (the current Γ_h) the graph only grows: its
    vertices and edges stay in it, its edges are preferred (:data:`PERSISTENCE`). Within a
    time step the damage iterates may dip back below d_c where they crossed it, and a path
    through a band two cells wide may flip between two about equally short ones; rebuilding
    Γ_h back and forth then kept the staggered iterations from converging (seen in a
    water-driven KGD trial: Γ_h length 0.2833 ↔ 0.2832 m, max |Δd| stuck at 0.13).
    """
    space = damage.function_space
    comm = space.mesh.comm
    imap = space.dofmap.index_map
    owned = imap.size_local
    values = damage.x.array
    local_to_global = imap.local_to_global(np.arange(owned + imap.num_ghosts, dtype=np.int32))
    coordinates = space.tabulate_dof_coordinates()[:, :2]
    ridge = patch_mean(damage)
    member = values >= threshold
    if previous is not None and len(previous.vertices):
        member |= np.isin(local_to_global, previous.vertices)
    damaged = np.flatnonzero(member[:owned])
    pairs = _facet_dof_pairs(space, owned_only=True)
    keep = member[pairs].all(axis=1)
    local = (local_to_global[damaged], coordinates[damaged], ridge[damaged],
             local_to_global[pairs[keep]])
    gathered = comm.gather(local, root=0)
    network = None
    if comm.rank == 0:
        network = _shortest_path_tree(gathered, np.asarray(sources, float).reshape(-1, 2),
                                      tip_radius, capture_radius, previous)
    return comm.bcast(network, root=0)


def _shortest_path_tree(gathered, sources, tip_radius, capture_radius,
                        previous: Network | None = None) -> Network:
    ids = np.concatenate([g[0] for g in gathered])
    points = np.concatenate([g[1] for g in gathered]).reshape(-1, 2)
    ridge = np.concatenate([g[2] for g in gathered])
    ids, first = np.unique(ids, return_index=True)
    points, ridge = points[first], ridge[first]
    pair_ids = np.concatenate([g[3] for g in gathered]).reshape(-1, 2)
    empty = Network(np.zeros(0, np.int64), np.zeros((0, 2)), np.zeros((0, 2), np.int64),
                    np.full(len(sources), -1))
    if len(ids) == 0 or len(pair_ids) == 0:
        return empty
    edges = np.unique(np.sort(np.searchsorted(ids, pair_ids), axis=1), axis=0)
    n = len(ids)
    lengths = np.linalg.norm(points[edges[:, 1]] - points[edges[:, 0]], axis=1)
    weights = (1 - ridge[edges].mean(axis=1) + WEIGHT_FLOOR) * lengths
    kept = np.zeros(len(edges), dtype=bool)
    if previous is not None and len(previous.edges):
        old = np.sort(np.searchsorted(ids, previous.vertices[previous.edges]), axis=1)
        kept = np.isin(edges[:, 0] * n + edges[:, 1], old[:, 0] * n + old[:, 1])
        weights[kept] *= PERSISTENCE

    def graph(w):
        m = coo_matrix((w, (edges[:, 0], edges[:, 1])), shape=(n, n)).tocsr()
        return m + m.T

    distance, nearest = cKDTree(points).query(sources)
    source_vertices = np.where(distance <= capture_radius, nearest, -1)
    starts = np.unique(source_vertices[source_vertices >= 0])
    if len(starts) == 0:
        return empty
    cost, predecessors, origin = dijkstra(graph(weights), indices=starts, min_only=True,
                                          return_predecessors=True)
    reached = np.flatnonzero(np.isfinite(cost))
    # how far a vertex is from the source its path starts at: straight, not along the path,
    # whose length grows with every zig-zag across the band's rows
    reach = np.zeros(n)
    reach[reached] = np.linalg.norm(points[reached] - points[origin[reached]], axis=1)
    tree = cKDTree(points[reached])
    tips = []
    for i in reached:
        near = reached[tree.query_ball_point(points[i], tip_radius)]
        best = near[np.lexsort((near, -reach[near]))[0]]  # farthest, then lowest id
        if best == i and reach[i] > 0:
            tips.append(i)
    chosen = {tuple(e) for e in edges[kept].tolist()}
    for tip in tips:
        i = tip
        while predecessors[i] >= 0:
            chosen.add((min(i, predecessors[i]), max(i, predecessors[i])))
            i = predecessors[i]
    chosen = _without_dead_ends(chosen, set(tips) | set(starts.tolist()))
    if not chosen:
        return empty
    chosen_edges = np.array(sorted(chosen), dtype=np.int64)
    used = np.unique(chosen_edges)
    renumber = np.full(n, -1, dtype=np.int64)
    renumber[used] = np.arange(len(used))
    source_index = np.where(source_vertices >= 0, renumber[np.maximum(source_vertices, 0)], -1)
    return Network(ids[used], points[used], renumber[chosen_edges], source_index)


def _without_dead_ends(edges: set, ends: set) -> set:
    """``edges`` (vertex pairs) without the branches that end at a vertex not in ``ends``
    (the tips and the sources), repeatedly: a previous Γ_h's tip that the growing band's new
    tip, beside it on another row of the band, has left behind. Kept, its path stood as a
    spur beside the new one, the two shared the band's opening between them, each read an
    aperture of ~0 (3e-7 against 1e-5 m) and the fluid could not reach the tip: a K-vertex
    crack (benchmarks/kgd_toughness.py, h = ℓ/2) stalled for up to 11 s, its pressure 13 %
    high, until the band broke through."""
    edges = set(edges)
    while True:
        degree: dict = {}
        for a, b in edges:
            degree[a] = degree.get(a, 0) + 1
            degree[b] = degree.get(b, 0) + 1
        dead = {v for v, k in degree.items() if k == 1 and v not in ends}
        if not dead:
            return edges
        edges = {e for e in edges if e[0] not in dead and e[1] not in dead}


def pruned(network: Network, damage_values: np.ndarray, threshold: float) -> Network:
    """``network`` without the tip vertices (one edge, not a source) whose neighbour has
    d < ``threshold`` d_c too, repeatedly (``damage_values``: d at its vertices): a Γ_h
    grown within a step keeps at most one vertex past the last one with d >= d_c at each
    tip, to hold the fluid's front between the two (coupling's _front).

    A staggered iterate can overshoot by two or three cells where the next one falls back (a
    KGD Carter run: d = 1 at two new vertices, 0.58 and 0.13 at the step's end); the front,
    behind both, could not be put there (a tip only goes back to its neighbour), and the
    next step's fresh extraction cut Γ_h back by up to 1.5 cm."""
    keep = np.ones(len(network.vertices), dtype=bool)
    sources = set(network.sources[network.sources >= 0].tolist())
    edges = network.edges
    while True:
        live = edges[keep[edges].all(axis=1)]
        degree = np.bincount(live.ravel(), minlength=len(keep))
        drop = []
        for tip in np.flatnonzero((degree == 1) & keep):
            if tip in sources or damage_values[tip] >= threshold:
                continue
            neighbour = live[np.any(live == tip, axis=1)][0].sum() - tip
            if damage_values[neighbour] < threshold:
                drop.append(tip)
        if not drop:
            break
        keep[drop] = False
    if keep.all():
        return network
    renumber = np.cumsum(keep) - 1
    live = edges[keep[edges].all(axis=1)]
    return Network(network.vertices[keep], network.points[keep], renumber[live],
                   np.where(network.sources >= 0, renumber[np.maximum(network.sources, 0)], -1))


def smoothed_points(network: Network, width: float) -> np.ndarray:
    """The vertices of ``network`` (m) moved onto a line fitted to their neighbours along it:
    the principal line of the vertices within a window |s| <= min(2σ, distance to the nearest
    junction or source) along the graph, weighted by exp(−s²/(2 σ²)), σ = ``width`` (m), and
    each vertex projected onto its own line. Junctions and sources (a well at a crack's end)
    stay. A tip's window is one-sided (the crack behind it), and so are those of the vertices
    next to it: the line, unlike a weighted mean, has no bias there, so a straight chain stays
    where it is, its spacing too, up to and including its tips.

    The extracted ridge follows mesh vertices: it zig-zags on an unstructured band and steps
    from one row of vertices to the next where the band drifts by less than h. The nearest-
    edge shares of the aperture (:meth:`LubricationMesh._attribution`) give the bulk on one
    side of a step to one vertex and the other side to the next; each vertex's mean
    displacement ū_i is then that of one face, and its opening vanishes (a KGD run: 5e-6
    against 4e-5 m on either side of a 4 mm step at h = ℓ/2, a 4 MPa drop at one vertex).
    On the smoothed line both faces at a point share the same vertices. A weighted mean kept
    the tips where they were, and a step at a tip stayed: Γ_h ended in a kink at 45° that read
    the last two vertices' apertures at half their neighbours' and took the load off the tip,
    whose growth stalled for 8 s (a K-vertex run, h = ℓ/2: the ridge stepped from the row
    7.5 mm below the crack line onto it, the band's centre 3–4 mm below it all along).
    """
    points = network.points
    n = len(points)
    if n == 0 or width <= 0:
        return points.copy()
    lengths = np.linalg.norm(points[network.edges[:, 1]] - points[network.edges[:, 0]], axis=1)
    graph = coo_matrix((lengths, (network.edges[:, 0], network.edges[:, 1])), shape=(n, n))
    graph = (graph + graph.T).tocsr()
    degree = np.diff(graph.indptr)
    sources = network.sources[network.sources >= 0]
    fixed = np.union1d(np.flatnonzero(degree > 2), sources).astype(np.int64)
    limit = 2 * width * (1 + 1e-9)  # past round-off: a window must not lose one of its ends
    reach = np.full(n, 2 * width)
    if len(fixed):
        to_fixed = dijkstra(graph, indices=fixed, min_only=True, limit=limit)
        reach = np.minimum(reach, to_fixed)
    out = points.copy()
    moved = np.flatnonzero(reach > 0)
    for chunk in np.array_split(moved, max(1, len(moved) // 256)):  # rows of n distances
        distances = dijkstra(graph, indices=chunk, limit=limit)
        for row, i in enumerate(chunk):
            window = np.flatnonzero(distances[row] <= reach[i] * (1 + 1e-9))
            if len(window) < 3:
                continue   # a line through two points holds both
            weights = np.exp(-0.5 * (distances[row, window] / width) ** 2)
            centre = weights @ points[window] / weights.sum()
            offsets = points[window] - centre
            _, vectors = np.linalg.eigh((weights[:, None] * offsets).T @ offsets)
            tangent = vectors[:, -1]
            out[i] = centre + ((points[i] - centre) @ tangent) * tangent
    return out


def tip_points(network: Network, points: np.ndarray, damage: fem.Function, threshold: float,
               extent: float, width: float, tree=None, lines: dict | None = None) -> np.ndarray:
    """``points`` (the vertices of ``network``, m) with each tip moved on along the crack to
    where d falls to ``threshold`` d_c: the d_c point on the ray from the tip in the direction
    of the crack's last stretch (from the point ``width`` m back along it, or the nearest
    junction), at most ``extent`` (m) on: a tip whose ray stays above d_c over all of it
    goes to ``extent``, one whose ray leaves the mesh to its last sample inside. A tip whose
    own d is below d_c (Γ_h grew into it within a step and the damage fell back) goes back
    along that line to where d rises to d_c, keeping :data:`MIN_TIP_EDGE` of its edge.

    A tip is a vertex with one edge that is not a source (a well at a crack's end stays).
    The ridge vertices with d ≥ d_c end up to an edge (h) short of the d_c point: the fluid,
    which fills Γ_h only, then left a dry zone of up to h at the tip, and the crack needed a
    higher pressure to grow (a toughness-dominated KGD run: p(0) 55 % above the reference,
    K from the pressure on Γ_h alone 2.08 against K_eff 1.99 MPa m^0.5). ``tree``: the bulk
    mesh's bounding-box tree, if at hand. With ``lines`` (a dict), lines[tip] = (point,
    direction, least s, most s): the line each tip was searched along, point + s direction
    (m). Collective; the same result on every rank.
    """
    out = points.copy()
    n = len(points)
    if n == 0 or extent <= 0:
        return out
    edges = network.edges
    degree = np.bincount(edges.ravel(), minlength=n)
    tips = np.setdiff1d(np.flatnonzero(degree == 1), network.sources[network.sources >= 0])
    if len(tips) == 0:
        return out
    neighbours = [[] for _ in range(n)]
    for a, b in edges.tolist():
        neighbours[a].append(b)
        neighbours[b].append(a)
    directions = np.zeros((len(tips), 2))
    # how far a tip may go back towards its neighbour (a fraction of their edge)
    back = np.array([(1 - MIN_TIP_EDGE)
                     * np.linalg.norm(points[tip] - points[neighbours[tip][0]]) for tip in tips])
    for k, tip in enumerate(tips):
        previous, current, walked = tip, neighbours[tip][0], 0.0
        while True:
            walked += np.linalg.norm(points[current] - points[previous])
            if walked >= width or degree[current] != 2:
                break
            previous, current = current, next(v for v in neighbours[current] if v != previous)
        step = points[tip] - points[current]
        directions[k] = step / np.linalg.norm(step)
    samples = 32
    s = extent * np.arange(samples + 1) / samples
    behind = np.arange(samples + 1) / samples
    rays = np.concatenate([
        points[tips][:, None, :] + s[None, :, None] * directions[:, None, :],
        points[tips][:, None, :] - (back[:, None] * behind[None, :])[..., None]
        * directions[:, None, :]], axis=1)
    values = PointSampler(damage.function_space.mesh, rays.reshape(-1, 2), outside=True,
                          tree=tree)(damage).reshape(len(tips), 2 * (samples + 1))
    ahead, below = values[:, : samples + 1], values[:, samples + 1:]
    for k, tip in enumerate(tips):
        if lines is not None:
            lines[int(tip)] = (points[tip].copy(), directions[k].copy(), -back[k], extent)
        if not ahead[k, 0] >= threshold:  # a vertex Γ_h grew into whose d fell back: behind it
            along = -back[k]
            for j in range(1, samples + 1):
                if below[k, j] >= threshold:
                    after = below[k, j - 1]
                    fraction = 0.0 if np.isnan(after) or after >= below[k, j] else \
                        np.clip((threshold - after) / (below[k, j] - after), 0.0, 1.0)
                    along = -back[k] * (behind[j - 1] + fraction * (behind[j] - behind[j - 1]))
                    break
            out[tip] = points[tip] + along * directions[k]
            continue
        along = extent
        for j in range(1, samples + 1):
            if np.isnan(ahead[k, j]):
                along = s[j - 1]
                break
            if ahead[k, j] < threshold:
                before = ahead[k, j - 1]
                fraction = 0.0 if np.isnan(before) or before <= ahead[k, j] else \
                    np.clip((before - threshold) / (before - ahead[k, j]), 0.0, 1.0)
                along = s[j - 1] + fraction * (s[j] - s[j - 1])
                break
        out[tip] = points[tip] + along * directions[k]
    return out


class InPlaceAssembler:
    """Assembles each compiled bilinear form into the same PETSc matrix at every call, so
    that a form whose sparsity is fixed is not given a new matrix each time (creating one
    costs as much as assembling it). What it returns is overwritten by its next call for
    that form and must not be destroyed by the caller.

    The matrices live on the form's mesh communicator and die with this object: a parallel
    PETSc object that Python collects is only stashed by petsc4py until a collective
    clean-up of its communicator, which nothing calls, and the stash holds an MPI context
    id. Keep these objects to one per run (a cached matrix per rebuild of Γ_h, or cached
    vectors on their spaces' communicators, exhausted MPICH's context ids in the 2-rank
    test suite); :meth:`destroy` frees them at once."""

    def __init__(self):
        self._assembled: dict[int, PETSc.Mat] = {}

    def destroy(self) -> None:
        """Destroy the matrices (collective)."""
        for matrix in self._assembled.values():
            matrix.destroy()
        self._assembled.clear()

    def matrix(self, form: fem.Form) -> PETSc.Mat:
        """The bilinear ``form`` assembled at its current coefficients, into its matrix."""
        matrix = self._assembled.get(id(form))
        if matrix is None:
            matrix = self._assembled[id(form)] = fem_petsc.create_matrix(form)
        matrix.zeroEntries()
        fem_petsc.assemble_matrix(matrix, form)
        matrix.assemble()
        return matrix


class BandForms(InPlaceAssembler):
    """The bulk forms of the aperture operator for one damage field (module docstring, B, C_c,
    ḡ_c and m̄): ``opening`` −∫ ψ_k u·∇d dx and ``corrections`` ∫ ψ_k |∇d| u_c dx (bilinear,
    bulk P1 ``shares`` × the displacement of ``state_space``), ``slopes`` ∫ ψ_k ∂_c d dx and
    ``mass`` ∫ ψ_k |∇d| dx (linear). They are compiled once, and the bilinear ones reassembled
    in place at the current d: neither their code nor their sparsity changes as d grows and
    Γ_h is rebuilt (compiling them and creating their matrices for every solve took a
    quarter of the KGD demo's time)."""

    def __init__(self, damage: fem.Function, shares: fem.FunctionSpace,
                 state_space: fem.FunctionSpace):
        super().__init__()
        z = ufl.TestFunction(shares)
        trial = ufl.TrialFunction(state_space)
        u = ufl.split(trial)[0] if state_space.num_sub_spaces and \
            state_space.sub(0).num_sub_spaces else trial
        grad_d = ufl.grad(damage)
        weight = ufl.sqrt(ufl.inner(grad_d, grad_d))
        self.opening = fem.form(-z * ufl.inner(u, grad_d) * ufl.dx)
        self.corrections = [fem.form(z * weight * u[c] * ufl.dx) for c in range(2)]
        self.slopes = [fem.form(z * grad_d[c] * ufl.dx) for c in range(2)]
        self.mass = fem.form(z * weight * ufl.dx)


class LubricationMesh:
    """Γ_h of a :class:`Network`: the submesh, its P1 space and the aperture operator.

    ``damage_space`` is the P1 damage space (its global dof numbers name the vertices);
    ``reach`` (m): the half-length R of the normal lines of the aperture, and the distance
    from Γ_h within which the bulk feels its pressure; ``shares``: the bulk P1 space of that
    pressure (:meth:`extension`); ``positions`` (m; one per network vertex): where the
    submesh's vertices are put (:func:`smoothed_points`, :func:`tip_points`; None: on the
    ridge's mesh vertices). The lengths of the flow, the lumped masses and the aperture's
    shares all follow them; the topology (which facets, which parent vertices) does not.
    """

    def __init__(self, network: Network, damage_space: fem.FunctionSpace, reach: float,
                 shares: fem.FunctionSpace, positions: np.ndarray | None = None,
                 caps: bool = False):
        self.network = network
        self.caps = caps
        self.damage_space = damage_space
        msh = damage_space.mesh
        self.comm = msh.comm
        fdim = msh.topology.dim - 1
        imap = damage_space.dofmap.index_map
        local_to_global = imap.local_to_global(
            np.arange(imap.size_local + imap.num_ghosts, dtype=np.int32))
        pairs = np.sort(local_to_global[_facet_dof_pairs(damage_space, owned_only=True)], axis=1)
        wanted = np.sort(network.vertices[network.edges], axis=1) if len(network.edges) else \
            np.zeros((0, 2), np.int64)
        size = np.int64(imap.size_global)
        facets = np.flatnonzero(np.isin(pairs[:, 0] * size + pairs[:, 1],
                                        wanted[:, 0] * size + wanted[:, 1])).astype(np.int32)
        self.mesh, self.cell_map, self.vertex_map, _ = dmesh.create_submesh(msh, fdim, facets)
        # the network vertex of each geometry node (they sit on the ridge's mesh vertices)
        self._node_vertex = (cKDTree(network.points).query(self.mesh.geometry.x[:, :2])[1]
                             if len(network.points) else np.zeros(0, dtype=np.int64))
        self.positions = network.points.copy()
        self.space = fem.functionspace(self.mesh, ("Lagrange", 1))
        sub_imap = self.space.dofmap.index_map
        self.num_owned = sub_imap.size_local
        self.num_global = sub_imap.size_global
        self.global_offset = sub_imap.local_range[0]

        # Γ dof → parent damage dof (global number), through the sub- and parent vertices
        sub_vertex_dofs = vertex_dofs(self.space)
        n_sub_vertices = len(sub_vertex_dofs)
        parent_vertices = self.vertex_map.sub_topology_to_topology(
            np.arange(n_sub_vertices, dtype=np.int32), False)
        parent_dofs = vertex_dofs(damage_space)[parent_vertices]
        n_dofs = sub_imap.size_local + sub_imap.num_ghosts
        self.parent_dofs_local = np.empty(n_dofs, dtype=np.int64)
        self.parent_dofs_local[sub_vertex_dofs] = parent_dofs
        self.parent_ids = local_to_global[self.parent_dofs_local]

        # Every owned Γ dof on every rank: (global Γ dof, parent id)
        mine = (np.arange(self.num_owned) + self.global_offset,
                self.parent_ids[: self.num_owned])
        everyone = self.comm.allgather(mine)
        self.all_dofs = np.concatenate([e[0] for e in everyone]).astype(np.int64)
        self.all_dofs_sorted = np.sort(self.all_dofs)
        self.all_parent_ids = np.concatenate([e[1] for e in everyone]).astype(np.int64)
        self.shares = shares
        self.reach = reach
        self.edges = self._gathered_edges()
        # the ends of Γ_h (one edge), by position in all_dofs_sorted
        self._ends = np.bincount(np.searchsorted(self.all_dofs_sorted, self.edges.ravel()),
                                 minlength=len(self.all_dofs)) == 1
        self.source_dofs = self._source_dofs()
        # the tips: the ends of Γ_h that are not sources (local Γ dofs, owned and ghosts)
        sub_imap_all = np.arange(sub_imap.size_local + sub_imap.num_ghosts, dtype=np.int32)
        tips = np.setdiff1d(self.all_dofs_sorted[self._ends],
                            [dof for dof in self.source_dofs if dof >= 0])
        self.tip_dofs = np.flatnonzero(np.isin(sub_imap.local_to_global(sub_imap_all), tips))
        self._lumped_form = fem.form(ufl.TestFunction(self.space) * ufl.dx(domain=self.mesh))
        self.lumped_mass = self.attribution = self.load_attribution = None
        self.move_vertices(self.positions if positions is None else positions)

    def move_vertices(self, positions: np.ndarray) -> None:
        """Put Γ_h's vertices at ``positions`` (m, one per network vertex, the same on every
        rank) and remeasure what depends on where they are: ``points``, ``all_points``, the
        lumped masses L_i, the length and the aperture's shares P (the aperture operator
        built from the old ones is then stale)."""
        self.positions = np.asarray(positions, dtype=float).copy()
        if len(self._node_vertex):
            self.mesh.geometry.x[:, :2] = self.positions[self._node_vertex]
        self.points = self.space.tabulate_dof_coordinates()[:, :2]
        everyone = self.comm.allgather(self.points[: self.num_owned])
        self.all_points = np.concatenate(everyone).reshape(-1, 2)
        for old in {id(m): m for m in (self.lumped_mass, self.attribution,
                                       self.load_attribution) if m is not None}.values():
            old.destroy()
        lumped = fem_petsc.assemble_vector(self._lumped_form)
        lumped.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        self.lumped_mass = lumped   # L_i (m)
        self._length = global_sum(self.comm, lumped.array_r[: self.num_owned])
        self.attribution = self._attribution(self.reach)
        self.load_attribution = self._attribution(self.reach, ahead_too=True) if self.caps \
            else self.attribution

    def destroy(self) -> None:
        """Destroy this Γ_h's PETSc objects (collective), when it is replaced
        (:class:`InPlaceAssembler` says why)."""
        owned = (self.lumped_mass, self.attribution, self.load_attribution,
                 getattr(self, "opening_scale", None), getattr(self, "load_scale", None))
        for obj in {id(m): m for m in owned if m is not None}.values():
            obj.destroy()
        self.lumped_mass = self.attribution = self.load_attribution = None
        self.opening_scale = self.load_scale = None

    @property
    def length(self) -> float:
        """Length of Γ_h (m), Σ L_i: that of the smoothed line the fluid flows along (the
        ridge's own, ``network.length``, is longer by its zig-zags)."""
        return self._length

    def _gathered_edges(self) -> np.ndarray:
        """(edges, 2) global Γ dofs of every Γ_h edge, on every rank."""
        sub = self.mesh
        owned = sub.topology.index_map(1).size_local
        local = self.space.dofmap.list[:owned].astype(np.int64)
        imap = self.space.dofmap.index_map
        glob = imap.local_to_global(np.arange(imap.size_local + imap.num_ghosts,
                                              dtype=np.int32)).astype(np.int64)
        return np.concatenate(self.comm.allgather(glob[local])).reshape(-1, 2)

    def _gathered_parent_facets(self) -> np.ndarray:
        """Global bulk-facet index of every Γ_h edge, on every rank, in the order of
        :meth:`_gathered_edges` (owned cells of the submesh, rank by rank)."""
        owned = self.mesh.topology.index_map(1).size_local
        facets = self.cell_map.sub_topology_to_topology(np.arange(owned, dtype=np.int32),
                                                        False)
        glob = self.damage_space.mesh.topology.index_map(1).local_to_global(
            np.asarray(facets, dtype=np.int32)).astype(np.int64)
        return np.concatenate(self.comm.allgather(glob))

    def _attribution(self, reach: float, ahead_too: bool = False) -> PETSc.Mat:
        """P (bulk P1 × Γ dofs): a bulk vertex within ``reach`` of Γ_h, projected onto its
        nearest edge at the fraction θ from its vertex a to b, gets 1 − θ of a and θ of b;
        one ahead of a tip, none (P̃, ``ahead_too``: all of the tip vertex)."""
        imap = self.shares.dofmap.index_map
        owned = imap.size_local
        P = PETSc.Mat().createAIJ(((owned, imap.size_global),
                                   (self.num_owned, self.num_global)), nnz=(2, 2),
                                  comm=self.comm)
        P.setOption(PETSc.Mat.Option.NEW_NONZERO_ALLOCATION_ERR, False)
        if len(self.edges):
            x = self.shares.tabulate_dof_coordinates()[:owned, :2]
            edge, theta, distance, ahead, _ = self._nearest_edges(x)
            # Not beyond a tip (an end of Γ_h) for P: the band's cap there is no channel
            # (its ∇d runs along the crack: (u − ū)·∇d there is the stretch along it, which
            # read as a mobility aperture of the end vertex 3 times its neighbours'); P̃ gives
            # it to the tip vertex (stored volume and load: module docstring, "Caps")
            near = (distance <= reach) & (ahead_too | ~ahead)
            rows = np.arange(len(x))
            start = imap.local_range[0]
            for row, e, t in zip(rows[near], edge[near], theta[near]):
                P.setValue(int(row + start), int(self.edges[e, 0]), 1.0 - t, addv=True)
                P.setValue(int(row + start), int(self.edges[e, 1]), t, addv=True)
        P.assemble()
        return P

    def _nearest_edges(self, x: np.ndarray):
        """For each of the points ``x`` (m, (n, 2)): the nearest Γ_h edge (its row in
        ``edges``), the fraction θ of the foot of the perpendicular along it (clipped to
        [0, 1]), the distance (m) to that foot, and whether the point lies ahead of a tip (past
        an end of Γ_h along its end edge) and whether that edge is an end edge."""
        position = {dof: k for k, dof in enumerate(self.all_dofs.tolist())}
        a = self.all_points[[position[i] for i in self.edges[:, 0]]]
        b = self.all_points[[position[i] for i in self.edges[:, 1]]]
        # candidate edges: the few whose midpoints are nearest, then the exact distance
        k = min(8, len(self.edges))
        _, candidates = cKDTree((a + b) / 2).query(x, k=k)
        candidates = candidates.reshape(len(x), k)
        ab = b[candidates] - a[candidates]
        along = (np.einsum("nkj,nkj->nk", x[:, None, :] - a[candidates], ab)
                 / np.einsum("nkj,nkj->nk", ab, ab))
        theta = np.clip(along, 0.0, 1.0)
        foot = a[candidates] + theta[..., None] * ab
        distance = np.linalg.norm(x[:, None, :] - foot, axis=2)
        best = np.argmin(distance, axis=1)
        rows = np.arange(len(x))
        edge, theta, along = candidates[rows, best], theta[rows, best], along[rows, best]
        tip_a = self._ends[np.searchsorted(self.all_dofs_sorted, self.edges[edge, 0])]
        tip_b = self._ends[np.searchsorted(self.all_dofs_sorted, self.edges[edge, 1])]
        # (beyond by more than round-off: the bulk on a symmetry line through a well at the
        # crack's end projects onto its end vertex at along = 0 ± ε once the first edge is
        # tilted by the smoothing, and losing one side of it halved the aperture there)
        ahead = ((along < -AHEAD) & tip_a) | ((along > 1 + AHEAD) & tip_b)
        return edge, theta, distance[rows, best], ahead, tip_a | tip_b

    def reached(self, points: np.ndarray) -> np.ndarray:
        """Whether this Γ_h covered each of ``points`` (m, (n, 2)) before: nearest to one of
        its edges that does not end at a tip or a well (an end of Γ_h), and within 1.5 of its
        mean edge lengths of it. A rebuilt Γ_h whose path moved to a neighbouring row of mesh
        vertices (a zig-zag of the ridge straightened, or a reroute) has vertices new to it
        that the old one covered; a new branch's vertices, but for the first, lie farther off,
        and those near an end edge count as new: the tip vertex stands ahead of its mesh
        vertex (:func:`tip_points`), so the end edge holds what the step reached."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        if not len(self.edges) or not len(points):
            return np.zeros(len(points), dtype=bool)
        spacing = self.length / len(self.edges)   # the mean edge length (m)
        _, _, distance, ahead, end_edge = self._nearest_edges(points)
        return ~ahead & ~end_edge & (distance <= 1.5 * spacing)

    def _source_dofs(self) -> list[int]:
        """The global Γ dof of each source point (−1: none)."""
        out = []
        for index in self.network.sources:
            if index < 0:
                out.append(-1)
                continue
            vertex_id = self.network.vertices[index]
            match = np.flatnonzero(self.all_parent_ids == vertex_id)
            out.append(int(self.all_dofs[match[0]]) if len(match) else -1)
        return out

    def opening_matrix(self, forms: "BandForms", threshold: float,
                       load: bool = False) -> PETSc.Mat:
        """M_Γ A (Γ dofs × state dofs): row i is L_i w_i (m²) as a function of the state
        (module docstring), from the bulk forms ``forms`` at their current damage;
        ``threshold`` d_c, the least damage on Γ_h, bounds the scale s_i by 1/d_c. Sets
        ``opening_scale`` (s_i, a Γ vector) and, without ``caps``, ``load_scale`` (the same).

        With ``load`` (and ``caps``; call after A): M_Γ Ã, the same with the shares P̃ that
        give the tip vertex the band's cap ahead of it too, and the scale s_i of A but 1 at
        the ends of Γ_h (sets ``load_scale``): the stored volume and the face load (module
        docstring, "Caps"). Without ``caps``, Ã = A: this returns A again."""
        P = self.load_attribution if load else self.attribution
        opening = P.transposeMatMult(forms.matrix(forms.opening))
        mass = self.projected(forms.mass, load)
        mass_values = mass.getArray()
        for slope_form, correction_form in zip(forms.slopes, forms.corrections):
            slope = self.projected(slope_form, load)
            ratio = slope.getArray()
            ratio[:] = np.divide(ratio, mass_values, out=np.zeros_like(ratio),
                                 where=mass_values > 0)
            correction = P.transposeMatMult(forms.matrix(correction_form))
            correction.diagonalScale(slope, None)
            opening.axpy(1.0, correction, structure=PETSc.Mat.Structure.DIFFERENT_NONZERO_PATTERN)
            correction.destroy()
            slope.destroy()
        if not load:
            # the band's own length of each vertex's share, m̄_i/2, in place of L_i (module
            # docstring): s_i = L_i/(m̄_i/2), at most 1/d_c
            lumped = self.lumped_mass.array_r[: self.num_owned]
            self.opening_scale = mass.duplicate()
            self.opening_scale.setArray(np.where(
                mass_values > 0,
                np.minimum(2 * lumped / np.where(mass_values > 0, mass_values, 1.0),
                           1.0 / threshold), 1.0))
            if not self.caps:
                self.load_scale = self.opening_scale
        else:  # the caps' volume unscaled: s_i = 1 at the ends of Γ_h
            if getattr(self, "load_scale", None) is not None:  # with caps: its own copy
                self.load_scale.destroy()
            self.load_scale = self.opening_scale.copy()
            mine = self._ends[np.searchsorted(self.all_dofs_sorted,
                                              np.arange(self.num_owned) + self.global_offset)]
            self.load_scale.array[mine] = 1.0
        opening.diagonalScale(self.load_scale if load else self.opening_scale, None)
        mass.destroy()
        return opening

    def projected(self, form, load: bool = False) -> PETSc.Vec:
        """Pᵀ b (a Γ vector) of the bulk P1 vector b of ``form`` (a linear form on the
        bulk P1 space of the attribution): b's entries gathered onto the Γ vertices
        (``load``: P̃ᵀ b)."""
        P = self.load_attribution if load else self.attribution
        v = fem_petsc.assemble_vector(form)
        v.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        out = P.createVecRight()
        P.multTranspose(v, out)
        v.destroy()
        return out

    def extension(self, values: PETSc.Vec, out: PETSc.Vec) -> None:
        """p_ext = P̃ p (bulk P1): the Γ values ``values`` carried across the band (and over
        its caps, with ``caps``), for the damage's crack-pressure potential (the face
        load's)."""
        self.load_attribution.mult(values, out)

    def transfer(self, old: "LubricationMesh", old_values: np.ndarray) -> np.ndarray:
        """Values at this mesh's dofs (owned + ghosts) of a field on ``old`` (its dofs, owned +
        ghosts): at the same parent vertex, else the old value at the nearest old vertex."""
        ids, vals, pts = _gathered_owned(old, old_values)
        if len(ids) == 0:
            return np.zeros(len(self.parent_ids))
        return vals[_same_or_nearest(ids, pts, self.parent_ids, self.points)]

    def carried(self, old: "LubricationMesh", old_values: np.ndarray) -> np.ndarray:
        """A per-vertex amount on ``old`` (m², its owned dofs first) moved onto this mesh's
        owned dofs (ghosts 0) so that its sum is kept exactly: each old vertex's value goes to
        the vertex at the same parent vertex, else to the nearest one."""
        ids, vals, pts = _gathered_owned(old, old_values)
        out = np.zeros(len(self.parent_ids))
        if len(ids) == 0 or len(self.all_dofs) == 0:
            return out
        target = _same_or_nearest(self.all_parent_ids, self.all_points, ids, pts)
        local = self.all_dofs[target] - self.global_offset
        mine = (local >= 0) & (local < self.num_owned)
        np.add.at(out, local[mine], vals[mine])
        return out

    def geometry(self) -> dict:
        """Γ_h as plain lists, the same on every rank: vertices (m; smoothed, see
        :func:`smoothed_points`), ridge_vertices (m; the same vertices where they sit in the
        bulk mesh), edges (index pairs into them) and, for each edge, the global index of its
        parent facet (an edge of the bulk mesh; the numbering depends on the partition)."""
        position = {dof: k for k, dof in enumerate(self.all_dofs.tolist())}
        order = np.argsort(self.network.vertices)
        ridge = self.network.points[order[np.searchsorted(self.network.vertices[order],
                                                          self.all_parent_ids)]]
        return {"vertices": self.all_points.tolist(), "ridge_vertices": ridge.tolist(),
                "edges": [[position[a], position[b]] for a, b in self.edges.tolist()],
                "parent_facets": self._gathered_parent_facets().tolist()}

    def gathered(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(points, values) of all Γ dofs on every rank, ordered along global dof numbers."""
        owned = self.num_owned
        everyone = self.comm.allgather((self.points[:owned], values[:owned]))
        pts = np.concatenate([e[0] for e in everyone]).reshape(-1, 2)
        vals = np.concatenate([e[1] for e in everyone])
        return pts, vals


def stored_network(network: Network) -> dict:
    """The graph without its dof numbers, which depend on the partition: vertex coordinates
    (m), edges and sources (for :mod:`hfcoupled.checkpoint`)."""
    return {"points": network.points.copy(), "edges": network.edges.copy(),
            "sources": network.sources.copy()}


def restored_network(stored: dict, damage_space: fem.FunctionSpace) -> Network:
    """The graph of :func:`stored_network` on this partition: each vertex named by the global
    number of the damage dof at its coordinates."""
    from .checkpoint import match_points

    imap = damage_space.dofmap.index_map
    comm = damage_space.mesh.comm
    owned = imap.size_local
    points = np.asarray(stored["points"], dtype=float).reshape(-1, 2)
    coordinates = damage_space.tabulate_dof_coordinates()[:, :2]
    # a vertex is on some rank: match against all of them, keep the owned matches
    everyone = np.concatenate(comm.allgather(coordinates[:owned])).reshape(-1, 2)
    global_numbers = np.concatenate(comm.allgather(
        imap.local_to_global(np.arange(owned, dtype=np.int32)).astype(np.int64)))
    index = match_points(everyone, points, comm, "fracture network vertices")
    return Network(global_numbers[index], points, np.asarray(stored["edges"], dtype=np.int64),
                   np.asarray(stored["sources"], dtype=np.int64))


def values_by_vertex(mesh: LubricationMesh, values: np.ndarray) -> np.ndarray:
    """A field on Γ_h's dofs (owned first) as one value per network vertex, on every rank
    (NaN at a vertex without a Γ_h dof)."""
    ids, vals, _ = _gathered_owned(mesh, values)
    out = np.full(len(mesh.network.vertices), np.nan)
    out[_network_index(mesh.network, ids)] = vals
    return out


def values_at_dofs(mesh: LubricationMesh, by_vertex: np.ndarray, name: str) -> np.ndarray:
    """The local array (owned and ghost dofs) of :func:`values_by_vertex`'s ``by_vertex``."""
    out = np.asarray(by_vertex)[_network_index(mesh.network, mesh.parent_ids)]
    if mesh.comm.allreduce(bool(np.isnan(out).any()), op=MPI.LOR):
        from .checkpoint import CheckpointError

        raise CheckpointError(f"checkpoint field {name!r}: a vertex of Γ_h has no value")
    return out


def _network_index(network: Network, parent_ids: np.ndarray) -> np.ndarray:
    """Index into ``network.vertices`` of each global damage-dof number in ``parent_ids``."""
    order = np.argsort(network.vertices)
    return order[np.searchsorted(network.vertices[order], parent_ids)]


def _gathered_owned(mesh: LubricationMesh, values: np.ndarray):
    """(parent ids, values, points) of the owned dofs of ``mesh``, of every rank, on every
    rank."""
    owned = mesh.num_owned
    everyone = mesh.comm.allgather((mesh.parent_ids[:owned], values[:owned],
                                    mesh.points[:owned]))
    return (np.concatenate([e[0] for e in everyone]).astype(np.int64),
            np.concatenate([e[1] for e in everyone]),
            np.concatenate([e[2] for e in everyone]).reshape(-1, 2))


def _same_or_nearest(ids: np.ndarray, points: np.ndarray, query_ids: np.ndarray,
                     query_points: np.ndarray) -> np.ndarray:
    """For each query (parent id, point), the index of the entry with the same parent id,
    else of the one nearest to its point (``ids`` not empty)."""
    order = np.argsort(ids)
    position = np.minimum(np.searchsorted(ids[order], query_ids), len(ids) - 1)
    same = ids[order][position] == query_ids
    out = np.empty(len(query_ids), dtype=np.int64)
    out[same] = order[position[same]]
    if (~same).any():
        out[~same] = cKDTree(points).query(query_points[~same])[1]
    return out


def global_sum(comm: MPI.Comm, values: np.ndarray) -> float:
    return comm.allreduce(float(np.sum(values)), op=MPI.SUM)
