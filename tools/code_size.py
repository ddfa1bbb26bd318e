"""Size limits of the code (issue 24): modules, functions and positional parameters over their limits.

    python tools/code_size.py [--check] [--hints] [PACKAGE ...]

Reads every ``.py`` file of the packages (default ``ridegym agents uq``) with :mod:`ast` and prints each module
over ``MAX_MODULE_LINES`` lines, each function or method over ``MAX_FUNCTION_LINES`` lines (from its ``def`` to
its last line, docstring included) and each one with more than ``MAX_POSITIONAL`` positional parameters
(``self`` and ``cls`` not counted; keyword-only parameters, after ``*``, are free), then a count of each.
It also counts the public functions (and the functions nested in them) whose parameters or return lack type
hints (``--hints`` lists them): every one is an error since 0.9.1. ``--check`` exits 1 if there is any (CI runs
it so).

One module and one function are exempt, for the reasons :data:`EXEMPT_MODULES` and :data:`EXEMPT_SIGNATURES`
give: the compiled kernel's file and its innermost call.
"""

from __future__ import annotations

import ast
import os
import sys

MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 80
MAX_POSITIONAL = 10

EXEMPT_MODULES = {
    "ridegym/kernel.py":
        "numba's on-disk cache (cache=True) checks only the source file that defines a compiled function, not the "
        "files of the functions and constants it inlines (numba PRs 8396 and 9563, unmerged). Split across "
        "modules, an edit or a `git pull` that changes only a callee's file would leave the callers' cached "
        "machine code in use: old physics, silently. The kernel's compiled code therefore stays in one file; "
        "its functions meet the function limits.",
}
"""Modules allowed over ``MAX_MODULE_LINES``, with the reason (printed by every run)."""

EXEMPT_SIGNATURES = {
    "ridegym/kernel.py:_rhs":
        "the integrator's innermost call (four a step, inlined): its arrays and scalars grouped into tuples made "
        "the 500-member batch 4 % slower (measured with 0.8.1's grouped version against the flat one), so its 15 "
        "arguments stay flat; the public kernel.rhs takes them grouped.",
}
"""Functions allowed over ``MAX_POSITIONAL`` (``path:name``), with the reason (printed by every run)."""

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def python_files(package: str) -> list[str]:
    """Every ``.py`` file under ``package`` (a folder of the repository), sorted."""
    out = []
    for folder, dirs, files in os.walk(os.path.join(ROOT, package)):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        out += [os.path.join(folder, f) for f in sorted(files) if f.endswith(".py")]
    return out


def measure(path: str) -> dict:
    """The module's line count and, per function (``Class.method`` for methods), its length in lines and its
    positional parameters."""
    with open(path, encoding="utf-8") as f:
        text = f.read()
    tree = ast.parse(text, filename=path)
    functions = []

    def visit(node: ast.AST, prefix: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                args = child.args
                positional = [a.arg for a in args.posonlyargs + args.args if a.arg not in ("self", "cls")]
                hinted = child.returns is not None and all(
                    a.annotation is not None for a in args.posonlyargs + args.args + args.kwonlyargs
                    if a.arg not in ("self", "cls"))
                functions.append({"name": prefix + child.name, "line": child.lineno,
                                  "lines": child.end_lineno - child.lineno + 1, "positional": len(positional),
                                  "hinted": hinted})
                visit(child, prefix + child.name + ".")
            elif isinstance(child, ast.ClassDef):
                visit(child, prefix + child.name + ".")
            else:
                visit(child, prefix)

    visit(tree, "")
    return {"lines": len(text.splitlines()), "functions": functions}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    check = "--check" in argv
    packages = [a for a in argv if not a.startswith("--")] or ["ridegym", "agents", "uq"]
    modules, long_functions, wide_functions = [], [], []
    for package in packages:
        for path in python_files(package):
            rel = os.path.relpath(path, ROOT)
            m = measure(path)
            if m["lines"] > MAX_MODULE_LINES and rel.replace(os.sep, "/") not in EXEMPT_MODULES:
                modules.append((rel, m["lines"]))
            for fn in m["functions"]:
                where = f"{rel}:{fn['line']} {fn['name']}"
                if fn["lines"] > MAX_FUNCTION_LINES:
                    long_functions.append((where, fn["lines"]))
                if fn["positional"] > MAX_POSITIONAL and f"{rel.replace(os.sep, '/')}:{fn['name']}" not in EXEMPT_SIGNATURES:
                    wide_functions.append((where, fn["positional"]))
    for title, rows, unit in ((f"modules over {MAX_MODULE_LINES} lines", modules, "lines"),
                              (f"functions over {MAX_FUNCTION_LINES} lines", long_functions, "lines"),
                              (f"functions with more than {MAX_POSITIONAL} positional parameters", wide_functions,
                               "positional")):
        print(f"{title}: {len(rows)}")
        for where, n in sorted(rows, key=lambda r: -r[1]):
            print(f"  {n:5d} {unit:10s} {where}")
    for rel, why in EXEMPT_MODULES.items():
        if os.path.isfile(os.path.join(ROOT, rel)):
            print(f"exempt from the module limit: {rel} ({measure(os.path.join(ROOT, rel))['lines']} lines): {why}")
    for name, why in EXEMPT_SIGNATURES.items():
        print(f"exempt from the parameter limit: {name}: {why}")
    unhinted = [f"{os.path.relpath(p, ROOT)}:{fn['line']} {fn['name']}" for package in packages
                for p in python_files(package) for fn in measure(p)["functions"]
                if not fn["hinted"] and not any(part.startswith("_") for part in fn["name"].split("."))]
    print(f"public functions without complete type hints (parameters and return): {len(unhinted)}")
    if "--hints" in argv:
        for where in unhinted:
            print(f"  {where}")
    total = len(modules) + len(long_functions) + len(wide_functions) + len(unhinted)
    print(f"in all: {total} over the limits ({', '.join(packages)})")
    return 1 if check and total else 0


if __name__ == "__main__":
    sys.exit(main())
