# expect-status: 3
# expect-message: missing required section 'controller'
# expect-at: 4:1
parameters:
  a: 0.5
plant:
  states:
    x1: {init: 0.2, rate: "x2 + a*x1^2"}
    x2: {init: 0, rate: "u + d1"}
  inputs:
    u: {limit: 50}
disturbances:
  d1:
    W: [[0, 1], [-1, 0]]
    C: [1, 0]
    init: [0.5, 0]
time: {end: 2, step: 0.01}
expect:
  - {signal: s1.e, after: 1, max_abs: 1}
