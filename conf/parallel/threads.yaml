# Cases in threads (numpy/scipy release the GIL in their kernels).
defaults:
  - _base
  - _self_
backend: threading
