"""A name -> object table that a user's package extends through Python entry points.

`Registry(group)` is a read-only mapping of the built-in entries (added with `add`) and
of what installed packages declare in the entry-point group `group`. The entry points
are read lazily, once: only when a name is not among the entries already there, or when
the whole table is listed. An entry point's object is registered under its own name if
it is an entry (`Registry(group, kind=...)`); loading anything else (a module) is
expected to register its entries itself. An entry point that fails to load is reported
once as a warning and skipped.
"""
from __future__ import annotations

import warnings
from typing import Callable, Generic, Iterator, Mapping, TypeVar

T = TypeVar("T")


class Registry(Mapping[str, T], Generic[T]):
    def __init__(self, group: str, kind: type | None = None, name_of: Callable[[T], str] = lambda x: x.name) -> None:
        self.group = group
        self._kind = kind
        self._name_of = name_of
        self._table: dict[str, T] = {}
        self._loaded = False

    def add(self, entry: T, *, replace: bool = False) -> T:
        """Register `entry` under its name; a name already taken is an error unless `replace`."""
        name = self._name_of(entry)
        if not replace and name in self._table and self._table[name] is not entry:
            raise ValueError(f"{self.group}: '{name}' is registered already")
        self._table[name] = entry
        return entry

    def remove(self, name: str) -> None:
        """Unregister `name` (for tests and for a package that withdraws an entry)."""
        self._table.pop(name, None)

    def load_entry_points(self) -> None:
        """Load the entry points of the group (done once, on the first miss or listing)."""
        if self._loaded:
            return
        self._loaded = True
        from importlib.metadata import entry_points

        for ep in entry_points(group=self.group):
            try:
                obj = ep.load()
            except Exception as exc:  # a broken plugin must not break primdsl
                warnings.warn(f"{self.group}: entry point '{ep.name}' ({ep.value}) failed to load: "
                              f"{type(exc).__name__}: {exc}", RuntimeWarning, stacklevel=2)
                continue
            if self._kind is not None and isinstance(obj, self._kind):
                self.add(obj, replace=True)

    def __getitem__(self, name: str) -> T:
        try:
            return self._table[name]
        except KeyError:
            if self._loaded:
                raise
        self.load_entry_points()
        return self._table[name]

    def __contains__(self, name: object) -> bool:
        if name in self._table:
            return True
        if not self._loaded:
            self.load_entry_points()
        return name in self._table

    def __iter__(self) -> Iterator[str]:
        self.load_entry_points()
        return iter(list(self._table))

    def __len__(self) -> int:
        self.load_entry_points()
        return len(self._table)

    def __repr__(self) -> str:
        return f"Registry({self.group!r}, {sorted(self._table)})"
