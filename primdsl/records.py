"""`record`: primdsl's one way to declare a record class, `dataclasses.dataclass` built
without `exec`.

`dataclasses.dataclass` generates its methods with `exec`: 0.4-0.7 ms a class here,
and the check path defines about a hundred record classes, which would cost more than
the whole check latency budget. `record` sets the same ``__dataclass_fields__`` (so
`dataclasses.fields`, `replace`, `asdict` and pydantic see a dataclass) and the same
methods from shared functions: about 20 us a class. Frozen and keyword-only by default;
`tests/test_records.py` holds it to dataclass behaviour.
"""
from __future__ import annotations

import dataclasses
import inspect
from functools import lru_cache
from typing import Any

_MISSING = dataclasses.MISSING
_FIELD = dataclasses._FIELD  # type: ignore[attr-defined]


def record(cls=None, *, frozen: bool = True, kw_only: bool = True, slots: bool = False):
    """Decorator: ``@dataclass(frozen=frozen, kw_only=kw_only, slots=slots)``, without exec.

    With ``kw_only=False`` the fields may also be passed positionally, in order. A field
    of ``field(init=False)`` takes its default (or factory) and cannot be passed.
    """
    if cls is None:
        return lambda c: record(c, frozen=frozen, kw_only=kw_only, slots=slots)
    own = cls.__dict__
    ann: dict[str, Any] = {}
    inherited: dict[str, dataclasses.Field] = {}
    for base in cls.__mro__[-1:0:-1]:  # the fields of record and dataclass bases, in order
        for n, f in getattr(base, "__dataclass_fields__", {}).items():
            if f._field_type is _FIELD:  # type: ignore[attr-defined]
                ann[n], inherited[n] = f.type, f
    ann.update(inspect.get_annotations(cls))  # its own, as written (strings under postponed annotations)
    fields_: dict[str, dataclasses.Field] = {}
    defaults: dict[str, Any] = {}
    factories: dict[str, Any] = {}
    for n, tp in ann.items():
        if str(tp).startswith(("ClassVar", "typing.ClassVar")):
            continue
        raw = own[n] if n in own else inherited[n] if n in inherited else _MISSING
        if isinstance(raw, dataclasses.Field):
            f = dataclasses.field(default=raw.default, default_factory=raw.default_factory, init=raw.init,
                                  repr=raw.repr, hash=raw.hash, compare=raw.compare, metadata=raw.metadata,
                                  kw_only=kw_only)
        else:
            f = dataclasses.field(default=raw, kw_only=kw_only)
        f.name = n
        f.type = tp
        f._field_type = _FIELD  # type: ignore[attr-defined]
        fields_[n] = f
        if f.default is not _MISSING:
            defaults[n] = f.default
        elif f.default_factory is not _MISSING:
            factories[n] = f.default_factory
    names = tuple(fields_)
    if slots:
        cls = _with_slots(cls, names)
    else:
        for n in defaults:
            setattr(cls, n, defaults[n])
        for n in factories:
            if n in own:
                delattr(cls, n)
    cls.__record__ = _Shape(
        cls.__name__, names, tuple(n for n in names if fields_[n].init), defaults, factories,
        tuple(n for n in names if fields_[n].compare), tuple(n for n in names if fields_[n].repr),
        kw_only, hasattr(cls, "__post_init__"))
    for name, method in (("__init__", _init), ("__eq__", _eq), ("__repr__", _repr)):
        if name not in own:  # as dataclasses: a method the class defines stays
            setattr(cls, name, method)
    if own.get("__hash__") is None:  # none of the class's own (defining __eq__ sets it None)
        cls.__hash__ = _hash if frozen else None  # type: ignore[assignment]
    if frozen:
        cls.__setattr__ = _frozen_setattr
        cls.__delattr__ = _frozen_delattr
        if slots:
            cls.__getstate__ = _getstate
            cls.__setstate__ = _setstate
    cls.__dataclass_fields__ = fields_
    cls.__dataclass_params__ = _params(frozen, kw_only, slots)
    cls.__match_args__ = () if kw_only else names
    return cls


