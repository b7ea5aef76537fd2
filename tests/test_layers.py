"""The package's shape: no two modules import each other, directly or through others, counting the
imports inside functions (which hide a circle from Python but not from a reader). The layers
between packages are an import-linter contract in pyproject.toml (``lint-imports``, run by
``make lint``); this test covers the modules inside one layer too."""

from __future__ import annotations

import grimp


def _circles(graph: grimp.ImportGraph) -> list[list[str]]:
    """The strongly connected groups of more than one module (Tarjan's algorithm, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []
    for root in sorted(graph.modules):
        if root in index:
            continue
        work = [(root, iter(sorted(graph.find_modules_directly_imported_by(root))))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph.find_modules_directly_imported_by(child)))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                group = []
                while True:
                    top = stack.pop()
                    on_stack.discard(top)
                    group.append(top)
                    if top == node:
                        break
                if len(group) > 1:
                    out.append(sorted(group))
    return out


def test_the_circle_finder_finds_a_circle() -> None:
    graph = grimp.ImportGraph()
    for name in ("pkg", "pkg.a", "pkg.b", "pkg.c"):
        graph.add_module(name)
    graph.add_import(importer="pkg.a", imported="pkg.b")
    graph.add_import(importer="pkg.b", imported="pkg.c")
    graph.add_import(importer="pkg.c", imported="pkg.a")
    assert _circles(graph) == [["pkg.a", "pkg.b", "pkg.c"]]


def test_no_module_of_ps14_imports_itself_through_others() -> None:
    graph = grimp.build_graph("ps14", include_external_packages=False)
    assert _circles(graph) == []


def test_engines_read_the_sampler_through_its_public_interface() -> None:
    # The fused kernel's builder takes the sampler's tables from its table form
    # (sampler.table_form, sampler.memo), never from the numpy pipeline's private classes,
    # tables or caches (whose shape may change with the numpy sampler).
    import ast
    from pathlib import Path

    import ps14

    private = {"_cache", "_texels", "_point_table", "_magic", "_Fixed", "_Float", "_pipeline"}
    found = []
    for path in sorted((Path(ps14.__file__).parent / "engines").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Attribute) and (
                    node.attr in private
                    or (isinstance(node.value, ast.Name) and node.value.id == "sampler" and node.attr.startswith("_"))):
                found.append(f"{path.name}:{node.lineno}: .{node.attr}")
    assert found == []
