"""memtube's results in Python: `memtube.open(path)` reads and checks a results file and gives its
points, series, Widom accumulators, staged samples (also as alchemlyb's u_nk and dHdl), spectra
and snapshots as numpy arrays and pandas DataFrames (docs/python.md)."""

from .errors import ResultsError
from .results import SUPPORTED_FORMAT, Results, open
from .snapshots import read_snapshot

__all__ = ["ResultsError", "Results", "SUPPORTED_FORMAT", "open", "read_snapshot"]
__version__ = "0.1.0"
