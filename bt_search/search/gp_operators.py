"""Genetic-programming operators over free behavior trees (the ``gp`` method).

Pure functions of a :class:`~bt_search.tree.model.Tree` and a ``numpy.random.Generator``.

- **Genes** are a tree's nodes in pre-order, a negated condition ``! ( (c) )`` counting as one
  gene (a *literal*, like a plain condition); a tree's **length** is its number of genes.
- A tree is **valid** when every composite has a child, no fallback is a child of a fallback
  and no sequence of a sequence, no composite ends with a literal, no two equal literals
  stand side by side, and it fits :class:`Alphabet`'s ``max_length`` grammar symbols (the
  tokens of its text, as the grammar counts them) and :data:`MAX_DEPTH` levels. A single
  action is a valid tree; a single literal is not.
- Every operator returns a valid tree (or pair) or ``None`` when it found none.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from bt_search.tree.model import (
    MAX_DEPTH,
    Kind,
    Path,
    Tree,
    action,
    condition,
    not_,
)

CONTROL_SHARE = 0.5
"""Share of control nodes among random nodes."""
CONDITION_SHARE = 0.3
"""Share of literals among random leaves."""
ATTEMPTS = 100
"""Draws an operator makes before it gives up and returns ``None``."""


@dataclass(frozen=True)
class Alphabet:
    """What trees are built from: actions, conditions (negated too when ``negation``), and
    the most grammar symbols a tree may have."""

    actions: tuple[str, ...]
    conditions: tuple[str, ...] = ()
    negation: bool = True
    max_length: int = 160

    def __post_init__(self) -> None:
        if not self.actions:
            raise ValueError("an alphabet needs at least one action")


# --- measures and validity -------------------------------------------------------------------
def symbols(tree: Tree) -> int:
    """Grammar symbols (tokens of the text): 1 per leaf, 3 per composite or ``!``."""
    return sum(1 if node.kind.is_leaf else 3 for _, node in tree.nodes())


def genes(tree: Tree) -> list[Path]:
    """Paths of the genes in pre-order (a ``!``'s condition is not a gene of its own)."""
    out: list[Path] = []
    stack: list[tuple[Path, Tree]] = [((), tree)]
    while stack:
        path, node = stack.pop()
        out.append(path)
        if node.kind.is_composite:
            stack += [((*path, i), c) for i, c in reversed(list(enumerate(node.children)))]
    return out


def length(tree: Tree) -> int:
    """Number of genes."""
    return len(genes(tree))


def is_literal(node: Tree) -> bool:
    return node.kind in (Kind.CONDITION, Kind.NOT)


def is_valid(tree: Tree, alphabet: Alphabet) -> bool:
    """Is ``tree`` valid (module docstring) for ``alphabet``?"""
    if is_literal(tree) or tree.depth() > MAX_DEPTH or symbols(tree) > alphabet.max_length:
        return False
    for _, node in tree.nodes():
        if not node.kind.is_composite:
            continue
        kids = node.children
        if not kids or is_literal(kids[-1]) or any(c.kind is node.kind for c in kids):
            return False
        if any(is_literal(a) and a == b for a, b in itertools.pairwise(kids)):
            return False
    return True


# --- editing ---------------------------------------------------------------------------------
def splice(tree: Tree, path: Path, items: Sequence[Tree]) -> Tree | None:
    """``tree`` with the node at ``path`` replaced by ``items`` in its parent (none: removed).
    A composite left without children is removed in turn; ``None`` if the root is. Replacing
    the root (``path == ()``) needs exactly one item. Raises ValueError past MAX_DEPTH."""
    if not path:
        if len(items) != 1:
            return None
        return items[0]
    parent = tree.at(path[:-1])
    i = path[-1]
    kids = (*parent.children[:i], *items, *parent.children[i + 1:])
    if not kids:
        return splice(tree, path[:-1], ())
    return splice(tree, path[:-1], (Tree(parent.kind, "", kids),))


def replace(tree: Tree, path: Path, new: Tree) -> Tree:
    """``tree`` with the node at ``path`` replaced by ``new``."""
    out = splice(tree, path, (new,))
    assert out is not None  # one item never empties a composite
    return out


def flattened(kind: Kind, children: Sequence[Tree]) -> list[Tree]:
    """``children`` of a ``kind`` composite, each child of the same kind replaced by its own
    children (a fallback in a fallback ticks as its children would: the same tree)."""
    out: list[Tree] = []
    for c in children:
        out += c.children if c.kind is kind else (c,)
    return out


def opposite(kind: Kind | None, rng: np.random.Generator) -> Kind:
    """The other composite kind; a random one for ``None``."""
    if kind is Kind.FALLBACK:
        return Kind.SEQUENCE
    if kind is Kind.SEQUENCE:
        return Kind.FALLBACK
    return Kind.FALLBACK if rng.random() < 0.5 else Kind.SEQUENCE


# --- random material -------------------------------------------------------------------------
def random_action(alphabet: Alphabet, rng: np.random.Generator) -> Tree:
    return action(alphabet.actions[int(rng.integers(len(alphabet.actions)))])


def random_literal(alphabet: Alphabet, rng: np.random.Generator,
                   avoid: Tree | None = None) -> Tree | None:
    """A random condition (negated with probability 1/2 when allowed) other than ``avoid``;
    ``None`` when there is no other."""
    choices = [condition(c) for c in alphabet.conditions]
    if alphabet.negation:
        choices += [not_(condition(c)) for c in alphabet.conditions]
    choices = [c for c in choices if c != avoid]
    if not choices:
        return None
    return choices[int(rng.integers(len(choices)))]


def random_leaf(alphabet: Alphabet, rng: np.random.Generator, avoid: Tree | None = None) -> Tree:
    """A literal with probability :data:`CONDITION_SHARE` (if there is one), else an action."""
    if rng.random() < CONDITION_SHARE:
        lit = random_literal(alphabet, rng, avoid)
        if lit is not None:
            return lit
    return random_action(alphabet, rng)


def random_tree(alphabet: Alphabet, n: int, rng: np.random.Generator) -> Tree:
    """A random valid tree of ``n`` genes (a control node with probability
    :data:`CONTROL_SHARE` wherever one fits); a single action if none fits the limits."""
    for _ in range(ATTEMPTS):
        tree = _grow(alphabet, n, None, rng)
        if is_valid(tree, alphabet):
            return tree
    return random_action(alphabet, rng)


def _grow(alphabet: Alphabet, n: int, parent: Kind | None, rng: np.random.Generator) -> Tree:
    if n <= 1:
        return random_action(alphabet, rng)
    kind = opposite(parent, rng)
    kids: list[Tree] = []
    left = n - 1
    while left > 0:
        if left >= 2 and rng.random() < CONTROL_SHARE:
            m = int(rng.integers(2, left + 1))
            kids.append(_grow(alphabet, m, kind, rng))
        elif left == 1:
            kids.append(random_action(alphabet, rng))  # a composite ends with an action
            m = 1
        else:
            kids.append(random_leaf(alphabet, rng, kids[-1] if kids else None))
            m = 1
        left -= m
    return Tree(kind, "", tuple(kids))


# --- crossover and mutation ------------------------------------------------------------------
def crossover(a: Tree, b: Tree, alphabet: Alphabet,
              rng: np.random.Generator) -> tuple[Tree, Tree] | None:
    """Exchange one subtree: a random non-root gene of each parent (the root of a one-gene
    parent), swapped; both children valid. Lengths add up: ``length(a) + length(b)``."""
    points_a = genes(a)[1:] or [()]
    points_b = genes(b)[1:] or [()]
    for _ in range(ATTEMPTS):
        pa = points_a[int(rng.integers(len(points_a)))]
        pb = points_b[int(rng.integers(len(points_b)))]
        try:
            ca, cb = replace(a, pa, b.at(pb)), replace(b, pb, a.at(pa))
        except ValueError:  # past MAX_DEPTH
            continue
        if is_valid(ca, alphabet) and is_valid(cb, alphabet):
            return ca, cb
    return None


def delete_gene(tree: Tree, alphabet: Alphabet, rng: np.random.Generator) -> Tree | None:
    """Delete a random non-root gene: a leaf (and any composite left empty), or a composite
    whose children take its place in its parent (flattened into it where of its kind)."""
    points = genes(tree)[1:]
    if not points:
        return None
    path = points[int(rng.integers(len(points)))]
    node = tree.at(path)
    items = flattened(tree.at(path[:-1]).kind, node.children) if node.kind.is_composite else []
    return splice(tree, path, items)


def add_gene(tree: Tree, alphabet: Alphabet, rng: np.random.Generator) -> Tree | None:
    """Insert a random node at a random place (any child position of any composite): a leaf,
    or with probability :data:`CONTROL_SHARE` a composite of the other kind holding a literal
    and an action. A one-action tree is wrapped in a random composite after a new leaf."""
    if not tree.kind.is_composite:
        return Tree(opposite(None, rng), "", (random_leaf(alphabet, rng), tree))
    slots = [(p, k) for p in genes(tree) if (node := tree.at(p)).kind.is_composite
             for k in range(len(node.children) + 1)]
    path, k = slots[int(rng.integers(len(slots)))]
    parent = tree.at(path)
    if rng.random() < CONTROL_SHARE:
        lit = random_literal(alphabet, rng)
        kids = (random_action(alphabet, rng),) if lit is None else (lit,
                                                                   random_action(alphabet, rng))
        new = Tree(opposite(parent.kind, rng), "", kids)
    else:
        new = random_leaf(alphabet, rng)
    kids_all = (*parent.children[:k], new, *parent.children[k:])
    return replace(tree, path, Tree(parent.kind, "", kids_all))


def replace_gene(tree: Tree, alphabet: Alphabet, rng: np.random.Generator) -> Tree | None:
    """Change a random gene: a composite becomes the other kind (flattening children and
    parent of that kind into it); a leaf becomes another random leaf or, with probability
    :data:`CONTROL_SHARE`, a composite of the other kind holding it and a new leaf (a new
    leaf first before an action, a new action after a literal)."""
    points = genes(tree)
    path = points[int(rng.integers(len(points)))]
    node = tree.at(path)
    parent_kind = tree.at(path[:-1]).kind if path else None
    if node.kind.is_composite:
        kind = opposite(node.kind, rng)
        new = Tree(kind, "", tuple(flattened(kind, node.children)))
        if parent_kind is kind:
            return splice(tree, path, new.children)
        return replace(tree, path, new)
    if rng.random() < CONTROL_SHARE:
        pair = ((random_leaf(alphabet, rng, node), node) if node.kind is Kind.ACTION
                else (node, random_action(alphabet, rng)))
        return replace(tree, path, Tree(opposite(parent_kind, rng), "", pair))
    for _ in range(ATTEMPTS):
        leaf = random_leaf(alphabet, rng)
        if leaf != node:
            return replace(tree, path, leaf)
    return None


Mutation = Callable[[Tree, Alphabet, np.random.Generator], Tree | None]


def mutate(tree: Tree, alphabet: Alphabet, rng: np.random.Generator, p_add: float,
           p_delete: float) -> Tree | None:
    """One mutation: delete with probability ``p_delete``, add with ``p_add``, else replace;
    redrawn until the child is valid and differs from ``tree`` (``None`` if it never does)."""
    for _ in range(ATTEMPTS):
        r = rng.random()
        op: Mutation = (delete_gene if r < p_delete
                        else add_gene if r < p_delete + p_add else replace_gene)
        try:
            child = op(tree, alphabet, rng)
        except ValueError:  # past MAX_DEPTH
            continue
        if child is not None and child != tree and is_valid(child, alphabet):
            return child
    return None
