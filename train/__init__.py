"""Training CLI and sweeps.  Built under issues 5 and 6; empty until then."""
