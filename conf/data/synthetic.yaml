# Built-in synthetic emotional walkers (root-centred gait cycles, like EWalk): no download.
_target_: ewarenet.datamodules.emotion.EmotionDataModule
name: synthetic
source:
  _target_: ewarenet.synthetic.synthetic_emotion_records
  _partial_: true
  n: 2000
  seed: 0               # the dataset is fixed; the run seed varies split and training
  frames: 75
  fps: 30.0
  mode: cycle
  gaits_per_subject: 4
  style_noise: 1.0
  min_frames: null
gait_length: 75
split: holdout          # 80/10/10 train/val/test; "paper" = 90/10 train/val, tested on val; kfold (below)
split_by: subject       # a walker's 4 gaits stay in one split (key: one gait, so test walkers also train)
fold: 0                 # split=kfold: the test fold, 0..folds-1; all folds in one command:
folds: 5                #   python train.py -m model=ecn_cpu data=synthetic data.split=kfold data.fold=0,1,2,3,4
seed: ${seed}
view_angles: [30, 110, 200, 300]   # ProxEmo's: one per view group
jitter_angles: true     # training draws each view's angle uniformly inside its group
batch_size: 64
num_workers: 0
projection: null        # 2d: project each rotated view onto the image plane (x, y down)
channels: 3
