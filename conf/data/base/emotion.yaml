# What every emotion data config shares (not a data option: conf/data/*.yaml are). A config pulls
# it in with `defaults: [base/emotion@_here_, _self_]`, sets name and source and overrides the rest.
_target_: ewarenet.training.datamodules.emotion.EmotionDataModule
name: ???
source: ???             # the reader: a _partial_ call returning labelled gait records
gait_length: 75
split: holdout          # holdout 80/10/10 | paper 90/10 tested on val | kfold (data.fold=0..folds-1)
split_by: subject       # the actor or walker a key names: one's gaits stay in one split
fold: 0                 # split=kfold: the test fold, 0..folds-1; all folds in one command:
folds: 5                #   python train.py -m model=ecn_cpu data=<data> data.split=kfold data.fold=0,1,2,3,4
seed: ${seed}
view_angles: [30, 110, 200, 300]   # ProxEmo's: one per view group
jitter_angles: true     # training draws each view's angle uniformly inside its group
batch_size: 64
num_workers: 0
projection: null        # 2d: project each rotated view onto the image plane (x, y down)
channels: 3
crop_frames: null       # L or [min, max]: each training view is a random window of that many frames
                        #   (fitted to gait_length like a deployed window), e.g. [30, 75]
eval_frames: null       # L: validation / test views are each gait's centred L-frame window
align_heading: false    # turn each window to mean body heading 0 before the view rotation (walkers
                        #   facing anywhere: data=synthetic_walk_emotion)
