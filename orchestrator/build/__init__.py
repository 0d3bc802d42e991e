"""Building the project's FMUs (pythonfmu) and users' script FMUs.
"""
