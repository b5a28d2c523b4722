# UP-COUNT (Zenodo doi 10.5281/zenodo.12683104): 3840x2160 frames, padded to 3840x2176 (a
# multiple of 32), masks 960x544 (factor 4). Training: mosaic, then the authors' augmentation.
_target_: dotloc.data.DotDataModule
_convert_: all
dataset: upcount
root: ${paths.data_dir}/upcount
image_size: [3840, 2176]
mask_size: [960, 544]
frame_size: [3840, 2160]
on_size_mismatch: raise      # raise | resize | pad (frames of another size)
pad_mode: pad                # pad (the paper) | resize (the authors' code: 2160 -> 2176)
mean: null                   # null: the dataset's own statistics (method.md)
std: null
normalize_on_device: false   # true: uint8 batches, normalised on the GPU after transfer
batch_size: 8
eval_batch_size: null        # null: batch_size
num_workers: auto            # auto: the cores less one (shared by the DDP processes), at most 12
pin_memory: null             # null: when CUDA is available
prefetch_factor: 2           # batches each worker prepares ahead
cache: none                  # uint8: each decoded frame kept once as an array (small sets read
cache_dir: null              # every epoch; 25 MB a 4K frame); null: ~/.cache/dotloc/frames
train_every_nth: 1
fold: null
on_error: raise              # raise | skip (unreadable samples skipped with a warning, counted)
max_samples: null            # int, or {train: n, val: n, test: n}: the first n frames
predict_path: null
drop_last: true
train_crop: null             # [w, h]: train on random crops of this size at native resolution
                             # (a sliding-window model); val / test keep whole frames
mosaic:
  p: 0.8
  split_range: [0.3, 0.7]
  partners: dataset          # dataset: drawn from the whole set (up to 4 decodes a sample);
                             # recent: among the frames the loader worker loaded last, batch:
                             # other frames of the same batch (one decode a sample either way;
                             # they cost the quickstart 4.0 / 7.0 in-style and 4.2 / 9.4 held-out
                             # L-mAP: docs/results.md "Photometric augmentation on the device")
  recent_frames: 32          # recent: frames kept per loader worker (25 MB each at 4K)
augment:
  enabled: true
  photometric: device        # device: noise, colour, gamma on the uint8 batch on the GPU (same
                             # distributions); cpu: in the loader workers with albumentations
  geometry: fused            # fused: rotation and resized crop as one warp (the same draws);
                             # separate: A.Rotate, then A.RandomResizedCrop
  hflip_p: 0.5
  vflip_p: 0.5
  flip_mode: independent     # independent h / v flips | authors (A.Flip() of albumentations 1.x: one of h, v, both, p hflip_p)
  quarter_turn_p: 0.25       # 90/270 deg; a 16:9 frame is fitted back (crop + black bars)
  rotate_p: 0.5
  rotate_limit: 30.0
  noise_p: 0.5               # one of ISO noise / Gaussian noise
  iso_noise_weight: 0.5
  iso_color_shift: [0.01, 0.05]
  iso_intensity: [0.1, 0.5]
  gauss_noise_weight: 0.5
  gauss_std: [0.0124, 0.0277] # albumentations 1.x var_limit (10, 50) in 0..255
  color_p: 0.5               # one of colour jitter / RGB shift
  color_jitter_weight: 0.7
  brightness: 0.8
  contrast: 0.2
  saturation: 0.2
  hue: 0.1
  rgb_shift_weight: 0.3
  rgb_shift: 30.0
  gamma_p: 0.8
  gamma_limit: [40.0, 220.0]
  crop_p: 0.4                # random resized crop back to image_size
  crop_scale: [0.5, 1.0]
  crop_ratio: [1.0, 1.0]     # crop width / height (the authors: square, stretched to 16:9)
  canvas_p: 0.5              # beyond the paper: a crop of random size at a random place on the
  canvas_min_fraction: 0.5   # canvas, the rest filled like the network pads (so no model learns
  canvas_fill: replicate     # where one frame size ends); 0 turns it off (the authors)
