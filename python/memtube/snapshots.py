"""memtube snapshot files (docs/output.md, snapshot files) as numpy arrays."""

import os

import numpy as np

from . import consistency, layout

from .errors import ResultsError
from .hdf5_reading import Group, open_hdf5


def read_snapshot(path: str) -> dict:
    """Every array of a snapshot file: positions (R, N, 3), neighbors, box_length (R, 2),
    protein_vertex, mean_curvature and spontaneous_curvature (R, N), and per replica the display
    triangles (corner points unwrapped so no triangle spans the box) as `display[r]` dicts with
    points (3F, 3), mean_curvature, spontaneous_curvature, field (3F); `triangles` (F, 3)."""
    with open_hdf5(path) as h5:
        root = Group(h5, path)
        if "format" not in h5.attrs or root.string_attribute("format") != "memtube-snapshot":
            raise ResultsError(f"{path} is not a memtube snapshot file")
        # The layout memtube's C++ reader checks (results_layout.toml, [[snapshot]]), then each
        # replica's mesh and fields (consistency.py).
        layout.check(h5, {}, f"snapshot {os.path.basename(path)}: ", "snapshot")
        out = {"step": root.integer_attribute("step")}
        shape = root.shape("positions")
        if len(shape) != 3 or shape[2] != 3:
            raise ResultsError(f"{path}/positions: not (replicas, vertices, 3)")
        R, N = shape[0], shape[1]
        out["positions"] = root.array("positions", np.float64).reshape(R, N, 3)
        out["box_length"] = root.array("box_length", np.float64).reshape(R, 2)
        consistency.check_snapshot_state(h5, os.path.basename(path))
        for name in ("mean_curvature", "spontaneous_curvature"):
            values = root.array(name, np.float64)
            if len(values) != R * N:
                raise ResultsError(f"{path}/{name}: not (replicas, vertices)")
            out[name] = values.reshape(R, N)
        display = root.group("display")
        triangles = display.array("triangles", np.int64)
        if len(triangles) % 3:
            raise ResultsError(f"{path}/display/triangles: not (triangles, 3)")
        out["triangles"] = triangles.reshape(-1, 3)
        corners = len(triangles)
        if corners and (triangles.min() < 0 or triangles.max() >= corners):
            raise ResultsError(f"{path}/display/triangles: corner index out of range")
        out["display"] = []
        for r in range(R):
            g = display.group(f"replica_{r}")
            replica = {"points": g.array("points", np.float64)}
            if len(replica["points"]) != 3 * corners:
                raise ResultsError(f"{path}/display/replica_{r}/points: not (3F, 3)")
            replica["points"] = replica["points"].reshape(corners, 3)
            for name in ("mean_curvature", "spontaneous_curvature", "field"):
                values = g.array(name, np.float64)
                if len(values) != corners:
                    raise ResultsError(f"{path}/display/replica_{r}/{name}: not one value per corner")
                replica[name] = values
            out["display"].append(replica)
        return out
