"""Built-in scenarios (experiments) of ffstwin."""
