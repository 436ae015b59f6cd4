# Headline cases of the Brescia indexing cam (paper sec. 6.1, fig. 4-5, Table I): Table I
# values with g1 = 0.8 deg and g2 = 0, inverter at 1500 rpm synchronous speed, and the same
# drive without backlash to show what g1 adds.
# The paper prints no numeric platform acceleration (fig. 5 is a plot; Delta = 0.2 rad/s^2
# compares with its measurement), so there are no paper rows for outputs; the inputs it
# states (Table I, g1, g2) are the defaults of conf/task/cam_indexing.yaml.
defaults:
  - /task@params: cam_indexing
  - _self_
task: cam_indexing
params: {}
cases:
  - {label: "Table I, g1=0.8deg"}
  - {label: "Table I, no backlash", g1_deg: 0.0}
paper: []
