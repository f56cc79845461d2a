# Tail-strike risk of the FBW pitch law when the pitch attitude it reads is biased: the
# tail_strike.yaml envelope and techniques, plus a pitch-attitude bias on the control law's
# input from brake release (truncated normal 0 +- 1 deg on [-3, 3] deg: the law believes the
# tail is higher than it is when the bias is negative) and a small pitch-rate bias; protection
# on vs off on common random numbers. Engine batch (the sensor faults are the scenario's
# sensor_bias events, flown bit for bit as ground_sim.flight.harness.run_takeoff flies them).
# Units in the key names; distributions: fixed, normal, uniform, truncated, discrete
# (ground_sim.campaign.spec). Envelope: CG 12 .. 33 % MAC, mass 55 t .. MTOW (79 016 kg).
campaign:
  description: tail-strike risk with a biased pitch-attitude sensor, protection on vs off
  scenario: normal                 # config/scenarios/normal.yaml (FBW law, calm, dry)
  engine: batch
  runs: 2000
  seed: 20261216
  chunk_runs: 50
  worst_k: 3
  inputs:
    mass_kg: {kind: uniform, low: 55000.0, high: 79016.0}
    cg_mac_pct: {kind: truncated, mean: 24.0, sd: 6.0, low: 12.0, high: 33.0}
    thrust_rating: {kind: discrete, values: [1.0, 0.95, 0.9], weights: [0.5, 0.3, 0.2]}
    theta_bias_deg: {kind: truncated, mean: 0.0, sd: 1.0, low: -3.0, high: 3.0}
    q_bias_deg_s: {kind: truncated, mean: 0.0, sd: 0.2, low: -0.6, high: 0.6}
  correlations:
    - {a: mass_kg, b: cg_mac_pct, rho: -0.3}   # heavy loads tend to sit further forward
  techniques:
    - name: normal                 # the calibrated FCTM technique (spec module docstring)
      weight: 0.85
      rotation_speed_offset_kt: {kind: truncated, mean: 0.0, sd: 2.0, low: -10.0, high: 10.0}
      rotation_rate_deg_s: {kind: truncated, mean: 2.5, sd: 0.4, low: 1.0, high: 5.0}
      target_pitch_deg: {kind: fixed, value: 15.0}
    - name: abusive                # early and fast: the tail-strike causes of FOR 1986
      weight: 0.15
      rotation_speed_offset_kt: {kind: truncated, mean: -10.0, sd: 4.0, low: -20.0, high: -2.0}
      rotation_rate_deg_s: {kind: truncated, mean: 5.5, sd: 1.2, low: 3.5, high: 8.0}
      target_pitch_deg: {kind: uniform, low: 14.0, high: 17.0}
  variants:
    - {name: protection_on, protection: true}
    - {name: protection_off, protection: false}
