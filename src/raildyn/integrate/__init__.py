"""raildyn.integrate"""
