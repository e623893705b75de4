# A CPU-sized Emotion Context Network: ProxEmo's layer list, narrower, on 32 x 32 gait images,
# padded convs and a size-independent pooled head.
_target_: ewarenet.tasks.emotion.EmotionTask
_convert_: all
net:
  image_size: [32, 32]
  gait_length: ${oc.select:data.gait_length,75}
  center_root: true
  channels: [8, 16, 8]
  groups: 4
  dropout: 0.2
  padding: 1
  head: pooled
  input_scale: 0.00392156862745098
  in_channels: ${oc.select:data.channels,3}   # 2 for image-plane gaits (data=synthetic_2d)   # 1/255
optim:
  name: adam
  lr: 0.003
  betas: [0.9, 0.999]
  weight_decay: 1.0e-5
scheduler:
  name: cosine
  t_max: ${trainer.max_epochs}
label_smoothing: 0.0
