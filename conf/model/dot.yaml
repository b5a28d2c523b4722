# The Dot network (dotloc.models.DotNet, built by dotloc.build_model): stem, UNet decoder on the
# encoder of encoder/, deep-supervision heads. hydra.utils.instantiate(cfg.model) gives the
# network of a resolved training config (dotloc.training.config.resolve_train_config fills the
# null values below). The stem follows from the top-level pd=true|false (the design card's
# shortcut: Pixel Distill or bilinear interpolation) unless model.stem is set.
_target_: dotloc.models.build_model
encoder: ${encoder.name}              # from the encoder/ group: encoder=mit_b2, encoder.name=...
encoder_weights: ${encoder.weights}   # encoder.weights=imagenet|null|<file>
stem: null            # null: from pd (pd / interpolate); or pd, interpolate, none
factor: null          # null: data.image_size / data.mask_size; set it and the mask size follows
decoder_channels: [256, 128, 64, 32, 16]
n_heads: 3            # deep supervision on the three finest decoder levels
decoder_attention: null   # null, scse or cbam
stem_options: {}      # e.g. {coordinate_attention: false}
offset_head: false    # a 2-channel sub-cell offset head (on by itself when loss.offset_weight > 0)
readout: null         # null: the loss's (sigmoid for PDL, mse for MSE: dotloc.losses.READOUT)
pad_mode: replicate   # padding to a multiple of 32 * f: replicate (no learnable frame edge) or zeros (the authors)
channels_last: false   # NHWC weights and batches (faster convolutions on tensor cores)
compile: false         # torch.compile the network (first steps slower; checkpoints unchanged)
