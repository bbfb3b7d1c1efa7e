# The command filter (6) on a known input: the regressor of channel 1 is the
# exogenous state s = sin(t), so its filtered copy must follow
# tau phif' + phif = sin(t), phif(0) = 0, whatever the controller does.
plant:
  states:
    s:  {init: 0, rate: "cos(t)"}
    x1: {init: 0.1, rate: "x2"}
    x2: {init: 0, rate: "u + 0.1*s"}
  inputs:
    u: {limit: 100}
controller:
  tau: 0.7
  subsystems:
    - name: s1
      input: u
      yr: "0"
      yr_dot: "0"
      channels:
        - state: x1
          phi: ["s"]
        - state: x2
time: {end: 5, step: 0.05}
