"""
Traction and braking: the speed profile is an output
====================================================

In the inertial-frame model the axle torque is the input and the forward speed, the
wheel spin and the slip follow from the creep forces. The thesis's sequence is 31 s
long (``examples/scenarios/traction_braking.toml``); this example keeps its shape at a
tenth of the length: +5000 N m of traction for 1 s from 10 m/s, 0.5 s without torque,
then -5000 N m of braking for 1 s (a few seconds of wall time).
"""

import matplotlib.pyplot as plt

import raildyn as rd
from raildyn.railway.reference_case import REFERENCE_NOMINAL_RADIUS
from raildyn.scenarios.summaries import segment_summaries

torque = [(0.0, 5000.0), (1.0, 5000.0), (1.0, 0.0), (1.5, 0.0), (1.5, -5000.0), (2.5, -5000.0)]
scenario = rd.scenarios.TorqueSequence(initial_speed=10.0, points=torque)
results = rd.simulate(rd.vehicles.wheelset_in_bogie(), scenario, t_end=2.5)

# %%
# Speed, spin and longitudinal creep force against time:
fig, axes = plt.subplots(3, 1, sharex=True, figsize=(7, 7), layout="constrained")
axes[0].plot(results.time, results.series("forward speed"))
axes[0].set_ylabel("forward speed (m/s)")
axes[1].plot(results.time, results.series("wheelset spin speed"))
axes[1].set_ylabel("spin speed (rad/s)")
for side in ("right", "left"):
    axes[2].plot(results.time, results.series("longitudinal creep force", side) / 1e3, label=side)
axes[2].set_ylabel("longitudinal creep\nforce (kN)")
axes[2].set_xlabel("time (s)")
axes[2].legend()

# %%
# Distance, revolutions and slip over each torque phase (slip < 0: the wheel turns
# more than it rolls, as under traction):
for phase in segment_summaries(results, [0.0, 1.0, 1.5, 2.5], REFERENCE_NOMINAL_RADIUS):
    print(phase)
