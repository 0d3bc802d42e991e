"""Active anti-roll controller: roll angle and roll-rate feedback through a limited actuator."""
