"""pentsim: a cycle-approximate Pentium MMX (P55C) simulator for MASM listings."""
