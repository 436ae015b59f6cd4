# Regression tolerances (python -m pipeline regress). A float column passes when
# |new - baseline| <= atol + rtol * |baseline|, atol in the column's own SI unit.
# Statuses, strings, booleans and integer counts (iterations, nfev) always compare exactly.
# Tasks are deterministic (same params, same result, bit for bit), so the defaults are tight;
# they leave room only for BLAS/libm differences between machines of the same kind.
default: {rtol: 1.0e-9, atol: 1.0e-12}
timing_band: 3.0        # warn when normalised time is outside [1/3, 3] x baseline
tasks:
  demo:
    default: {rtol: 1.0e-12}
  hydraulic_relief:
    default: {rtol: 1.0e-8, atol: 1.0e-12}
    columns:
      residual: {rtol: 0.0, atol: 1.0e-10}   # m^3/s, final flow imbalance
  apt_static:
    default: {rtol: 1.0e-10, atol: 1.0e-9}      # closed form: only libm differences
  apt_trolley:
    default: {rtol: 1.0e-6, atol: 1.0e-6}       # Radau at rtol 1e-8: step sequences may differ
    columns:
      energy_residual: {atol: 1.0e-3}            # J, integrator-tolerance sized by nature
      energy_residual_rel: {atol: 1.0e-6}
      force_balance_residual: {atol: 1.0e-6}     # N
      equilibrium_residual: {atol: 1.0e-6}       # N
      settle_error_rotation: {atol: 1.0e-6}      # rad
      settle_error_translation: {atol: 1.0e-6}   # m
  orbit_transfer:
    default: {rtol: 1.0e-7, atol: 1.0e-15}      # SQP iterates: only libm/BLAS differences
  cam_follower:
    default: {rtol: 1.0e-6, atol: 1.0e-9}       # DOP853 at rtol 1e-7
  cam_indexing:
    default: {rtol: 1.0e-6, atol: 1.0e-9}
  cam_identify:
    default: {rtol: 1.0e-6, atol: 1.0e-9}
  robot_design:
    default: {rtol: 1.0e-6, atol: 1.0e-12}      # SLSQP optimum; BLAS threads can move digits
  robot_design/pareto:                          # per-case table: one row per Pareto design
    default: {rtol: 1.0e-6, atol: 1.0e-12}      # NSGA-II with a seed: same front bit for bit
  hydraulic_circuit:
    default: {rtol: 1.0e-8, atol: 1.0e-12}
    columns:
      residual: {rtol: 0.0, atol: 1.0e-10}       # m^3/s, final flow imbalance
