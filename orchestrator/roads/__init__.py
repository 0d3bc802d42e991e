"""Routes: a road centre line (geometry, readers) and a speed policy along it."""
