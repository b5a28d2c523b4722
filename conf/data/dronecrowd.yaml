# DroneCrowd (github.com/VisDrone/DroneCrowd): 1920x1080 frames, padded to 1920x1088, masks
# 960x544 (factor 2). The authors train on every 4th frame of the training split. Everything not
# set here (augmentation, mosaic, loaders, error policy) is as in upcount.yaml.
defaults:
  - upcount
  - _self_

dataset: dronecrowd
root: ${paths.data_dir}/dronecrowd
image_size: [1920, 1088]
mask_size: [960, 544]
frame_size: [1920, 1080]
train_every_nth: 4
fold: null                   # 0..4: the authors' folds over clips; null: the official split
