"""Post-processing and references: the monolithic reference ODE, head motion, ISO 2631-1 doses
and plots.
"""
