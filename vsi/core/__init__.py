"""Jitted kernels: they take NumPy arrays, floats and ints only, and run whole time loops."""
