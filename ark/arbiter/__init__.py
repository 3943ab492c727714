"""The fixed-priority arbiter, the safety governor, the BLOCKED rule and the reactive controller."""
