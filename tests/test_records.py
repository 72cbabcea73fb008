"""`primdsl.records.record` behaves as `dataclasses.dataclass` does for what primdsl uses."""
from __future__ import annotations

import dataclasses
from typing import ClassVar

import pytest

from primdsl.records import record


@record
class Point:
    x: float
    y: float = 0.0
    tags: list = dataclasses.field(default_factory=list, compare=False)


@record(frozen=False, kw_only=False)
class Box:
    name: str
    size: float = 1.0


def test_construction_defaults_and_factories() -> None:
    p = Point(x=1.0)
    assert (p.x, p.y, p.tags) == (1.0, 0.0, [])
    assert Point(x=1.0).tags is not p.tags  # a new list each time
    with pytest.raises(TypeError, match="keyword arguments only"):
        Point(1.0)
    with pytest.raises(TypeError, match="missing argument 'x'"):
        Point()
    with pytest.raises(TypeError, match="unexpected"):
        Point(x=1.0, z=2.0)


def test_positional_when_asked() -> None:
    b = Box("a", 2.0)
    assert (b.name, b.size) == ("a", 2.0)
    with pytest.raises(TypeError, match="two values"):
        Box("a", name="b")
    b.size = 3.0  # not frozen
    assert b.size == 3.0 and Box.__hash__ is None


def test_equality_hash_and_frozen() -> None:
    assert Point(x=1.0, tags=[1]) == Point(x=1.0, tags=[2])  # compare=False
    assert Point(x=1.0) != Point(x=2.0)
    assert hash(Point(x=1.0)) == hash(Point(x=1.0))
    with pytest.raises(dataclasses.FrozenInstanceError):
        Point(x=1.0).x = 2.0


def test_the_dataclasses_module_sees_a_dataclass() -> None:
    p = Point(x=1.0, y=2.0)
    assert dataclasses.is_dataclass(p)
    assert [f.name for f in dataclasses.fields(p)] == ["x", "y", "tags"]
    assert dataclasses.replace(p, y=5.0) == Point(x=1.0, y=5.0)
    assert dataclasses.asdict(p) == {"x": 1.0, "y": 2.0, "tags": []}
    assert repr(p) == "Point(x=1.0, y=2.0, tags=[])"


def test_pydantic_accepts_it_as_a_field() -> None:
    import pydantic

    class Holder(pydantic.BaseModel):
        point: Point

    assert Holder(point={"x": 1.0}).point == Point(x=1.0)


@record(slots=True, kw_only=False)
class Slotted:
    mode: str
    force: float = 0.0


@record(frozen=False, kw_only=False)
class Cache:
    name: str
    seen: dict = dataclasses.field(default_factory=dict, init=False, repr=False)
    limit: ClassVar[int] = 3  # a class variable, not a field


def test_slots_as_dataclass_does() -> None:
    import copy
    import pickle

    s = Slotted("f", force=2.0)
    assert not hasattr(s, "__dict__") and Slotted.__slots__ == ("mode", "force")
    assert pickle.loads(pickle.dumps(s)) == s and copy.deepcopy(s) == s
    assert Slotted("p").force == 0.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.force = 1.0
    with pytest.raises(AttributeError):
        object.__setattr__(s, "other", 1)  # no room for attributes that are not fields


def test_init_false_and_class_variables() -> None:
    c = Cache("a")
    assert c.seen == {} and Cache("b").seen is not c.seen
    with pytest.raises(TypeError, match="unexpected"):
        Cache("a", seen={})
    with pytest.raises(TypeError, match="at most 1"):
        Cache("a", {})
    assert [f.name for f in dataclasses.fields(c)] == ["name", "seen"] and Cache.limit == 3
    assert repr(c) == "Cache(name='a')"


@dataclasses.dataclass(frozen=True)
class _Base:
    a: int


@record(kw_only=False)
class _Derived(_Base):
    b: int = 2

    def __eq__(self, other: object) -> bool:  # the class's own method stays
        return isinstance(other, _Derived) and self.a == other.a

    def __hash__(self) -> int:
        return hash(self.a)


def test_fields_of_a_dataclass_base_and_own_methods() -> None:
    d = _Derived(1)
    assert (d.a, d.b) == (1, 2) and [f.name for f in dataclasses.fields(d)] == ["a", "b"]
    assert d == _Derived(1, 3) and hash(d) == hash(1)
