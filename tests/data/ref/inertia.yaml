# Trajectory case for tests/reference: two second-order subsystems whose last
# channels are coupled through a known, non-diagonal, symmetric positive
# definite inertia M (docs/model.md section 6): M [w1; w2]' = u + Phi theta +
# f + d, p_j' = w_j. Regressors in both force rows, a known spring term,
# observers on both force rows.
name: inertia
description: Two coupled second-order subsystems with a non-diagonal input inertia M.

parameters:
  M11: 2
  M12: 0.6
  M22: 1.2
  det: M11*M22 - M12^2
  a1: -0.8           # the truth, unknown to the controller
  b1: 0.5
  a2: -0.6

plant:
  states:
    p1: {init: 0.5, rate: "w1"}
    p2: {init: -0.3, rate: "w2"}
    w1: {init: 0, rate: "(M22*F1 - M12*F2)/det"}
    w2: {init: 0, rate: "(M11*F2 - M12*F1)/det"}
  inputs:
    u1: {limit: 15}
    u2: {limit: 10}

disturbances:
  d1: {W: [[0, 1], [-1, 0]], C: [1, 0], init: [0.5, 0]}
  d2: {W: [[0, 2], [-2, 0]], C: [1, 0], init: [0, 0.3], varpi: ["0", "0.05*sin(5*t)"]}

signals:
  F1: "u1 + a1*w1 + b1*sin(p1) - 0.4*p1 + d1"
  F2: "u2 + a2*abs(w2)*w2 - 0.3*p2 + d2"

controller:
  inertia: [[M11, M12], [M12, M22]]
  defaults: {k: 5, c: 5, eps: 1.5, gamma: 2, sigma: 0.01, h: 5, psi: 1e-3, Psi: 0.01, vartheta: 0.01}
  subsystems:
    - name: a
      input: u1
      yr: "0.5*sin(t)"
      yr_dot: "0.5*cos(t)"
      chihat0: 1
      channels:
        - {state: p1}
        - state: w1
          f: "-0.4*p1"
          phi: ["w1", "sin(p1)"]
          disturbance: {W: [[0, 1], [-1, 0]], C: [1, 0], Gamma: [2, 1]}
    - name: b
      input: u2
      yr: "0.3*cos(t)"
      yr_dot: "-0.3*sin(t)"
      chihat0: 1
      channels:
        - {state: p2}
        - state: w2
          f: "-0.3*p2"
          phi: ["abs(w2)*w2"]
          disturbance: {W: [[0, 2], [-2, 0]], C: [1, 0], Gamma: [3, 1]}

time: {end: 5, step: 0.01}
