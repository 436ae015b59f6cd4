# Paper-reproduction report (python -m pipeline report): one page per paper, figures redrawn
# from the stored Parquet results and rerun recordings. Figure kinds: lines (x vs y, one line
# per `hue` value), bar (aggregate y per x: mean, count, ok_rate), heatmap (pivot x, y, value),
# series (time histories of labelled cases, read back from their .rrd recordings).
# `where` filters rows by column values; `status` defaults to ok; `label_base` is a case's
# label without its sub-grid suffix (for hue). Series figures: `ylog` (true, or a list of
# series names) draws a symmetric-log axis, linear below `linthresh`. Axis units come from the
# dataset; `xscale`/`yscale` with an explicit label only change the display unit.
# `experiment`: the conf/experiment file that produces the figure's rows (paper = the main
# job); a figure whose selected rows cannot show anything (none stored, fewer than half of its
# `study`'s cases, one point per line, a heatmap on one row) is replaced by a note naming
# `python -m pipeline experiment=<experiment>`. Page intros may use `code` spans.
pages:
  hydraulics:
    title: "Pseudo-dynamic simulation method solving hydraulic stationary problems"
    studies: [hydraulic_relief_paper, hydraulic_circuit_paper]
    intro: >-
      Simplified system (section 4, figure 1) and five-capacity circuit (section 5,
      figure 11), solved by the paper's explicit pseudo-dynamic method and its peers.
      Run `python -m pipeline experiment=hydraulic_qu` and
      `experiment=hydraulic_valve_map` for the sweep figures.
    figures:
      - name: fig03_10_histories
        experiment: paper
        title: "Simplified system: pseudo-time histories (figures 3-10)"
        kind: series
        task: hydraulic_relief
        where: {solver: pseudo_dynamic}
        labels: ["fig3 Q_u=0", "fig4 Q_u=0.5 l/s", "fig5 Q_u=2.5 l/s", "fig6 Q_u=5.95 l/s",
                 "fig7 Q_u=7 l/s", "fig8 Q_u=-0.5 l/s", "fig9 Q_u=-2 l/s", "fig10 Q_u=-3 l/s"]
        series: ["pressure/p_C1", "flow"]
        scale: {"pressure/p_C1": 1.0e-6, "flow": 1000.0}
        ylabels: {"pressure/p_C1": "p_C1 [MPa]", "flow": "Q_st, Q_vlp [l/s]"}
        size: [8, 6]
      - name: qu_sweep_pressure
        experiment: hydraulic_qu
        study: hydraulic_relief_qu
        title: "Simplified system: stationary p_C1 against user flow"
        kind: lines
        task: hydraulic_relief
        status: [ok]
        where: {solver: pseudo_dynamic}
        x: Q_u
        y: p_C1
        xscale: 1000.0
        xlabel: "Q_u [l/s]"
        yscale: 1.0e-6
        ylabel: "p_C1 [MPa]"
      - name: qu_sweep_flows
        experiment: hydraulic_qu
        study: hydraulic_relief_qu
        title: "Simplified system: stationary flows against user flow"
        kind: lines
        task: hydraulic_relief
        where: {solver: pseudo_dynamic}
        x: Q_u
        y: [Q_st, Q_vlp, Q_u_delivered]
        xscale: 1000.0
        xlabel: "Q_u [l/s]"
        yscale: 1000.0
        ylabel: "flow [l/s]"
      - name: valve_map_success
        experiment: hydraulic_valve_map
        title: "Valve map: success rate of each solver over Q_n1 x XSV x a_St"
        kind: bar
        task: hydraulic_circuit
        study: hydraulic_valve_map
        status: any
        x: solver
        agg: ok_rate
        ylabel: "fraction of cases converged"
      - name: valve_map_cost
        experiment: hydraulic_valve_map
        title: "Valve map: mean residual evaluations per solver (converged cases)"
        kind: bar
        task: hydraulic_circuit
        study: hydraulic_valve_map
        x: solver
        y: nfev
        agg: mean
        ylabel: "mean nfev"
      - name: valve_map_newton_hybr
        experiment: hydraulic_valve_map
        title: "Valve map: Newton (hybr) success fraction over a_St, on (XSV, Q_n1)"
        kind: heatmap
        task: hydraulic_circuit
        study: hydraulic_valve_map
        status: any
        where: {solver: newton_hybr}
        x: XSV
        y: Q_n1
        value: ok_rate
        xscale: 1000.0
        xlabel: "XSV [mm]"
        yscale: 1000.0
        ylabel: "Q_n1 [l/s]"
        vlabel: "fraction converged"
      - name: valve_map_pd_cost
        experiment: hydraulic_valve_map
        title: "Valve map: log10 steps of the explicit pseudo-dynamic method (a_St = 1)"
        kind: heatmap
        task: hydraulic_circuit
        study: hydraulic_valve_map
        where: {solver: pseudo_dynamic, a_St: 1.0}
        x: XSV
        y: Q_n1
        value: nfev
        vlog10: true
        xscale: 1000.0
        xlabel: "XSV [mm]"
        yscale: 1000.0
        ylabel: "Q_n1 [l/s]"
        vlabel: "log10 nfev"
      - name: valve_map_p_n1
        experiment: hydraulic_valve_map
        title: "Valve map: stationary p_n1 (pseudo-transient, a_St = 1)"
        kind: heatmap
        task: hydraulic_circuit
        study: hydraulic_valve_map
        where: {solver: pseudo_transient, a_St: 1.0}
        x: XSV
        y: Q_n1
        value: p_n1
        vscale: 1.0e-6
        vlabel: "p_n1 [MPa]"
        contour: 20.0e+6
        xscale: 1000.0
        xlabel: "XSV [mm]"
        yscale: 1000.0
        ylabel: "Q_n1 [l/s]"
      - name: fig14_15_circuit
        experiment: paper
        title: "Circuit, fig14-15 SV shut, St shut: pseudo-time histories (figures 14-15)"
        kind: series
        task: hydraulic_circuit
        where: {solver: pseudo_dynamic}
        labels: ["fig14-15 SV shut, St shut"]
        series: ["pressure", "flow"]
        scale: {"pressure": 1.0e-6, "flow": 1000.0}
        ylabels: {"pressure": "pressure [MPa]", "flow": "flow [l/s]"}
        size: [9, 6]
      - name: fig16_17_circuit
        experiment: paper
        title: "Circuit, fig16-17 SV open, St shut: pseudo-time histories (figures 16-17)"
        kind: series
        task: hydraulic_circuit
        where: {solver: pseudo_dynamic}
        labels: ["fig16-17 SV open, St shut"]
        series: ["pressure", "flow"]
        scale: {"pressure": 1.0e-6, "flow": 1000.0}
        ylabels: {"pressure": "pressure [MPa]", "flow": "flow [l/s]"}
        size: [9, 6]
      - name: fig18_19_circuit
        experiment: paper
        title: "Circuit, fig18-19 SV shut, St open: pseudo-time histories (figures 18-19)"
        kind: series
        task: hydraulic_circuit
        where: {solver: pseudo_dynamic}
        labels: ["fig18-19 SV shut, St open"]
        series: ["pressure", "flow"]
        scale: {"pressure": 1.0e-6, "flow": 1000.0}
        ylabels: {"pressure": "pressure [MPa]", "flow": "flow [l/s]"}
        size: [9, 6]
      - name: fig20_21_circuit
        experiment: paper
        title: "Circuit, fig20-21 SV open, St open: pseudo-time histories (figures 20-21)"
        kind: series
        task: hydraulic_circuit
        where: {solver: pseudo_dynamic}
        labels: ["fig20-21 SV open, St open"]
        series: ["pressure", "flow"]
        scale: {"pressure": 1.0e-6, "flow": 1000.0}
        ylabels: {"pressure": "pressure [MPa]", "flow": "flow [l/s]"}
        size: [9, 6]
      - name: fig22_23_circuit
        experiment: paper
        title: "Circuit, fig22-23 Q_n1=2 l/s: pseudo-time histories (figures 22-23)"
        kind: series
        task: hydraulic_circuit
        where: {solver: pseudo_dynamic}
        labels: ["fig22-23 Q_n1=2 l/s"]
        series: ["pressure", "flow"]
        scale: {"pressure": 1.0e-6, "flow": 1000.0}
        ylabels: {"pressure": "pressure [MPa]", "flow": "flow [l/s]"}
        size: [9, 6]
  orbit:
    title: "Optimization of relative orbit transfer with low thrust propulsion"
    studies: [orbit_transfer_paper]
    intro: >-
      Clohessy-Wiltshire and eccentric (true-anomaly) relative dynamics, multiple shooting
      with piecewise-linear controls (the paper's Lagrange polynomials as an option) and RK4 elements, solved by the paper's barrier
      method; each subproblem by Newton steps on the sparse KKT system. 100 kg, Isp 4000 s,
      |u| <= 2 mN. Every case also reports U*, the smallest peak thrust any control needs
      (minimum-norm duality on the linear model). Run
      `python -m pipeline experiment=orbit_nodes` for the node-count sweep and
      `python -m pipeline experiment=orbit_thrust_limit` for the thrust-limit sweep.
    figures:
      - name: fig06_trajectory
        experiment: paper
        title: "Relative trajectories, circular reference (figures 6, 8, 9)"
        kind: path3d
        task: orbit_transfer
        labels: ["fig6 circular tilt 0-30 deg", "fig6 circular tilt 0-35 deg (limit active)",
                 "fig8 circular initialisation", "fig9 radial amplitude 10-100 m"]
        series: "trajectory/relative"
        axes: ["x radial [m]", "y along-track [m]", "z cross-track [m]"]
        size: [8, 7]
      - name: fig07_trajectory
        experiment: paper
        title: "Relative trajectories, eccentric reference (figures 7-9)"
        kind: path3d
        task: orbit_transfer
        labels: ["fig7 eccentric tilt 0-30 deg", "fig8 eccentric initialisation",
                 "fig9 eccentric along-track extent 10-100 m"]
        series: "trajectory/relative"
        axes: ["x radial [m]", "y along-track [m]", "z cross-track [m]"]
        size: [8, 7]
      - name: thrust_histories
        experiment: paper
        title: "Thrust components and magnitude against the 2 mN limit"
        kind: series
        task: orbit_transfer
        labels: ["fig6 circular tilt 0-30 deg", "fig6 circular tilt 0-35 deg (limit active)"]
        series: ["thrust/u", "mass/m"]
        size: [8, 6]
      - name: fig10_multirev
        experiment: paper
        title: "Size x10 in one and in four periods: thrust and mass (figures 9-10)"
        kind: series
        task: orbit_transfer
        labels: ["fig9 radial amplitude 10-100 m", "fig10 radial amplitude 10-100 m four periods"]
        series: ["thrust/u", "mass/m"]
        size: [8, 6]
      - name: barrier_history
        experiment: paper
        title: "Barrier method per outer iteration (limit active case)"
        kind: series
        task: orbit_transfer
        labels: ["fig6 circular tilt 0-35 deg (limit active)"]
        series: ["solver/mu", "solver/cost", "solver/max_violation", "solver/sqp_iterations"]
        ylog: ["solver/mu"]
        linthresh: 1.0e-12
        size: [8, 8]
      - name: thrust_limit
        experiment: orbit_thrust_limit
        title: "J / J_unconstrained - 1 against the margin U_max / U* - 1 (none feasible below 0)"
        kind: lines
        task: orbit_transfer
        study: orbit_thrust_limit
        x: thrust_margin_rel
        y: J_excess_rel
        hue: label_base
        marker: o
        logy: true
        linthresh: 1.0e-9
      - name: nodes_cost
        experiment: orbit_nodes
        title: "Node-count sweep: cost J against the number of phases N"
        kind: lines
        task: orbit_transfer
        study: orbit_nodes
        x: n_phases
        y: J_N2s
        hue: label_base
        marker: "o"
      - name: nodes_size
        experiment: orbit_nodes
        title: "Node-count sweep: NLP variables against N"
        kind: lines
        task: orbit_transfer
        study: orbit_nodes
        x: n_phases
        y: n_nlp_variables
        hue: label_base
        marker: "o"
  apt:
    title: "Multi-body dynamic modelling of the expected performance of APT facilities"
    studies: [apt_static_paper, apt_trolley_paper]
    intro: >-
      Static design calculations (section 4, eqs. 1-15) and a reduced 9-DOF multibody model
      of one loading trolley (section 5). Run `python -m pipeline experiment=apt_regulation`
      (figures 5-8) and `experiment=apt_profile` (speed sweep on the sinusoidal track).
    figures:
      - name: fig05_power
        experiment: apt_regulation
        title: "Power per trolley against speed, no slip (figure 5)"
        kind: lines
        task: apt_static
        study: apt_regulation
        where: {alpha_deg: 0.0}
        x: v
        y: [p_roll, p_air]
        yscale: 1.0e-3
        ylabel: "power per trolley [kW]"
      - name: fig06_alpha_max
        experiment: apt_regulation
        title: "Maximum sideslip angle against speed at full motor power (figure 6)"
        kind: lines
        task: apt_static
        study: apt_regulation
        where: {alpha_deg: 0.0}
        x: v
        y: alpha_max_deg
      - name: fig07_v_max
        experiment: apt_regulation
        title: "Maximum speed against sideslip angle (figure 7, Cardano eqs. 13-15)"
        kind: lines
        task: apt_static
        study: apt_regulation
        where: {v: 0.0}
        x: alpha_deg
        y: v_max
      - name: fig08_arm_force
        experiment: apt_regulation
        title: "Arm axial force at full motor power (figure 8)"
        kind: lines
        task: apt_static
        study: apt_regulation
        where: {alpha_deg: 0.0}
        x: v
        y: [arm_axial_force_full_power, side_force_full_power, centrifugal_force]
        yscale: 1.0e-3
        ylabel: "force [kN]"
      - name: regulation_margin
        experiment: apt_regulation
        title: "Power margin eta_t P_mot - P_tot of the four trolleys (regulation map)"
        kind: heatmap
        task: apt_static
        study: apt_regulation
        x: v
        y: alpha_deg
        value: power_margin
        vscale: 1.0e-3
        vlabel: "margin [kW]"
        contour: 0.0
        status: [ok, infeasible]
      - name: fig10_flat_3deg
        experiment: paper
        title: "Wheel loads and side forces, flat road, 3 deg sideslip (figure 10)"
        kind: series
        task: apt_trolley
        labels: ["fig10 flat 3deg"]
        series: ["wheel/load", "wheel/side_force"]
      - name: fig11_tie_rod_history
        experiment: paper
        title: "Tie-rod force while the sideslip is applied (figure 11)"
        kind: series
        task: apt_trolley
        labels: ["fig11 sideslip 1deg", "fig11 sideslip 2deg", "fig11 sideslip 4deg",
                 "fig11 sideslip 6deg"]
        series: ["steering/tie_rod_force", "wheel/sideslip"]
        size: [8, 6]
      - name: fig11_tie_rod
        experiment: paper
        title: "Tie-rod force against static sideslip (figure 11)"
        kind: lines
        task: apt_trolley
        study: apt_trolley_paper
        where: {profile: flat, steer_mode: sideslip, K_b: 5.0e+7, rail_misalignment: 0.0}
        x: sideslip_static_deg
        y: tie_rod_force_static
        marker: "o"
      - name: fig12_bearings
        experiment: paper
        title: "Largest bearing force against bearing stiffness, 0.2 mm rail misfit (figure 12)"
        kind: bar
        task: apt_trolley
        where: {rail_misalignment: 2.0e-4}
        x: K_b
        y: bearing_force_max_static
      - name: fig13_steer
        experiment: paper
        title: "Tyre steer angle against tie-rod displacement (figure 13)"
        kind: lines
        task: apt_trolley
        study: apt_trolley_paper
        where: {profile: flat, K_b: 5.0e+7}
        x: tie_rod_travel_static
        y: steer_angle_deg
        marker: "o"
      - name: fig14_shaft_torques
        experiment: paper
        title: "Central-shaft torques of the four trolleys, ground frame, sine left track (figure 14)"
        kind: series
        task: apt_trolley
        labels: ["fig15-16 sine left, independent arms", "fig17 sine left, stiff bar",
                 "fig14 sine left, closed track 25 wavelengths"]
        series: ["shaft/torque"]
        size: [8, 6]
      - name: fig15_17_wheels
        experiment: paper
        title: "Left track sinusoidal, 10 km/h: independent arms vs stiff bar (figures 15-17)"
        kind: series
        task: apt_trolley
        labels: ["fig15-16 sine left, independent arms", "fig17 sine left, stiff bar"]
        series: ["wheel/load", "wheel/displacement"]
        size: [8, 6]
      - name: profile_sweep
        experiment: apt_profile
        title: "Wheel-load oscillation against speed on the sinusoidal track"
        kind: lines
        task: apt_trolley
        study: apt_profile
        x: v
        xscale: 3.6
        xlabel: "v [km/h]"
        y: [Fz_left_amp, Fz_right_amp]
        hue: bar_stiffness
        yscale: 1.0e-3
        ylabel: "load amplitude [kN]"
      - name: profile_ratio
        experiment: apt_profile
        title: "Right/left wheel-load oscillation ratio against speed"
        kind: lines
        task: apt_trolley
        study: apt_profile
        x: v
        xscale: 3.6
        xlabel: "v [km/h]"
        y: Fz_amp_ratio_right_left
        hue: bar_stiffness
  cam:
    title: "A characterization of cam transmissions through identification of lumped parameters"
    studies: [cam_follower_paper, cam_indexing_paper, cam_identify_paper]
    intro: >-
      LARM cam-follower test-bed model (figure 7, eqs. 17-18, Table II) with unilateral
      contact, Brescia indexing cam (figure 4, eqs. 14-15, Table I) with backlash, and the
      8-step identification procedure on virtual experiments. Run
      `python -m pipeline experiment=cam_speeds` and `experiment=cam_identify_sweep` for the
      sweep figures.
    figures:
      - name: follower_histories
        experiment: paper
        title: "Follower acceleration and contact force, 120 / 176 / 250 rpm (figure 8)"
        kind: series
        task: cam_follower
        labels: ["120 rpm", "176 rpm + onset", "250 rpm"]
        series: ["follower/acceleration", "contact/force", "follower/lift"]
        size: [8, 7]
      - name: speed_sweep_acc
        experiment: cam_speeds
        title: "Peak follower acceleration against camshaft speed"
        kind: lines
        task: cam_follower
        study: cam_follower_speeds
        x: speed_rpm
        y: [peak_follower_acc, max_kinematic_acc]
        ylabel: "acceleration [m/s^2]"
        marker: "o"
      - name: speed_sweep_contact
        experiment: cam_speeds
        title: "Minimum contact force against camshaft speed (jump where it reaches 0)"
        kind: lines
        task: cam_follower
        study: cam_follower_speeds
        x: speed_rpm
        y: min_contact_force
        marker: "o"
      - name: drive_speed_sweep
        experiment: cam_speeds
        title: "DC gearmotor drive: cam speed dip and motion margin against set speed (stall below ~100 rpm)"
        kind: lines
        task: cam_follower
        study: cam_follower_drive_speeds
        x: speed_rpm
        y: [min_shaft_speed_ratio, motion_margin]
        ylabel: "ratio [1]"
        marker: "o"
      - name: indexing_histories
        experiment: paper
        title: "Indexing cam: platform acceleration and motor speed, with and without backlash"
        kind: series
        task: cam_indexing
        labels: ["Table I, g1=0.8deg", "Table I, no backlash"]
        series: ["platform/acceleration", "motor/speed"]
        size: [8, 5]
      - name: indexing_peaks
        experiment: cam_speeds
        title: "Indexing cam: platform acceleration peak against motor speed"
        kind: lines
        task: cam_indexing
        study: cam_indexing_loads
        x: motor_speed_rpm
        y: peak_platform_acc
        hue: added_inertia
        marker: "o"
      - name: identify_errors
        experiment: cam_identify_sweep
        title: "Identification: largest tuned-parameter error against noise level"
        kind: lines
        task: cam_identify
        study: cam_identify_sweep
        status: [ok, not_converged]
        x: noise_level
        y: max_tuned_rel_error
        hue: n_tuned
        marker: "o"
      - name: identify_history
        experiment: paper
        title: "Identification: calibration error Delta per iteration"
        kind: series
        task: cam_identify
        labels: ["Table II truth, 1% noise"]
        series: ["identification/delta_rms"]
  robot:
    title: "A multi-objective optimization design for a 4R service robot"
    studies: [robot_design_paper]
    intro: >-
      SIDEMAR 4R arm: reach, mass, compliant displacements, path time and head injury
      criterion (eqs. 1-22), scalarised and solved by SLSQP from the Table I design, and a
      NSGA-II Pareto front (pymoo). Run `python -m pipeline experiment=robot_weights` for the
      weight and bound sweeps and the Pareto front.
    figures:
      - name: fig04_objectives
        experiment: paper
        title: "Normalised objectives per SLSQP iteration, equal weights (figure 4)"
        kind: series
        task: robot_design
        status: [ok, infeasible, not_converged]
        labels: ["optimum, equal weights"]
        series: ["objectives", "scalarised"]
        ylog: true
        linthresh: 0.01
        size: [9, 7]
      - name: fig05_constraints
        experiment: paper
        title: "Constraints per iteration (figure 5)"
        kind: series
        task: robot_design
        status: [ok, infeasible, not_converged]
        labels: ["optimum, equal weights"]
        series: ["constraints"]
      - name: fig06_design
        experiment: paper
        title: "Design variables per iteration (figure 6)"
        kind: series
        task: robot_design
        status: [ok, infeasible, not_converged]
        labels: ["optimum, equal weights"]
        series: ["design/lengths", "design/areas"]
        size: [8, 6]
      - name: pareto_mass_hic
        experiment: robot_weights
        title: "Pareto front (NSGA-II): mass against HIC objective, coloured by reach objective"
        kind: scatter
        task: robot_design
        table: pareto
        status: [ok, infeasible, not_converged]
        x: f2_mass
        y: f7_hic
        hue: f1_reach
      - name: pareto_reach_time
        experiment: robot_weights
        title: "Pareto front (NSGA-II): reach against path-time objective"
        kind: scatter
        task: robot_design
        table: pareto
        status: [ok, infeasible, not_converged]
        x: f1_reach
        y: f6_time
        hue: f2_mass
