# A plant whose rate becomes NaN at t = 0.3 (sqrt of a negative number): the
# run must stop with a solver failure that names the signal and the time.
plant:
  states:
    x1: {init: 0, rate: "x2 + sqrt(0.3 - t)"}
    x2: {init: 0, rate: "u"}
  inputs:
    u: {limit: 10}
controller:
  subsystems:
    - name: s1
      input: u
      yr: "0"
      yr_dot: "0"
      channels: [{state: x1}, {state: x2}]
time: {end: 1, step: 0.01}
