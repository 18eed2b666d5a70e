"""
Inertial frame against track following (TFR)
=============================================

The same wheelset in its bogie frame in the two formulations, over the same 5 mm
lateral kink at 15 m/s: raildyn's inertial-frame model (contact as constraints, the
profiles evaluated where the wheels touch) and the conventional track-following
model (small motions about a frame moving at the prescribed speed, contact data
interpolated from a table made from the same profiles). ``raildyn compare v15`` runs
10 s; this example 3 s (the kink is reached at 1.3 s).
"""

import matplotlib.pyplot as plt

import raildyn as rd
from raildyn.railway.irregularities import LateralRamp
from raildyn.studies import compare
from raildyn.tfr.simulate import simulate_tfr

kink = rd.scenarios.reference_disturbance()
inertial = rd.simulate(
    rd.vehicles.wheelset_in_bogie(), rd.scenarios.ConstantSpeed(15.0, kink), t_end=3.0
)
table, note = compare.reference_table()
tfr_model = compare.tfr_model_for(compare.load_case("v15"), table)
tfr = simulate_tfr(
    tfr_model, 15.0, 3.0, disturbance=LateralRamp(kink.amplitude, kink.at, kink.length)
)
print(note)

# %%
# Lateral displacement of the wheelset and lateral creep force on the right wheel:
fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 5.5), layout="constrained")
for results, label in ((inertial, "inertial frame"), (tfr, "TFR")):
    axes[0].plot(results.distance, results.series("wheelset lateral displacement") * 1e3,
                 label=label)  # fmt: skip
    axes[1].plot(results.distance, results.series("lateral creep force", "right") / 1e3,
                 label=label)  # fmt: skip
axes[0].set_ylabel("wheelset lateral\ndisplacement (mm)")
axes[1].set_ylabel("lateral creep force,\nright wheel (kN)")
axes[1].set_xlabel("distance (m)")
axes[0].legend()
