"""Runtime: the ctypes binding, simulations, trim, plots and the command line (``python -m runtime``)."""
