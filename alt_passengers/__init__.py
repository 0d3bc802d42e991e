"""Alternative passenger models with the 12-DOF passenger's ports, one package per FMU.
"""
