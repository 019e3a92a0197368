"""Finite elements of the guideway: Hermite shape functions, element matrices, assembly."""
