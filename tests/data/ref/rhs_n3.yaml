# Right-hand-side case for tests/reference: one third-order subsystem with a
# regressor in every channel (q = 2, 1, 1), an observer of dimension 2 on
# channel 1 and of dimension 3 on channel 3, a known term on channel 2, and the
# binomial c = (s + 1)^4.
name: rhs_n3
description: One third-order subsystem, observers of dimension 2 and 3.

parameters:
  b1: 0.5
  b2: -0.7
  b3: 0.4
  b4: 0.2

plant:
  states:
    x1: {init: 0.2, rate: "x2 + b1*x1 + b2*sin(x1) + d1"}
    x2: {init: 0, rate: "x3 + b3*x1*x2 - 0.3*cos(x1)"}
    x3: {init: 0, rate: "u + b4*x3*abs(x3) + d3"}
  inputs:
    u: {limit: 1.5}

disturbances:
  d1: {W: [[0, 1], [-1, 0]], C: [1, 0], init: [0.3, 0]}
  d3: {W: [[0, 1, 0], [-4, 0, 0], [0, 0, -0.5]], C: [1, 0, 1], init: [0.2, 0, 0.3], varpi: ["0.05*sin(5*t)", "0", "0"]}

controller:
  defaults: {k: 4, c: [4, 6, 4, 1], eps: 1.5, gamma: 2, h: 5, psi: 1e-2, vartheta: 0.02}
  subsystems:
    - name: s
      input: u
      yr: "0.3*sin(t)"
      yr_dot: "0.3*cos(t)"
      chihat0: 0.8
      channels:
        - state: x1
          phi: ["x1", "sin(x1)"]
          disturbance: {W: [[0, 1], [-1, 0]], C: [1, 0], Gamma: [2, 1]}
        - state: x2
          phi: ["x1*x2"]
          f: "-0.3*cos(x1)"
        - state: x3
          phi: ["x3*abs(x3)"]
          disturbance: {W: [[0, 1, 0], [-4, 0, 0], [0, 0, -0.5]], C: [1, 0, 1], Gamma: [3, 2, 1]}

time: {end: 1, step: 0.01}
