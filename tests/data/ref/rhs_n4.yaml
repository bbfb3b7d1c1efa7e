# Right-hand-side case for tests/reference: a fourth-order subsystem (c =
# (s + 1)^5, per-step k) and a second-order one; regressors with q = 1 and 2
# (one regressor entry a constant), observers of dimension 1, 2 and 3, known
# terms depending on t and on the other subsystem's states.
name: rhs_n4
description: Subsystems of orders 4 and 2.

parameters:
  c1: 0.3
  c2: -0.5
  c3: 0.6
  c4: 0.25
  c5: -0.4

plant:
  states:
    x1: {init: 0.1, rate: "x2 + c1*x1"}
    x2: {init: 0, rate: "x3 + c2*x2*x1 + d2"}
    x3: {init: 0, rate: "x4 + 0.2*sin(t)*x3"}
    x4: {init: 0, rate: "u1 + c3*x4 + c4*x1*x3 + d4"}
    q1: {init: -0.2, rate: "q2 + c5*sin(q1)"}
    q2: {init: 0, rate: "u2 + 0.5*x1*q2 + dq"}
  inputs:
    u1: {limit: 4}
    u2: {limit: 1}

disturbances:
  d2: {W: [[0, 2], [-2, 0]], C: [1, 0], init: [0.1, 0.2]}
  d4: {W: [[0, 1, 0], [0, 0, 1], [0, -1, 0]], C: [1, 0, 0], init: [0.1, 0.2, 0]}
  dq: {W: [[-1]], C: [1], init: [0.5]}

controller:
  defaults: {k: 3, eps: 1.3, gamma: 1, sigma: 0.01, h: 6, psi: 2e-3, Psi: 0.01, vartheta: 0.05}
  subsystems:
    - name: A
      input: u1
      c: [5, 10, 10, 5, 1]
      k: [3, 3, 4, 4, 5]
      yr: "0.2*sin(0.7*t)"
      yr_dot: "0.14*cos(0.7*t)"
      chihat0: 1
      channels:
        - {state: x1, phi: ["x1"]}
        - state: x2
          phi: ["x2*x1", "1"]
          disturbance: {W: [[0, 2], [-2, 0]], C: [1, 0], Gamma: [2, 2]}
        - {state: x3, f: "0.2*sin(t)*x3"}
        - state: x4
          phi: ["x4", "x1*x3"]
          disturbance: {W: [[0, 1, 0], [0, 0, 1], [0, -1, 0]], C: [1, 0, 0], Gamma: [3, 3, 1]}
    - name: B
      input: u2
      c: 4
      yr: "0.1"
      yr_dot: "0"
      chihat0: 1.5
      channels:
        - {state: q1, phi: ["sin(q1)"]}
        - state: q2
          f: "0.5*x1*q2"
          disturbance: {W: [[-1]], C: [1], Gamma: [1.5]}

time: {end: 1, step: 0.01}
