"""A route-following driver (pure pursuit and a PI speed controller): core and FMU adapter."""
