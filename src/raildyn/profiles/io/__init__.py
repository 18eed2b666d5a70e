"""raildyn.profiles.io"""
