"""How the vehicle moves: the water current (:mod:`~marine_sim.dynamics.current`), the
vehicle's pymunk body and the state held outside it (:mod:`~marine_sim.dynamics.body`), the
vehicle with its pilot and depth (:mod:`~marine_sim.dynamics.vehicle`), the control period
integrated exactly or by a fine reference (:mod:`~marine_sim.dynamics.drag`), their numba
kernels (:mod:`~marine_sim.dynamics.kernels`, switched by :mod:`~marine_sim.dynamics.jit`),
pymunk's own C calls (:mod:`~marine_sim.dynamics.chipmunk`), the drifting navigation
(:mod:`~marine_sim.dynamics.navigation`) and a world seed's random streams
(:mod:`~marine_sim.dynamics.streams`). The lowest room of the simulator: it imports only
:mod:`marine_sim.params`."""
