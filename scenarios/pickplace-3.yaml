# The mobile pick-and-place benchmark of Iovino et al. (ICRA 2021), scenario 3: three cubes, one at each pick table.
# Deterministic (the peer's setting); reward = -cost (bt_search/tasks/pickplace/cost.py).
# Groups: one per pick table (what fetching a cube from there takes) and one to deliver it;
# head up/down are in both, as both phases need them.
name: pickplace-3
task: pickplace
seed: 0
task_params:
  scenario: 3
  deterministic: true
  noise: true
  max_ticks: 60
groups:
  - {name: fetch0, actions: [localise, up, tuck, move_pick0, down, pick], conditions: [have_block, cube0_placed, task_done]}
  - {name: fetch1, actions: [localise, up, tuck, move_pick1, down, pick], conditions: [have_block, cube1_placed, task_done]}
  - {name: fetch2, actions: [localise, up, tuck, move_pick2, down, pick], conditions: [have_block, cube2_placed, task_done]}
  - {name: deliver, actions: [up, move_place, down, place], conditions: [have_block, task_done]}
default_action: null
# The structure a user of this robot would write (docs/scenarios.md, "Declaring a grammar"):
# a level-1 subtree is the goal check (task_done) or one cube's job, possibly guarded by a
# condition of its table first (! (cube<i>_placed): not done yet), a job being that table's
# fetch steps in their order, then the delivery's, each step an action or a guarded block
# ? ( cond -> ( steps ) ). The root's fallback then does each cube's job in turn, tick by tick
# (a placed cube's job fails at its guard and the next one runs), and the jobs are the
# subtrees the search learns and reuses. Table I's own subtrees stay available beside them.
grammar:
  ordered: [fetch0, fetch1, fetch2, deliver]
  depth: 1
  productions: |
    <s>     ::= (task_done) | <job0> | <job1> | <job2>
    <job0>  ::= -> ( <seq:fetch0> <seq:deliver> ) | -> ( <Cv:fetch0> <seq:fetch0> <seq:deliver> )
    <job1>  ::= -> ( <seq:fetch1> <seq:deliver> ) | -> ( <Cv:fetch1> <seq:fetch1> <seq:deliver> )
    <job2>  ::= -> ( <seq:fetch2> <seq:deliver> ) | -> ( <Cv:fetch2> <seq:fetch2> <seq:deliver> )
learning:
  method: mcdags-sa
  selection: quantile           # rank-based UCT: the cost is heavy-tailed
  improvement_reference: idle   # backward edges for trees better than doing nothing
  sa_scale: spread              # SA's temperature from the spread of rewards, not |f*|
  regrow_weight: 0.5            # half of SA's moves inside a subtree:
  # the five single moves, and a job's analogue for another cube (the fetch groups list
  # their leaves alike, so one cube's job suggests the next one's: docs/scenarios.md)
  sa_inner_moves: [regrow, prune, shift, grow, fresh, analogue]
  rounds: 500
  samples_per_round: 200
  episodes_per_evaluation: 1
  max_evaluations: 50000
evaluation:
  episodes: 1
  seed: 100000
