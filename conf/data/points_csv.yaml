# A folder of images + one CSV of points (dotloc.data.points_csv, docs/datasets.md):
#   <root>/images/...     the frames, any size and format (subfolders are sequences)
#   <root>/points.csv     header image,x,y[,split]; one row per person; 'name.jpg,,' for none
# python src/train.py data=points_csv data.root=DIR    (eval.py and test_data= alike)
# Frames of any size are padded to image_size (pad_mode=resize stretches larger ones); masks
# at image_size / 4. mean/std null: ImageNet's (the dataset brings none). Everything not set
# here (augmentation, mosaic, loaders, error policy) is as in upcount.yaml.
defaults:
  - upcount
  - _self_

dataset: points_csv
root: ${paths.data_dir}/points_csv
image_size: [1920, 1088]
mask_size: [480, 272]
frame_size: null             # null: any size; [w, h] with on_size_mismatch to insist on one
