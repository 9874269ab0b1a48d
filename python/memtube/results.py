"""memtube results files in Python: `memtube.open(path)` (docs/python.md, docs/output.md).

The reader checks what memtube's C++ reader checks before it indexes anything (format, string and
segment hashes, the replica table, array sizes against each other, the staged ladders, the history
chain) and refuses a damaged file with the same one-line message (`ResultsError`). Arrays come as
numpy arrays, tables as pandas DataFrames with units in their column names (kT, a0 = the bead
diameter, 1/a0 for curvatures)."""

import io
import os

import numpy as np
import pandas as pd

from . import consistency, history, layout
from .errors import ResultsError, printable, require
from .hashing import fnv1a64, stored_hash
from .hdf5_reading import Group, open_hdf5, split_lines
from .snapshots import read_snapshot

# The newest results format this reader knows (include/memtube/results_file.hpp).
SUPPORTED_FORMAT = 4

# The /series observables (host/io/series_observables.cpp): name, the results format that
# introduced it, and whether it is recorded only with the test-area method.
SERIES_OBSERVABLES = [
    ("energy", 1, False), ("area", 1, False), ("excess_area", 1, False), ("vertex_acceptance", 1, False),
    ("flip_acceptance", 1, False), ("exchange_acceptance", 1, False), ("vertex_step", 1, False),
    ("mean_curvature_squared", 2, False), ("projected_area", 4, False), ("test_area_plus", 1, True),
    ("test_area_minus", 1, True),
]

# Units of the known /series columns (docs/output.md); others keep their bare name.
SERIES_UNITS = {
    "energy": "kT",
    "area": "a0^2",
    "excess_area": "A/A_p",
    "vertex_step": "a0",
    "mean_curvature_squared": "1/a0^2",
    "projected_area": "a0^2",
    "test_area_plus": "kT",
    "test_area_minus": "kT",
}
REPLICA_UNITS = {
    "kappa": "kT",
    "sigma_bare": "kT/a0^2",
    "c0": "1/a0",
    "epsilon2": "a0^2",
    "field_cutoff": "a0",
    "link_length": "a0",
    "frame_tension": "kT/a0^2",
    "box_x": "a0",
    "box_y": "a0",
}


def wave_vectors(box_x: float, box_y: float, q_max: float):
    """(n, m, qx, qy, |q|) with 0 < |q| <= q_max, one of each +-q pair, sorted by |q| (stable): the
    modes memtube accumulates (host/analysis/undulation_spectrum.cpp)."""
    dqx, dqy = 2 * np.pi / box_x, 2 * np.pi / box_y
    n_max, m_max = int(q_max / dqx), int(q_max / dqy)
    out = []
    for m in range(m_max + 1):
        for n in range(-n_max, n_max + 1):
            if m == 0 and n <= 0:
                continue
            q = float(np.hypot(n * dqx, m * dqy))
            if q <= q_max:
                out.append((n, m, n * dqx, m * dqy, q))
    return sorted(out, key=lambda w: w[4])


def as_int32(value: int) -> int:
    """The value as the C++ reader holds it in an int (an attribute read as 64 bits, then narrowed)."""
    return (int(value) + 2**31) % 2**32 - 2**31


def with_unit(name: str, unit: str) -> str:
    return f"{name} [{unit}]" if unit else name



def _identity(path):
    try:
        st = os.stat(path)
    except OSError:
        return None
    return (st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns)


def open(path) -> "Results":  # noqa: A001 - the package's entry point, as h5py.File or pandas.read_*
    """Reads and checks a memtube results file (with its history segments); raises ResultsError, and
    only ResultsError, for anything it cannot read (a damaged HDF5 object, a value of the wrong kind)."""
    path = os.fspath(path)
    before = _identity(path)
    try:
        return _read(path)
    except ResultsError as error:
        # A run that completed while we read: the consolidated file replaced the one that listed
        # the segments, which are gone. Read the new file once (as memtube info does).
        if "history segment" in str(error) and _identity(path) != before:
            return _read(path)
        raise


def _read(path):
    try:
        return Results(path)
    except ResultsError:
        raise
    except (OSError, ValueError, TypeError, KeyError, RuntimeError, OverflowError, IndexError) as error:
        raise ResultsError(f"damaged results file: {path}: cannot be read ({type(error).__name__}: {error})") \
            from None


