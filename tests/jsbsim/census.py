"""The import status of every aircraft the `jsbsim` wheel ships: `python census.py TRIM_MCAP
OUT_MD` runs `trim-mcap import --json` on each `aircraft/NAME/NAME.xml`, as is and with α̇ and
β̇ frozen at 0 (`--set aero/alphadot-rad_sec=0 --set aero/betadot-rad_sec=0`), and writes a
markdown table: imported (functions, terms, tables, engines, how closely the tables reproduce
the functions) or the reason it is refused.
"""

import json
import os
import subprocess
import sys

import jsbsim

FREEZE = ["--set", "aero/alphadot-rad_sec=0", "--set", "aero/betadot-rad_sec=0"]


def status(trim_mcap, xml, extra):
    out = subprocess.run([trim_mcap, "import", xml, "--json"] + extra, capture_output=True, text=True)
    if out.returncode == 0:
        r = json.loads(out.stdout)
        exact = "exact" if r["check"]["max_difference"] < 1e-9 else "within %.1e" % r["check"]["max_difference"]
        return True, "imported: %d functions, %d terms, %d tables, %d cells, %s; tables %s" % (
            len(r["functions"]), r["terms"], r["tables"], r["control_cells"],
            ", ".join(r["engines"]) or "no engine", exact)
    msg = out.stderr.strip().replace("error: ", "", 1)
    # The part after the file: the element or function, and why.
    lines = [l.strip() for l in msg.splitlines() if l.strip()]
    head = lines[0].split(": ", 1)[-1] if lines else ""
    why = " ".join(lines[1:]) if len(lines) > 1 else ""
    return False, (head + " — " + why).replace("|", "\\|")


def main():
    trim_mcap, out_md = sys.argv[1], sys.argv[2]
    root = os.path.join(os.path.dirname(jsbsim.__file__), "aircraft")
    names = sorted(n for n in os.listdir(root) if os.path.isfile(os.path.join(root, n, n + ".xml")))
    rows, ok_plain, ok_frozen = [], 0, 0
    for n in names:
        xml = os.path.join(root, n, n + ".xml")
        a, sa = status(trim_mcap, xml, [])
        b, sb = status(trim_mcap, xml, FREEZE)
        ok_plain += a
        ok_frozen += b
        rows.append((n, sa, sb if sb != sa else "same"))
    with open(out_md, "w") as f:
        f.write("# The `jsbsim` wheel's aircraft, imported\n\n")
        f.write("Written by `python tests/jsbsim/census.py target/release/trim-mcap docs/jsbsim-aircraft.md` "
                "with `jsbsim==%s` (the aircraft are read from the installed wheel, not copied here). "
                "Each aircraft is imported as is, and with α̇ and β̇ frozen at 0 "
                "(`--set aero/alphadot-rad_sec=0 --set aero/betadot-rad_sec=0`: exact at a trim, "
                "the stability then lacking those terms). docs/jsbsim.md says what each reason means.\n\n" % jsbsim.__version__)
        f.write("%d aircraft; %d imported as is, %d with α̇, β̇ frozen.\n\n" % (len(names), ok_plain, ok_frozen))
        f.write("| aircraft | as is | α̇, β̇ frozen at 0 |\n|---|---|---|\n")
        for n, sa, sb in rows:
            f.write("| %s | %s | %s |\n" % (n, sa, sb))
    print("%d aircraft; %d imported as is, %d with alphadot/betadot frozen" % (len(names), ok_plain, ok_frozen))


if __name__ == "__main__":
    main()
