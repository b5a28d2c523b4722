# The synthetic set with fresh training frames every epoch (dotloc.data.stream):
# training frames are rendered in the loader workers from seeds that change every epoch, so no
# training frame repeats; validation and both test splits are the files of data=synthetic's set
# (generated into root on first use). Reproducible from seed and data.synthetic.seed; a
# resumed run renders from its epoch on what an uninterrupted run would have.
defaults:
  - synthetic
  - _self_

stream:
  sequences: 64            # sequences an epoch (64 x 8 = 512 frames)
  frames: 8                # frames of each
  group: 8                 # sequences rendered together: a batch holds one frame of each
  flight_fraction: 0.25    # sequences that are segments of longer flights (camera drift, yaw)
  flight_length: 20        # seconds (frames at 1 fps) such a flight lasts
  empty_fraction: 0.1      # sequences with no or almost no people
  distractor_density: 1.5  # person-sized things that are not people, x the fixed set's
  hard_negatives: 0.0      # extra headless person-sized things in every family (bins, shapes, chairs,
                           # dogs, head-sized blobs), x their rates per 100 m^2; 0: none
