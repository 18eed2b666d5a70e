"""raildyn.contact"""
