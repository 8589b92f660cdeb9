"""The exact phase portrait of the aphelion map: periodic orbits, barriers, chaos, measure."""
