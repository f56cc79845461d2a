# Tail-strike risk of the FBW pitch law across the CG and weight envelope, normal and abusive
# rotations, gusty wind and wet runways: protection on vs off on common random numbers.
# Engine batch: the compiled batch engine flies each run's offline FBW takeoff in its wind
# (log shear, the 1-cos gust), on its runway, with the lateral pilot holding the centre line
# (equal bit for bit to ground_sim.flight.harness.run_takeoff with the scenario's
# Environment); engine: harness flies the whole scenario profile instead (0.6 s a flight).
# Units in the key names; distributions: fixed, normal, uniform, truncated, discrete
# (ground_sim.campaign.spec). Envelope: CG 12 .. 33 % MAC, mass 55 t .. MTOW (79 016 kg).
campaign:
  description: tail-strike risk, envelope x technique x wind x runway, protection on vs off
  scenario: normal                 # config/scenarios/normal.yaml (FCTM rotation, FBW law)
  runs: 2000
  seed: 20261215
  engine: batch
  chunk_runs: 25
  worst_k: 3
  inputs:
    mass_kg: {kind: uniform, low: 55000.0, high: 79016.0}
    cg_mac_pct: {kind: truncated, mean: 24.0, sd: 6.0, low: 12.0, high: 33.0}
    thrust_rating: {kind: discrete, values: [1.0, 0.95, 0.9], weights: [0.5, 0.3, 0.2]}
    wind_speed_kt: {kind: truncated, mean: 8.0, sd: 6.0, low: 0.0, high: 30.0}
    wind_from_deg: {kind: uniform, low: 0.0, high: 360.0}
    gust_amplitude_kt: {kind: truncated, mean: 0.0, sd: 5.0, low: -15.0, high: 15.0}
    gust_start_s: {kind: uniform, low: 30.0, high: 42.0}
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
  runway:
    - {surface: dry, weight: 0.8}
    - {surface: wet, weight: 0.2}
  variants:
    - {name: protection_on, protection: true}
    - {name: protection_off, protection: false}
