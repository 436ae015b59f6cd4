# Paper-reproduction report (python -m pipeline report): one page per paper, figures redrawn
# from the stored Parquet results and rerun recordings. Figure kinds: lines (x vs y, one line
# per `hue` value), bar (aggregate y per x: mean, count, ok_rate), heatmap (pivot x, y, value),
# series (time histories of labelled cases, read back from their .rrd recordings).
# `where` filters rows by column values; `status` defaults to ok. Axis units come from the
# dataset; `xscale`/`yscale` with an explicit label only change the display unit.
pages:
  hydraulics:
    title: "Pseudo-dynamic simulation method solving hydraulic stationary problems"
    studies: [hydraulic_relief, hydraulic_circuit]
    intro: >-
      Simplified system (section 4, figure 1) and five-capacity circuit (section 5,
      figure 11), solved by the paper's explicit pseudo-dynamic method and its peers.
      Run `python -m pipeline experiment=hydraulic_qu` and
      `experiment=hydraulic_valve_map` for the sweep figures.
    figures:
      - name: fig03_10_histories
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
