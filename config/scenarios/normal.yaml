# Calm, dry, all engines: the Boeing FCTM technique, "a smooth continuous rotation at VR
# toward 15 degrees of pitch attitude" at 2-3 deg/s (here 3 deg/s). Reference: 737 FCTM all-engine figure, lift-off about 3 s and 35 ft about 6.5 s
# after V_R (doc/aircraft_data.md 7.1). Units in the key names; SI inside.
scenario:
  description: calm, dry, all engines, FBW pitch law, FCTM rotation 3 deg/s toward 15 deg
  aircraft:
    file: ''                 # '' = config/aircraft/b737_800.yaml (MTOW, aft CG)
  airport:
    elevation_ft: 0.0
    isa_deviation_c: 0.0
  runway:
    length_m: 3000.0
    surface: dry
  wind:
    speed_kt: 0.0
  pilot:
    profile: normal_takeoff_fbw
    rotation_rate_deg_s: 3.0
    target_pitch_deg: 15.0
