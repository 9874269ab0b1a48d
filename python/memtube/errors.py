"""The one error memtube's reader raises."""


class ResultsError(ValueError):
    """A results file memtube refuses. `str(error)` is the line `memtube info FILE` prints after
    "memtube info: " for the same file (docs/python.md)."""


def require(ok: bool, dataset: str, what: str) -> None:
    """The C++ reader's `require`: a damaged dataset, named, with the rule it breaks."""
    if not ok:
        raise ResultsError(f"damaged results file: {dataset}: {what}")
