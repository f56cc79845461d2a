# Tail-strike risk of the FBW pitch law across the CG and weight envelope, normal and abusive
# rotations: protection on vs off on common random numbers (the same inputs for both).
# Engine batch: the compiled batch engine flies the offline FBW takeoff (brake release at
# take-off thrust, here in calm air on a dry runway at sea level; equal bit for bit to
# ground_sim.flight.harness.run_takeoff with the pitch law), with the stabilizer from a trim
# card over the envelope. Units in the key names; distributions: fixed, normal, uniform,
# truncated, discrete (ground_sim.campaign.spec). Envelope: CG 12 .. 33 % MAC, mass
# 55 t .. MTOW (79 016 kg). tail_strike_gusty.yaml adds wind, gusts and wet runways (batch too).
campaign:
  description: tail-strike risk over the envelope, normal and abusive rotations, protection on vs off
  scenario: normal                 # config/scenarios/normal.yaml (FBW law, calm, dry)
  engine: batch
  runs: 2000
  seed: 20261215
  chunk_runs: 50
  worst_k: 3
  inputs:
    mass_kg: {kind: uniform, low: 55000.0, high: 79016.0}
    cg_mac_pct: {kind: truncated, mean: 24.0, sd: 6.0, low: 12.0, high: 33.0}
    thrust_rating: {kind: discrete, values: [1.0, 0.95, 0.9], weights: [0.5, 0.3, 0.2]}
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
