# @package hydra.callbacks
# Every job writes mechsweep_job.json into its folder (in the worker that ran it, for any
# launcher); a multirun then prints one summary of all jobs and exits with the largest
# job exit code (fail_on honoured in each job). Keep this callback when adding your own:
# `hydra.callbacks.mine={_target_: ...}` adds one, `hydra/callbacks=...` would replace it.
mechsweep_summary:
  _target_: pipeline.app.SummaryCallback
