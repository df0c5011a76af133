# The paper's claims on Fig. 5 (marine target search and response; ../../shared/paper.txt,
# Section V-C 2), each judged by `bt-search experiment ... --claims` on the trials.
claims:
  - claim: "MCDAGS+SA outperforms MCTS+SA (\"significantly outperforms the cases where MCDAGS is replaced with MCTS\")"
    better: mcdags-sa
    than: mcts-sa
  - claim: "alternating SA with MCDAGS improves on MCDAGS alone (\"a small improvement\")"
    better: mcdags-sa
    than: mcdags
  - claim: "the structured grammar matters (\"when there is no enforced structure, the learning was relatively poor\")"
    better: mcdags-sa
    than: no-structure
  - claim: "restarts matter (\"our method without restarts also did poorly\")"
    better: mcdags-sa
    than: no-restarts
  - claim: "groups matter (\"performed significantly better when the actions and conditions are grouped together\")"
    better: mcdags-sa
    than: no-groups
  - claim: "the default action helps (\"marginal improvement was achieved when a* is provided\")"
    better: mcdags-sa
    than: no-default
  - claim: "MCDAGS+SA outperforms random search (\"outperforms all of the comparison learning methods\")"
    better: mcdags-sa
    than: random
  - claim: "MCDAGS+SA reaches the manual design (\"reaches a similar performance to the manually-designed tree (reward 1.0)\")"
    method: mcdags-sa
    at_least: 1.0
