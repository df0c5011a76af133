"""Groups of related actions and conditions: the input the grammar is built from."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Group:
    """A group of related actions and conditions (the paper's g = [A_g, C_g])."""

    name: str
    actions: tuple[str, ...]
    conditions: tuple[str, ...] = ()
