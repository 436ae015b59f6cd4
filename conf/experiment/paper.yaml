# @package _global_
# The main job (`python -m pipeline` with no arguments): every implemented paper's headline
# cases, and the paper-vs-ours table. Each study lives in conf/study/<task>_paper.yaml.
defaults:
  - /study@studies.hydraulic_relief: hydraulic_relief_paper
  - /study@studies.apt_static: apt_static_paper
  - /study@studies.apt_trolley: apt_trolley_paper
