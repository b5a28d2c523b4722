# MiT-B2 (SegFormer), the paper's encoder. Any SMP encoder or timm model ("tu-<name>") works
# through encoder.name=...; weights: imagenet, null (random) or a path to a local file.
name: mit_b2
weights: imagenet
