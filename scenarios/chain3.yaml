# A third-order chain with one saturated input, written by a new user from
# docs/model.md and docs/tutorial.md alone: unknown parameters in channels 2
# and 3, a harmonic disturbance with its observer in channel 3, the binomial
# c of (s + 1)^4 and chihat0: 1 (docs/model.md section 10). It starts on its
# reference with yr_dot(0) = 0: for n >= 3 the virtual-control filters start
# at 0, and an initial offset of 0.01 already drives the start-up out of
# bounds (docs/model.md section 5).
name: chain3
description: Third-order single-input chain, unknown parameters in channels 2 and 3, harmonic disturbance.

parameters:
  th1: 0.5            # truth, unknown to the controller
  th2: -2

plant:
  states:
    x1: {init: 0, rate: "x2"}
    x2: {init: 0, rate: "x3 + th1*x2^2"}
    x3: {init: 0, rate: "u + th2*sin(x1) + d"}
  inputs:
    u: {limit: 10}

disturbances:
  d: {W: [[0, 3], [-3, 0]], C: [1, 0], init: [0.5, 0], varpi: ["0", "0.1*sin(7*t)"]}

controller:
  adaptation: ii
  last_step: bounding
  tau: 1
  tau_alpha: 0.01
  defaults: {k: 20, c: [4, 6, 4, 1], eps: 3, gamma: 2, sigma: 0.01, h: 5, psi: 1e-4, Psi: 0.01, vartheta: 0.01}
  subsystems:
    - name: s1
      input: u
      chihat0: 1
      yr: "0.5*(1 - cos(t))"      # yr(0) = 0 = x1(0), yr_dot(0) = 0
      yr_dot: "0.5*sin(t)"
      channels:
        - state: x1
        - state: x2
          phi: ["x2^2"]
        - state: x3
          phi: ["sin(x1)"]
          disturbance: {W: [[0, 3], [-3, 0]], C: [1, 0], Gamma: [4, 0]}

time: {end: 20, step: 0.01}
expect:
  - {signal: s1.e, after: 10, max_abs: 0.01}
