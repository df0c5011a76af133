# The marine target search and response task (paper V-C): the default *family* of worlds.
# Each world seed draws its own layout from the ranges below ([lo, hi], uniform): where the
# comms zone, the base (the vehicle's start) and the drop-off lie, the current's speed and
# direction and an eddy, and how many targets, mines, objects and clutter there are. On top:
# the calibrated belief (the prior from the expected density of things, forgetting towards
# it), inert mines that only an inspection tells apart, and coverage in straight lanes one
# sonar swath apart, and navigation by dead reckoning: the position estimate drifts while
# submerged (a random walk and the part of the current the vehicle's model misses) until a
# GPS fix at the surface resets it (the `navigation` group: get_fix, fix_needed); contacts
# are recorded where the vehicle believes they are. Every task_params key is documented in
# marine_sim/params/; keys not given here take the task's defaults (those of
# scenarios/marine-fixed.yaml). marine-classic.yaml is this family with exact navigation.
# Learning: fresh training worlds every round (rotate_worlds) and hill climbing with small
# rules after each round (climb_literals), on 100 MCDAGS samples a round; why:
# docs/results/rotation/README.md. The learn ends at 1,200 distinct evaluations
# (in its sixth round), with SA from round 5 (initial_mcdags_rounds: 3): Fig. 5's budget and
# schedule, at which held-out rewards were no lower than 20 full rounds' (4,500 evaluations)
# in a third of the time; why: docs/results/default-learn/README.md.
name: marine-default
task: marine
seed: 0
task_params:
  navigation: {model: dead_reckoning}      # dead reckoning drifts; a GPS fix at the surface
  area: {width: 600, height: 600}          # m
  duration_s: 900
  current:
    speed: [0.1, 0.6]                      # m/s
    direction_deg: [0, 360]                # where it flows to (ccw from east)
    vortices:
      - {x: [150, 450], y: [150, 450], radius: [50, 100], speed: [-0.3, 0.3]}
    surface_factor: 1.25                   # worst case (0.6 + 0.3) * 1.25 = 1.125 < 2.5 m/s
  belief:
    model: calibrated                      # prior from the entities' expected density
    decay_s: 300                           # forgetting time constant (s)
    found: 0.97
    likely: 0.5
  entities: {targets: [3, 7], mines: [3, 7], objects: [3, 7], clutter: [4, 12],
             inert_share: 0.4}
  comms: {x: [60, 540], y: [60, 540], radius: [70, 120]}
  base: {x: [30, 570], y: [30, 570]}
  drop_off: {x: [40, 560], y: [40, 560], radius: 20}
  work: {inspect_s: 10}                    # disarm inspects a mine (10 s) before disarming
  coverage: {pattern: lanes}               # swath 2 * min(r0, max_range) = 80 m
groups:
  - {name: comms, actions: [go_to_comms, report], conditions: [in_comms, target_found, at_surface]}
  - {name: mines, actions: [disarm], conditions: [mine_found, is_armed]}
  - {name: objects, actions: [pick_up, take_to_drop_off], conditions: [object_found, carrying_object]}
  - {name: likely, actions: [go_to_likely_target], conditions: [likely_target_found]}
  - {name: random_walk, actions: [random_walk], conditions: []}
  - {name: shortest_path, actions: [shortest_path], conditions: []}
  - {name: coverage, actions: [coverage], conditions: []}
  - {name: navigation, actions: [get_fix], conditions: [fix_needed, at_surface]}
default_action: coverage
learning: {method: mcdags-sa, rotate_worlds: 1, climb_literals: 2, climb_evaluations: 100, rounds: 20, samples_per_round: 100, episodes_per_evaluation: 8, batch_size: 8, sa_iterations: 200, validation_episodes: 64,
          initial_mcdags_rounds: 3, max_evaluations: 1200}
evaluation: {episodes: 100, seed: 100000}
