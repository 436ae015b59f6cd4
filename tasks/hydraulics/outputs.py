"""Declared scalar outputs of the hydraulics tasks: the columns of their results datasets.

One ``Output(name, dtype, unit, nullable)`` per scalar a case may return; generated from
the nightly suite's results and the task code. ``nullable=False``: every ok case has it.
Changing a declaration changes the dataset schema: bump the task's version with it.
"""

from tasks.result import Output

HYDRAULIC_RELIEF_OUTPUTS: tuple[Output, ...] = (
    Output('p_C1', 'float', 'Pa', nullable=False),
    Output('Q_st', 'float', 'm^3/s', nullable=False),
    Output('Q_vlp', 'float', 'm^3/s', nullable=False),
    Output('X_rv', 'float', 'm', nullable=False),
    Output('Q_u_delivered', 'float', 'm^3/s', nullable=False),
    Output('Q_u_deficit', 'float', 'm^3/s', nullable=False),
    Output('cavitating', 'bool', '', nullable=False),
    Output('vlp_open', 'bool', '', nullable=False),
    Output('st_reversed', 'bool', '', nullable=False),
    Output('p_C1_above_p_S', 'bool', '', nullable=False),
    Output('flow_imbalance', 'float', 'm^3/s', nullable=False),
    Output('FRV0', 'float', 'N', nullable=False),
    Output('stability_ratio', 'float', '1', nullable=False),
    Output('pseudo_time', 'float', 's', nullable=False),
)

HYDRAULIC_CIRCUIT_OUTPUTS: tuple[Output, ...] = (
    Output('p_n1', 'float', 'Pa', nullable=False),
    Output('p_2', 'float', 'Pa', nullable=False),
    Output('p_n2', 'float', 'Pa', nullable=False),
    Output('p_A', 'float', 'Pa', nullable=False),
    Output('p_B', 'float', 'Pa', nullable=False),
    Output('Q_vlp', 'float', 'm^3/s', nullable=False),
    Output('Q_sm', 'float', 'm^3/s', nullable=False),
    Output('Q_svp', 'float', 'm^3/s', nullable=False),
    Output('Q_st', 'float', 'm^3/s', nullable=False),
    Output('Q_sa', 'float', 'm^3/s', nullable=False),
    Output('Q_ab', 'float', 'm^3/s', nullable=False),
    Output('Q_br', 'float', 'm^3/s', nullable=False),
    Output('Q_sb', 'float', 'm^3/s', nullable=False),
    Output('Q_ar', 'float', 'm^3/s', nullable=False),
    Output('X_rv', 'float', 'm', nullable=False),
    Output('X_svp', 'float', 'm', nullable=False),
    Output('vlp_open', 'bool', '', nullable=False),
    Output('rq2_regulating', 'bool', '', nullable=False),
    Output('njev', 'int', '1', nullable=False),
    Output('gershgorin_ratio', 'float', '1', nullable=False),
    Output('imbalance_n1', 'float', 'm^3/s', nullable=False),
    Output('imbalance_2', 'float', 'm^3/s', nullable=False),
    Output('imbalance_n2', 'float', 'm^3/s', nullable=False),
    Output('imbalance_A', 'float', 'm^3/s', nullable=False),
    Output('imbalance_B', 'float', 'm^3/s', nullable=False),
)
