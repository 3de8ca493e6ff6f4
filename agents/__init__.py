"""Grip-force policies: the papers' rule-based controller (SB3 agents follow in issue 5)."""

from agents.rule_based import RuleBasedController

__all__ = ["RuleBasedController"]
