# A cluttered harbour: debris everywhere that the sonar often mistakes for targets, mines
# and objects, and many false contacts. Checking every likely contact no longer pays, and
# reports of clutter waste trips: the best tree likely drops or demotes go_to_likely_target.
# The harbour has structure the vehicle can hit (obstacles, marine_sim.map.obstacles): two piers
# running north from the south quay either side of the base, 10 m wide and 120-180 m long, a
# wreck lying at a random angle mid-harbour and a shoal towards the north-east. Routes go
# around them along the roadmap; a collision costs only the time lost against them.
# Navigation drifts between GPS fixes at the surface, as in the default family; a drifted
# vehicle plans in its estimate and may meet a pier it thought it had cleared.
name: marine-harbour
task: marine
seed: 0
task_params:
  navigation: {model: dead_reckoning}      # dead reckoning drifts; a GPS fix at the surface
  area: {width: 500, height: 500}
  current: {speed: 0.15, direction_deg: 135}
  sensor:
    false_alarm_rate: 0.15      # per look
    confusion:
      clutter: {clutter: 0.4, target: 0.2, mine: 0.2, object: 0.2}
  belief: {model: calibrated, decay_s: 300, found: 0.97}   # the prior follows the 30 clutter
  entities: {targets: 4, mines: 4, objects: 4, clutter: 30, min_separation: 15, inert_share: 0.4}
  comms: {x: 250, y: 40, radius: 120}
  base: {x: 250, y: 20}
  drop_off: {x: 470, y: 470, radius: 20}
  roadmap: {waypoints: 80}
  work: {inspect_s: 10}
  coverage: {pattern: lanes}
  obstacles:
    boxes:
      - {x: [90, 130], y: [60, 90], width: 10, height: [120, 180]}      # west pier
      - {x: [370, 410], y: [60, 90], width: 10, height: [120, 180]}     # east pier
      - {x: [200, 300], y: [250, 330], width: 40, height: 12, angle_deg: [0, 180]}   # wreck
    discs:
      - {x: [340, 400], y: [330, 380], radius: [15, 30]}              # shoal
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
learning: {method: mcdags-sa, rotate_worlds: 0, climb_literals: 0, rounds: 20, samples_per_round: 200, episodes_per_evaluation: 8, batch_size: 8, sa_iterations: 200, validation_episodes: 64, initial_mcdags_rounds: 10, max_evaluations: null}
evaluation: {episodes: 100, seed: 100000}
