"""Failed-law evidence: one line per run folder from its summary.json (N/mm, shares).

    python notes/failedlaw/summ.py RUN_FOLDER [RUN_FOLDER ...]
"""

import json
import sys

from cutting import scene_io

cols = ("run", "steady from [t0]", "Fc", "se_bm", "Fc_contact", "Ft", "plastic share",
        "friction share", "other share", "max |balance|", "mass lost", "components",
        "largest share", "failed in chip", "n_failed", "wall [s]")
print("| " + " | ".join(cols) + " |\n|" + "---|" * len(cols))
for f in sys.argv[1:]:
    d = json.load(open(f"{f}/summary.json"))
    st = d.get("steady") or {}
    sc = scene_io.load(f"{f}/scene.toml")
    t0, V = sc.t0, sc.process.cutting_speed
    w = d["work_shares"]
    row = (f.rstrip("/").split("/")[-1],
           f"{st['t_start'] * V / t0:.1f}" if st.get("t_start") else "–",
           f"{st.get('Fc', float('nan')) / 1e3:.1f}", f"{st.get('Fc_se', float('nan')) / 1e3:.1f}",
           f"{st.get('Fc_contact', float('nan')) / 1e3:.1f}",
           f"{st.get('Ft', float('nan')) / 1e3:.1f}",
           f"{w['plastic']:.3f}", f"{w['friction']:.3f}", f"{w.get('other', 0):.4f}",
           f"{d['max_balance_error']:.4f}", f"{d['mass_lost_fraction']:.3g}",
           str(d.get("chip_components")), f"{d.get('chip_largest_share') or float('nan'):.3f}",
           f"{d.get('failed_in_chip_share') or float('nan'):.4f}", str(d.get("n_failed")),
           f"{d['wall_time_s']:.0f}")
    print("| " + " | ".join(row) + " |")
