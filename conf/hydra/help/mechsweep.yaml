# `python -m pipeline --help`: what mechsweep is, its subcommands, groups and config.
app_name: mechsweep
header: |
  mechsweep: parallel batch experiments for the numerical models of IJMC Vol. 08 No. 02 (2007).

  Usage:
    python -m pipeline [experiment=<name> | task=<task> task.<field>=<value> ...] [key=value ...]
    python -m pipeline -m task=<task> task.<field>=a,b,c [hydra/launcher=joblib]   (multirun)
  With no task and no experiment, the main job runs: experiment=paper.

  Subcommands:
    python -m pipeline describe [task=<task>]   list the tasks, or a task's fields (default, unit, range, doc)
    python -m pipeline regress --results DIR    compare a results folder with the baselines
    python -m pipeline nightly [--bless]        reference suite in every parallel mode, then regress
    python -m pipeline report                   figures and pages from the stored results
    python -m pipeline compact [--task T] [--output-dir D]   merge small part files into large ones (atomic)
footer: |
  SI units throughout. Exit codes: 0 ok, 1 a case with a status in fail_on, 2 bad input
  (nothing ran), 130 interrupted. Hydra's own flags: --hydra-help.
template: |
  ${hydra.help.header}
  == Configuration groups ==
  Compose your configuration from those groups (group=option)

  $APP_CONFIG_GROUPS

  == Config ==
  Override anything in the config (foo.bar=value)

  $CONFIG

  ${hydra.help.footer}
