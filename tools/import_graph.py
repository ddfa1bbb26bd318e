"""The project's import graph: cycles and each layer's imports (imports inside functions included).

    python tools/import_graph.py            # cycles (none expected) and the module -> imports table

Uses grimp (import-linter's graph builder), which records every import statement of a
module, at module level or inside a function. A package's ``__init__`` importing its own
submodules is not a dependency between layers and is left out.
"""

from __future__ import annotations

import sys

PACKAGES = ("ridegym", "agents", "uq")


def graph(grimp):
    return grimp.build_graph(*PACKAGES, cache_dir=None)


def _edges(g) -> dict[str, set[str]]:
    out: dict[str, set[str]] = {}
    for m in g.modules:
        deps = set()
        for d in g.find_modules_directly_imported_by(m):
            if m.count(".") < d.count(".") and d.startswith(m + "."):
                continue  # a package importing its own submodules
            deps.add(d)
        out[m] = deps
    return out


def cycles(grimp) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    edges = _edges(graph(grimp))
    index, low, stack, on, comps = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in sorted(edges):
        if v not in index:
            visit(v)
    return comps


def main() -> int:
    import grimp

    cyc = cycles(grimp)
    print(f"cycles: {len(cyc)}" + "".join(f"\n  {' -> '.join(c)}" for c in cyc))
    edges = _edges(graph(grimp))
    for m in sorted(edges):
        if edges[m]:
            print(f"{m} -> {', '.join(sorted(edges[m]))}")
    return 1 if cyc else 0


if __name__ == "__main__":
    sys.exit(main())
