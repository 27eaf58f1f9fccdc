"""Name scopes of the checker, and the kinds of names that are not plain values."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

from swaygen.ir.nodes import Node


@dataclass
class LoopVar:
    """The variable of a `sum`: it can only index arrays over its axis."""

    node: Node
    axis: str


@dataclass
class ArrayInput:
    """An array input: it can only be indexed."""

    node: Node
    axis: str


class FragmentOnly:
    """A fragment-stage uniform (tint, alpha_cutoff): declared, but not visible to the vertex
    displacement."""


class Scope:
    """Names visible at one point. A name bound to None is poisoned: its declaration failed
    and was reported, so later uses are not reported again."""

    def __init__(
        self,
        names: dict[str, object],
        parent: Scope | None = None,
        channels: dict[str, Node] | None = None,
    ):
        self.names = names
        self.parent = parent
        # the channels of the effect (or a term body's placeholders) in force here: what a
        # term's channel read means at a call, kept apart from parameters and lets
        self.channels = channels

    def _channels(self) -> dict[str, Node]:
        """The channels in force here: those of the nearest scope that has any."""
        return next((s.channels for s in self._chain() if s.channels is not None), {})

    def channel(self, name: str) -> Node | None:
        return self._channels().get(name)

    def channel_names(self) -> list[str]:
        return list(self._channels())

    def is_channel(self, name: str) -> bool:
        """True where `name` is bound in this scope itself to a channel (not shadowed)."""
        node = self.names.get(name)
        return node is not None and node is self.channel(name)

    def _chain(self) -> Iterator[Scope]:
        s: Scope | None = self
        while s is not None:
            yield s
            s = s.parent

    def lookup(self, name: str):
        return next((s.names[name] for s in self._chain() if name in s.names), None)

    def defines(self, name: str) -> bool:
        """True if some scope binds `name`, even to None (a declaration that failed)."""
        return any(name in s.names for s in self._chain())

    def all_names(self) -> set[str]:
        return set().union(*(s.names for s in self._chain()))


@dataclass
class TextureParam:
    """A texture parameter: it can only be sampled (`sample_level(name, uv, level)`)."""

    name: str
