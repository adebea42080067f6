"""The 500 Hz flight loop: estimation, control, the compiled core and its numba geodesy."""
