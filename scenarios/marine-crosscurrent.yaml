# A strong, tidal cross-current with an eddy in the middle and the comms zone in the far
# corner: every report costs a long crab across the stream, so the best tree likely reports
# less eagerly than the manual design (or gives disarming and pick-ups priority).
# One fixed layout (a hard corner of the family in marine.yaml), with the family's sensing and
# work model: calibrated belief, inert mines, lane coverage.
name: marine-crosscurrent
task: marine
seed: 0
task_params:
  current:
    speed: 1.1                  # m/s, flowing east across the area
    direction_deg: 0
    shear: 0.001                # faster to the north
    vortices:
      - {x: 300, y: 300, radius: 80, speed: 0.4}
    tidal_period_s: 1200        # slack to full flood within an episode
    tidal_amplitude: 0.3
    tidal_phase_deg: 0
    surface_factor: 1.25        # worst case (1.1 + 0.42 + 0.4) * 1.25 = 2.4 < 2.5 m/s
  comms: {x: 560, y: 560, radius: 60}
  base: {x: 40, y: 40}
  drop_off: {x: 560, y: 40, radius: 20}
  belief: {model: calibrated, decay_s: 300, found: 0.97}
  entities: {inert_share: 0.4}
  work: {inspect_s: 10}
  coverage: {pattern: lanes}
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
