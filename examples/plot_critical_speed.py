"""
The critical speed three ways
=============================

The speed above which the wheelset hunts, found

1. from the eigenvalues of the linearised inertial-frame model (the speed at which the
   hunting eigenvalue's real part crosses zero; and of the track-following model for
   comparison);
2. by bisection over constant-speed runs after a 2 mm lateral disturbance (a run is
   unstable when its oscillation envelope grows);
3. from a ramp: the speed decreasing slowly from a limit cycle, the critical speed
   read where the envelope of the oscillation peaks.

``raildyn validate`` runs the time-domain methods on the inertial-frame model
(``docs/validation.md``). To take seconds here they run on the cheap track-following
(TFR) model, with 6 s constant-speed runs, a 1 m/s bisection tolerance and a 24 s ramp
from 25 m/s at -0.25 m/s²; the linear scan uses a coarse grid of speeds.
"""

import matplotlib.pyplot as plt
import numpy as np

import raildyn as rd
from raildyn.studies import compare, linear
from raildyn.studies import critical_speed as cs
from raildyn.tfr import linear as tfr_linear

inertial = rd.vehicles.wheelset_in_bogie(constant_speed=15.0)
table, note = compare.reference_table()
tfr = compare.tfr_model_for(compare.load_case("v15"), table)

# %%
# 1. Linear: real part of the hunting eigenvalue against speed.
linear_vc, boundaries = linear.critical_speed(inertial, (10.0, 40.0), grid=7, tolerance=0.05)
tfr_vc = tfr_linear.critical_speed(tfr, (2.0, 60.0), grid=30, persistent=True)
print(f"linear, inertial frame: {linear_vc:.2f} m/s; linear, TFR: {tfr_vc:.2f} m/s")

speeds = np.linspace(10.0, 40.0, 7)
real = [linear.hunting_real_part(inertial, v) for v in speeds]
fig, ax = plt.subplots(figsize=(6, 3.5), layout="constrained")
ax.plot(speeds, real, "o-")
ax.axhline(0.0, color="0.5", lw=0.8)
ax.axvline(linear_vc, color="tab:red", ls="--", label=f"critical {linear_vc:.1f} m/s")
ax.set_xlabel("speed (m/s)")
ax.set_ylabel("hunting eigenvalue,\nreal part (1/s)")
ax.legend()

# %%
# 2. Bisection over constant-speed runs (TFR model).
constant, ramp = cs.tfr_runners(tfr, t_end=6.0, disturbance_amplitude=0.002)
bisection = cs.bisection_critical_speed(constant, 15.0, 35.0, tolerance=1.0)
print(
    f"bisection: {bisection.critical_speed:.2f} m/s (stable at {bisection.stable_speed:.2f}, "
    f"unstable at {bisection.unstable_speed:.2f} m/s, {len(bisection.runs)} runs)"
)

# %%
# 3. Ramp: from 25 m/s (above the critical speed, hunting) down at 0.25 m/s² (TFR model).
trace = ramp(25.0, 0.25, 24.0)
result = cs.ramp_critical_speed(trace)
print(f"ramp: {result.critical_speed:.2f} m/s")
fig, ax = plt.subplots(figsize=(6, 3.5), layout="constrained")
ax.plot(trace.speed, trace.lateral * 1e3, lw=0.8)
ax.axvline(result.critical_speed, color="tab:red", ls="--", label="envelope maximum")
ax.invert_xaxis()
ax.set_xlabel("speed (m/s), decreasing")
ax.set_ylabel("wheelset lateral\ndisplacement (mm)")
ax.legend()
