"""Sub-commands of the exleaf command line, one module each."""
