# expect-status: 3
# expect-message: time.end (2) must be after time.start (2)
# expect-at: 31:23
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
controller:
  tau: 1
  tau_alpha: 0.01
  defaults: {k: 5, c: 5, eps: 1.5, gamma: 2, h: 5}
  subsystems:
    - name: s1
      input: u
      yr: "0.5*sin(t)"
      yr_dot: "0.5*cos(t)"
      channels:
        - state: x1
          phi: ["x1^2"]
        - state: x2
          disturbance: {W: [[0, 1], [-1, 0]], C: [1, 0], Gamma: [2, 0]}
time: {start: 2, end: 2, step: 0.01}
expect:
  - {signal: s1.e, after: 1, max_abs: 1}
