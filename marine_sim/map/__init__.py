"""What lies where in a world: the entities in the water (:mod:`~marine_sim.map.entities`),
the obstacles and the vehicle against them (:mod:`~marine_sim.map.obstacles`), the roadmap
(:mod:`~marine_sim.map.roadmap`, with the point-set kernels of
:mod:`~marine_sim.map.pointsets`), the waypoints an episode has visited
(:mod:`~marine_sim.map.visits`), the lane pattern (:mod:`~marine_sim.map.sweep`) and the
immutable layout drawn per world seed (:mod:`~marine_sim.map.layout`). Above
:mod:`marine_sim.dynamics`, below :mod:`marine_sim.sensing`."""
