# How much thrust does a transfer need? Beyond the paper: the thrust limit U_max (N) swept
# across the smallest feasible peak U* of two transfers, U* from the minimum-norm duality on the
# linear model (thrust_peak_min_N; 0.2305 mN for the four-period growth 10 -> 100 m of the
# radial amplitude, 2.481 mN for the one-period 0 -> 45 deg tilt of a 100 m orbit), and the
# transcription's own bound U*_h >= U* (thrust_peak_min_transcription_N: its piecewise-linear
# controls are a subset of all controls; 0.2344 mN and 2.481 mN on these grids). Below U*_h
# every case must come back infeasible, above it ok, with J falling towards the unconstrained
# optimum as U_max grows.
defaults:
  - /task@params: orbit_transfer
  - _self_
params: {nonlinear_check: false}
cases:
  - {label: "four-period growth 10-100 m", rho0_m: 10.0, rho1_m: 100.0, incl1_deg: 0.0,
     revolutions: 4.0, n_phases: 16,
     grid: {thrust_max_N: [0.17e-3, 0.20e-3, 0.22e-3, 0.225e-3, 0.2285e-3, 0.2325e-3,
                           0.235e-3, 0.24e-3, 0.25e-3, 0.26e-3, 0.28e-3, 0.30e-3]}}
  - {label: "one-period tilt 0-45 deg", incl1_deg: 45.0,
     grid: {thrust_max_N: [2.0e-3, 2.3e-3, 2.4e-3, 2.46e-3, 2.505e-3, 2.55e-3, 2.6e-3,
                           2.7e-3, 2.8e-3, 3.0e-3, 3.2e-3, 3.4e-3]}}
