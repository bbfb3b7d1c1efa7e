# expect-status: 3
# expect-message: the scenario must be a mapping, not a scalar
# expect-at: 4:1
just a string