"""A scenario's open-loop commands as an FMU (steering table, speed profile and its speed
controller): the source that makes an exported system self-contained."""
