"""
The reference case and its animation
====================================

The wheelset in its bogie frame (gauge 1067 mm, rails inclined 1:20, r0 = 0.425 m,
Polach creep forces) at a constant 15 m/s over a 5 mm lateral kink of the track at
x = 20 m, which ``raildyn demo`` runs for 10 s. Here the run is shortened to 3 s of
simulated time (a few seconds of wall time): the kink is reached at 1.3 s and the first
hunting cycles that follow it are shown.
"""

import raildyn as rd
from raildyn.results.plots import plot_overview

model = rd.vehicles.wheelset_in_bogie()
scenario = rd.scenarios.ConstantSpeed(15.0, rd.scenarios.reference_disturbance())
results = rd.simulate(model, scenario, t_end=3.0)
print(results)

# %%
# Speed, lateral displacements, yaw angles and normal forces against distance:
plot_overview(results, "reference_overview.png")

# %%
# Frequency, wavelength and damping of the wheelset's lateral motion after the kink
# (too few cycles in 3 s for a firm verdict; the full 10 s run gives one):
try:
    print(results.oscillation_metrics(equilibrium=0.005))
except rd.RaildynError as why:
    print("not enough oscillation:", why)

# %%
# The animation ``raildyn demo`` writes (a few frames at a low resolution here): the
# cross-section on both rails with the real profiles to scale, each contact enlarged
# with its normal (red) and lateral creep (green) force, the plan view, and cursors on
# the speed and lateral-displacement histories.
results.animate("reference_animation.gif", fps=5.0, max_frames=12, dpi=50)
