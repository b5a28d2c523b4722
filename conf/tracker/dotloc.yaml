# dotloc's tracker (dotloc.tracking.Tracker defaults; src/predict.py on a video and src/track.py):
# Hungarian matching on a 20 px gate with a cost for leaving a track unmatched (min_cost),
# constant velocity, phase-correlation camera motion. `assignment: max_pairs` is the max-pairs
# tracker (it forces as many pairs as it can, which hands identities along a dense
# crowd: docs/tracking.md, Results).
name: dotloc
max_distance: 20.0      # association gate in pixels
max_missed: 3           # frames a track may coast undetected
min_hits: 2             # detections before a track is confirmed
motion: constant_velocity   # or static
compensate: phase_correlation   # camera-motion compensation: phase_correlation, ecc (+ rotation), optical_flow, null
velocity_smoothing: 0.5
assignment: min_cost    # or max_pairs (as many pairs as the gate allows)
gate_m: null            # altitude-aware gate in metres on the ground (needs the altitude)
new_gate_m: null        # metres, for tracks seen once (no velocity yet; with cascade: true)
cascade: false          # tracks seen once that found nothing near search new_gate_m, unambiguous pairs only
gate_growth: 0.0        # the gate widens by this fraction per missed frame
birth_confidence: null  # only detections this confident start tracks; null: all
edge_confidence: null    # confident detections within edge_band_px (+ the camera's motion) of the frame edge are
edge_band_px: 8.0       #   confirmed at once: people in view for a single frame as the drone flies
fresh_motion: zero      # tracks seen once: predicted where they were (zero) or one coherent step on (coherent)
guess_confidence: 0.5   # with coherent: a guessed first step confirms at min_hits only if both detections reach this
step_m: null            # with coherent: the longest first step in metres (needs the altitude); null: 3 gates
appearance: null        # colour re-identification (dotloc.tracking.appearance); see tracker=dotloc_plus
stitch:                 # offline re-linking of broken tracks (dotloc.tracking.stitching)
  enabled: false
