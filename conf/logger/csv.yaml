# <run>/csv/metrics.csv: the logged scalars as a table (no pictures)
_target_: lightning.pytorch.loggers.CSVLogger
save_dir: ${paths.output_dir}
name: csv
version: ""
