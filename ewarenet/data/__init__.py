"""The data room: gaits on the canonical 16-joint skeleton, as numpy, from files or generated.

- ``skeleton``: joint names, parents, mirror pairs, the source-skeleton maps, geometry helpers;
- ``records``: what every reader returns (``GaitRecord``, ``ReadResult``, ``DataError``);
- ``formats/``: one reader per on-disk format (EWalk / E-Gait HDF5, NTU ``.skeleton``, PoseTrack
  JSON, the project's ``.npz``), folder reading and the reader cache;
- ``synthetic``: the procedural emotional walkers (the default data), with ``capture`` (the
  randomised capture that makes them look like other sources).

May import numpy, h5py, the standard library and ``ewarenet.contract``; never torch, Lightning or
Hydra, so data can be read, checked and converted without the training stack.
"""
