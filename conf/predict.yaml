# python src/predict.py ckpt=PATH input=PATH [tracker=dotloc|dotloc_plus|norfair] [key=value ...]
# input: an image, a folder of images (searched recursively), a glob ('frames/*.jpg', quoted)
# or a video (.mp4 .mov .avi .mkv). Points are in original image pixels whatever the size.
# On a video with video.counter=tracks, the tracker is conf/tracker/ (as src/track.py's):
# its tracks go to tracks/<video>.txt, the same file src/track.py writes for that video.
defaults:
  - inference: default  # ckpt, baseline, strategy, tiles, threshold ... (shared with eval)
  - _self_
  - paths: default
  - hydra: default
  - tracker: dotloc     # video.counter=tracks: dotloc, dotloc_plus or norfair (conf/tracker/)

task_name: predict

# The detector: exactly one of ckpt=, baseline=blob (conf/inference/default.yaml, with the
# strategy and point-extraction options) and
onnx: null              # an .onnx file from src/export.py (run by onnxruntime)
blob:                   # options of baseline=blob (dotloc.baselines.BlobDetector)
  sigma: 2.0            # blob scale in pixels (about a head's radius)
  threshold: 0.02       # minimum DoG response (grey levels / 255)
  polarity: dark        # dark (hair seen from above) or bright

input: ???
out: null               # output folder; null: this run's Hydra directory (logs/predict/runs/...)
overwrite: false        # out= holding an earlier run's outputs: refused; true: replace them

workers: 2              # threads decoding images ahead of the model (0: none)
skip_unreadable: false  # skip (and list) unreadable images instead of stopping
max_pixels: null        # refuse images declaring more pixels (decompression bombs); null:
                        # $DOTLOC_MAX_IMAGE_PIXELS, else 100000000 (12 4K frames)
jpeg_decoder: auto      # auto (simplejpeg, else OpenCV) | simplejpeg | opencv | nvjpeg (on the
                        # CUDA GPU, through torchvision; the CPU decodes where there is none)

# Per-image files into <out>/ (counts.csv is always written)
outputs:
  csv: true             # points.csv: image, x, y, confidence
  json: true            # points.json: {image: {count, points: [[x, y, confidence], ...]}}
  loc_txt: true         # loc/<stem>_loc.txt, the evaluation toolkit's prediction files
  overlays: true        # overlays/<stem>.jpg: red dots and the count (images only)

# Video input (dotloc.tracking.VideoCounter; the tracker: tracker=, conf/tracker/)
video:
  counter: tracks       # tracks (unique tracks per direction), paper (the paper's rule) or none
  line_y: null          # threshold line's pixel row; null: the frame centre
  every: 1              # process every n-th frame
  max_frames: null      # stop after this many processed frames
  fps: null             # null: the video file's frame rate (30 if it does not store one)
  write_video: true     # annotated.mp4: dots, line, tracks, running count, mini-map
  paper_radius: 20.0    # counter=paper: nearest-neighbour pairing radius in pixels
  tracker:              # old names of tracker.<key> (null: the tracker group's value)
    max_distance: null
    max_missed: null
    min_hits: null
    motion: null
    compensate: null
  # Ground mapping: needs a camera and either a telemetry file or a fixed pose altitude.
  camera:               # dotloc.video.camera_from_config: the first of calibration_file,
    preset: dji_mini_2  # fx/fy (+cx, cy, width, height), a field of view, or a preset
    calibration_file: null   # JSON / YAML / OpenCV FileStorage (camera_matrix, dist_coeffs, size)
    width: null         # the size the intrinsics are for (preset default 3840 x 2160); they
    height: null        # are scaled to the video's frames of the same aspect
    fx: null
    fy: null
    cx: null
    cy: null
    hfov_deg: null
    vfov_deg: null
    dfov_deg: null
    dist: null          # OpenCV distortion (k1, k2, p1, p2, k3)
  telemetry: null       # a telemetry CSV or DJI .SRT file (altitude, pitch, yaw, position per frame)
  pose:                 # a fixed pose when there is no telemetry; also the pitch / yaw for
    altitude_m: null    #   telemetry files without them. altitude_m null: no fixed pose
    pitch_deg: -90.0    # gimbal pitch: -90 looks straight down
    yaw_deg: 0.0        # camera heading, degrees clockwise from north
    lat: null           # drone position (WGS84) for latitude / longitude outputs
    lon: null
  target_height_m: 0.0  # map onto a plane this high above the ground (1.7 for heads)
  minimap_size: 0.3     # mini-map side as a fraction of the frame's shorter side
  heatmap_cell_m: 1.0   # density.png cell size in metres
  heatmap_sigma_m: 2.0  # density.png smoothing in metres
  loc_txt: false        # counter=none: also loc/<video>_<frame>_loc.txt per frame
