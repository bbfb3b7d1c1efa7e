# Three subsystems of orders 1, 2 and 3: two regressor entries in one channel,
# a known term, observers of a linear and of a general (van der Pol) exosystem,
# and channels without any model. For the closed-loop tests.
parameters:
  tha1: 0.8
  tha2: -0.5
  thc: 0.3
plant:
  states:
    xa:  {init: 0.3, rate: "ua + tha1*xa + tha2*sin(xa)"}
    xb1: {init: -0.2, rate: "xb2 + db"}
    xb2: {init: 0, rate: "ub + xa*xb1"}
    xc1: {init: 0.1, rate: "xc2"}
    xc2: {init: 0, rate: "xc3 + thc*xc2^2"}
    xc3: {init: 0, rate: "uc + dc"}
  inputs:
    ua: {limit: 40}
    ub: {limit: 60}
    uc: {limit: 200}
disturbances:
  db:
    W: [[0, 2], [-2, 0]]
    C: [1, 0]
    init: [0.3, 0]
  dc:
    states:
      p1: {init: 0.2, rate: "p2"}
      p2: {init: 0.1, rate: "-p1 + 0.5*p2*(1 - p1^2)"}
    output: "p1"
controller:
  defaults: {k: 4, c: 4, eps: 1.5, gamma: 2, h: 5, psi: 1e-3}
  subsystems:
    - name: A
      input: ua
      chihat0: 1
      yr: "0.3*sin(t)"
      yr_dot: "0.3*cos(t)"
      channels:
        - {state: xa, phi: ["xa", "sin(xa)"]}
    - name: B
      input: ub
      chihat0: 1
      yr: "0.2*cos(t)"
      yr_dot: "-0.2*sin(t)"
      k: [4, 4, 8]
      channels:
        - state: xb1
          disturbance: {W: [[0, 2], [-2, 0]], C: [1, 0], Gamma: [3, 1]}
        - {state: xb2, f: "xa*xb1"}
    - name: C
      input: uc
      chihat0: 1
      c: [4, 6, 4, 1]           # (s + 1)^4: Hurwitz in the sense of (48)
      yr: "0.2*sin(0.5*t)"
      yr_dot: "0.1*cos(0.5*t)"
      channels:
        - {state: xc1}
        - {state: xc2, phi: ["xc2^2"]}
        - state: xc3
          disturbance: {W: [[0, 1], [-1, 0]], C: [1, 0], Gamma: [3, 2]}
time: {end: 10, step: 0.01}
