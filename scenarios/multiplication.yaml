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
evaluation:
  episodes: 1
  seed: 100000
