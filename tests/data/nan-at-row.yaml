# A test scenario (tests/cli.sh): Example 1 whose x11 rate uses a signal
# that is not finite for |t - tbad| < 1e-10 only, so that the integrator's
# steps miss it and the output row at t = tbad hits it.
# Example 1 of Han, Liu, Su et al., Sci China Inf Sci 66:222203 (2023),
# section 5.1, eq. (51)-(52), with the paper's gains, initial conditions,
# exosystems and saturation limits. The paper does not print its references:
# y_{1,r} = y_{2,r} = sin(t) is used here.
name: example1
description: Two coupled second-order subsystems with saturated inputs and exosystem disturbances.

parameters:
  tbad: 1.5
  theta1: 1          # the plant's truth, unknown to the controller
  theta2: 1

signals:
  root: "sqrt((t - tbad)^2 - 1e-20)"

plant:
  states:
    x11: {init: 1,    rate: "x12 + theta1*x11^2 + 0*root"}
    x12: {init: -0.5, rate: "u1 + d1"}
    x21: {init: -1,   rate: "x22 + d2"}
    x22: {init: 0,    rate: "u2 + theta2*x11*x21"}
  inputs:
    u1: {limit: 80}
    u2: {limit: 170}

disturbances:
  d1:                          # eta' = W eta + varpi(t), d = C eta  (52)
    W: [[0, 1], [-1, 0]]
    C: [1, 0]
    init: [1, 2]
    varpi: ["sin(5*t)", "0"]
  d2:
    W: [[0, 1], [-1, 0]]
    C: [1, 0]
    init: [-1, 0]
    varpi: ["0", "cos(5*t)"]

controller:
  adaptation: ii               # the paper's I&I law
  last_step: bounding          # the bounding estimation law (39)
  tau: 1                       # error and regressor filters
  tau_alpha: 0.01              # virtual-control filters
  defaults: {k: 5, c: 5, eps: 1.5, gamma: 2, sigma: 0.01, h: 5, psi: 1e-4, Psi: 0.01, vartheta: 0.01}
  subsystems:
    - name: s1
      input: u1
      yr: "sin(t)"
      yr_dot: "cos(t)"
      channels:
        - state: x11
          phi: ["x11^2"]
        - state: x12
          disturbance: {W: [[0, 1], [-1, 0]], C: [1, 0], Gamma: [2, 0]}
    - name: s2
      input: u2
      yr: "sin(t)"
      yr_dot: "cos(t)"
      channels:
        - state: x21
          disturbance: {W: [[0, 1], [-1, 0]], C: [1, 0], Gamma: [2, 0]}
        - state: x22
          phi: ["x11*x21"]

time: {end: 20, step: 0.01}

expect:
  - {signal: s1.e, after: 10, max_abs: 0.02}
  - {signal: s2.e, after: 10, max_abs: 0.02}
