# Nightly reference sweep of the orbit transfer: shooting node counts on the inactive and the
# active thrust-limit cases, and the segment-integration modes (all must give the same J).
defaults:
  - /task@params: orbit_transfer
  - _self_
task: orbit_transfer
params: {n_elements: 1, nonlinear_check: false}
cases:
  - {label: "tilt 0-30 nodes", grid: {n_phases: [4, 16]}}
  - {label: "tilt 0-35 active nodes", incl1_deg: 35.0, grid: {n_phases: [4, 16]}}
  - {label: "tilt 0-30 segment modes", grid: {segment_mode: [sequential, threads]}}
