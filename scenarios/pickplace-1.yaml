# The mobile pick-and-place benchmark of Iovino et al. (ICRA 2021), scenario 1: one cube at pick table 0.
# Deterministic (the peer's setting); reward = -cost (bt_search/tasks/pickplace/cost.py).
# Groups: one per pick table (what fetching a cube from there takes) and one to deliver it;
# head up/down are in both, as both phases need them.
name: pickplace-1
task: pickplace
seed: 0
task_params:
  scenario: 1
  deterministic: true
  noise: true
  max_ticks: 60
groups:
  - {name: fetch0, actions: [localise, up, tuck, move_pick0, down, pick], conditions: [have_block, cube0_placed, task_done]}
  - {name: deliver, actions: [up, move_place, down, place], conditions: [have_block, task_done]}
default_action: null
learning:
  # Table I cannot derive the trees this task needs (a guard over several actions inside a
  # sequence: the peer's 'f( have_block? s( tuck move_pick0 ) )'), so the learner searches
  # the simplified grammar of Sec. V-A over the same leaves (see the README's notes).
  method: no-structure
  rounds: 50
  samples_per_round: 200
  episodes_per_evaluation: 1
  max_evaluations: 5000
evaluation:
  episodes: 1
  seed: 100000
