# Right-hand-side case for tests/reference: one second-order subsystem with
# regressors in both channels (q = 1 and q = 2), observers on both channels
# (the second's truth is a van der Pol oscillator), a known term, per-channel
# gain overrides, non-default tau, tau_alpha, thhat0, etahf0 and gamma_N.
name: rhs_n2
description: One second-order subsystem, both channels with regressors and observers.

parameters:
  a1: 0.8
  a2: -0.6
  a3: 0.3

plant:
  states:
    x1: {init: 0.4, rate: "x2 + a1*x1^2 + d1"}
    x2: {init: 0, rate: "u + a2*sin(x1) + a3*x2 + 0.5*x1*x2 + d2"}
  inputs:
    u: {limit: 2.5}

disturbances:
  d1: {W: [[0, 1.5], [-1.5, 0]], C: [1, 0], init: [0.2, 0.1]}
  d2:
    states:
      p1: {init: 0.1, rate: "p2"}
      p2: {init: 0.3, rate: "-2*p1 + p2*(1 - p1^2)"}
    output: "p1"

controller:
  tau: 0.8
  tau_alpha: 0.02
  defaults: {k: [4, 5, 6], c: 4, eps: 1.6, gamma: 1.5, sigma: 0.03, h: 4, psi: 5e-3, Psi: 0.02, vartheta: 0.03}
  subsystems:
    - name: s
      input: u
      yr: "0.4*sin(1.3*t)"
      yr_dot: "0.52*cos(1.3*t)"
      chihat0: 1.2
      gamma_N: 0.05
      channels:
        - state: x1
          phi: ["x1^2"]
          gamma: 3
          disturbance: {W: [[0, 1.5], [-1.5, 0]], C: [1, 0], Gamma: [3, 1], etahf0: [0.05, -0.02]}
        - state: x2
          phi: ["sin(x1)", "x2"]
          thhat0: [0.1, -0.2]
          f: "0.5*x1*x2"
          k: 7
          sigma: 0.05
          disturbance: {W: [[0, 1], [-2, 0]], C: [1, 0], Gamma: [4, 2]}

time: {end: 1, step: 0.01}
