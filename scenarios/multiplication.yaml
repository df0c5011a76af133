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
  # Settings beyond the paper, each explained and measured in docs/design.md:
  length_bias: 2.0          # rollouts favour small subtrees
  guarded_weight: 0.8       # fresh subtrees start with conditions
  incumbent_weight: 0.8     # rollouts end the root's list with the best tree's subtrees
  shortcut_reset: 8         # clear the retained set after 8 rounds without progress
  climb_literals: 2         # hill-climb between rounds with rules of up to two conditions
evaluation:
  episodes: 1
  seed: 100000
