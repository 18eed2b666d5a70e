"""raildyn.studies: analyses built on many runs or on both models.

They sit above :mod:`raildyn.simulation` and :mod:`raildyn.tfr` and below
:mod:`raildyn.validation` and the command line; nothing below imports them.

* :mod:`~raildyn.studies.critical_speed`: critical speed by bisection and by a
  speed ramp (inertial-frame or track-following model);
* :mod:`~raildyn.studies.sweep`: hunting against speed, one Dask task per speed;
* :mod:`~raildyn.studies.linear`: the linearised inertial-frame model and its
  root locus;
* :mod:`~raildyn.studies.compare`: one case in both models, overlaid.
"""
