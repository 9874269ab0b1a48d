"""The one error memtube's reader raises."""


class ResultsError(ValueError):
    """A results file memtube refuses. `str(error)` is the line `memtube info FILE` prints after
    "memtube info: " for the same file (docs/python.md)."""


def require(ok: bool, dataset: str, what: str) -> None:
    """The C++ reader's `require`: a damaged dataset, named, with the rule it breaks."""
    if not ok:
        raise ResultsError(f"damaged results file: {dataset}: {what}")


def printable(text: str) -> str:
    """A stored text as one printable line (the C++ reader's printable): control characters as
    \\n, \\t or \\xHH, everything else as it is."""
    out = []
    for ch in text:
        if ch == "\n":
            out.append("\\n")
        elif ch == "\t":
            out.append("\\t")
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append("\\x%02x" % ord(ch))
        else:
            out.append(ch)
    return "".join(out)
