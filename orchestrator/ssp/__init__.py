"""SSP 1.0: the names, the reader and the writer."""
