"""What the searches found: python results/calibration_search/summarize.py wide.jsonl focused.jsonl"""
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
FILES = ["wide.jsonl", "focused.jsonl", "per_material.jsonl", "taper_grid.jsonl", "paper_texture_grid.jsonl", "contact.jsonl"]
sys.path.insert(0, str(HERE.parents[1]))
from envs.hand_model import MATERIALS  # noqa: E402

SHIPPED = {"contact_s": {m: v.striker_contact_s for m, v in MATERIALS.items()}, "taper": {m: v.taper_deg for m, v in MATERIALS.items()}}
every_seed = [json.loads(line) for name in (sys.argv[1:] or FILES) for line in (HERE / name).read_text().splitlines()]
rows = [r for r in every_seed if r["cfg"].get("seed", 0) == 0]  # the trade-off is read on seed 0, as the sets were chosen
print(f"{len(every_seed)} runs, {len(rows)} of them with seed 0")
weight_ok = [r for r in rows if r["weight"]["paper"] <= 10 and min(r["weight"]["interpolated"], r["weight"]["fit"]) <= 5 and r["dropped"] == 0 and r["ns_slipped"] == 0]
print(f"{len(rows)} parameter sets; {len(weight_ok)} keep the weight paper's criteria (paper method <= 10 %, best <= 5 %) and drop no cup")
print("all four slip criteria (36/36 declared, 0 no-slip crossings, median <= 6 ms):",
      sum(1 for r in weight_ok if r["detected"] == 36 and r["ns_cross"] == 0 and r["median"] <= 6))
print("fewest no-slip crossings at each number of slips declared, then most growth of dF (the trade-off):")
best = {}
for r in weight_ok:
    rank = (r["ns_cross"], -r["dFg"], -(r["rho"]["delta_f_n"] or 0))
    if r["detected"] not in best or rank < best[r["detected"]][0]:
        best[r["detected"]] = (rank, r)
for detected in sorted(best, reverse=True):
    r = best[detected][1]
    print(f"  {detected:2d}/36 declared: {r['ns_cross']} of 27 no-slip trials cross; dF rank corr. {r['rho']['delta_f_n']}, objects with dF growing {r['dFg']}/9, d1sq growing {r['d1g']}/9; "
          f"cfg {json.dumps(r['cfg'])}")
grows = max(weight_ok, key=lambda r: (r["dFg"], r["rho"]["delta_f_n"] or 0))
print(f"most growth of dF: {grows['dFg']}/9 objects, rank corr. {grows['rho']['delta_f_n']} ({grows['detected']}/36 declared, {grows['ns_cross']} no-slip crossings)")

print("the shipped set on every seed run:")
for r in sorted((r for r in every_seed if {k: v for k, v in r["cfg"].items() if k != "seed"} == SHIPPED), key=lambda r: r["cfg"].get("seed", 0)):
    print(f"  seed {r['cfg'].get('seed', 0)}: {r['detected']}/36 declared ({r['slipped']} slipped), {r['ns_cross']} no-slip crossings, "
          f"weight {r['weight']['paper']:.2f} % / {min(r['weight']['interpolated'], r['weight']['fit']):.2f} %, dF growing {r['dFg']}/9, d1sq growing {r['d1g']}/9, "
          f"rank corr. dF {r['rho']['delta_f_n']} d1sq {r['rho']['d1sq_max']}")
