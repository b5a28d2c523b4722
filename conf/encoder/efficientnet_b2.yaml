# efficientnet-b2 encoder (segmentation-models-pytorch). weights: imagenet, null or a local file.
name: efficientnet-b2
weights: imagenet
