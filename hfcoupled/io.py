"""Results on disk: an output directory that appears whole or not at all.

A run writes into a staging directory ``.NAME.partial`` beside the requested one; every file in
it is written atomically (temporary file + rename), so the partial results of a running or
crashed job are readable. Only when the run has finished is the staging directory renamed to
NAME (an existing NAME is replaced only with ``overwrite``). A failed run leaves its staging
directory, with ``error.txt``, and never touches an existing NAME.

Layout of NAME::

    case.toml            the resolved case (every key, defaults included)
    timeseries.csv       one row per time step; SI units in the header
    summary.json         final metrics, and errors against analytical solutions for benchmarks
    fields/*.bp          VTX (ADIOS2) files for ParaView: u (P2), p_m (P1), d (P1);
                         properties.bp: heterogeneous properties and ℓ (DG0, t = 0);
                         after the k-th restart NAME.restartK.bp, from its restart time on
    checkpoint.pkl       the state at the last checkpoint (hfcoupled.checkpoint)
    profiles/NAME.csv    line profiles: time,x,y,<fields>
    fracture/NNNN.json   fluid-driven fractures, at every field output: Γ_h (vertices in m,
                         edges, parent facets), fracture pressure (Pa) and aperture (m);
                         fracture/index.json lists the files and their times
    fracture/NNNN.vtu    the same Γ_h as VTK line cells for ParaView (point data: fracture
                         pressure, aperture; cell data: parent facet)
    fracture.pvd         ParaView collection of fracture/*.vtu with their times (s)
    *.png                plots
"""

from __future__ import annotations

import csv
import io as _io
import json
import math
import os
import shutil
from pathlib import Path

import numpy as np
from mpi4py import MPI


class OutputError(RuntimeError):
    """The output directory cannot be used (exists, or not writable)."""