class _Shape:
    """What the shared methods need of one record class."""

    __slots__ = ("name", "names", "init", "defaults", "factories", "compared", "shown", "kw_only", "post_init",
                 "plain")

    def __init__(self, *values: Any) -> None:
        for slot, value in zip(self.__slots__, values):
            setattr(self, slot, value)
        self.plain = self.init == self.names and not self.factories  # __init__'s fast path serves


_set = object.__setattr__


def _init(self, *args, **kw):
    shape: _Shape = type(self).__record__  # type: ignore[attr-defined]
    if args:
        if shape.kw_only:
            raise TypeError(f"{shape.name}() takes keyword arguments only")
        if len(args) > len(shape.init):
            raise TypeError(f"{shape.name}() takes at most {len(shape.init)} arguments")
        for n, v in zip(shape.init, args):
            if n in kw:
                raise TypeError(f"{shape.name}() got two values for '{n}'")
            kw[n] = v
    values = {**shape.defaults, **kw}
    if shape.plain and len(values) == len(shape.names):  # every field given or defaulted, none unknown
        try:
            for n in shape.names:
                _set(self, n, values[n])
        except KeyError:
            pass
        else:
            if shape.post_init:
                self.__post_init__()
            return
    _init_slowly(self, shape, kw)


def _init_slowly(self, shape: "_Shape", kw: dict) -> None:
    """`_init` where a factory makes a value, a field is not given, or one is unknown."""
    for n in shape.init:
        if n in kw:
            _set(self, n, kw.pop(n))
        elif n in shape.defaults:
            _set(self, n, shape.defaults[n])
        elif n in shape.factories:
            _set(self, n, shape.factories[n]())
        else:
            raise TypeError(f"{shape.name}() missing argument '{n}'")
    if kw:
        raise TypeError(f"{shape.name}() got unexpected argument(s) {', '.join(map(repr, kw))}")
    for n in shape.names:
        if n not in shape.init:  # a field of init=False
            _set(self, n, shape.defaults[n] if n in shape.defaults else shape.factories[n]())
    if shape.post_init:
        self.__post_init__()


def _eq(self, other):
    if other.__class__ is not self.__class__:
        return NotImplemented
    for n in self.__record__.compared:
        if getattr(self, n) != getattr(other, n):
            return False
    return True


def _repr(self):
    shape = self.__record__
    return f"{shape.name}(" + ", ".join(f"{n}={getattr(self, n)!r}" for n in shape.shown) + ")"


def _hash(self):
    return hash(tuple(getattr(self, n) for n in self.__record__.compared))


def _frozen_setattr(self, attr, value):
    raise dataclasses.FrozenInstanceError(f"cannot assign to field '{attr}'")


def _frozen_delattr(self, attr):
    raise dataclasses.FrozenInstanceError(f"cannot delete field '{attr}'")


def _getstate(self):
    return [getattr(self, n) for n in self.__record__.names]


def _setstate(self, state):
    for n, v in zip(self.__record__.names, state):
        _set(self, n, v)


def _with_slots(cls, names: tuple[str, ...]):
    """A new class like `cls` whose instances keep `names` in slots (as dataclasses does)."""
    body = {k: v for k, v in cls.__dict__.items() if k not in names and k not in ("__dict__", "__weakref__")}
    body["__slots__"] = names
    new = type(cls)(cls.__name__, cls.__bases__, body)
    new.__qualname__ = cls.__qualname__
    return new


@lru_cache(maxsize=None)
def _params(frozen: bool, kw_only: bool, slots: bool):
    sig = inspect.signature(dataclasses._DataclassParams)  # type: ignore[attr-defined]
    values = dict(init=True, repr=True, eq=True, order=False, unsafe_hash=False, frozen=frozen,
                  match_args=not kw_only, kw_only=kw_only, slots=slots, weakref_slot=False)
    return dataclasses._DataclassParams(**{k: v for k, v in values.items() if k in sig.parameters})  # type: ignore[attr-defined]
