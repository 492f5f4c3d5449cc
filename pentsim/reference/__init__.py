"""Numpy references: exact fixed-point twins of the asm listings, and float ideals."""
