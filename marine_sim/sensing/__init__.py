"""What the vehicle perceives and believes: the sonar's detection model
(:mod:`~marine_sim.sensing.sonar`), the contacts and the Bayesian belief over them
(:mod:`~marine_sim.sensing.contacts`), a new contact's prior and forgetting
(:mod:`~marine_sim.sensing.prior`), the side-scan's strip and sensor
(:mod:`~marine_sim.sensing.swath`, :mod:`~marine_sim.sensing.sidescan`), the contacts by
what they are believed to be (:mod:`~marine_sim.sensing.believed`) and what the conditions
fired on (:mod:`~marine_sim.sensing.firelog`). Above :mod:`marine_sim.map`, below
:mod:`marine_sim.world`."""
