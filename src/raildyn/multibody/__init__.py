"""raildyn.multibody"""
