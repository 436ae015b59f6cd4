# @package _global_
defaults:
  - /study@studies.demo_paper: demo_paper
