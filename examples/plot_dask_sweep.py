"""
A speed sweep on Dask
=====================

Constant-speed runs after a lateral kink at several speeds, one Dask task each
(``raildyn sweep 15 20 25`` on the command line; ``scheduler`` can also be the
address of a ``distributed`` cluster). Each run's wheelset lateral motion is
classified (stable, unstable, limit cycle) from the growth of its oscillation
envelope. ``raildyn sweep`` runs 8 s per speed; here 2 s with a kink at 3 m, on
threads so that the workers share the compiled kernels (a few seconds per run).
"""

import raildyn as rd
from raildyn.studies.sweep import speed_sweep, write_sweep

kink = rd.scenarios.LateralKink(0.005, at=3.0)
points = speed_sweep([15.0, 25.0, 35.0], t_end=2.0, disturbance=kink, scheduler="threads")
for point in points:
    print(f"{point.speed:5.1f} m/s  {point.verdict:12s}  growth rate {point.growth_rate}")

# %%
# ``write_sweep`` writes the table (CSV, JSON) and the growth rate against speed:
written = write_sweep(points, ".")
for path in written:
    if path.suffix != ".png":
        path.unlink()  # keep the example folder clean; the figure goes to the gallery
