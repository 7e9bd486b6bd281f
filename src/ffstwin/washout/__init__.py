"""Motion cueing: aircraft frames and specific force, washout filters (thesis 9.4-9.5,
Figs 24-28)."""
