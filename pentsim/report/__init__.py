"""Reports on a Timeline: summaries, per-instruction tables, the U/V timeline, JSON."""
