"""raildyn.tfr"""
