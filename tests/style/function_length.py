#!/usr/bin/env python3
"""Lists the functions in host/ longer than a limit (issue 26: none over 120 lines).

A function is a top-level or class-member definition: a line that ends in '{' after a ')' (or a
'const', 'noexcept', 'override' qualifier) at brace depth 0 or 1 inside a namespace, up to its
matching '}'. Lambdas and nested blocks count with the function that holds them. Usage:
function_length.py [--limit N] [--report] ROOT...; exit 1 when a function is over the limit.
"""
import argparse
import pathlib
import re
import sys

HEADER = re.compile(r"\)\s*(const\s*)?(noexcept\s*)?(override\s*)?(->\s*[\w:<>, ]+\s*)?\{\s*(//.*)?$")
CONTROL = re.compile(r"^\s*(if|for|while|switch|catch|else|do)\b")


def strip(line):
    """The line without string and character literals and // comments (braces in them)."""
    line = re.sub(r'"(\\.|[^"\\])*"', '""', line)
    line = re.sub(r"'(\\.|[^'\\])*'", "''", line)
    return line.split("//", 1)[0]


def functions(path):
    text = path.read_text(errors="replace").splitlines()
    depth, namespace_depths, start, name, open_depth = 0, set(), None, None, None
    for number, raw in enumerate(text, 1):
        line = strip(raw)
        if start is None and HEADER.search(line) and not CONTROL.match(line) and "=" not in line.split("(")[0]:
            outer = depth - len([d for d in namespace_depths if d < depth])
            if outer <= 1:
                start, name, open_depth = number, line.strip()[:80], depth
        for ch in line:
            if ch == "{":
                if re.match(r"^\s*namespace\b", line) and start is None:
                    namespace_depths.add(depth)
                depth += 1
            elif ch == "}":
                depth -= 1
                namespace_depths.discard(depth)
                if start is not None and depth == open_depth:
                    yield name, start, number - start + 1
                    start = None


def self_test():
    """The checker finds a long function (with a lambda and blocks inside) and passes short ones."""
    import tempfile
    body = "\n".join("  x += %d;  // {" % i for i in range(125))
    text = (
        "namespace a {\nnamespace {\nint short_one(int x) {\n  return x;\n}\n}  // namespace\n"
        "int long_one(int x) {\n  auto f = [](int y) {\n    return y;\n  };\n  if (x) {\n" + body +
        "\n  }\n  return f(x);\n}\nstruct S {\n  int member() const {\n    return 1;\n  }\n};\n}\n")
    with tempfile.TemporaryDirectory() as folder:
        path = pathlib.Path(folder) / "sample.cpp"
        path.write_text(text)
        found = {name.split("(")[0].split()[-1]: length for name, _, length in functions(path)}
    expected = {"short_one": 3, "long_one": 133, "member": 3}
    if found != expected:
        print(f"self-test failed: found {found}, expected {expected}")
        return 1
    print("self-test passed")
    return 0


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    parser = argparse.ArgumentParser()
    parser.add_argument("--limit", type=int, default=120)
    parser.add_argument("--report", action="store_true", help="print every function over the limit")
    parser.add_argument("roots", nargs="+")
    args = parser.parse_args()
    over = []
    for root in args.roots:
        for path in sorted(pathlib.Path(root).rglob("*.cpp")):
            for name, line, length in functions(path):
                if length > args.limit:
                    over.append((length, f"{path}:{line}", name))
    for length, where, name in sorted(over, reverse=True):
        print(f"{length:5d} lines  {where}  {name}")
    print(f"{len(over)} functions over {args.limit} lines")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
