"""EN 15302 Annex E: equivalent conicity of the nine reference Δr functions.

Data: tests/data/en15302_annexE (see tests/data/PROVENANCE.md): Δr(y) in mm on
the grids listed there, reference tan γe against amplitude 1.0 to 7.5 mm.
The standard's tolerance is ± min(0.05, 0.5 tan γe); we ask for ± 0.01.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from raildyn.contact.characteristics import equivalent_conicity_en15302
from raildyn.errors import ParameterError

DATA = Path(__file__).resolve().parents[1] / "data" / "en15302_annexE"

# Grid of each Δr file (first and last shift, mm; step 0.1 mm): PROVENANCE.md.
GRIDS = {
    1: (-6.8, 6.8),
    2: (-6.8, 6.8),
    3: (-6.8, 6.8),
    4: (-7.1, 7.1),
    5: (-6.8, 6.8),
    6: (-6.9, 6.8),
    7: (-6.8, 6.7),
    8: (-7.1, 7.0),
    9: (-6.8, 6.8),
}
# Amplitudes whose turning points lie outside the stored Δr range.
UNREACHABLE = {(5, 6), (6, 6), (7, 6)}


def load_case(case: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    delta_r = np.loadtxt(DATA / f"dr_ce_E{case}.dat") * 1e-3
    first, last = GRIDS[case]
    count = round((last - first) / 0.1) + 1
    shifts = (first + 0.1 * np.arange(count)) * 1e-3
    assert shifts.size == delta_r.size
    reference = np.loadtxt(DATA / f"ben_E{case}.dat")
    return shifts, delta_r, reference


@pytest.mark.parametrize("case", sorted(GRIDS))
def test_annex_e_conicity(case):
    shifts, delta_r, reference = load_case(case)
    for amplitude in (1, 2, 3, 4, 5, 6):
        ref = reference[np.argmin(np.abs(reference[:, 0] - amplitude)), 1]
        if (case, amplitude) in UNREACHABLE:
            with pytest.raises(ParameterError, match="amplitude"):
                equivalent_conicity_en15302(shifts, delta_r, amplitude * 1e-3)
            continue
        got = equivalent_conicity_en15302(shifts, delta_r, amplitude * 1e-3)[0]
        assert abs(got - ref) <= 0.01, f"E{case} at {amplitude} mm: {got:.4f} vs {ref:.3f}"
