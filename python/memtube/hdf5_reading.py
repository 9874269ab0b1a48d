"""Checked reads of memtube's HDF5 objects: the messages of host/io/hdf5_io.cpp."""

import os

import h5py
import numpy as np

from .errors import ResultsError
from .hashing import fnv1a64, stored_hash


def split_lines(text: str) -> list:
    """The non-empty lines of a stored list (segment names, snapshot files, counter names)."""
    return [line for line in text.split("\n") if line]


def open_hdf5(path: str) -> h5py.File:
    """Opens `path` read-only, refusing what memtube refuses before HDF5 sees it."""
    if not os.path.lexists(path):
        raise ResultsError(f"no such file: {path}")
    # A FIFO or device would block or stream forever; a directory is not a file.
    if not os.path.isfile(path):
        raise ResultsError(f"{path} is not a regular file")
    if not h5py.is_hdf5(path):
        raise ResultsError(f"{path} is not an HDF5 file")
    try:
        return h5py.File(path, "r")
    except OSError:
        raise ResultsError(f"cannot open HDF5 file {path}") from None


class Group:
    """A group of an open file, named as the C++ reader names it (`FILE/group`)."""

    def __init__(self, h5, label: str):
        self.h5 = h5
        self.label = label

    def has(self, name: str) -> bool:
        return name in self.h5

    def group(self, name: str) -> "Group":
        if name not in self.h5 or not isinstance(self.h5[name], h5py.Group):
            raise ResultsError(f"{self.label}/{name}: missing group")
        return Group(self.h5[name], f"{self.label}/{name}")

    def array(self, name: str, dtype) -> np.ndarray:
        """A numeric dataset, flattened (the C++ reader checks sizes, not shapes), converted to dtype."""
        if name not in self.h5 or not isinstance(self.h5[name], h5py.Dataset):
            raise ResultsError(f"{self.label}/{name}: missing dataset")
        dataset = self.h5[name]
        if dataset.dtype.kind not in "iuf":
            raise ResultsError(f"{self.label}/{name}: cannot read")
        try:
            # Fletcher-32 is verified by HDF5 as the chunks are read.
            return np.asarray(dataset[()], dtype=dtype).reshape(-1)
        except (OSError, ValueError, TypeError):
            raise ResultsError(f"{self.label}/{name}: cannot read") from None

    def int_array(self, name: str) -> np.ndarray:
        """A dataset the C++ reader holds in an int: HDF5's conversion saturates at the int range."""
        return np.clip(self.array(name, np.int64), -2**31, 2**31 - 1)

    def shape(self, name: str) -> tuple:
        if name not in self.h5 or not isinstance(self.h5[name], h5py.Dataset):
            raise ResultsError(f"{self.label}/{name}: missing dataset")
        return tuple(self.h5[name].shape)

    def string(self, name: str) -> str:
        """A fixed-length string dataset checked against its `fnv1a64` attribute."""
        if name not in self.h5 or not isinstance(self.h5[name], h5py.Dataset):
            raise ResultsError(f"{self.label}/{name}: missing dataset")
        dataset = self.h5[name]
        if dataset.shape != ():
            raise ResultsError(f"{self.label}/{name}: not a string (rank {len(dataset.shape)})")
        if dataset.dtype.kind != "S" or h5py.check_string_dtype(dataset.dtype) is None:
            if h5py.check_string_dtype(dataset.dtype) is not None:
                raise ResultsError(f"{self.label}/{name}: not a fixed-length string")
            raise ResultsError(f"{self.label}/{name}: not a string")
        raw = bytes(dataset[()])
        text = raw.split(b"\0", 1)[0]
        if "fnv1a64" in dataset.attrs:
            stored = np.asarray(dataset.attrs["fnv1a64"])
            if stored.ndim > 1 or stored.size != 1 or stored.dtype.kind not in "iu":
                raise ResultsError(f"{self.label}/{name}: damaged checksum")
            if stored_hash(stored.reshape(-1)[0]) != fnv1a64(text):
                raise ResultsError(f"{self.label}/{name}: checksum mismatch: the text is damaged")
        return text.decode("utf-8", errors="replace")

    def attribute(self, name: str):
        if name not in self.h5.attrs:
            raise ResultsError(f"{self.label}/{name}: missing attribute")
        value = np.asarray(self.h5.attrs[name])
        if value.ndim > 1:
            raise ResultsError(f"{self.label}/{name}: not a single value (rank {value.ndim})")
        if value.size != 1:
            raise ResultsError(f"{self.label}/{name}: not a single value")
        value = value.reshape(-1)[0]
        return value.decode() if isinstance(value, bytes) else value

    def string_attribute(self, name: str) -> str:
        value = self.attribute(name)
        kind = h5py.check_string_dtype(self.h5.attrs.get_id(name).dtype)
        if kind is None:
            raise ResultsError(f"{self.label}/{name}: not a string attribute")
        if kind.length is None:  # variable length (what h5py writes for a str)
            raise ResultsError(f"{self.label}/{name}: not a fixed-length string attribute")
        if not isinstance(value, str):
            raise ResultsError(f"{self.label}/{name}: not a string attribute")
        return value

    def integer_attribute(self, name: str) -> int:
        value = self.attribute(name)
        if isinstance(value, str):
            raise ResultsError(f"{self.label}/{name}: missing attribute")
        if isinstance(value, (float, np.floating)):
            # As HDF5 converts a double to long long on x86: NaN and values out of range become -2^63.
            v = float(value)
            if np.isnan(v):
                return -2**63
            if v >= 2.0**63:
                return 2**63 - 1
            return -2**63 if v < -2.0**63 else int(v)
        return int(value)

    def real_attribute(self, name: str) -> float:
        value = self.attribute(name)
        if isinstance(value, str):
            raise ResultsError(f"{self.label}/{name}: missing attribute")
        return float(value)
