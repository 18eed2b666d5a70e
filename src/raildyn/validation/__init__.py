"""The validation report: every reference case, the cross-checks, ``report.md`` and
``validation.json`` (``raildyn validate --out DIR``); see :mod:`raildyn.validation.cases`."""
