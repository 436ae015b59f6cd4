defaults:
  - /task@params: demo
  - _self_
params: {a: 3.0}
cases:
  - {label: x1, x: 1.0}
  - {label: x2, x: 2.0}
  - {label: boom, mode: raise}
grid:
  x: {start: -1.0, stop: 1.0, num: 5}
paper:
  - {case: x1, column: y, paper: 3.0, unit: m, rtol: 1.0e-9, source: "closed form",
     kind: by_construction}
  - {case: x2, column: y, paper: 12.5, unit: m, atol: 0.1, source: "off on purpose",
     kind: prediction}
