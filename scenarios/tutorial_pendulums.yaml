# Two inverted pendulums coupled by a spring, each hinged on a parked cart and
# driven by a torque motor at its pivot (the decentralized-control benchmark,
# e.g. Spooner and Passino, IEEE TAC 44(11), 1999, with pivot friction and a
# vibrating floor added). Built step by step in docs/tutorial.md.
#
#   J_j om_j' = m_j g r sin(th_j) - c_j om_j + (spring torque) - m_j r cos(th_j) a(t) + u_j
#
# Subsystem p_j: channel 1 th_j (th_j' = om_j), channel 2 om_j (torque form,
# controller.inertia = diag(J1, J2)). Unknown: m_j g r and c_j (the regressor)
# and the floor acceleration a(t) (its frequency is known: the observer).
name: tutorial_pendulums
description: Two spring-coupled inverted pendulums on parked carts, one torque motor at each pivot.

parameters:            # the truth; the controller sees only what its expressions use
  g: 9.81              # gravity (m/s^2)
  r: 0.5               # pivot to centre of mass (m)
  m1: 2                # pendulum masses (kg): unknown to the controller
  m2: 2.5
  J1: 0.5              # inertias about the pivots (kg m^2): known
  J2: 0.625
  ks: 100              # spring constant (N/m): known
  l: 0.5               # distance between the pivots (m)
  b: 0.4               # natural length of the spring (m)
  c1: 0.2              # pivot friction (N m s): unknown
  c2: 0.3

signals:               # net torque on each pendulum (N m); uses the disturbance a, so it is truth only
  T1: "m1*g*r*sin(th1) - c1*om1 - ks*r^2/4*(sin(th1) - sin(th2)) + ks*r/2*(l - b) - m1*r*cos(th1)*a + u1"
  T2: "m2*g*r*sin(th2) - c2*om2 - ks*r^2/4*(sin(th2) - sin(th1)) - ks*r/2*(l - b) - m2*r*cos(th2)*a + u2"

plant:
  states:
    th1: {init: 0.2,   rate: "om1"}     # angle from upright (rad)
    om1: {init: 0,     rate: "T1/J1"}   # angular rate (rad/s)
    th2: {init: -0.15, rate: "om2"}
    om2: {init: 0,     rate: "T2/J2"}
  inputs:
    u1: {limit: 20}                     # motor torque limits (N m)
    u2: {limit: 20}

disturbances:
  a:                                    # floor acceleration (m/s^2), a = C eta
    W: [[0, 4], [-4, 0]]                # a 4 rad/s vibration ...
    C: [1, 0]
    init: [1.5, 0]                      # ... of amplitude 1.5 m/s^2
    varpi: ["0", "0.5*sin(11*t)"]       # plus something the model does not know

controller:
  inertia: [[J1, 0], [0, J2]]           # J_j om_j' = u_j + ...: last channels in torque form
  # Tuned in docs/tutorial.md, steps 5 to 8. c = (s+1)^3 is Hurwitz; chihat0: 1
  # below, not the paper's 0. The paper's Example 1 values were k: 5, eps: 1.5, h: 5.
  defaults: {k: 20, c: [3, 3, 1], eps: 5, gamma: 2, sigma: 0.01, h: 20, psi: 1e-4, Psi: 0.01, vartheta: 0.01}
  subsystems:
    - name: p1
      input: u1
      chihat0: 1                        # not the paper's 0: see step 5
      yr: "0.1*sin(t)"
      yr_dot: "0.1*cos(t)"
      channels:
        - state: th1                    # th1' = om1: nothing unknown
        - state: om1                    # J1 om1' = u1 + f + theta^T phi + d
          f: "-ks*r^2/4*(sin(th1) - sin(th2)) + ks*r/2*(l - b)"
          phi: ["sin(th1)", "om1"]      # theta = [m1*g*r, -c1]
          disturbance: {W: [[0, 4], [-4, 0]], C: [1, 0], Gamma: [4, 1]}   # knows the 4 rad/s only
    - name: p2
      input: u2
      chihat0: 1
      yr: "-0.1*sin(t)"
      yr_dot: "-0.1*cos(t)"
      channels:
        - state: th2
        - state: om2
          f: "-ks*r^2/4*(sin(th2) - sin(th1)) - ks*r/2*(l - b)"
          phi: ["sin(th2)", "om2"]
          disturbance: {W: [[0, 4], [-4, 0]], C: [1, 0], Gamma: [4, 1]}

time: {end: 10, step: 0.01}

# Measured with these gains: max |e| after 5 s is 0.0037 (p1) and 0.0042 (p2).
expect:
  - {signal: p1.e, after: 5, max_abs: 0.01}
  - {signal: p2.e, after: 5, max_abs: 0.01}
