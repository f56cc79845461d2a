"""ground_sim: real-time takeoff simulator for on-ground fly-by-wire control-law design."""
