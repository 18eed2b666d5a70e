"""2-D wheel and rail profiles: quintic splines, fitting, transforms, readers, library."""

from raildyn.profiles.fitting import SPLINE_ORDER, estimate_noise, fit_profile
from raildyn.profiles.profile import Profile, ProfileKind

__all__ = ["SPLINE_ORDER", "Profile", "ProfileKind", "estimate_noise", "fit_profile"]
