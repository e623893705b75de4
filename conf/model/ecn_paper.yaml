# ProxEmo's network at paper size: 244 x 244 images, 334,849 parameters (for a GPU: about 180 ms
# per image forward on a 2-core CPU). The paper's optimiser: Adam (0.9, 0.999), lr 0.009,
# weight decay 1e-5 (ProxEmo), 10% decay every 250 epochs.
_target_: ewarenet.tasks.emotion.EmotionTask
_convert_: all
net:
  image_size: [244, 244]
  gait_length: ${oc.select:data.gait_length,75}
  center_root: true
  channels: [32, 64, 16]
  groups: 4
  dropout: 0.2
  padding: 0
  head: proxemo
  input_scale: 0.00392156862745098
  in_channels: ${oc.select:data.channels,3}   # 2 for image-plane gaits (data=synthetic_2d)
optim:
  name: adam
  lr: 0.009
  betas: [0.9, 0.999]
  weight_decay: 1.0e-5
scheduler:
  name: step
  step_size: 250
  gamma: 0.9
label_smoothing: 0.0
