"""Named tables that other packages extend: `Registry(group)` holds entries registered in
code (`register`) and, loaded on first lookup, those a package announces in the Python
entry point group `group` of its metadata. primdsl's extension points are registries of
this kind (see docs/architecture.md)."""
from __future__ import annotations

from typing import Any, Callable, Generic, Iterator, TypeVar

T = TypeVar("T")


class RegistryError(LookupError):
    """An unknown name, or an entry point that cannot be loaded; the message says which."""


class Registry(Generic[T]):
    """`adapt(name, loaded, value)` makes an entry of what an entry point ``value``
    (``module:attr``) loads to, where that is not an entry itself (a scene file's path
    becomes a scene); `builtin(registry)` registers primdsl's own entries on the first
    lookup, for entries that cost something to make (files to read)."""

    def __init__(self, group: str, what: str, kind: type | None = None, *,
                 adapt: Callable[[str, Any, str], T] | None = None,
                 builtin: Callable[["Registry[T]"], None] | None = None) -> None:
        self.group = group  # entry point group, e.g. "primdsl.backends"
        self.what = what  # what an entry is, for messages ("backend")
        self.kind = kind  # the class every entry is an instance of, where there is one
        self._adapt = adapt
        self._builtin = builtin
        self._entries: dict[str, T] = {}
        self._origin: dict[str, str] = {}
        self._pending: dict[str, object] | None = None  # entry points not loaded yet

    def register(self, name: str, entry: T, *, origin: str = "primdsl", replace: bool = False) -> T:
        """Add `entry` under `name`; a second entry of one name is an error unless `replace`."""
        self._own()
        if not replace and name in self._entries:
            raise RegistryError(f"{self.what} {name!r} is registered already (by {self._origin[name]})")
        self._entries[name] = entry
        self._origin[name] = origin
        return entry

    def add(self, name: str, entry: T, *, source: object = None, replace: bool = False) -> T:
        """`register` for a user-facing call: the entry must be a `kind`, and its origin is
        the module `source` (a function of the entry's) comes from ("primdsl" for ours)."""
        if self.kind is not None and not isinstance(entry, self.kind):
            raise TypeError(f"a {self.what} must be a {self.kind.__name__}, not {type(entry).__name__}")
        module = getattr(source, "__module__", None) or "primdsl"
        return self.register(name, entry, origin="primdsl" if module.startswith("primdsl.") else module,
                             replace=replace)

    def find(self, name: str) -> T | str:
        """The entry of `name`, or why there is none (unknown, its entry point fails, or it
        is not a `kind`): for callers that turn the reason into a diagnostic."""
        try:
            found = self.get(name)
        except RegistryError as exc:
            return str(exc)
        if self.kind is not None and not isinstance(found, self.kind):
            return (f"{self.what} {name!r} ({self.origin(name)}) is a {type(found).__name__}, "
                    f"not a {self.kind.__name__}")
        return found

    def _own(self) -> None:
        if self._builtin is not None:
            builtin, self._builtin = self._builtin, None
            builtin(self)

    def _discover(self) -> dict[str, object]:
        self._own()
        if self._pending is None:
            from importlib.metadata import entry_points

            self._pending = {ep.name: ep for ep in entry_points(group=self.group) if ep.name not in self._entries}
        return self._pending

    def get(self, name: str) -> T:
        """The entry of `name`, loading its entry point if a package announced it."""
        self._own()
        if name in self._entries:
            return self._entries[name]
        ep = self._discover().pop(name, None)
        if ep is None:
            known = ", ".join(self.names()) or "none"
            raise RegistryError(f"unknown {self.what} {name!r}; known: {known}")
        try:
            entry = ep.load()  # type: ignore[attr-defined]
        except Exception as exc:  # a broken plugin is a message, not a traceback
            raise RegistryError(f"{self.what} {name!r} of {ep.value} cannot be loaded: "  # type: ignore[attr-defined]
                                f"{type(exc).__name__}: {exc}") from None
        dist = getattr(getattr(ep, "dist", None), "name", None)
        if self._adapt is not None:
            entry = self._adapt(name, entry, ep.value)  # type: ignore[attr-defined]
        return self.register(name, entry, origin=f"{dist or ep.value} (entry point)")  # type: ignore[attr-defined]

    def names(self) -> list[str]:
        """Every name: registered ones in order, then those announced and not loaded yet."""
        pending = self._discover()
        return [*self._entries, *sorted(pending)]

    def registered(self) -> list[T]:
        """The entries registered or loaded so far, in order (no entry point is loaded)."""
        self._own()
        return list(self._entries.values())

    def origin(self, name: str) -> str:
        """Where an entry comes from: 'primdsl', a package's name, or a module path."""
        self.get(name)
        return self._origin[name]

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and (name in self._discover() or name in self._entries)

    def __iter__(self) -> Iterator[str]:
        return iter(self.names())

    def forget_discovered(self) -> None:
        """Look at the installed packages' entry points again on the next lookup."""
        self._pending = None
