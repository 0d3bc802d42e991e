"""Many rides: sweeps on Dask, sensitivity, optimisation, comparisons, paper reproductions and
step-size convergence.
"""
