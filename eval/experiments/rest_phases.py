"""Where the thumb's pad comes to rest on the wall's texture after the hand-over, for each placement
(a fraction of the texture's wavelength, 0-0.95 in steps of 0.05), on the slip paper's nine cups at
eval.paper's slip grasp (``PaperProtocol.slip_grasp_factor`` x the holding force), noise off, no knock.

    python -m eval.experiments.rest_phases > results/placement_check/rest_phases.txt
"""

from __future__ import annotations

import sys

import numpy as np

from envs.cli import ArgumentParser
from envs.trial import simulate_trial
from eval.paper import PaperProtocol, cup

PLACEMENTS = np.round(np.arange(0.0, 1.0, 0.05), 2)


def rest_phases(protocol: PaperProtocol | None = None, objects=None) -> list[str]:
    """The table's lines: a header of placements, then one line per cup of where its thumb pad rests."""
    protocol = protocol or PaperProtocol()
    lines = ["placed  " + " ".join(f"{p:5.2f}" for p in PLACEMENTS)]
    for material, mass in protocol.slip_objects if objects is None else objects:
        grasp = protocol.slip_grasp_factor * cup(material, mass).holding_force_n()
        rest = [
            simulate_trial(material, mass, grasp, 0.0, duration_s=0.02, noise=False, texture_phase=float(p))
            .params["texture_phase_at_rest"]
            for p in PLACEMENTS
        ]
        lines.append(f"{material[:3]} {mass:.3f} " + " ".join(f"{r:5.2f}" for r in rest))
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = ArgumentParser(prog="python -m eval.experiments.rest_phases", description=__doc__.split("\n\n")[0])
    parser.parse_args(sys.argv[1:] if argv is None else argv)
    for line in rest_phases():
        print(line, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
