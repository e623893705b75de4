# What the emotion networks share (ecn_cpu, ecn_paper start from it; not a model to select).
# ??? marks what each must set.
_target_: ewarenet.tasks.emotion.EmotionTask
_convert_: all
net:
  image_size: ???
  gait_length: ${oc.select:data.gait_length,75}
  center_root: true
  channels: ???
  groups: 4
  dropout: 0.2
  padding: ???
  head: ???
  input_scale: 0.00392156862745098                # 1/255
  in_channels: ${oc.select:data.channels,3}       # 2 for image-plane gaits (data=synthetic_2d)
optim:
  name: adam
  lr: ???
  betas: [0.9, 0.999]
  weight_decay: 1.0e-5
scheduler: ???
label_smoothing: 0.0
