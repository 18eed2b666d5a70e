"""Results of simulations: named variables with SI units, metrics, writers, plots.

* :mod:`~raildyn.results.variables`: the catalogue of output variables.
* :mod:`~raildyn.results.dataset`: :class:`Results`, an :class:`xarray.Dataset`
  looked up by long name, written atomically to netCDF and CSV, plotted.
* :mod:`~raildyn.results.metrics`: frequency, wavelength, damping ratio,
  growth rate, limit-cycle amplitude, phase lag, stability verdict, slip.
* :mod:`~raildyn.results.writers`: atomic file writers.
* :mod:`~raildyn.results.plots`: matplotlib (Agg) figures.
"""

from raildyn.results.dataset import Failure, Results
from raildyn.results.metrics import (
    InsufficientOscillationError,
    OscillationMetrics,
    StabilityVerdict,
    damping_ratio,
    dominant_frequency,
    growth_rate,
    limit_cycle_amplitude,
    logarithmic_decrement,
    oscillation_metrics,
    phase_lag,
    slip_distance,
    stability_verdict,
    wavelength,
)
from raildyn.results.variables import CONTACTS, VARIABLES, Variable, lookup

__all__ = [
    "CONTACTS",
    "VARIABLES",
    "Failure",
    "InsufficientOscillationError",
    "OscillationMetrics",
    "Results",
    "StabilityVerdict",
    "Variable",
    "damping_ratio",
    "dominant_frequency",
    "growth_rate",
    "limit_cycle_amplitude",
    "logarithmic_decrement",
    "lookup",
    "oscillation_metrics",
    "phase_lag",
    "slip_distance",
    "stability_verdict",
    "wavelength",
]
