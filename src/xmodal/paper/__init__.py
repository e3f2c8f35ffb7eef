"""Write paper/: the reproduction document, generated from the pipeline's results only (document),
with its tables (tables)."""
