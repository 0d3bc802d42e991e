"""The car's actuator limits between a controller and the vehicle: a limiter FMU."""
