# Headline cases of the Brescia indexing cam (paper sec. 6.1, fig. 4-5, Table I): Table I
# values with g1 = 0.8 deg and g2 = 0, inverter at 1500 rpm synchronous speed, and the same
# drive without backlash to show what g1 adds.
# What the paper states about the indexing cam: the inputs (Table I, g1 = 0.8 deg "by
# considering results of experimental tests", g2 "generally very close to zero", an AC motor
# under open-loop inverter control; these are the defaults of conf/task/cam_indexing.yaml),
# that the backlash g1 "is particularly important when the transmission ratio is high"
# (tau = 1/124 here), and a calibration error Delta = 0.2 rad/s^2 against its measured
# platform acceleration (fig. 5, plots only). There is no measured signal here and no
# printed acceleration value, so Delta and fig. 5 cannot be compared; the rows below are
# the backlash statement (qualitative) and its by-construction counterpart.
defaults:
  - /task@params: cam_indexing
  - _self_
cases:
  - {label: "Table I, g1=0.8deg"}
  - {label: "Table I, no backlash", g1_deg: 0.0}
paper:
  - {case: "Table I, g1=0.8deg", column: backlash_crossed, paper: true, unit: "",
     kind: qualitative, source: "sec. 6.1: g1 = 0.8 deg; 'its value is particularly
     important when the transmission ratio is high' (Table I: tau = 1/124)",
     note: "the reducer dead band is traversed (backlash impacts) in every index cycle"}
  - {case: "Table I, no backlash", column: backlash_crossed, paper: false, unit: "",
     kind: by_construction, source: "follows from the input g1 = 0 (no dead band)",
     note: "counterpart of the row above: without g1 nothing is traversed"}
