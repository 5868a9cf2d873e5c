"""Learning in one process: the navigation task over the simulator core, training on it,
the map-aware expert and its demonstrations, the gymnasium task and the study."""
