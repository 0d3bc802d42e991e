"""What leaves a run: result files, output-path checks, SSP archives and the container.
"""