def atomic_write(path: Path, data: str | bytes) -> None:
    """Write a whole file or nothing: temporary file in the same folder, fsync, rename."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    mode = "wb" if isinstance(data, bytes) else "w"
    with open(tmp, mode) as handle:
        handle.write(data)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(tmp, path)


def atomic_write_vtu(path: Path, mesh) -> None:
    """Write a meshio mesh as VTU, whole or not at all (meshio writes VTU only to a named
    file, not to a buffer: temporary file in the same folder, fsync, rename)."""
    import meshio

    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    meshio.write(tmp, mesh, file_format="vtu")
    with open(tmp, "rb") as handle:
        os.fsync(handle.fileno())
    os.replace(tmp, path)


class OutputDirectory:
    """Staged output directory shared by all ranks; rank 0 does the file-system work."""

    def __init__(self, path: str | Path, comm: MPI.Comm, overwrite: bool = False,
                 resume: bool = False):
        """With ``resume`` the staging directory holding a checkpoint is kept (an unfinished
        run's), or else made a copy of the finished NAME with its checkpoint, to carry on
        writing into (:meth:`resume_from`)."""
        self.final, self.staging = self._paths(path, comm)
        self.comm = comm
        error = None
        if comm.rank == 0 and resume:
            try:
                source = self.resume_from(path, comm=None)
                if source.parent != self.staging:
                    if self.staging.exists():
                        shutil.rmtree(self.staging)
                    shutil.copytree(self.final, self.staging)
                (self.staging / "error.txt").unlink(missing_ok=True)
            except OutputError as err:
                error = str(err)
            except OSError as err:
                error = f"cannot prepare {self.staging} for the restart: {err}"
        elif comm.rank == 0:
            if self.final.exists() and not overwrite:
                error = (f"output directory {self.final} exists: choose another with -o, or "
                         "pass --overwrite to replace it")
            elif self.final.exists() and not self.final.is_dir():
                error = f"output path {self.final} exists and is not a directory"
            else:
                try:
                    if self.staging.exists():
                        shutil.rmtree(self.staging)
                    self.staging.mkdir(parents=True)
                except OSError as err:
                    error = f"cannot create output directory {self.staging}: {err.strerror}"
        error = comm.bcast(error, root=0)
        if error:
            raise OutputError(error)

    @staticmethod
    def _paths(path: str | Path, comm: MPI.Comm | None) -> tuple[Path, Path]:
        # Rank 0's path wins, so that all ranks write the same collective files.
        resolved = str(Path(path).resolve())
        final = Path(comm.bcast(resolved, root=0) if comm is not None else resolved)
        return final, final.with_name(f".{final.name}.partial")

    @classmethod
    def resume_from(cls, path: str | Path, comm: MPI.Comm | None) -> Path:
        """The checkpoint a restart into ``path`` continues from: the unfinished run's (in
        the staging directory) if there is one, else the finished run's in NAME."""
        from .checkpoint import FILE_NAME

        final, staging = cls._paths(path, comm)
        for candidate in (staging / FILE_NAME, final / FILE_NAME):
            if candidate.is_file():
                return candidate
        raise OutputError(f"nothing to restart from: no {FILE_NAME} in {staging} (an "
                          f"unfinished run) or in {final} (a finished one)")

    def path(self, relative: str) -> Path:
        """Absolute path of a file inside the staging directory (parents created)."""
        target = self.staging / relative
        if self.comm.rank == 0:
            target.parent.mkdir(parents=True, exist_ok=True)
        self.comm.barrier()
        return target

    def write_text(self, relative: str, text: str) -> None:
        if self.comm.rank == 0:
            atomic_write(self.staging / relative, text)

    def write_json(self, relative: str, data: dict) -> None:
        self.write_text(relative, json.dumps(_jsonable(data), indent=2, allow_nan=False) + "\n")

    def write_vtu(self, relative: str, mesh) -> None:
        """Write a meshio mesh as VTU (rank 0: the mesh must already be the whole one)."""
        if self.comm.rank == 0:
            atomic_write_vtu(self.staging / relative, mesh)

    def save_figure(self, figure, relative: str) -> None:
        """Save a matplotlib figure as PNG (rank 0) and close it."""
        import matplotlib.pyplot as plt

        if self.comm.rank == 0:
            buffer = _io.BytesIO()
            figure.savefig(buffer, format="png", dpi=130)
            atomic_write(self.staging / relative, buffer.getvalue())
        plt.close(figure)

    def commit(self) -> Path:
        """Rename the finished staging directory to its final name (replacing an old one)."""
        self.comm.barrier()
        if self.comm.rank == 0:
            old = None
            if self.final.exists():
                old = self.final.with_name(f".{self.final.name}.old")
                if old.exists():
                    shutil.rmtree(old)
                os.replace(self.final, old)
            os.replace(self.staging, self.final)
            if old is not None:
                shutil.rmtree(old)
        self.comm.barrier()
        return self.final

    def fail(self, message: str) -> None:
        """Leave the staging directory with the reason; the final directory is untouched."""
        if self.comm.rank == 0 and self.staging.exists():
            atomic_write(self.staging / "error.txt", message + "\n")


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (np.floating, float)):
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"refusing to write a non-finite number ({value}) as a result")
        return value
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


class Table:
    """Rows of numbers with named, unit-carrying columns, rewritten atomically as a CSV.

    The header reads ``name [unit]`` (``[-]`` for dimensionless quantities).
    """

    def __init__(self, columns: list[tuple[str, str]]):
        self.columns = list(columns)
        self.rows: list[list[float]] = []

    @property
    def header(self) -> list[str]:
        return [f"{name} [{unit}]" for name, unit in self.columns]

    def append(self, row: dict) -> None:
        names = [name for name, _ in self.columns]
        missing = set(names) - set(row)
        extra = set(row) - set(names)
        if missing or extra:
            raise KeyError(f"table row mismatch: missing {sorted(missing)}, extra {sorted(extra)}")
        values = [float(row[name]) for name in names]
        bad = [n for n, v in zip(names, values) if not math.isfinite(v)]
        if bad:
            raise FloatingPointError(f"non-finite values in {', '.join(bad)}")
        self.rows.append(values)

    def column(self, name: str) -> np.ndarray:
        index = [n for n, _ in self.columns].index(name)
        return np.array([row[index] for row in self.rows])

    def to_csv(self) -> str:
        buffer = _io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(self.header)
        for row in self.rows:
            writer.writerow([f"{v:.12g}" for v in row])
        return buffer.getvalue()


def read_table(path: str | Path) -> dict[str, np.ndarray]:
    """Read a CSV written by :class:`Table`: column name (without unit) -> values."""
    with open(path) as handle:
        reader = csv.reader(handle)
        header = next(reader)
        rows = [[float(v) for v in row] for row in reader]
    names = [h.rsplit(" [", 1)[0] for h in header]
    data = np.array(rows).reshape(-1, len(names))
    return {name: data[:, i] for i, name in enumerate(names)}
