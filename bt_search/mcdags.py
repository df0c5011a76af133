"""Monte Carlo DAG search over the grammar (the paper's Alg. 2), and MCTS as its tree mode.

The DAG's nodes are words (partial derivations), keyed by the word; edges are production
applications. One sample:

1. *Selection*: from the root, follow the child with the highest UCT value while the node is
   fully expanded (``Q + c * sqrt(ln N(parent) / N(child))``, Q the mean reward normalised
   to [0, 1] by the smallest and largest rewards seen in this search, unvisited children
   first).
2. *Expansion*: apply one untried production at any non-terminal position. If the word is
   already in the DAG, add an edge to that node (a transposition); otherwise add a node.
3. *Rollout*: complete the word with random productions (:meth:`Grammar.complete`) and
   evaluate the tree: f(b) and the reconstructed tree b'.
4. *Backward edges* (if f > 0): search backwards from the new node by inverse production
   application, up to ``backward_depth`` steps and ``backward_max`` words; wherever a word
   found is in the DAG, connect it to the new node along that chain of productions.
5. *Backpropagation*: the reward enters the mean of every ancestor; visit counts grow only on
   the selection path (``backprop="selection-path"``, the paper's rule) or at every ancestor
   (``"all-ancestors"``, the authors' code).

At the end of a round, shortcuts are extracted: at each DAG level (derivation depth), the
node with the highest mean reward; its best rollout's b' is split into level-1 subtrees.

With ``transpositions=False`` the same code is plain MCTS: every expansion makes a new node,
identical words reached by different paths stay distinct, and there are no backward edges.

Several samples can be in flight at once (``batch``): each selection adds a virtual loss to
its path so the next selection spreads out; the batch's rollouts are evaluated together and
backpropagated in selection order. With a batch of 1 this is exactly the serial algorithm.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from bt_search.evaluation import Evaluation
from bt_search.grammar import DEFAULT_ROLLOUT, Application, Grammar, RolloutPolicy, Word
from bt_search.tree import Tree, parse, split_subtrees

EvaluateBatch = Callable[[Sequence[str]], list[Evaluation]]
"""Evaluates tree texts in order; returns fewer results than asked when the budget ran out."""


@dataclass(eq=False)
class Node:
    """One word in the DAG with its search statistics."""

    word: Word
    depth: int
    terminal: bool
    parents: list[Node] = field(default_factory=list)
    children: list[Node] = field(default_factory=list)
    untried: list[Application] | None = None
    value_sum: float = 0.0
    value_n: int = 0
    visits: int = 0
    virtual: int = 0
    rollout_reward: float = -math.inf
    rollout_tree: str | None = None

    @property
    def mean(self) -> float:
        return self.value_sum / self.value_n if self.value_n else 0.0


@dataclass(frozen=True)
class SearchResult:
    best_tree: str | None
    best_reward: float
    shortcuts: tuple[Tree, ...]
    samples: int


class DagSearch:
    """One MCDAGS (or MCTS) search over ``grammar``; :meth:`run` spends samples on it."""

    def __init__(self, grammar: Grammar, rng: np.random.Generator, *, uct_c: float = 1.0,
                 transpositions: bool = True, backward_depth: int = 3,
                 backward_max: int = 1000, backprop: str = "selection-path",
                 rollout: RolloutPolicy = DEFAULT_ROLLOUT, default_subtree: str | None = None):
        self.grammar = grammar
        self.rng = rng
        self.uct_c = uct_c
        self.transpositions = transpositions
        self.backward_depth = backward_depth if transpositions else 0
        self.backward_max = backward_max
        self.backprop = backprop
        self.rollout = rollout
        self.default_subtree = default_subtree
        self.nodes: dict[Word, Node] = {}
        self.all_nodes: list[Node] = []
        self.root = self._new_node(grammar.start, 0)
        self.low = math.inf
        self.high = -math.inf
        self.best_tree: str | None = None
        self.best_reward = -math.inf
        self.samples = 0

    # --- the loop ------------------------------------------------------------------------
    def run(self, samples: int, evaluate: EvaluateBatch, batch: int = 1) -> SearchResult:
        done = 0
        while done < samples:
            k = min(batch, samples - done)
            proposals = [self._propose() for _ in range(k)]
            for path, _, _ in proposals:
                for n in path:
                    n.virtual -= 1  # release the virtual losses before the updates
            results = evaluate([text for _, _, text in proposals])
            for (path, leaf, _), ev in zip(proposals, results, strict=False):
                self._update(path, leaf, ev)
            done += len(results)
            if len(results) < k:
                break
        return SearchResult(self.best_tree, self.best_reward, self.shortcuts(), self.samples)

    def _propose(self) -> tuple[list[Node], Node, str]:
        path = self._select()
        leaf = self._expand(path[-1])
        if leaf is not path[-1]:
            path.append(leaf)
        for n in path:
            n.virtual += 1
        word = leaf.word if leaf.terminal else self.grammar.complete(
            leaf.word, self.rng, self.rollout)
        return path, leaf, self.grammar.to_text(word)

    def _update(self, path: list[Node], leaf: Node, ev: Evaluation) -> None:
        self.samples += 1
        f = ev.reward
        self.low = min(self.low, f)
        self.high = max(self.high, f)
        if f > 0 and self.backward_depth > 0:
            self._add_backward_edges(leaf)
        self._backpropagate(path, leaf, f)
        if f > leaf.rollout_reward:
            leaf.rollout_reward, leaf.rollout_tree = f, ev.reconstructed
        if f > self.best_reward:
            self.best_reward, self.best_tree = f, ev.tree

    # --- phases ----------------------------------------------------------------------------
    def _select(self) -> list[Node]:
        node = self.root
        path = [node]
        while not node.terminal and self._fully_expanded(node) and node.children:
            node = self._best_child(node)
            path.append(node)
        return path

    def _fully_expanded(self, node: Node) -> bool:
        if node.untried is None:
            apps = self.grammar.applications(node.word)
            order = self.rng.permutation(len(apps))
            node.untried = [apps[int(k)] for k in order]
        return not node.untried

    def _best_child(self, node: Node) -> Node:
        span = self.high - self.low
        log_n = math.log(max(node.visits + node.virtual, 1))
        best, best_value = node.children[0], -math.inf
        for child in node.children:
            n = child.visits + child.virtual
            if n == 0:
                return child
            q = (child.mean - self.low) / span if span > 0 else 0.0
            # a virtual loss counts as a visit that earned the lowest reward seen
            q = q * child.visits / n
            value = q + self.uct_c * math.sqrt(log_n / n)
            if value > best_value:
                best, best_value = child, value
        return best

    def _expand(self, node: Node) -> Node:
        if node.terminal or not node.untried:
            return node
        i, p = node.untried.pop()
        word = Grammar.apply(node.word, i, p)
        existing = self.nodes.get(word) if self.transpositions else None
        if existing is not None:
            if existing not in node.children:
                self._link(node, existing)
            return existing
        child = self._new_node(word, node.depth + 1)
        self._link(node, child)
        return child

    def _add_backward_edges(self, target: Node) -> None:
        visited = {target.word}
        frontier: list[tuple[Word, list[Word]]] = [(target.word, [])]
        for _ in range(self.backward_depth):
            nxt = []
            for word, chain in frontier:
                for prev, _, _ in self.grammar.backward(word):
                    if prev in visited:
                        continue
                    if len(visited) >= self.backward_max:
                        return
                    visited.add(prev)
                    below = [word, *chain]
                    known = self.nodes.get(prev)
                    if known is not None:
                        self._connect_chain(known, below)
                    else:
                        nxt.append((prev, below))
            frontier = nxt

    def _connect_chain(self, top: Node, below: list[Word]) -> None:
        parent = top
        for word in below:
            node = self.nodes.get(word)
            if node is None:
                node = self._new_node(word, parent.depth + 1)
            if node not in parent.children:
                self._link(parent, node)
            parent = node

    def _backpropagate(self, path: list[Node], leaf: Node, f: float) -> None:
        ancestors = self._ancestors(leaf)
        for n in ancestors:
            n.value_sum += f
            n.value_n += 1
        counted = ancestors if self.backprop == "all-ancestors" else path
        for n in counted:
            n.visits += 1

    def _ancestors(self, node: Node) -> list[Node]:
        seen = {id(node)}
        out = [node]
        k = 0
        while k < len(out):
            for p in out[k].parents:
                if id(p) not in seen:
                    seen.add(id(p))
                    out.append(p)
            k += 1
        return out

    # --- shortcuts ---------------------------------------------------------------------------
    def shortcuts(self) -> tuple[Tree, ...]:
        """Level-1 subtrees of b' of the best node at each DAG level (no default).

        A node's reward and b' are those of its own rollout (the one made when it was
        expanded, or its best one if it was reached again), so each level contributes a
        different tree rather than repeating the overall best."""
        best_at: dict[int, Node] = {}
        for n in self.all_nodes:
            if n.rollout_tree is None:
                continue
            cur = best_at.get(n.depth)
            if cur is None or n.rollout_reward > cur.rollout_reward:
                best_at[n.depth] = n
        out: dict[str, Tree] = {}
        for depth in sorted(best_at):
            text = best_at[depth].rollout_tree
            assert text is not None
            for sub in split_subtrees(parse(text)):
                s = str(sub)
                if s != self.default_subtree and s not in out:
                    out[s] = sub
        return tuple(out.values())

    # --- helpers -----------------------------------------------------------------------------
    def _new_node(self, word: Word, depth: int) -> Node:
        node = Node(word, depth, self.grammar.is_terminal(word))
        if self.transpositions:
            self.nodes[word] = node
        self.all_nodes.append(node)
        return node

    @staticmethod
    def _link(parent: Node, child: Node) -> None:
        parent.children.append(child)
        child.parents.append(parent)


def random_search(grammar: Grammar, rng: np.random.Generator, samples: int,
                  evaluate: EvaluateBatch, batch: int = 1,
                  rollout: RolloutPolicy = DEFAULT_ROLLOUT) -> SearchResult:
    """The floor: evaluate random derivations of the grammar."""
    best_tree, best = None, -math.inf
    done = 0
    while done < samples:
        k = min(batch, samples - done)
        texts = [grammar.to_text(grammar.random_word(rng, rollout)) for _ in range(k)]
        results = evaluate(texts)
        for ev in results:
            if ev.reward > best:
                best_tree, best = ev.tree, ev.reward
        done += len(results)
        if len(results) < k:
            break
    return SearchResult(best_tree, best, (), done)
