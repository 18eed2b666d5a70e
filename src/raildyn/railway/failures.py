"""What an integrator failure means physically, where that is known.

The integrator reports what it sees ("Required step size is less than spacing
between numbers", a fixed point that did not converge, a profile coordinate
outside its domain); the user wants to know what happened to the vehicle.
:func:`explain_failure` reads the cause and the last accepted state and puts the
physical reading first, keeping the integrator's own words in brackets:

* some part of a wheel overlaps its rail at the last state
  (:class:`~raildyn.railway.penetration.PenetrationCheck`): the flange (or another
  part of the profile) passed through the rail;
* a surface parameter left its profile's domain: the wheel ran off its profile;
* the creep/normal-force fixed point did not converge;
* the step size collapsed with none of the above: said as such.
"""

from __future__ import annotations

import numpy as np

STEP_COLLAPSE = ("less than spacing between numbers", "below min_step")
PROFILE_EXIT = {"outside the wheel profile": "wheel", "outside the rail profile": "rail"}
FIXED_POINT = "fixed-point iteration"


def explain_failure(cause: str, check=None, state=None) -> str:
    """The failure ``cause`` of an integration, read physically where that is known.

    Parameters
    ----------
    cause
        The integrator's message (``IntegrationError.cause``).
    check
        The run's :class:`~raildyn.railway.penetration.PenetrationCheck`, or ``None``.
    state
        ``(t, y)`` of the last accepted state, or ``None``.

    Returns
    -------
    str
        The physical reading followed by ``(integrator: cause)``, or ``cause``
        unchanged when nothing more is known.
    """
    if check is not None and state is not None and np.all(np.isfinite(state[1])):
        worst = check.worst(state[1])
        if worst is not None and worst.depth > check.tolerance:
            return f"{check.describe(state[0], state[1])} (integrator: {cause})"
    for text, surface in PROFILE_EXIT.items():
        if text in cause:
            return (
                f"the contact point ran off the {surface} profile: the wheel left the part "
                f"of the {surface} profile the model covers (a lateral excursion larger than "
                f"the profiles, or the wheel climbing the rail) (integrator: {cause})"
            )
    if FIXED_POINT in cause:
        return (
            "the creep forces could not be made consistent with the normal forces (their "
            "fixed-point iteration did not converge): the contact is near lift-off or the "
            f"creep forces change faster than the step can follow (integrator: {cause})"
        )
    if any(text in cause for text in STEP_COLLAPSE):
        return (
            "the integrator's step size collapsed: the motion changes faster at this state "
            "than any step can follow; no wheel passes through its rail there and every "
            f"contact point is on its profiles (integrator: {cause})"
        )
    return cause
