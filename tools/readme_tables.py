"""The README's tables of report numbers, generated from a report's results.json (issue 27: no hand copies).

    python tools/readme_tables.py seat-report/results.json [--write | --check]

Renders the table of what ``ridegym report`` measures (every seat and road: mean / P95 of the ride index,
the end-stop probability where there is one; the clairvoyant bound) and the robust-design table (nominal
against robust design, each seat on its design road), and puts each between its markers in README.md
(``<!-- report-table -->`` ... ``<!-- /report-table -->``, ``<!-- design-table -->`` ... ``<!-- /design-table
-->``): ``--write`` rewrites README.md (atomically), ``--check`` exits 1 where README.md differs from the
results, neither prints the tables. The README's prose around them is written by hand from the same run.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

NAMES = {"rigid": "rigid", "passive": "passive", "skyhook": "skyhook", "lqg": "LQG", "lqr": "LQR",
         "adaptive_lqg": "adaptive LQG", "rl": "RL", "mpc": "MPC", "mpc_preview": "MPC with preview"}
"""How the README names the report's seats."""


def report_table(res: dict) -> str:
    """Seat x road: mean / P95 (m/s^2), P(end-stop) where any; the bound's row."""
    roads = res["settings"]["roads"]
    rows = {(r["seat"], r["road"]): r for r in res["rows"]}
    seats = list(dict.fromkeys(r["seat"] for r in res["rows"] if r["seat"] != "bound"))
    out = ["| seat | " + " | ".join(f"road {rd}" for rd in roads) + " |", "|---|" + "---|" * len(roads)]
    for s in seats:
        cells = []
        for rd in roads:
            r = rows.get((s, rd))
            if r is None:
                cells.append("")
                continue
            p = f", P {r['p_endstop']:.2f}" if r["p_endstop"] else ""
            flag = " *" if not r.get("surrogate_ok", True) else ""
            cells.append(f"{r['mean']:.3f} / {r['percentiles']['P95']:.3f}{p}{flag}")
        out.append(f"| {NAMES.get(s, s)} | " + " | ".join(cells) + " |")
    out.append("| bound | " + " | ".join(f"{rows[('bound', rd)]['mean']:.3f}" if ("bound", rd) in rows else ""
                                        for rd in roads) + " |")
    return "\n".join(out)


def design_table(res: dict) -> str:
    """Nominal against robust design per seat (on its design road): variables, mean + 3 sigma (* where a gPC is
    flagged: then it is not a result), P(end-stop), the price in the nominal condition."""
    seats = (res.get("design") or {}).get("seats") or {}
    out = ["| seat (road) | nominal design | robust design | mean + 3 sigma, nominal / robust | P(end-stop), "
           "nominal / robust | price in the nominal condition |", "|---|---|---|---|---|---|"]
    for seat, e in seats.items():
        nom, rob = e["designs"]["nominal"], e["designs"]["robust"]
        mark = "" if nom.get("surrogate_ok", True) and rob.get("surrogate_ok", True) else " *"

        def var(x, name, seat=seat, e=e):
            text = (f"k {x['stiffness']:.0f} N/m, c {x['damping']:.0f} N s/m" if seat == "passive"
                    else f"{e['gain']} {x[e['gain']]:.4g}" + (" N s/m" if e["gain"] == "c_sky" else ""))
            return text + ("" if e["feasible"].get(name, True) else " (bound not met)")

        change = rob["mean_plus_3std"] / nom["mean_plus_3std"] - 1
        out.append(f"| {NAMES.get(seat, seat)} ({e['road']}) | {var(nom, 'nominal')} | {var(rob, 'robust')} | "
                   f"{nom['mean_plus_3std']:.3f} / {rob['mean_plus_3std']:.3f} ({100 * change:+.1f} %){mark} | "
                   f"{nom['p_endstop']:.2f} / {rob['p_endstop']:.2f} | {100 * e['price_nominal']:+.1f} % |")
    return "\n".join(out)


def fill(readme: str, res: dict) -> str:
    """``readme`` with both tables between their markers (ValueError where a marker pair is missing)."""
    for name, table in (("report-table", report_table(res)), ("design-table", design_table(res))):
        pattern = re.compile(rf"(<!-- {name} -->\n).*?(\n<!-- /{name} -->)", re.S)
        if not pattern.search(readme):
            raise ValueError(f"README.md has no <!-- {name} --> ... <!-- /{name} --> block")
        readme = pattern.sub(lambda m, t=table: m.group(1) + t + m.group(2), readme)
    return readme


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("results", help="a report's results.json (ridegym report --out DIR writes DIR/results.json)")
    ap.add_argument("--write", action="store_true", help="rewrite README.md's tables")
    ap.add_argument("--check", action="store_true", help="exit 1 where README.md's tables differ")
    ap.add_argument("--readme", default=os.path.join(ROOT, "README.md"))
    ap.add_argument("--force", action="store_true", help="take a --quick or design-less report too")
    args = ap.parse_args(argv)
    with open(args.results, encoding="utf-8") as f:
        res = json.load(f)
    rows = [r for r in res.get("rows", []) if r.get("seat") != "bound"]
    if not rows or any("percentiles" not in r for r in rows):
        print(f"{args.results}: not a results.json of ridegym 0.9 or later (its rows lack percentiles): rerun "
              "ridegym report", file=sys.stderr)
        return 2
    if (res.get("settings") or {}).get("quick") and not args.force:
        print(f"{args.results}: a --quick report (a smoke test): its numbers do not go into the README "
              "(--force to write them anyway)", file=sys.stderr)
        return 2
    if not (res.get("design") or {}).get("seats") and not args.force:
        print(f"{args.results}: a report without the design section (--no-design): it would empty the README's "
              "design table (--force to write it anyway)", file=sys.stderr)
        return 2
    with open(args.readme, encoding="utf-8") as f:
        old = f.read()
    new = fill(old, res)
    if args.check:
        if new != old:
            print(f"{args.readme}: its tables differ from {args.results} (rerun with --write)", file=sys.stderr)
            return 1
        return 0
    if args.write:
        from ridegym.files import atomic_write_text

        atomic_write_text(args.readme, new)
        print(f"{args.readme}: tables written from {args.results}")
        return 0
    print(report_table(res) + "\n\n" + design_table(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
