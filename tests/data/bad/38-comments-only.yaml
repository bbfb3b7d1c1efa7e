# expect-status: 3
# expect-message: the scenario is empty
# expect-at: none
# nothing here