class Results:
    """One results file, read whole and checked. Attributes hold the root attributes (`status`,
    `step`, `total_steps`, ...); methods give tables."""

    def __init__(self, path: str):
        self.path = path
        with open_hdf5(path) as h5:
            root = Group(h5, path)
            if "checkpoint" not in h5 or "replicas" not in h5:
                raise ResultsError(f"{path} is not a memtube results file (no replicas/ or checkpoint/ group)")
            if root.string_attribute("format") != "memtube-results":
                raise ResultsError(f"{path} is not a memtube results file")
            self.format_version = as_int32(root.integer_attribute("format_version"))
            if not 1 <= self.format_version <= SUPPORTED_FORMAT:
                raise ResultsError(f"{path}: results format version {self.format_version} is not supported "
                                   f"(this memtube reads versions 1 to {SUPPORTED_FORMAT})")
            self.code_version = root.string_attribute("code_version")
            self.config_name = root.string_attribute("config_name")
            self.seed = root.integer_attribute("seed") & 0xFFFFFFFFFFFFFFFF
            self.mpi_ranks = as_int32(root.integer_attribute("mpi_ranks")) if "mpi_ranks" in h5.attrs else 1
            require(self.mpi_ranks >= 1, "mpi_ranks", "not a rank count")
            self.total_steps = root.integer_attribute("total_steps")
            self.equilibration_steps = root.integer_attribute("equilibration_steps")
            # Format 3 records run.steps at the run's start (equilibration is a fraction of it).
            require(("first_run_steps" in h5.attrs) == (self.format_version >= 3), "first_run_steps",
                    "missing (format 3 records it)" if self.format_version >= 3 else
                    f"present in a format {self.format_version} file, which does not record it")
            self.first_run_steps = root.integer_attribute("first_run_steps") if self.format_version >= 3 else 0
            require(self.format_version < 3 or 1 <= self.first_run_steps <= 2 ** 50, "first_run_steps",
                    f"{self.first_run_steps}, expected a run length in [1, 2^50]")
            self.status = root.string_attribute("status")
            self.message = root.string_attribute("message")
            self.point_count = as_int32(root.integer_attribute("point_count"))
            self.config = root.string("config")
            if self.format_version == 1:
                for name in ("history", "series/mean_curvature_squared"):
                    require(name not in h5, "format_version",
                            f"1, but the file holds /{name}, which format 1 files do not have")
            # Every dataset's type, shape and values as declared, before any is used (layout.py).
            layout.check(h5, {"U": self.point_count}, "")
            self._read_replicas(root.group("replicas"))
            self._series = self._read_series(root)
            self._read_histogram(root.group("curvature_histogram"))
            self._read_widom(root)
            self._read_spectrum(root)
            self._read_staged(root)
            self._read_snapshots(root.group("snapshots"))
            self._read_checkpoint(root.group("checkpoint"))
            require(self.total_steps >= 1 and 0 <= self.equilibration_steps < self.total_steps,
                    "total_steps, equilibration_steps", "out of range")
            require(self.status in ("running", "completed", "interrupted", "failed"), "status",
                    f'"{printable(self.status)}" is not running, completed, interrupted or failed')
            require(self.status != "completed" or self.step == self.total_steps, "status",
                    f"completed at step {self.step} of {self.total_steps}")
            require(bool(np.all(root.group("checkpoint").array("move_counts", np.int64) >= 0)),
                    "checkpoint/move_counts", "negative count")
            self._check_checkerboard(root.group("replicas"))
            if "history" in h5:
                self._assemble_history(root)
            if self.format_version >= 2:
                g = root.group("checkpoint")
                listed = g.integer_attribute("series_rows")
                held = len(self._series["step"])
                require(listed == held, "checkpoint/series_rows",
                        f"the run has {listed} series rows, the file and its history hold {held}")
                listed = g.integer_attribute("staged_rows")
                held = len(self._staged["step"]) if self._staged else 0
                require(listed == held, "checkpoint/staged_rows",
                        f"the run has {listed} staged rows, the file and its history hold {held}")
            self._check_series_steps()
            if self._staged:
                require(bool(np.all(np.diff(self._staged["step"]) > 0)), "staged/step", "steps must increase")
            if True:  # every format (the checks that need the stored config are C++ only)
                windows = h5["replicas/window"][()] if "window" in h5["replicas"] else np.full(
                    len(self._replicas["point"]), -1)
                consistency.check_replica_order(self._replicas, self.point_count, self.windows, self.windows > 0)
                consistency.check_counts(h5, self._series["production"], windows)
                if self._staged:
                    consistency.check_tubular_fraction(self._staged["tubular_fraction"],
                                                       h5["checkpoint/positions"].shape[1])
                    consistency.check_ladder_windows(
                        self._staged["window"].reshape(-1, len(self._replicas["point"])),
                        self._staged_ladders["members"])
                    consistency.check_exchange_crossings(
                        self._staged["window"].reshape(-1, len(self._replicas["point"])), self._staged["step"],
                        self.step, self.equilibration_steps, self._staged_ladders["members"],
                        self._staged_ladders["exchange_accepts"], self._staged_ladders["replica_of_window"])
                consistency.check_checkpoint_state(h5, self._replicas["n_p"], self._replicas["box_x"],
                                                   self._replicas["box_y"], self.windows > 0)

    # --- reading -------------------------------------------------------------------------------
    def _read_replicas(self, g: Group):
        names = ["point", "replica_in_point", "n_p"]
        columns = {n: g.int_array(n) for n in names}
        columns["replica_id"] = g.array("replica_id", np.uint32)
        for n in ["kappa", "sigma_bare", "c0", "epsilon2", "field_cutoff", "link_length", "excess_area_target",
                  "box_x", "box_y"]:
            columns[n] = g.array(n, np.float64)
        require(g.has("frame_tension") == (self.format_version >= 4), "replicas/frame_tension",
                "missing (format 4 records it)" if self.format_version >= 4 else
                f"present in a format {self.format_version} file, which does not record it")
        if self.format_version >= 4:
            columns["frame_tension"] = g.array("frame_tension", np.float64)
        R = len(columns["point"])
        require(R >= 1, "replicas/point", "no replicas")
        for n, values in columns.items():
            require(len(values) == R, "replicas", f"arrays of different lengths ({len(values)} and {R})")
        require(self.point_count >= 1, "point_count", "no sweep point")
        point = columns["point"]
        for r in range(R):
            require(0 <= point[r] < self.point_count, "replicas/point",
                    f"replica {r} names point {point[r]} of {self.point_count}")
            require(columns["n_p"][r] >= 0, "replicas/n_p", "negative")
            require(columns["replica_in_point"][r] >= 0, "replicas/replica_in_point", "negative")
            c, replica = columns, f"replica {r}"
            require(np.isfinite(c["kappa"][r]) and c["kappa"][r] > 0, "replicas/kappa", f"{replica}: not a rigidity > 0")
            require(np.isfinite(c["sigma_bare"][r]), "replicas/sigma_bare", f"{replica}: not a finite tension")
            require(np.isfinite(c["c0"][r]), "replicas/c0", f"{replica}: not a finite curvature")
            require(np.isfinite(c["epsilon2"][r]) and c["epsilon2"][r] > 0, "replicas/epsilon2",
                    f"{replica}: not an extent > 0")
            require(np.isfinite(c["field_cutoff"][r]) and c["field_cutoff"][r] >= 0, "replicas/field_cutoff",
                    f"{replica}: not a cutoff >= 0")
            require(np.isfinite(c["link_length"][r]) and 1 < c["link_length"][r] < 1.7320509, "replicas/link_length",
                    f"{replica}: not a link length in (1, sqrt 3)")
            require(np.isfinite(c["excess_area_target"][r]) and c["excess_area_target"][r] >= 0,
                    "replicas/excess_area_target", f"{replica}: not a target >= 0")
            bx, by = columns["box_x"][r], columns["box_y"][r]
            require(0 < bx <= 1e5 and 0 < by <= 1e5, "replicas/box_x, box_y", "not a positive box")
        seen = set(point.tolist())
        for p in range(self.point_count):
            require(p in seen, "point_count", f"{self.point_count} points, but point {p} has no replica")
        if g.has("window"):
            ladder, window = g.int_array("ladder"), g.int_array("window")
            if len(ladder) != R or len(window) != R:
                raise ResultsError("replicas/ladder, replicas/window: lengths differ from replicas/point")
            columns["ladder"], columns["window"] = ladder, window
        else:
            columns["ladder"] = np.full(R, -1, np.int64)
            columns["window"] = np.full(R, -1, np.int64)
        self._replicas = columns

    def _check_checkerboard(self, g: Group):
        """replicas/checkerboard_* (files since 2026-12-17): one per replica, a real checkerboard."""
        if not g.has("checkerboard_cells_x"):
            return
        R = len(self._replicas["point"])
        cx, cy = g.int_array("checkerboard_cells_x"), g.int_array("checkerboard_cells_y")
        fields = g.int_array("protein_checkerboard")
        require(len(cx) == R and len(cy) == R and len(fields) == R, "replicas/checkerboard_cells_x",
                "not one entry per replica")
        for r in range(R):
            require(1 <= cx[r] <= 4096 and 1 <= cy[r] <= 4096 and fields[r] in (0, 1), "replicas/checkerboard_cells_x",
                    f"replica {r}: not a checkerboard")

    def _read_series(self, parent: Group) -> dict:
        g = parent.group("series")
        R = len(self._replicas["point"])
        series = {"step": g.array("step", np.int64), "production": g.int_array("production")}
        S = len(series["step"])
        require(len(series["production"]) == S, "series/production", f"{len(series['production'])} for {S} samples")
        test_area = "test_area_epsilon" in g.h5.attrs or any(g.has(n) for n, _, ta in SERIES_OBSERVABLES if ta)
        if test_area:
            epsilon = g.real_attribute("test_area_epsilon")
            require(np.isfinite(epsilon) and 0 < epsilon <= 0.005, "series/test_area_epsilon", "out of range")
        for name, since, needs_test_area in SERIES_OBSERVABLES:
            if (needs_test_area and not test_area) or self.format_version < since:
                continue
            require(g.has(name), f"series/{name}", "missing")
        for name in sorted(g.h5.keys()):
            if name in ("step", "production"):
                continue
            values = g.array(name, np.float64)
            require(len(values) == S * R, f"series/{name}",
                    f"a (samples, replicas) array holds {len(values)} values, not {S * R}")
            series[name] = values.reshape(S, R)
        return series

    def _read_histogram(self, g: Group):
        R = len(self._replicas["point"])
        edges = g.array("edges", np.float64)
        counts = g.array("counts", np.int64)
        outside = g.array("outside", np.int64)
        require(len(edges) >= 2 and bool(np.all(np.isfinite(edges))) and edges[-1] > edges[0],
                "curvature_histogram/edges", "fewer than two increasing edges")
        B = len(edges) - 1
        require(len(counts) == R * B, "curvature_histogram/counts",
                f"{len(counts)} values for {R} replicas x {B} bins")
        require(len(outside) == 2 * R, "curvature_histogram/outside", "not (replicas, 2)")
        require(bool(np.all(counts >= 0)), "curvature_histogram/counts", "negative count")
        require(bool(np.all(outside >= 0)), "curvature_histogram/outside", "negative count")
        self.curvature_edges = edges
        self._curvature_counts = counts.reshape(R, B)

    def _read_widom(self, root: Group):
        g = root.group("widom")
        R = len(self._replicas["point"])
        interval = as_int32(g.integer_attribute("interval"))
        insertions = as_int32(g.integer_attribute("insertions_per_sample"))
        cut = g.real_attribute("curvature_cut")
        block_samples = as_int32(g.integer_attribute("block_samples"))
        samples = g.integer_attribute("samples")
        edges = g.array("curvature_edges", np.float64)
        require(2 <= len(edges) <= 100001 and bool(np.all(np.isfinite(edges))) and edges[-1] > edges[0],
                "widom/curvature_edges", f"{len(edges)} edges")
        require(block_samples >= 1 and interval >= 1 and insertions >= 0 and samples >= 0 and np.isfinite(cut),
                "widom", "attributes out of range")
        slots = 3 + len(edges) - 1

        def raw(group):
            h = g.group(group)
            return [h.array(n, np.float64) for n in ("log_weight_max", "scaled_weight_sum", "log_squared_weight_max",
                                                      "scaled_squared_weight_sum")] + [h.array("insertions", np.int64)]

        def sized(parts, n, name):
            require(all(len(p) == n for p in parts), f"widom/{name}", f"expected {n} entries per array")
            require(bool(np.all(parts[4] >= 0)), f"widom/{name}/insertions", "negative count")
            log_max, scaled, log_max2, scaled2 = parts[:4]
            for i in range(n):
                ok = (not np.isnan(log_max[i]) and log_max[i] != np.inf and not np.isnan(log_max2[i])
                      and log_max2[i] != np.inf and np.isfinite(scaled[i]) and scaled[i] >= 0
                      and np.isfinite(scaled2[i]) and scaled2[i] >= 0)
                require(ok, f"widom/{name}", f"entry {i} is not a log-sum-exp state")

        total, current = raw("accumulators"), raw("current_block")
        self._widom_raw = {"total": total, "blocks": None, "slots": slots}
        block_shape = g.group("blocks").shape("insertions")
        blocks = raw("blocks")
        sized(total, R * slots, "accumulators")
        sized(current, R * 3, "current_block")
        require(len(block_shape) == 3 or block_shape == (0,), "widom/blocks", "expected (blocks, replicas, 3)")
        block_count = block_shape[0] if len(block_shape) == 3 else 0
        sized(blocks, block_count * R * 3, "blocks")
        self._widom_raw["blocks"] = blocks
        self._widom_raw["block_count"] = block_count

    def _widom_values(self) -> dict:
        """Per-replica Widom estimates from the stored accumulators, as memtube computes them
        (host/analysis/widom.cpp, summarize_widom): mu = -(ln sum w - ln K), +inf without weight;
        ESS = (sum w)^2 / sum w^2; block error = sd of the block mu over sqrt(blocks)."""
        raw = self._widom_raw
        R = len(self._replicas["point"])
        log_max, scaled, log_max2, scaled2, insertions = raw["total"]
        b_log_max, b_scaled, _, _, b_insertions = raw["blocks"]

        def mu_of(m, sc, k):
            if not (sc > 0 and np.isfinite(m)) or k == 0:  # no weight: an empty log-sum-exp
                return np.inf
            return -(m + np.log(sc) - np.log(float(k)))

        out = {}
        for kind, slot in (("ex", 0), ("p", 1), ("t", 2)):
            mu, error, ess, count = [], [], [], []
            for r in range(R):
                i = r * raw["slots"] + slot
                mu.append(mu_of(log_max[i], scaled[i], insertions[i]))
                empty = not (scaled[i] > 0 and np.isfinite(log_max[i]))
                ess.append(0.0 if empty else float(np.exp(2 * (log_max[i] + np.log(scaled[i]))
                                                         - (log_max2[i] + np.log(scaled2[i])))))
                count.append(int(insertions[i]))
                blocks = [mu_of(b_log_max[(b * R + r) * 3 + slot], b_scaled[(b * R + r) * 3 + slot],
                                b_insertions[(b * R + r) * 3 + slot]) for b in range(raw["block_count"])]
                blocks = [m for m in blocks if np.isfinite(m)]
                error.append(float(np.std(blocks, ddof=1) / np.sqrt(len(blocks))) if len(blocks) >= 2 else np.nan)
            out[f"mu_{kind}"] = np.array(mu)
            out[f"mu_{kind}_block_error"] = np.array(error)
            out[f"ess_{kind}"] = np.array(ess)
            out[f"insertions_{kind}"] = np.array(count, dtype=np.int64)
        return out

    def _read_spectrum(self, root: Group):
        g = root.group("spectrum")
        R = len(self._replicas["point"])
        offsets = g.array("offsets", np.int64)
        frames = g.array("frames", np.int64)
        spectrum = {"offsets": offsets, "frames": frames}
        for name in ("n", "m", "qx", "qy", "q", "hh_sum", "h_h0_sum", "h0h0_sum"):
            spectrum[name] = g.array(name, np.float64) if name not in ("n", "m") else g.int_array(name)
        K = len(spectrum["q"])
        require(len(offsets) == R + 1, "spectrum/offsets", f"{len(offsets)} entries for {R} replicas")
        require(len(frames) == R, "spectrum/frames", f"{len(frames)} entries for {R} replicas")
        require(all(len(spectrum[n]) == K for n in ("n", "m", "qx", "qy", "hh_sum", "h_h0_sum", "h0h0_sum")),
                "spectrum", "mode arrays of different lengths")
        require(offsets[0] == 0 and offsets[-1] == K, "spectrum/offsets", f"must run from 0 to the mode count {K}")
        require(bool(np.all(np.diff(offsets) >= 0)), "spectrum/offsets", "not increasing")
        require(bool(np.all(frames >= 0)), "spectrum/frames", "negative frame count")
        q_max = g.real_attribute("q_max")
        # The config's range (output.spectrum_q_max in [0, 10]): the modes are listed from it.
        require(np.isfinite(q_max) and 0 <= q_max <= 10, "spectrum", "q_max out of range")
        for r in range(R):
            # The modes of the replica's box and q_max, exactly (host/io/results_file.cpp).
            expected = wave_vectors(self._replicas["box_x"][r], self._replicas["box_y"][r], q_max) if q_max > 0 else []
            held = int(offsets[r + 1] - offsets[r])
            require(held == len(expected), "spectrum/offsets",
                    f"replica {r} holds {held} modes, its box and q_max give {len(expected)}")
            for k, (n, m, qx, qy, q) in enumerate(expected):
                i = int(offsets[r]) + k
                same = (spectrum["n"][i] == n and spectrum["m"][i] == m
                        and abs(spectrum["qx"][i] - qx) <= 1e-9 * (1 + abs(qx))
                        and abs(spectrum["qy"][i] - qy) <= 1e-9 * (1 + abs(qy))
                        and abs(spectrum["q"][i] - q) <= 1e-9 * (1 + q))
                require(same, "spectrum/n, m, qx, qy, q", f"mode {i} is not mode {k} of replica {r}'s box")
                hh, cross, h0 = spectrum["hh_sum"][i], spectrum["h_h0_sum"][i], spectrum["h0h0_sum"][i]
                require(np.isfinite(hh) and hh >= 0 and np.isfinite(h0) and h0 >= 0 and np.isfinite(cross),
                        "spectrum/hh_sum, h_h0_sum, h0h0_sum", f"mode {i}: not a sum of squares")
        self._spectrum = spectrum

    def _read_staged_samples(self, g: Group) -> dict:
        R = len(self._replicas["point"])
        s = {"step": g.array("step", np.int64), "window": g.int_array("window")}
        for name in ("a", "b", "host_curvature", "tubular_fraction"):
            s[name] = g.array(name, np.float64)
        S = len(s["step"])
        if any(len(s[n]) != S * R for n in ("window", "a", "b", "host_curvature", "tubular_fraction")):
            raise ResultsError("staged/sample arrays are inconsistent")
        if np.any((s["window"] < 0) | (s["window"] >= self.windows)):
            raise ResultsError("staged/window is inconsistent")
        if not all(np.all(np.isfinite(s[n])) for n in ("a", "b", "host_curvature", "tubular_fraction")):
            raise ResultsError("staged/sample values are not finite")
        for n in ("window", "a", "b", "host_curvature", "tubular_fraction"):
            s[n] = s[n].reshape(S, R)
        return s

    def _read_staged(self, root: Group):
        self.windows = 0
        self._staged = None
        if not root.has("staged"):
            require(bool(np.all(self._replicas["window"] < 0)) and bool(np.all(self._replicas["ladder"] < 0)),
                    "staged", "missing, while replicas/window names windows")
            return
        g = root.group("staged")
        self.windows = K = as_int32(g.integer_attribute("windows"))
        interval, exchange = as_int32(g.integer_attribute("interval")), as_int32(g.integer_attribute("exchange_interval"))
        pilot = g.integer_attribute("pilot_steps")
        require(interval >= 1 and exchange >= 1 and pilot >= 0, "staged",
                "interval, exchange_interval or pilot_steps out of range")
        members = g.int_array("members")
        R = len(self._replicas["point"])

        def bad(what):
            raise ResultsError(f"staged/{what} is inconsistent")

        if K < 2 or K > 256 or len(members) % K != 0 or len(members) != R:
            bad("windows or members")
        L = len(members) // K
        lambdas = g.array("lambdas", np.float64)
        replica_of_window = g.int_array("replica_of_window")
        attempts = g.array("exchange_attempts", np.int64)
        accepts = g.array("exchange_accepts", np.int64)
        last_end = g.int_array("last_end")
        round_trips = g.array("round_trips", np.int64)
        pilot = g.array("pilot_lambdas", np.float64) if g.has("pilot_lambdas") else np.zeros(0)
        if (len(lambdas) != L * K or len(replica_of_window) != L * K or len(last_end) != L * K
                or len(round_trips) != L * K or len(attempts) != L * (K - 1) or len(accepts) != L * (K - 1)
                or (len(pilot) and len(pilot) != L * K)):
            bad("ladder arrays")
        ladder, window = self._replicas["ladder"], self._replicas["window"]
        for r in range(R):
            if ladder[r] != r // K or window[r] != r % K or members[r] != r:
                bad("members or replicas/ladder, replicas/window")
        lam = lambdas.reshape(L, K)
        for l in range(L):
            held = replica_of_window[l * K:(l + 1) * K]
            if len(set(held.tolist())) != K or not set(held.tolist()) <= set(members[l * K:(l + 1) * K].tolist()):
                bad("replica_of_window")
            for k in range(K):  # in the C++ order, so a NaN gets the same message
                if k > 0 and not lam[l, k] > lam[l, k - 1]:
                    bad("lambdas")
                if (k == 0 and lam[l, 0] != 0) or (k == K - 1 and lam[l, k] != 1):
                    bad("lambdas (ends 0 and 1)")
        self.staged_lambdas = lam
        self._staged_ladders = {
            "members": members.reshape(L, K), "exchange_attempts": attempts.reshape(L, K - 1),
            "exchange_accepts": accepts.reshape(L, K - 1), "round_trips": round_trips.reshape(L, K),
            "replica_of_window": replica_of_window.reshape(L, K),
        }
        self._staged = self._read_staged_samples(g)

    def _read_snapshots(self, g: Group):
        steps = g.array("step", np.int64)
        files = split_lines(g.string("files"))
        require(len(files) == len(steps), "snapshots/files", f"{len(files)} files for {len(steps)} steps")
        for i, (step, name) in enumerate(zip(steps, files)):
            require(0 <= step <= self.total_steps and (i == 0 or step > steps[i - 1]), "snapshots/step",
                    "steps must increase within [0, total_steps]")
            require(name and not name.startswith("/") and ".." not in name, "snapshots/files",
                    f'"{name}" is not a snapshot name next to the results file')
        # Format 3 lists each snapshot file's hash; older files have none and may not hold one.
        hashed = g.has("content_fnv1a64")
        require(hashed == (self.format_version >= 3), "snapshots/content_fnv1a64",
                "missing (format 3 lists a hash per snapshot file)" if self.format_version >= 3 else
                f"present in a format {self.format_version} file, which has no snapshot hashes")
        self._snapshot_hashes = [stored_hash(h) for h in g.array("content_fnv1a64", np.int64)] if hashed else []
        require(not hashed or len(self._snapshot_hashes) == len(steps), "snapshots/content_fnv1a64",
                f"{len(self._snapshot_hashes)} hashes for {len(steps)} steps")
        self._snapshots = list(zip(steps.tolist(), files))

    def _read_checkpoint(self, g: Group):
        self.step = g.integer_attribute("step")
        names = split_lines(g.string("move_counter_names"))
        shape = g.shape("positions")
        R = len(self._replicas["point"])
        positions = g.array("positions", np.float64)
        neighbors = g.int_array("neighbors")
        protein_vertex = g.int_array("protein_vertex")
        protein_count = g.int_array("protein_count")
        vertex_step = g.array("vertex_step", np.float64)
        counts = {n: g.array(n, np.int64) for n in ("move_counts", "window_counts", "sample_counts")}
        fields_shape = g.shape("protein_vertex")
        require(len(shape) >= 1 and shape[0] == R, "checkpoint/positions",
                f"{shape[0] if shape else 0} replicas, the replica table has {R}")
        require(len(shape) == 3 and shape[2] == 3 and shape[1] >= 3, "checkpoint/positions",
                "not (replicas, vertices, 3)")
        N = int(shape[1])
        P = int(fields_shape[1]) if len(fields_shape) >= 2 else 0
        C = len(names)
        require(len(positions) == R * N * 3 and bool(np.all(np.isfinite(positions))), "checkpoint/positions",
                "wrong size or not finite")
        for r in range(R):
            require(self._replicas["n_p"][r] < N, "replicas/n_p", f"replica {r}: more fields than vertices")
        require(len(neighbors) == R * N * 10, "checkpoint/neighbors", "not (replicas, vertices, 10)")
        require(bool(np.all((neighbors >= -1) & (neighbors < N))), "checkpoint/neighbors", "vertex index out of range")
        require(len(protein_vertex) == R * P and len(protein_count) == R, "checkpoint/protein_vertex",
                "not (replicas, fields)")
        require(bool(np.all((protein_vertex >= -1) & (protein_vertex < N))), "checkpoint/protein_vertex",
                "vertex index out of range")
        for r in range(R):
            require(0 <= protein_count[r] <= P, "checkpoint/protein_count", "out of range")
            require(bool(np.all(protein_vertex[r * P:r * P + protein_count[r]] >= 0)), "checkpoint/protein_vertex",
                    "a counted field has no vertex")
        require(len(vertex_step) == R, "checkpoint/vertex_step", "not one per replica")
        require(bool(np.all((vertex_step > 0) & (vertex_step <= 1))), "checkpoint/vertex_step", "out of range")
        require(C >= 1, "checkpoint/move_counter_names", "no counters")
        require(all(len(c) == R * C for c in counts.values()), "checkpoint/move_counts", "not (replicas, counters)")
        require(0 <= self.step <= self.total_steps, "checkpoint", "step outside [0, total_steps]")
        self.vertex_count = N
        self.move_counter_names = names

    def _assemble_history(self, root: Group):
        symbols = {"R": len(self._replicas["point"])}
        if self.windows > 0:
            symbols["M"] = self.windows
        series_parts, staged_parts, end = history.assemble(
            root, self.path, self.step, self._read_series, self._read_staged_samples, symbols)
        require(len(self._series["step"]) == 0 or self._series["step"][0] > end, "series/step",
                "rows of the results file overlap its last history segment")
        if self._staged and staged_parts:
            last = max((int(p["step"][-1]) for p in staged_parts if len(p["step"])), default=None)
            require(last is None or len(self._staged["step"]) == 0 or self._staged["step"][0] > last, "staged/step",
                    "rows of the results file overlap the staged rows of its history segments")
        for part in series_parts:
            require(set(part) == set(self._series) or len(part["step"]) == 0, "history",
                    "a segment's series columns differ from the results file's")
        self._series = _concatenate(series_parts + [self._series])
        if self._staged:
            self._staged = _concatenate(staged_parts + [self._staged])

    def _check_series_steps(self):
        step, production = self._series["step"], self._series["production"]
        for i in range(len(step)):
            require(0 <= step[i] <= self.total_steps and (i == 0 or step[i] > step[i - 1]), "series/step",
                    "steps must increase within [0, total_steps]")
            require(production[i] == (1 if step[i] > self.equilibration_steps else 0), "series/production",
                    "disagrees with the steps and equilibration_steps")

    # --- tables --------------------------------------------------------------------------------
    @property
    def replicas(self) -> pd.DataFrame:
        """One row per results row (replica): its point, parameters (units in the names), ladder
        and window (-1 in plain runs)."""
        frame = pd.DataFrame({with_unit(k, REPLICA_UNITS.get(k, "")): v for k, v in self._replicas.items()})
        frame.index.name = "replica"
        return frame

    @property
    def points(self) -> pd.DataFrame:
        """One row per sweep point: its parameters and the mean production A/A_p of its lambda = 0
        replicas."""
        rows = []
        area = self._series.get("excess_area")
        production = self._series["production"] == 1
        for p in range(self.point_count):
            members = np.flatnonzero((self._replicas["point"] == p) & (self._replicas["window"] <= 0))
            first = members[0]
            row = {"point": p}
            for k in ("kappa", "sigma_bare", "c0", "epsilon2", "link_length", "n_p", "excess_area_target",
                      "frame_tension"):
                if k in self._replicas:
                    row[with_unit(k, REPLICA_UNITS.get(k, ""))] = self._replicas[k][first]
            row["replicas"] = len(members)
            row["excess_area [A/A_p]"] = (float(area[production][:, members].mean())
                                          if area is not None and production.any() else np.nan)
            rows.append(row)
        return pd.DataFrame(rows).set_index("point")

    @property
    def series(self) -> pd.DataFrame:
        """The time series in long form: one row per (sample, replica)."""
        S, R = len(self._series["step"]), len(self._replicas["point"])
        frame = {"step": np.repeat(self._series["step"], R), "replica": np.tile(np.arange(R), S),
                 "production": np.repeat(self._series["production"], R).astype(bool)}
        for name, values in self._series.items():
            if name not in ("step", "production"):
                frame[with_unit(name, SERIES_UNITS.get(name, ""))] = values.reshape(-1)
        return pd.DataFrame(frame)

    @property
    def widom(self) -> pd.DataFrame:
        """Plain Widom per replica: mu (kT), block errors, effective sample sizes, insertions, from
        the accumulators (the derived datasets of /widom are not read, as memtube does not)."""
        frame = {}
        for name, values in self._widom_values().items():
            unit = "kT" if name.startswith("mu_") else ""
            frame[with_unit(name, unit)] = values
        out = pd.DataFrame(frame)
        out.insert(0, "point", self._replicas["point"])
        out.index.name = "replica"
        return out

    @property
    def curvature_histogram(self) -> np.ndarray:
        """(replicas, bins) counts of the vertex mean curvature H; bin edges in `curvature_edges` (1/a0)."""
        return self._curvature_counts

    @property
    def spectra(self) -> pd.DataFrame:
        """Undulation spectrum per replica and mode: q (1/a0), <|h_q|^2> (a0^2), <Re h_q h0_q*>, <|h0_q|^2>."""
        s = self._spectrum
        replica = np.repeat(np.arange(len(s["offsets"]) - 1), np.diff(s["offsets"]))
        frames = np.maximum(s["frames"][replica], 1).astype(float)  # no frame: sums are 0
        return pd.DataFrame({"replica": replica, "n": s["n"], "m": s["m"], "qx [1/a0]": s["qx"],
                             "qy [1/a0]": s["qy"], "q [1/a0]": s["q"], "hh [a0^2]": s["hh_sum"] / frames,
                             "h_h0 [1]": s["h_h0_sum"] / frames, "h0h0 [1/a0^2]": s["h0h0_sum"] / frames,
                             "frames": s["frames"][replica]})

    @property
    def snapshots(self) -> list:
        """(step, path) of every snapshot file, the paths next to the results file."""
        folder = os.path.dirname(os.path.abspath(self.path))
        return [(step, os.path.join(folder, name)) for step, name in self._snapshots]

    def read_snapshot(self, k: int) -> dict:
        """The arrays of the k-th listed snapshot (memtube.read_snapshot), after checking that the
        file is the one the run wrote: its bytes against the listed hash (format 3), its step
        and its membranes against the results file."""
        step, path = self.snapshots[k]
        where = f"damaged results file: snapshot {self._snapshots[k][1]}: "
        if not os.path.exists(path):
            raise ResultsError(f"snapshot {path} listed in the results is missing")
        if not os.path.isfile(path):
            raise ResultsError(where + "not a regular file")
        if self._snapshot_hashes:
            with io.open(path, "rb") as f:  # this module's open() is memtube.open
                if fnv1a64(f.read()) != self._snapshot_hashes[k]:
                    raise ResultsError(where + "its content differs from the file the results file lists")
        frame = read_snapshot(path)
        if frame["step"] != step:
            raise ResultsError(where + f"holds step {frame['step']}, the results file lists {step}")
        R = len(self._replicas["point"])
        if frame["positions"].shape[0] != R:
            raise ResultsError(where + f"{frame['positions'].shape[0]} replicas, the run has {R}")
        return frame

    # --- staged insertion ----------------------------------------------------------------------
    def _require_staged(self):
        if not self._staged:
            raise ResultsError(f"{self.path}: no staged insertion in this run")

    def staged_ladders(self, point: int) -> list:
        """The ladders of a sweep point (each a row of `staged_lambdas`)."""
        self._require_staged()
        K = self.windows
        firsts = np.flatnonzero((self._replicas["point"] == point) & (self._replicas["window"] == 0))
        return [int(self._replicas["ladder"][r]) for r in firsts] if len(firsts) else []

    def staged_samples(self, production_only: bool = True) -> pd.DataFrame:
        """Every test-field sample: step, batch replica, its window and lambda, the couplings a and
        b (kT; E(lambda) = E_others + lambda^2 a - 2 lambda b), H at the host (1/a0), the tubular
        fraction."""
        self._require_staged()
        s = self._staged
        S, R = len(s["step"]), len(self._replicas["point"])
        K = self.windows
        ladder_of_batch = np.arange(R) // K
        window = s["window"].reshape(-1)
        frame = pd.DataFrame({
            "step": np.repeat(s["step"], R), "batch_replica": np.tile(np.arange(R), S),
            "point": np.tile(self._replicas["point"][np.arange(R)], S), "ladder": np.tile(ladder_of_batch, S),
            "window": window, "lambda": self.staged_lambdas[np.tile(ladder_of_batch, S), window],
            "a [kT]": s["a"].reshape(-1), "b [kT]": s["b"].reshape(-1),
            "host_curvature [1/a0]": s["host_curvature"].reshape(-1),
            "tubular_fraction": s["tubular_fraction"].reshape(-1)})
        if production_only:
            frame = frame[frame["step"] > self.equilibration_steps]
        return frame.reset_index(drop=True)

    def exclusion(self, point: int) -> float:
        """ln(N / (N - n_P)): the term memtube adds to f_{K-1} - f_0 in every staged mu."""
        n_p = int(self._replicas["n_p"][np.flatnonzero(self._replicas["point"] == point)[0]])
        return float(np.log(self.vertex_count / (self.vertex_count - n_p)))

    def _point_samples(self, point, ladder, first_step):
        ladders = self.staged_ladders(point)
        if ladder is not None:
            if ladder not in ladders:
                raise ResultsError(f"{self.path}: point {point} has no ladder {ladder} (it has {ladders})")
            ladders = [ladder]
        samples = self.staged_samples(production_only=True)
        samples = samples[samples["ladder"].isin(ladders) & (samples["step"] > first_step)]
        return samples.sort_values(["window", "ladder", "step"], kind="stable"), self.staged_lambdas[ladders[0]]

    def u_nk(self, point: int, ladder=None, first_step: int = 0) -> pd.DataFrame:
        """Reduced energies of every production sample of a point at every window's coupling, in
        alchemlyb's layout: index (time = step, fep-lambda = the sample's coupling), one column per
        lambda, values u_k = lambda_k^2 a - 2 lambda_k b in kT (the energy shared by all windows
        left out). All ladders pooled unless `ladder` is given; with several ladders a (time,
        lambda) pair repeats, once per ladder (concatenate per-ladder frames for alchemlyb's
        subsampling). Samples at steps <= max(equilibration, first_step) are left out, as memtube
        analyze does."""
        samples, lambdas = self._point_samples(point, ladder, first_step)
        a, b = samples["a [kT]"].to_numpy(), samples["b [kT]"].to_numpy()
        u = {float(l): l * l * a - 2 * l * b for l in lambdas}
        index = pd.MultiIndex.from_arrays([samples["step"].to_numpy(), samples["lambda"].to_numpy()],
                                          names=["time", "fep-lambda"])
        frame = pd.DataFrame(u, index=index)
        frame.attrs = {"temperature": 1.0, "energy_unit": "kT"}
        return frame

    def dHdl(self, point: int, ladder=None, first_step: int = 0) -> pd.DataFrame:
        """du/dlambda = 2 lambda a - 2 b (kT) of every production sample at its own coupling, in
        alchemlyb's layout (index time, fep-lambda; column fep)."""
        samples, _ = self._point_samples(point, ladder, first_step)
        lam = samples["lambda"].to_numpy()
        index = pd.MultiIndex.from_arrays([samples["step"].to_numpy(), lam], names=["time", "fep-lambda"])
        frame = pd.DataFrame({"fep": 2 * lam * samples["a [kT]"].to_numpy() - 2 * samples["b [kT]"].to_numpy()},
                             index=index)
        frame.attrs = {"temperature": 1.0, "energy_unit": "kT"}
        return frame


def _concatenate(parts):
    out = {}
    for key in parts[-1]:
        out[key] = np.concatenate([p[key] for p in parts], axis=0)
    return out
