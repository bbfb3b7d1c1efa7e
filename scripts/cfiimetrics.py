"""Signal helpers shared by scripts/results.py and the plot scripts (pure
Python, no packages needed)."""


def lowpass(t, x, tau):
    """The command filter (6), tau y' + y = x with y(0) = x(0), on the samples
    (t, x) by the trapezoidal rule: what the filtered-disturbance observer
    (15)/(31) estimates is the disturbance seen through this filter."""
    y = [x[0]]
    for k in range(1, len(t)):
        a = (t[k] - t[k - 1]) / (2 * tau)
        y.append(((1 - a) * y[-1] + a * (x[k] + x[k - 1])) / (1 + a))
    return y
