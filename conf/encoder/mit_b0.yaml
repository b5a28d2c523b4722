# mit_b0 encoder (segmentation-models-pytorch). weights: imagenet, null or a local file.
name: mit_b0
weights: imagenet
