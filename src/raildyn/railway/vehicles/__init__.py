"""raildyn.railway.vehicles"""
