"""The five lines of the design notes: the reference case at 25 m/s over a 5 mm kink.

Run ``python examples/five_lines.py [T_END]``; CI runs it with a short end time
(``T_END = 0.5`` s). The default 10 s shows the damped hunting after the kink at
x = 20 m (reached at 0.8 s); the plot goes to ``five_lines.png``.
"""

import sys

import raildyn as rd

t_end = float(sys.argv[1]) if len(sys.argv) > 1 else 10.0

model = rd.vehicles.wheelset_in_bogie()  # the reference case
scenario = rd.scenarios.ConstantSpeed(
    speed=25.0, disturbance=rd.scenarios.LateralKink(0.005, at=20.0)
)
results = rd.simulate(model, scenario, t_end=t_end)
results.plot("wheelset lateral displacement", x="distance", out="five_lines.png")

print(results)
