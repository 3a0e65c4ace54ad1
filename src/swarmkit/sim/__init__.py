"""The simulator: compiled, batched, deterministic (see DESIGN.md §2)."""
