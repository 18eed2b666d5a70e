"""raildyn.scenarios"""
