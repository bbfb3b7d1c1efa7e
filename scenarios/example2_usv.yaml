# Example 2 of Han, Liu, Su et al., Sci China Inf Sci 66:222203 (2023),
# section 5.2: the fully actuated CyberShip II (Skjetne, Fossen, Kokotovic,
# Automatica 41, 2005), eq. (53)-(54), in the design coordinates of
# controller.md section 7, with van der Pol disturbances (mu_j = j) and the
# paper's gains, initial states and input limits. The paper does not print
# its reference; eta_r(t) = [sin(wr t), 1 - cos(wr t), 0.3 sin(wr t)] with
# wr = 0.5 rad/s is used.
# This is Controller 2 (I&I adaptation); Controller 1 is the same file run
# with --set controller.adaptation=lyapunov.
name: example2_usv
description: CyberShip II trajectory tracking; M and C(nu) known, D(nu) unknown.

parameters:
  m: 23.8
  Iz: 1.76
  xg: 0.046
  Xud: -2.0
  Yvd: -10.0
  Yrd: 0.0
  Nrd: -1.0
  M11: m - Xud
  M22: m - Yvd
  M23: m*xg - Yrd
  M33: Iz - Nrd
  detM: M22*M33 - M23^2
  Xu: -0.72253
  Xuu: -1.32742
  Xuuu: -5.86643
  Yv: -0.88965
  Yvv: -36.47287
  Yrv: -0.805
  Yr: -7.250
  Yvr: -0.845
  Yrr: -3.450
  Nv: 0.03130
  Nvv: 3.95645
  Nrv: 0.130
  Nr: -1.900
  Nvr: 0.080
  Nrr: -0.750
  wr: 0.5                       # reference frequency (rad/s)

plant:
  states:                       # eta = [x, y, psi], nu = [u, v, r]
    x:   {init: 0.8, rate: "cos(psi)*u - sin(psi)*v"}
    y:   {init: 1,   rate: "sin(psi)*u + cos(psi)*v"}
    psi: {init: 0.1, rate: "r"}
    u:   {init: -0.3, rate: "F1/M11"}          # nu' = M^-1 (-C nu - D nu + tau + tau_d)
    v:   {init: 0.6,  rate: "(M33*F2 - M23*F3)/detM"}
    r:   {init: 0.2,  rate: "(M22*F3 - M23*F2)/detM"}
  inputs:
    tau1: {limit: 60}
    tau2: {limit: 60}
    tau3: {limit: 5}

disturbances:                   # tau_d,j = eta_{j,1} of a van der Pol oscillator, mu_j = j
  d1:
    states:
      q11: {init: 0.2, rate: "q12"}
      q12: {init: 0.5, rate: "-1*q11 + q12*(1 - q11^2)"}
    output: "q11"
  d2:
    states:
      q21: {init: 0.6, rate: "q22"}
      q22: {init: -0.3, rate: "-2*q21 + q22*(1 - q21^2)"}
    output: "q21"
  d3:
    states:
      q31: {init: 0, rate: "q32"}
      q32: {init: 0.7, rate: "-3*q31 + q32*(1 - q31^2)"}
    output: "q31"

signals:
  # reference and tracking errors in the earth frame (eta - eta_r)
  xr: "sin(wr*t)"
  yr: "1 - cos(wr*t)"
  psir: "0.3*sin(wr*t)"
  xrd: "wr*cos(wr*t)"
  yrd: "wr*sin(wr*t)"
  psird: "0.3*wr*cos(wr*t)"
  ex: "x - xr"
  ey: "y - yr"
  epsi: "psi - psir"
  # the design coordinates: e_b = J(psi)^T (eta - eta_r), with e_b' = nu + f_1
  eb1: "cos(psi)*ex + sin(psi)*ey"
  eb2: "-sin(psi)*ex + cos(psi)*ey"
  f11: "-(cos(psi)*xrd + sin(psi)*yrd) + r*eb2"
  f12: "-(-sin(psi)*xrd + cos(psi)*yrd) - r*eb1"
  # C(nu) nu, known to the controller (54)
  Cnu1: "(-M22*v - M23*r)*r"
  Cnu2: "M11*u*r"
  Cnu3: "(M22*v + M23*r)*u - M11*u*v"
  # the truth: D(nu) nu and the total force of each row
  Dnu1: "-(Xu*u + Xuu*abs(u)*u + Xuuu*u^3)"
  Dnu2: "-((Yv + Yvv*abs(v) + Yrv*abs(r))*v + (Yr + Yvr*abs(v) + Yrr*abs(r))*r)"
  Dnu3: "-((Nv + Nvv*abs(v) + Nrv*abs(r))*v + (Nr + Nvr*abs(v) + Nrr*abs(r))*r)"
  F1: "-Cnu1 - Dnu1 + tau1 + d1"
  F2: "-Cnu2 - Dnu2 + tau2 + d2"
  F3: "-Cnu3 - Dnu3 + tau3 + d3"

controller:
  adaptation: ii                # Controller 2
  last_step: bounding
  tau: 1
  tau_alpha: 0.01
  inertia: [[M11, 0, 0], [0, M22, M23], [0, M23, M33]]
  defaults: {k: [5, 5, 10], c: 5, eps: 1.5, gamma: 3, sigma: 0.01, h: 10, Psi: 0.01, vartheta: 0.01}
  subsystems:
    - name: surge
      input: tau1
      yr: "0"
      yr_dot: "0"
      psi: 1e-7
      channels:
        - {state: eb1, f: f11}
        - state: u
          f: "-Cnu1"
          phi: ["u", "abs(u)*u", "u^3"]
          disturbance: {W: [[0, 1], [-1, 0]], C: [1, 0], Gamma: [5, 5]}
    - name: sway
      input: tau2
      yr: "0"
      yr_dot: "0"
      psi: 1e-3
      channels:
        - {state: eb2, f: f12}
        - state: v
          f: "-Cnu2"
          phi: ["v", "abs(v)*v", "abs(r)*v", "r", "abs(v)*r", "abs(r)*r"]
          disturbance: {W: [[0, 1], [-2, 0]], C: [1, 0], Gamma: [5, 5]}
    - name: yaw
      input: tau3
      yr: "0"
      yr_dot: "0"
      psi: 1e-4
      channels:
        - {state: epsi, f: "-psird"}
        - state: r
          f: "-Cnu3"
          phi: ["v", "abs(v)*v", "abs(r)*v", "r", "abs(v)*r", "abs(r)*r"]
          disturbance: {W: [[0, 1], [-3, 0]], C: [1, 0], Gamma: [20, 10]}

time: {end: 30, step: 0.01}
output:
  settle: 20
