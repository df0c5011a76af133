# Mine countermeasures (MCM): an AUV surveys a square kilometre in lanes with a side-scan
# sonar to *detect* contacts, *reacquires* each contact from a new aspect to *classify* it
# (a contact is classified only after two independent detections: belief.classify_looks),
# then responds to the classified ones with the paper's actions: reports targets from the
# comms zone, disarms mines, delivers objects. Acting on a misclassified contact costs
# (work.misclassified_cost). It navigates by dead reckoning and surfaces for GPS fixes
# (get_fix), in a current ranged per world, among mine-like clutter. Lanes are spaced from
# the swath: 2 * (max_range - nadir_gap) * (1 - overlap) = 72 m at overlap 0 (nominal 100%
# coverage; the nadir holes unseen). The figures an engineer checks: `bt-search sheet
# marine-mcm`; the mission and its manual design: docs/mcm.md. Every task_params key is
# documented in marine_sim/params/.
name: marine-mcm
task: marine
seed: 0
task_params:
  mission: mcm                             # the MCM groups and manual design
  area: {width: 1000, height: 1000}        # m: 1 km^2
  duration_s: 7200                         # s: the survey (~5,900 s) and the response
  current:
    speed: [0.1, 0.5]                      # m/s
    direction_deg: [0, 360]                # where it flows to (ccw from east)
    surface_factor: 1.25
  sensor:
    model: side_scan                       # 40 m a side, 4 m nadir gap, 0.5-3 m/s band
    false_alarm_rate: 0.005                # per ping (~16 a mission)
    confusion:                             # clutter is mine-like: one look rarely tells
      clutter: {clutter: 0.7, target: 0.1, mine: 0.1, object: 0.1}
  belief:
    model: calibrated                      # prior from the entities' expected density
    decay_s: 0                             # no forgetting over the mission
    found: 0.9
    likely: 0.15                           # contact_unclassified: P(of interest) at least this
    classify_looks: 2                      # classified after two independent detections
  entities: {targets: [3, 6], mines: [4, 8], objects: [3, 6], clutter: [20, 40]}
  comms: {x: [150, 850], y: [120, 250], radius: [100, 150]}
  base: {x: [100, 900], y: [30, 60]}
  drop_off: {x: [100, 900], y: [40, 160], radius: 20}
  roadmap: {waypoints: 150}
  work: {misclassified_cost: 3, reacquire_attempts: 2}
  coverage: {pattern: lanes, overlap: 0}   # 72 m apart
  navigation: {model: dead_reckoning, random_walk: 0.1, unmodelled_current: [0.05, 0.15]}
groups:
  - {name: comms, actions: [go_to_comms, report], conditions: [in_comms, target_classified, at_surface]}
  - {name: mines, actions: [disarm], conditions: [mine_classified]}
  - {name: objects, actions: [pick_up, take_to_drop_off], conditions: [object_classified, carrying_object]}
  - {name: reacquire, actions: [reacquire], conditions: [contact_unclassified]}
  - {name: coverage, actions: [coverage], conditions: []}
  - {name: navigation, actions: [get_fix], conditions: [fix_needed, at_surface]}
default_action: coverage
# Learning: the default family's schedule (rotating worlds, climbing, SA from round 5, 8
# episodes an evaluation, the final choice on 64 validation worlds) on 2,000 distinct
# evaluations. At 1,500 seed 2 stayed below the manual design held out, and at 4 episodes
# an evaluation (1,500, 2,000 or 3,000 evaluations) seed 1 did (docs/results/mcm/README.md).
# Racing: an evaluation clearly below the best after 3 of its 8 episodes stops there
# (about half of them do; race_episodes: 0 plays every episode).
learning: {method: mcdags-sa, rotate_worlds: 1, climb_literals: 2, climb_evaluations: 100, rounds: 20, samples_per_round: 100, episodes_per_evaluation: 8, batch_size: 8, sa_iterations: 200, validation_episodes: 64,
          initial_mcdags_rounds: 3, max_evaluations: 2000, race_episodes: 3}
evaluation: {episodes: 100, seed: 100000}
