"""Grip-force policies with SB3's ``predict`` signature: the papers' rule-based controller and
a rule that follows the FSR-read load, which a learnt policy can also act on top of
(``OnLoadRatio``); trained SB3 agents are loaded by ``eval.policies``."""

from agents.load_ratio import LoadRatioRule, OnLoadRatio
from agents.rule_based import RuleBasedController

__all__ = ["LoadRatioRule", "OnLoadRatio", "RuleBasedController"]
