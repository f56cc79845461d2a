"""Sub-commands of the ground-sim CLI (see ground_sim.cli)."""
