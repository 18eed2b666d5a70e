"""raildyn.results"""
