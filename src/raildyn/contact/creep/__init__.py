"""raildyn.contact.creep"""
