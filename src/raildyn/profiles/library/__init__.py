"""raildyn.profiles.library"""
