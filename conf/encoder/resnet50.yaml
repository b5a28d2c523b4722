# resnet50 encoder (segmentation-models-pytorch). weights: imagenet, null or a local file.
name: resnet50
weights: imagenet
