"""Checkpoints: the whole state of a run at an accepted step, to restart it from.

A run writes ``checkpoint.pkl`` in its output directory at every field output and every
``output.checkpoint_every`` steps (the file is replaced atomically, so a job killed while
writing it keeps the previous one); ``hfcoupled run CASE -o OUT --restart`` continues from it.

Fields are stored by where their dofs are: the coordinates of each owned node with its values,
gathered on rank 0. A restart rebuilds the mesh from the case (gmsh meshes the same case
identically) and reads each field back by matching the coordinates of its nodes
(``scipy.spatial.cKDTree``), so it may run on another number of ranks than the run that wrote
the checkpoint: only the partition differs. A node farther than :data:`MATCH_TOLERANCE` of the
mesh's extent from every stored one means that the mesh is not the checkpoint's (another case
or gmsh version): :class:`CheckpointError`, before anything is computed or written. The
lubrication mesh Γ_h is stored as its graph (vertex coordinates, edges, sources) with where its
vertices were moved to, and its values per graph vertex; it is rebuilt on the restored damage.

The file is a pickle (numpy arrays, numbers, lists and dicts): read it only from runs you trust.
"""

from __future__ import annotations

import io as _io
import pickle
from pathlib import Path

import numpy as np
from mpi4py import MPI
from scipy.spatial import cKDTree

from .config import CaseError

#: checkpoint file layout version; a restart refuses a file of another version
FORMAT = 1

#: the file's name in the output directory
FILE_NAME = "checkpoint.pkl"

#: nodes match when they are within this fraction of the mesh's extent of each other
MATCH_TOLERANCE = 1e-9


class CheckpointError(CaseError):
    """A checkpoint that cannot be restarted from: missing, of another format, or of another
    case or mesh (bad input, like a bad case)."""


def gather_nodal(space, values: np.ndarray) -> dict | None:
    """The owned nodes of a (non-mixed) function space with the values there: ``{"points"
    (N, 2) in m, "values" (N, block size)}`` on rank 0, None on the others (collective).
    ``values`` is a local array of the space's layout (owned nodes first, unrolled blocks)."""
    imap = space.dofmap.index_map
    bs = space.dofmap.index_map_bs
    owned = imap.size_local
    points = space.tabulate_dof_coordinates()[:owned, :2]
    local = np.asarray(values)[: owned * bs].reshape(owned, bs)
    parts = space.mesh.comm.gather((points, local), root=0)
    if parts is None:
        return None
    return {"points": np.concatenate([p for p, _ in parts]).reshape(-1, 2),
            "values": np.concatenate([v for _, v in parts]).reshape(-1, bs)}


def scatter_nodal(space, stored: dict, name: str) -> np.ndarray:
    """The local array (owned and ghost nodes, unrolled blocks) of ``space`` from
    :func:`gather_nodal`'s ``stored``, node by node at the same coordinates; ``name`` says
    which field in the error when a node has no stored match."""
    points = space.tabulate_dof_coordinates()[:, :2]
    values = np.asarray(stored["values"])
    bs = space.dofmap.index_map_bs
    if values.shape[1] != bs:
        raise CheckpointError(f"checkpoint field {name!r} has {values.shape[1]} components "
                              f"per node, this case's {bs}")
    index = match_points(np.asarray(stored["points"]), points, space.mesh.comm, name)
    return values[index].reshape(-1)


def match_points(stored: np.ndarray, points: np.ndarray, comm: MPI.Comm, name: str) \
        -> np.ndarray:
    """For each of ``points`` (m), the index of the stored point at it; a
    :class:`CheckpointError` (on every rank) if one has none within the tolerance."""
    if len(stored) == 0 and len(points) == 0:
        return np.zeros(0, dtype=np.int64)
    extent = float(np.ptp(stored, axis=0).max()) if len(stored) else 1.0
    distance, index = (cKDTree(stored).query(points) if len(stored) else
                       (np.full(len(points), np.inf), np.zeros(len(points), dtype=np.int64)))
    worst = comm.allreduce(float(distance.max(initial=0.0)), op=MPI.MAX)
    if worst > MATCH_TOLERANCE * max(extent, 1e-300):
        raise CheckpointError(
            f"checkpoint field {name!r}: a node of this case's mesh is {worst:.3g} m from "
            f"every stored one (allowed {MATCH_TOLERANCE:g} of the mesh's extent, "
            f"{extent:.3g} m): the checkpoint was written for another mesh (another case, "
            "or another gmsh version)")
    return index


def write(path: Path, data: dict) -> None:
    """Pickle ``data`` (rank 0's) to ``path`` atomically."""
    from .io import atomic_write

    buffer = _io.BytesIO()
    pickle.dump({"format": FORMAT, **data}, buffer, protocol=pickle.HIGHEST_PROTOCOL)
    atomic_write(path, buffer.getvalue())


def read(path: Path) -> dict:
    """The checkpoint at ``path`` (every rank reads it)."""
    try:
        with open(path, "rb") as handle:
            data = pickle.load(handle)
    except FileNotFoundError:
        raise CheckpointError(f"no checkpoint at {path}") from None
    except (OSError, pickle.UnpicklingError, EOFError) as error:
        raise CheckpointError(f"checkpoint {path} cannot be read: {error}") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        found = data.get("format") if isinstance(data, dict) else None
        raise CheckpointError(f"checkpoint {path} has format {found!r}; this hfcoupled reads "
                              f"format {FORMAT}")
    return data
