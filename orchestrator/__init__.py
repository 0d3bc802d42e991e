"""Co-simulation master, FMU build pipeline, scenarios and the ``mscosim`` command line."""
