"""Co-simulation: scenario files, the fmpy-based master, sweeps and their results."""
