"""
The five lines
==============

The reference case (a narrow-gauge wheelset in its bogie frame) at a constant 25 m/s
over a 5 mm lateral kink of the track at x = 20 m, reached at 0.8 s. These are the five
lines of the README, as written there (the test suite checks that they are the same and
runs them). 1.5 s of simulated time take a few seconds of wall time and show the first
swing after the kink; ``t_end=10.0`` shows the whole damped response.

Run it with ``python examples/five_lines.py``; the plot goes to ``lateral.png``.
"""

import raildyn as rd
model = rd.vehicles.wheelset_in_bogie()                  # the reference case
scenario = rd.scenarios.ConstantSpeed(speed=25.0, disturbance=rd.scenarios.LateralKink(0.005, at=20.0))
results = rd.simulate(model, scenario, t_end=1.5)
results.plot("wheelset lateral displacement", x="distance", out="lateral.png")

# %%
# The results hold every output variable with its unit:
print(results)
