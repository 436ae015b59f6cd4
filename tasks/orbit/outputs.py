"""Declared scalar outputs of the orbit tasks: the columns of their results datasets.

One ``Output(name, dtype, unit, nullable)`` per scalar a case may return; generated from
the nightly suite's results and the task code. ``nullable=False``: every ok case has it.
Changing a declaration changes the dataset schema: bump the task's version with it.
"""

from tasks.result import Output

ORBIT_TRANSFER_OUTPUTS: tuple[Output, ...] = (
    Output('J_N2s', 'float', 'N^2 s', nullable=False),
    Output('J_unconstrained_N2s', 'float', 'N^2 s', nullable=False),
    Output('J_excess_rel', 'float', '1', nullable=False),
    Output('thrust_peak_N', 'float', 'N', nullable=False),
    Output('thrust_peak_unconstrained_N', 'float', 'N', nullable=False),
    Output('thrust_limit_active', 'bool', '', nullable=False),
    Output('max_violation_rel', 'float', '1', nullable=False),
    Output('max_defect', 'float', '1', nullable=False),
    Output('max_continuity_defect', 'float', '1', nullable=False),
    Output('thrust_peak_min_N', 'float', 'N', nullable=False),
    Output('thrust_margin_rel', 'float', '1', nullable=False),
    Output('J_gramian_N2s', 'float', 'N^2 s'),
    Output('thrust_peak_gramian_N', 'float', 'N'),
    Output('propellant_kg', 'float', 'kg', nullable=False),
    Output('delta_v_mps', 'float', 'm/s', nullable=False),
    Output('duration_s', 'float', 's', nullable=False),
    Output('n_nlp_variables', 'int', '1', nullable=False),
    Output('sqp_engine_used', 'str', '', nullable=False),
    Output('segment_mode_used', 'str', ''),
    Output('n_eq_constraints', 'int', '1', nullable=False),
    Output('n_ineq_constraints', 'int', '1', nullable=False),
    Output('n_elements_total', 'int', '1', nullable=False),
    Output('outer_iterations', 'int', '1', nullable=False),
    Output('sqp_iterations', 'int', '1', nullable=False),
    Output('best_violation_rel', 'float', '1', nullable=False),
    Output('linear_miss_m', 'float', 'm'),
    Output('nonlinear_miss_m', 'float', 'm'),
    Output('nonlinear_miss_mps', 'float', 'm/s'),
    # eq. 37 at every instant: node peak beside the dense peak; transcription's own bound
    Output('thrust_peak_nodes_N', 'float', 'N'),
    Output('thrust_peak_min_transcription_N', 'float', 'N'),
    Output('restoration_used', 'bool', ''),
    # multi-revolution transfers against their one-period references
    Output('thrust_peak_min_one_period_N', 'float', 'N'),
    Output('thrust_lower_than_one_period', 'bool', ''),
    Output('propellant_gramian_kg', 'float', 'kg'),
    Output('propellant_gramian_one_period_kg', 'float', 'kg'),
    Output('propellant_close_to_one_period', 'bool', ''),
    # model: nonlinear, against the same NLP on its linearisation
    Output('J_linearised_N2s', 'float', 'N^2 s'),
    Output('J_linearisation_rel', 'float', '1'),
    Output('thrust_peak_linearised_N', 'float', 'N'),
    Output('thrust_peak_linearisation_rel', 'float', '1'),
)
