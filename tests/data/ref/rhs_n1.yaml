# Right-hand-side case for tests/reference: two first-order subsystems whose
# channels are coupled through a known, non-diagonal inertia M (docs/model.md
# section 6 with n_j = 1, so a_j = yr_dot_j), regressors (q = 2 and q = 1), an
# observer on one channel, a known term on one channel, small input limits.
name: rhs_n1
description: Two first-order subsystems, M-weighted last step, regressors, one observer.

parameters:
  M11: 2
  M12: 0.4
  M22: 1.5
  det: M11*M22 - M12^2
  th1: 0.7
  th2: -0.4

plant:
  states:
    w1: {init: 0.3, rate: "(M22*F1 - M12*F2)/det"}
    w2: {init: -0.2, rate: "(M11*F2 - M12*F1)/det"}
  inputs:
    u1: {limit: 2}
    u2: {limit: 3}

disturbances:
  d1: {W: [[0, 1], [-1, 0]], C: [1, 0], init: [0.5, 0], varpi: ["0", "0.1*sin(3*t)"]}

signals:
  F1: "u1 + th1*w1 + th2*sin(w1) - 0.5*w2 + d1"
  F2: "u2 + th2*w2*abs(w2) + 0.2*cos(t)"

controller:
  inertia: [[M11, M12], [M12, M22]]
  defaults: {k: 4, c: 3, eps: 1.5, gamma: 2, sigma: 0.02, h: 5, psi: 1e-2, Psi: 0.05, vartheta: 0.05, gamma_N: 0.1}
  subsystems:
    - name: a
      input: u1
      yr: "0.5*sin(t)"
      yr_dot: "0.5*cos(t)"
      chihat0: 1
      channels:
        - state: w1
          phi: ["w1", "sin(w1)"]
          f: "-0.5*w2"
          disturbance: {W: [[0, 1], [-1, 0]], C: [1, 0], Gamma: [2, 1]}
    - name: b
      input: u2
      yr: "0.3*cos(2*t)"
      yr_dot: "-0.6*sin(2*t)"
      chihat0: 1
      channels:
        - state: w2
          phi: ["abs(w2)*w2"]
          thhat0: [0.1]

time: {end: 1, step: 0.01}
