# Example 1 of Han, Liu, Su et al., Sci China Inf Sci 66:222203 (2023), with
# the bounding estimation of the last step (39) replaced by the Nussbaum-type
# law of Wen, Zhou, Liu, Su (IEEE TAC 56(7), 2011) "under the same condition
# and parameters": the paper's Fig. 4. gamma_N defaults to psi. Everything
# else is scenarios/example1.yaml.
name: example1_nussbaum
description: Two coupled second-order subsystems with saturated inputs and exosystem disturbances.

parameters:
  theta1: 1          # the plant's truth, unknown to the controller
  theta2: 1

plant:
  states:
    x11: {init: 1,    rate: "x12 + theta1*x11^2"}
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
  last_step: nussbaum          # w = N(X) wbar, N(X) = X^2 cos(X), X' = gamma_N wbar z (Fig. 4)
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

# Tighter than cfii's default rtol 1e-6, at little cost. In the first
# 0.1 s the Nussbaum gain swings v between the input limits every few
# milliseconds (|w| up to 4e6), and that amplifies local errors by about
# 1e3: at rtol 1e-6 the e_j end 1.8e-3 away from a tight solution, 1.9e-4
# at 1e-7. The step size is set by a lightly damped closed-loop mode near
# 770 rad/s, not by the tolerance, so rtol 1e-9 takes 35 % more steps than
# 1e-6 (48302 against 35715) and lands within 4.0e-6 (docs/accuracy.md,
# dev/accuracy.py).
solver: {rtol: 1e-9}

# The bound 0.02 of Example 1 does not hold with the Nussbaum law: measured
# max |e| on [10, 20] is 0.128 (s1) and 0.087 (s2) (docs/results.md). These
# bounds record that measurement with a margin.
expect:
  - {signal: s1.e, after: 10, max_abs: 0.15}
  - {signal: s2.e, after: 10, max_abs: 0.1}
