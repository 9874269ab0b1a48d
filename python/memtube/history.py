"""History segments of a running, interrupted or failed results file (docs/output.md): their rows
come before the results file's own rows. Checked as host/io/results_file.cpp checks them."""

import os

import numpy as np

from . import layout
from .errors import ResultsError, require
from .hashing import fnv1a64, stored_hash
from .hdf5_reading import Group, open_hdf5, split_lines


def history_folder(results_path: str) -> str:
    return results_path + ".history"



def assemble(root: Group, path: str, checkpoint_step: int, read_series, read_staged_samples, symbols: dict):
    """The series and staged rows of every listed segment, in order, as two lists of dicts of arrays.
    read_series(group) / read_staged_samples(group) read one segment's rows; each segment's layout
    is checked with the results file's `symbols` (R, M)."""
    g = root.group("history")
    files = split_lines(g.string("files"))
    series_rows = g.array("series_rows", np.int64)
    staged_rows = g.array("staged_rows", np.int64)
    after_step = g.array("after_step", np.int64)
    up_to_step = g.array("up_to_step", np.int64)
    content_hash = g.array("content_fnv1a64", np.int64)
    for n in (len(series_rows), len(staged_rows), len(after_step), len(up_to_step), len(content_hash)):
        require(n == len(files), "history", f"{len(files)} files, {n} entries")
    for i in range(len(files)):
        require(after_step[i] == (0 if i == 0 else up_to_step[i - 1]) and up_to_step[i] > after_step[i],
                "history/after_step", f"segment {i} does not start where the previous one ends")
    require(not files or up_to_step[-1] >= checkpoint_step, "history/up_to_step",
            "the segments end before the checkpoint step")
    series_parts, staged_parts = [], []
    for i, name in enumerate(files):
        require(name and not name.startswith("/") and ".." not in name and "/" not in name, "history/files",
                f'"{name}" is not a segment name')
        segment_path = os.path.join(history_folder(path), name)
        try:
            if not os.path.isfile(segment_path):
                raise ResultsError(f"{segment_path} is not a regular file")
            with open(segment_path, "rb") as f:
                content = f.read()
            # The whole file against the listed hash: HDF5 does not checksum a chunk index.
            if fnv1a64(content) != stored_hash(content_hash[i]):
                raise ResultsError("its content differs from the one the results file lists")
            h5 = open_hdf5(segment_path)
        except ResultsError as error:
            raise ResultsError(f"damaged results file: history segment {segment_path} cannot be read ({error})") \
                from None
        with h5:
            segment = Group(h5, segment_path)
            require("series" in h5 and "format" in h5.attrs and segment.string_attribute("format") == "memtube-history",
                    "history/files", f"{name} is not a memtube history segment")
            require(segment.integer_attribute("after_step") == after_step[i]
                    and segment.integer_attribute("up_to_step") == up_to_step[i],
                    "history/files", f"{name} holds other steps than the results file lists")
            layout.check(h5, dict(symbols), f"history segment {name}: ")
            series = read_series(segment)
            staged = read_staged_samples(segment.group("staged")) if segment.has("staged") else None

        def check_rows(steps, listed, kind):
            for step in steps:
                require(after_step[i] < step <= up_to_step[i], "history", f"{name}: a row outside its steps")
            require(len(steps) == listed, f"history/{kind}_rows",
                    f"{name} holds {len(steps)} {kind} rows, the file lists {listed}")

        check_rows(series["step"], series_rows[i], "series")
        check_rows(staged["step"] if staged is not None else [], staged_rows[i], "staged")
        series_parts.append(series)
        if staged is not None:
            staged_parts.append(staged)
    end = int(up_to_step[-1]) if files else 0
    return series_parts, staged_parts, end
