"""GPS-free tracking filters."""
