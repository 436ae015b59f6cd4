# Test-only demo task: defaults from tests/pipeline/demo_task.py (DemoParams).
defaults:
  - /task_defaults@_here_: demo
  - _self_
