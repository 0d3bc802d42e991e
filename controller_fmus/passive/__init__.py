"""The passive controller: no command at all (the baseline car)."""
