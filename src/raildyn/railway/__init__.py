"""raildyn.railway"""
