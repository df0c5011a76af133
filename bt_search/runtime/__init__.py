"""Runtimes: the leaf contract and the runners that tick a tree over leaves.

Public here (for leaf authors): :class:`Leaf`, :data:`LeafFactory`, :class:`Status`,
:class:`TreeRunner`, :func:`build_runner` and :data:`RUNTIMES`. The runtimes' own modules
(``fast``, ``pytrees``, ``btcpp``, ``differential``) are internal.
"""

from bt_search.runtime.leaf import Leaf, LeafFactory, Status
from bt_search.runtime.runner import RUNTIMES, TreeRunner, build_runner

__all__ = ["RUNTIMES", "Leaf", "LeafFactory", "Status", "TreeRunner", "build_runner"]
