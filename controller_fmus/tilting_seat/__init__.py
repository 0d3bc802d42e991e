"""Tilting-seat controller: tilt into the curve by a fraction of the lateral specific force."""
