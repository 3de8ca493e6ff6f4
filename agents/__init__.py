"""Grip-force policies: the papers' rule-based controller and SB3 agents.  Built under issue 5; empty until then."""
