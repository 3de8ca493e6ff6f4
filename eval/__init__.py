"""Evaluator, paper reproduction and benchmarks.  Built under issues 4, 6 and 7; empty until then."""
