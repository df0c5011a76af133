# The paper's abstract task (Sec. V-B): choose the action equal to the product of the true
# conditions. Optimum 1.0. No groups and no default action.
name: multiplication
task: multiplication
seed: 0
task_params:
  conditions: [0, 1, 2, 3]
  actions: [0, 1, 2, 3, 4, 5, 6]
learning:
  method: mcdags-sa
  rounds: 50
  samples_per_round: 1000
  episodes_per_evaluation: 1
  # Rollouts favour small subtrees: the useful rules here are one or two conditions and an
  # action, and uniform rollouts mostly make larger subtrees (measured: median final reward
  # 0.875 with 2.0 on 8 seeds against 0.78 with 0.0 on 6, at 5,000 evaluations).
  length_bias: 2.0
  # Fresh subtrees start with conditions 80% of the time (a subtree that starts with an
  # action always acts and hides everything after it), and 80% of rollouts end the root's
  # list with the best tree's remaining subtrees, so a fresh subtree is scored as an
  # insertion into it (see the README's design notes for the measurements).
  guarded_weight: 0.8
  incumbent_weight: 0.8
  # With the rollouts above, longer epochs pay: the retained set is cleared after 8 rounds
  # without progress instead of 3 (50,000-evaluation mcdags runs on 10 seeds: 10/10 reach
  # 1.0 with 8, 10/10 with 5, 9/10 with 3, 2 or 12).
  shortcut_reset: 8
  # After every round, hill-climb from the incumbent by inserting rules of at most two
  # conditions and an action anywhere, or removing a subtree, until no neighbour is better
  # (at most 1,000 evaluations). The runs' 0.875 basins are left only by one exact such
  # insertion, which MCDAGS samples with probability ~2e-3 (20,000-evaluation mcdags runs,
  # seeds 0-19: median 1,775 evaluations to 1.0 with 2 literals, 1,745 with 3, 12,505 and
  # 9/20 reached with 1; see the README's design notes).
  climb_literals: 2
evaluation:
  episodes: 1
  seed: 100000
