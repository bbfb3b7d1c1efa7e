# Trajectory case for tests/reference: three inputs, three subsystems of order
# 3, a regressor (unknown parameters) in every channel, disturbance observers
# of dimension 2 (harmonic exosystems) and 3 (harmonic plus bias, or three
# modes), c = (s + 1)^4 (docs/model.md section 10), chihat0 = 1 (section 5),
# input limits that the initial transient reaches. The outputs start on their
# references, with yr_dot(0) = 0: with alpha^f(0) = 0 (section 5) and
# tau_alpha = 0.01 any initial alpha_1 is amplified about 100-fold per step of
# the chain, which for n = 3 drives v far beyond any sensible limit.
name: third_order
description: Three third-order subsystems, regressors everywhere, observers of dimension 2 and 3.

parameters:
  ta1: 0.5
  ta2: -0.4
  ta3: 0.3
  tb1: -0.6
  tb2: 0.5
  tb3: -0.3
  tc1: 0.4
  tc2: 0.3
  tc3a: -0.5
  tc3b: 0.2

plant:
  states:
    xa1: {init: 0, rate: "xa2 + ta1*sin(xa1)"}
    xa2: {init: 0, rate: "xa3 + ta2*xa1*xa2"}
    xa3: {init: 0, rate: "ua + ta3*xa3 + da"}
    xb1: {init: 0, rate: "xb2 + tb1*xb1 + db"}
    xb2: {init: 0, rate: "xb3 + tb2*sin(xb2)"}
    xb3: {init: 0, rate: "ub + tb3*xa1*xb3"}
    xc1: {init: 0, rate: "xc2 + tc1*xc1^2/(1 + xc1^2)"}
    xc2: {init: 0, rate: "xc3 + tc2*xc1*xc2 + dc2"}
    xc3: {init: 0, rate: "uc + tc3a*xc3 + tc3b*xb1 + dc3"}
  inputs:
    ua: {limit: 10}
    ub: {limit: 25}
    uc: {limit: 4}

disturbances:
  da: {W: [[0, 2], [-2, 0]], C: [1, 0], init: [0.5, 0]}
  db: {W: [[0, 1, 0], [-1, 0, 0], [0, 0, 0]], C: [1, 0, 1], init: [0.3, 0, 0.2]}
  dc2: {W: [[0, 1.5], [-1.5, 0]], C: [1, 0], init: [0, 0.4], varpi: ["0", "0.05*sin(7*t)"]}
  dc3: {W: [[0, 1, 0], [0, 0, 1], [0, -4, 0]], C: [1, 0, 0], init: [0.2, 0.3, 0]}

controller:
  adaptation: ii
  last_step: bounding
  tau: 1
  tau_alpha: 0.01
  defaults: {k: 5, c: [4, 6, 4, 1], eps: 1.5, gamma: 2, sigma: 0.01, h: 5, psi: 1e-3, Psi: 0.01, vartheta: 0.01}
  subsystems:
    - name: A
      input: ua
      chihat0: 1
      yr: "0.5*(1 - cos(t))"
      yr_dot: "0.5*sin(t)"
      channels:
        - {state: xa1, phi: ["sin(xa1)"]}
        - {state: xa2, phi: ["xa1*xa2"]}
        - state: xa3
          phi: ["xa3"]
          disturbance: {W: [[0, 2], [-2, 0]], C: [1, 0], Gamma: [4, 2]}
    - name: B
      input: ub
      chihat0: 1
      yr: "0.4*sin(t)^2"
      yr_dot: "0.4*sin(2*t)"
      channels:
        - state: xb1
          phi: ["xb1"]
          disturbance: {W: [[0, 1, 0], [-1, 0, 0], [0, 0, 0]], C: [1, 0, 1], Gamma: [3, 1, 1]}
        - {state: xb2, phi: ["sin(xb2)"]}
        - {state: xb3, phi: ["xa1*xb3"]}
    - name: C
      input: uc
      chihat0: 1
      yr: "0.3*(1 - cos(0.8*t))"
      yr_dot: "0.24*sin(0.8*t)"
      channels:
        - {state: xc1, phi: ["xc1^2/(1 + xc1^2)"]}
        - state: xc2
          phi: ["xc1*xc2"]
          disturbance: {W: [[0, 1.5], [-1.5, 0]], C: [1, 0], Gamma: [3, 2]}
        - state: xc3
          phi: ["xc3", "xb1"]
          disturbance: {W: [[0, 1, 0], [0, 0, 1], [0, -4, 0]], C: [1, 0, 0], Gamma: [4, 6, 2]}

time: {end: 5, step: 0.01}
