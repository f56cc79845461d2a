# Left engine fails at V_EF = 140 kt CAS, takeoff continued with the FCTM one-engine
# technique: rudder to hold the centre line, rotation at V_R at the normal rate to the
# one-engine target attitude (12-14 deg; here 2.5 deg/s toward 12 deg). Reference: 737 FCTM one-engine figure, lift-off about 5 s and 35 ft at 10-12 s
# after V_R (doc/aircraft_data.md 7.1).
scenario:
  description: engine failure at V_EF 140 kt, takeoff continued (FCTM one-engine technique)
  pilot:
    profile: normal_takeoff_fbw
    rotation_rate_deg_s: 2.5
    target_pitch_deg: 12.0
  events:
    - name: engine_failure
      trigger: {kind: cas_kt, value: 140.0}
      action: {kind: engine_cut, engine: left}
