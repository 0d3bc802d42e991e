"""Controllers against motion sickness, one package per FMU, and their shared port table and
actuator model.
"""
