# The marine target search and response task (paper V-C) in the single world the project
# started with (the old scenarios/marine.yaml, kept for comparison with the old figures):
# one layout for every world seed (only the entities move), the fixed-prior belief, every
# mine armed, coverage along the roadmap's rows. The values below are the task's defaults,
# written out (every task_params key is documented in marine_sim/params/).
name: marine-fixed
task: marine
seed: 0
task_params:
  area: {width: 600, height: 600}          # m
  duration_s: 900
  tick_period_s: 2.0                       # tree ticks and sonar looks
  integrator: exact                        # the drag equation solved over each control period
  physics_dt_s: 2.0                        # control period = pymunk step (stepped: 0.5)
  current:
    speed: 0.3                             # m/s
    direction_deg: 90                      # flowing north (ccw from east)
    shear: 0.0
    vortices: []
    tidal_period_s: 0
    tidal_amplitude: 0.0
    tidal_phase_deg: 0
    surface_factor: 1.25
  vehicle:
    max_speed: 2.5                         # m/s through the water (beats any current below it)
    max_thrust: 260                        # N
    mass: 150                              # kg
    drag_linear: 15
    drag_quadratic: 20
    turn_rate_deg_s: 30
    dive_time_s: 20
    surface_time_s: 15
    waypoint_radius: 8
  sensor:
    max_range: 70
    r0: 40
    p_max: 0.9
    false_alarm_rate: 0.02                 # per look
    sigma: 1.5
    sigma_per_m: 0.03
    confusion:
      target:  {clutter: 0.06, target: 0.82, mine: 0.06, object: 0.06}
      mine:    {clutter: 0.06, target: 0.06, mine: 0.82, object: 0.06}
      object:  {clutter: 0.06, target: 0.06, mine: 0.06, object: 0.82}
      clutter: {clutter: 0.55, target: 0.15, mine: 0.15, object: 0.15}
  belief:
    found: 0.9
    likely: 0.5
    prior: {nothing: 0.55, target: 0.15, mine: 0.15, object: 0.15}
    clutter_share: 0.5
    gate: 8
    drop: 0.98
  entities: {targets: 5, mines: 5, objects: 5, clutter: 8, radius: 1.0, margin: 30, min_separation: 20}
  comms: {x: 60, y: 540, radius: 100}
  base: {x: 300, y: 30}
  drop_off: {x: 540, y: 60, radius: 20}
  roadmap: {waypoints: 100, k_nearest: 6, margin: 20, visit_radius: 25}
  work: {report_s: 10, disarm_s: 30, pick_up_s: 20, drop_off_s: 10, work_radius: 5, match_radius: 10, inspect_range: 15}
groups:
  - {name: comms, actions: [go_to_comms, report], conditions: [in_comms, target_found, at_surface]}
  - {name: mines, actions: [disarm], conditions: [mine_found, is_armed]}
  - {name: objects, actions: [pick_up, take_to_drop_off], conditions: [object_found, carrying_object]}
  - {name: likely, actions: [go_to_likely_target], conditions: [likely_target_found]}
  - {name: random_walk, actions: [random_walk], conditions: []}
  - {name: shortest_path, actions: [shortest_path], conditions: []}
  - {name: coverage, actions: [coverage], conditions: []}
default_action: coverage
learning: {method: mcdags-sa, rotate_worlds: 0, climb_literals: 0, rounds: 20, samples_per_round: 200, episodes_per_evaluation: 8, batch_size: 8, sa_iterations: 200, validation_episodes: 64, initial_mcdags_rounds: 10, max_evaluations: null}
evaluation: {episodes: 100, seed: 100000}
