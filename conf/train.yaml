# python train.py [group=option ...] [key=value ...]     (see README "Configuration")
defaults:
  - data: synthetic_walks     # what the main model trains on
  - model: transformer        # the emotion-gated forecaster (emotion from an ECN trained first)
  - trainer: cpu
  - data@ecn.data: synthetic  # the emotion network's data and model, for forecasters whose
  - model@ecn.model: ecn_cpu  # emotion_source is ecn and that have no ecn_path yet
  - callbacks: default        # checkpoints (best + last), learning rate, run identity
  - logger: tensorboard       # tensorboard | csv | none
  - _self_
  - experiment: null

seed: 0                 # one seed per run: model init, split, augmentation
resume: false           # true: continue from <run dir>/checkpoints/last.ckpt (reuse hydra.run.dir); or a .ckpt path
test: true              # evaluate the best-on-validation checkpoint on the test split
export: true            # write export/: ecn.pt, forecaster.pt, intent.pt and manifest.json
export_onnx: true       # ... and their .onnx twins, where the onnx extra is installed (pip install -e ".[onnx]")

paths:
  root_dir: ${oc.env:EWARENET_ROOT,.}
  data_dir: ${paths.root_dir}/data
  output_dir: ${hydra:runtime.output_dir}

choices:                # recorded so evaluate.py can label table rows
  data: ${hydra:runtime.choices.data}
  model: ${hydra:runtime.choices.model}
  experiment: ${hydra:runtime.choices.experiment}

ecn:                    # stage 1 of the intent pipeline (python train.py with no arguments)
  max_epochs: 20
  choices:
    data: ${hydra:'runtime.choices[data@ecn.data]'}     # brackets: the group name holds a dot
    model: ${hydra:'runtime.choices[model@ecn.model]'}

checkpoint:             # null = the task's own (emotion: val/emotion_acc max; forecast: val/mpjpe min)
  monitor: null
  mode: null

# one directory per run: ${run_tag:} (train.py) is random per process, so runs started in the same
# second get directories of their own; a run refuses a directory that holds another run
hydra:
  run:
    dir: outputs/${hydra:runtime.choices.data}-${hydra:runtime.choices.model}/${now:%Y-%m-%d}/${now:%H-%M-%S}-${run_tag:}
  sweep:
    dir: multirun/${hydra:runtime.choices.data}-${hydra:runtime.choices.model}/${now:%Y-%m-%d}/${now:%H-%M-%S}-${run_tag:}
    subdir: ${hydra.job.num}
  output_subdir: .hydra/${run_tag:}     # Hydra's own record of each launch (resumes too), never overwritten
  job:
    chdir: false
