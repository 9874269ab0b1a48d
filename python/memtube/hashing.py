"""FNV-1a (64 bit): the hash memtube stores next to every string dataset and every history segment."""

# memtube's offset basis is 1469598103934665603, one digit short of FNV's published
# 14695981039346656037 (host/io/hdf5_io.cpp). Every stored hash uses it, so the reader does too.
_OFFSET = 1469598103934665603
_PRIME = 1099511628211
_MASK = 0xFFFFFFFFFFFFFFFF


def fnv1a64(data: bytes) -> int:
    """The 64-bit FNV-1a hash of `data` as an unsigned int (a sequential recurrence: no vector form)."""
    h = _OFFSET
    for byte in data:
        h = ((h ^ byte) * _PRIME) & _MASK
    return h


def stored_hash(value) -> int:
    """A hash stored as a signed 64-bit integer (memtube writes it as long long), as unsigned."""
    return int(value) & _MASK
