# The gait-affect literature's posture and movement features (STEP, Randhavane et al. 2019; ewarenet/models/affect.py)
# into a small MLP (net.hidden: [] = logistic regression), trained by gradient descent.
defaults:
  - base/emotion@_here_
  - _self_
net:
  name: affective
  fps: ${oc.select:data.source.fps,30.0}    # speeds, accelerations and cadence are per second
  hidden: [64]
  dropout: 0.1
optim:
  lr: 0.003
  weight_decay: 1.0e-4
scheduler:
  name: cosine
  t_max: ${trainer.max_epochs}
