"""marine_sim: the physics-grounded marine target search and response domain."""
