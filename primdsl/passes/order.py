"""Orders without recursion: the names an expression refers to, and the strongly
connected components of a graph, dependencies first.

Parameters defined from parameters and state graphs can be thousands long; the passes
that follow them use these iterative walks, so their depth is never Python's stack.
"""
from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator

from .. import ir


def expr_refs(e: ir.Expr) -> Iterator[str]:
    """Every name an expression refers to (`Ref`s), in no promised order."""
    todo: list = [e]
    while todo:
        x = todo.pop()
        k = x.kind
        if k == "ref":
            yield x.name
        elif k == "binop":
            todo.append(x.left)
            todo.append(x.right)
        elif k == "neg":
            todo.append(x.operand)
        elif k == "vector":
            todo.extend(x.items)
        elif k == "call":
            todo.extend(x.args)
        elif k == "attr":
            todo.append(x.base)


def components(roots: Iterable[str], succ: Callable[[str], Iterable[str]]) -> list[list[str]]:
    """The strongly connected components reachable from `roots` (Tarjan, iterative).

    A component comes after every component it reaches: walking the list in order
    visits what a name depends on before the name. Within a component, names are in the
    order they were first reached.
    """
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on: set[str] = set()
    stack: list[str] = []
    out: list[list[str]] = []
    for root in roots:
        if root in index:
            continue
        index[root] = low[root] = len(index)
        stack.append(root)
        on.add(root)
        work = [(root, iter(succ(root)))]
        while work:
            v, it = work[-1]
            for w in it:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(succ(w))))
                    break
                if w in on and index[w] < low[v]:
                    low[v] = index[w]
            else:
                work.pop()
                if work:
                    u = work[-1][0]
                    if low[v] < low[u]:
                        low[u] = low[v]
                if low[v] == index[v]:
                    k = len(stack) - 1
                    while stack[k] != v:
                        k -= 1
                    comp = stack[k:]
                    del stack[k:]
                    on.difference_update(comp)
                    out.append(comp)
    return out


def is_cycle(comp: list[str], succ: Callable[[str], Iterable[str]]) -> bool:
    """A component that is a cycle: more than one name, or one that reaches itself."""
    return len(comp) > 1 or comp[0] in succ(comp[0])
