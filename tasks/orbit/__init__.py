"""Task orbit_transfer: relative dynamics, multiple shooting, barrier NLP solver."""
