# @package _global_
# Low-thrust relative orbit transfer (seed paper sec. 4, figs 6-10): the headline study and the
# full-resolution runs of the five transfer types (plus the active-limit and infeasible cases),
# and the headline transfers on the nonlinear model (eq. 4) against their linear optimum.
defaults:
  - /study@studies.orbit_headline: orbit_transfer_paper
  - /study@studies.orbit_full: orbit_paper_full
  - /study@studies.orbit_nonlinear: orbit_nonlinear
