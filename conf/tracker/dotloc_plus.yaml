# dotloc's tracker with the parts that paid on the synthetic flights
# (docs/tracking.md, Results; each row there adds one part):
# - colour re-identification: each person's head and clothes colours (dotloc.tracking.appearance,
#   sized from the altitude) weigh in the association, so neighbours who pass keep their ids;
# - births at the frame edge from confidence: a confident detection near the edge (within
#   edge_band_px plus the camera's motion) is a person at once, as people in view for a single
#   frame of a moving drone are; 0.8 suits the simulated confidences: set it for your detector;
# - unique-people merging: offline stitching of broken tracks in flight coordinates.
# Added after (generator 4, chosen on flights of seed 1; docs/tracking.md, Results):
# - rotation-aware camera motion: phase correlation refined to rotation + translation by ECC,
#   also started from the previous frame's motion (a drone turns smoothly);
# - coherent first steps: a track seen once is predicted by the step its neighbours share;
# - a 15 px gate and slower velocity updates (0.3), which the two above made affordable;
# - long-gap re-identification: stitching links people the drone comes back over, where the
#   link is unambiguous.
# Metres are on the camera's ground (dotloc.video.camera's DJI Mini 2, the flights' pxPerMetre):
# the values chosen in the synthetic world's metres times 4/5, the same pixels on the flights.
# Switched off because they did not pay there: the cascade for tracks seen once, births from
# confidence everywhere, and dropping weak tracks.
name: dotloc
max_distance: 15.0      # gate in pixels around a track's prediction
max_missed: 3
min_hits: 2
motion: constant_velocity
compensate: ecc         # phase correlation refined to rotation + translation
velocity_smoothing: 0.3
fresh_motion: coherent  # tracks seen once move by the step their neighbours share
guess_confidence: 0.3   # a guessed first step confirms with two detections this confident, else three
step_m: null            # the longest first step in metres; null: 3 gates (45 px), which beat 1.5-2.5 m on flights_a
assignment: min_cost
gate_m: null            # metres instead of max_distance for every track (needs the altitude)
new_gate_m: null        # metres a track seen once searches (with cascade: true; 1.6 in the ablation's row)
cascade: false
gate_growth: 0.0        # the gate widens by this fraction per missed frame
birth_confidence: null  # e.g. 0.5: only confident detections start tracks
edge_confidence: 0.8    # confident detections at the frame edge are confirmed at once
edge_band_px: 8.0       # the edge band, plus the camera's frame-to-frame motion
appearance:
  weight: 0.02          # cost per L*a*b* unit, beside distance / gate (0..1)
  max_distance: null    # pairs whose colours differ more are never matched
  unmatched_distance: 20.0
  momentum: 0.7         # a track's colours: moving average over its detections
  head_m: 0.16          # head disc diameter (m on the ground; 0.2 m of the synthetic world)
  body_m: 0.28          # clothes ring outer radius (m; 0.35 m of the synthetic world)
  head_px: 2.5          # radii in pixels when the altitude is unknown
  body_px: 6.0
stitch:
  enabled: true
  max_gap: 6            # frames a person may be lost and still be re-linked
  radius_m: 0.4         # metres on the ground (DJI Mini 2 camera; 0.5 m of the synthetic world)
  speed_mps: 0.56       # (0.7 m/s of the synthetic world)
  radius_px: 12.0       # without an altitude
  speed_px: 15.0
  frame_interval_s: 1.0
  velocity_frames: 3
  min_length: 1         # tracks with fewer detections are dropped (3 in the ablation's last row)
  min_confidence: 0.0   # and tracks of lower mean confidence (0.4 there)
  long_gap: 40          # frames: re-identify people the drone comes back over (needs the altitude)
  long_radius_m: 0.8    # around the first track's line extrapolated to the second's start,
  long_drift_mps: 0.04  #   growing by this per second of gap
  long_min_rows: 3      # both tracks need this many rows (a line to extrapolate)
  long_ratio: 0.5       # and each must be the other's best candidate by this ratio
  long_stand_mps: 0.2   # slower tracks are people standing: placed at their mean, not extrapolated
