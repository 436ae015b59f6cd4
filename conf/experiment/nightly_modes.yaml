# @package _global_
# The part of the nightly suite that is re-run in the threading, sequential and vectorised
# modes (python -m pipeline nightly): the tasks with a batch path, so that every parallel
# mode must reproduce the same rows as the loky run.
defaults:
  - /study@studies.hydraulic_relief_paper: hydraulic_relief_paper
  - /study@studies.hydraulic_circuit_paper: hydraulic_circuit_paper
  - /study@studies.apt_static_paper: apt_static_paper
  - /study@studies.nightly_hydraulic_relief: nightly_hydraulic_relief
  - /study@studies.nightly_hydraulic_circuit: nightly_hydraulic_circuit
  - /study@studies.nightly_apt_static: nightly_apt_static
