"""The adapter that turns a physics core into a pythonfmu co-simulation slave.

Each model's slave script subclasses :class:`~mscosim_slave.core_slave.CoreSlave`. The build
(:mod:`orchestrator.build.fmu_build`) bundles this package into every FMU under a name unique to
that FMU, so FMUs of different versions never share a cached module in one process.
"""
