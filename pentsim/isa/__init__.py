"""The instruction set: operand forms, semantics and timing classes."""
