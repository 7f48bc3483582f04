"""trim-mcap beside JSBSim's own trimmer, FGTrim, on the same aircraft and conditions.

Usage: python fgtrim.py TRIM_MCAP AIRCRAFT_XML OUT_JSON [--speeds-kcas A:B:STEP]
       [--altitudes-ft H1,H2,...] [--extra-args "..."]

For each condition (calibrated airspeed × altitude, level flight and a 30° banked turn):

- FGTrim, in a fresh JSBSim instance on the same flat, non-rotating planet as the check
  (check.py): `simulation/do_simple_trim` = 1 (full) for level flight, 5 (turn) with
  ic/phi-deg = 30 for the turn; timed; success or failure (JSBSim raises on failure);
- trim-mcap: `solve condition --json` at the condition FGTrim flew (its true airspeed, its
  turn rate g·tan φ / V and its final β when it succeeded; β = 0 and the 30° turn rate
  otherwise), timed; every real trim within the engine's range handed to JSBSim (check.py)
  and its accelerations read;
- whether FGTrim's trim holds (its own accelerations below 1e-3 ft/s², 1e-4 rad/s² after it
  reports success: a "success" with α = 0 and throttle 0 is counted as a failure) and whether
  it is one of ours: α, θ, φ, elevator, aileron, rudder within 2e-3 rad and the throttle within
  2e-3.

Writes OUT_JSON with every condition and a summary; prints the summary table (markdown).
"""

import json
import math
import os
import subprocess
import sys
import tempfile
import time

import jsbsim

sys.path.insert(0, os.path.dirname(__file__))
import check  # noqa: E402

G_FTPS2 = 9.80665 / 0.3048


def read_first(fdm, names):
    for n in names:
        try:
            return fdm[n]
        except KeyError:
            continue
    return float("nan")


def fgtrim(aircraft_xml, planet, kcas, h_ft, turn):
    """One FGTrim run in a fresh instance: (ok, seconds, state)."""
    root = os.path.dirname(os.path.dirname(os.path.dirname(aircraft_xml)))
    name = os.path.splitext(os.path.basename(aircraft_xml))[0]
    fdm = jsbsim.FGFDMExec(root, None)
    fdm.set_debug_level(0)
    fdm.load_model(name)
    fdm.load_planet(planet, False)
    fdm["ic/h-sl-ft"] = h_ft
    fdm["ic/vc-kts"] = kcas
    fdm["ic/gamma-deg"] = 0.0
    fdm["ic/phi-deg"] = 30.0 if turn else 0.0
    fdm["ic/psi-true-deg"] = 0.0
    # Gear up, as the import's default configuration.
    fdm["gear/gear-cmd-norm"] = 0.0
    fdm["gear/gear-pos-norm"] = 0.0
    fdm["propulsion/set-running"] = -1
    fdm.run_ic()
    t0 = time.perf_counter()
    try:
        fdm["simulation/do_simple_trim"] = 5 if turn else 1
        ok = True
    except Exception:  # JSBSim raises TrimFailureException
        ok = False
    dt = time.perf_counter() - t0
    vt = fdm["velocities/vt-fps"]
    state = {
        "vt_fps": vt,
        "alpha_rad": fdm["aero/alpha-rad"],
        "beta_rad": fdm["aero/beta-rad"],
        "theta_rad": fdm["attitude/theta-rad"],
        "phi_rad": fdm["attitude/phi-rad"],
        "elevator_rad": fdm["fcs/elevator-pos-rad"],
        "aileron_rad": read_first(fdm, ("fcs/aileron-pos-rad", "fcs/left-aileron-pos-rad")),
        "rudder_rad": fdm["fcs/rudder-pos-rad"],
        "throttle": fdm["fcs/throttle-cmd-norm[0]"],
        "psidot_radps": G_FTPS2 * math.tan(fdm["attitude/phi-rad"]) / vt if turn else 0.0,
        "nan": any(math.isnan(fdm[p]) for p in ("aero/alpha-rad", "fcs/throttle-cmd-norm[0]")),
        # FGTrim's own result on the equations it trimmed (a "success" may not hold).
        "linear_ftps2": max(abs(fdm["accelerations/%sdot-ft_sec2" % a]) for a in "uvw"),
        "angular_radps2": max(abs(fdm["accelerations/%sdot-rad_sec2" % a]) for a in "pqr"),
    }
    return ok and not state["nan"], dt, state


def ours(trim_mcap, aircraft_xml, vt_fps, h_ft, psidot, beta, extra):
    cmd = [
        trim_mcap, "solve", "condition", "--model", aircraft_xml, "--json",
        f"--altitude-m={h_ft * 0.3048!r}",
        f"--airspeed-mps={vt_fps * 0.3048!r}",
        f"--turn-rate-radps={psidot!r}",
        f"--beta={beta!r}",
    ] + extra
    t0 = time.perf_counter()
    out = subprocess.run(cmd, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if out.returncode != 0:
        raise SystemExit(f"trim-mcap failed: {' '.join(cmd)}\n{out.stderr}")
    return json.loads(out.stdout), dt


def matches(fg, t):
    keys = ["alpha_rad", "theta_rad", "phi_rad", "elevator_rad", "aileron_rad", "rudder_rad"]
    d = max(abs(fg[k] - t[k]) for k in keys)
    d = max(d, abs(fg["throttle"] - t["throttle"]))
    return d


def main():
    trim_mcap, aircraft_xml, out_json = sys.argv[1:4]
    speeds = (150, 440, 10)
    altitudes = [5000.0, 15000.0, 25000.0]
    extra = []
    args = sys.argv[4:]
    while args:
        a = args.pop(0)
        if a == "--speeds-kcas":
            lo, hi, step = (float(x) for x in args.pop(0).split(":"))
            speeds = (lo, hi, step)
        elif a == "--altitudes-ft":
            altitudes = [float(x) for x in args.pop(0).split(",")]
        elif a == "--extra-args":
            extra = args.pop(0).split()
    kcas_list = []
    k = speeds[0]
    while k <= speeds[1] + 1e-9:
        kcas_list.append(k)
        k += speeds[2]
    rows = []
    with tempfile.TemporaryDirectory() as work:
        planet = os.path.join(work, "planet.xml")
        with open(planet, "w") as f:
            f.write(check.PLANET)
        for turn in (False, True):
            for h in altitudes:
                for kcas in kcas_list:
                    ok, t_fg, fg = fgtrim(aircraft_xml, planet, kcas, h, turn)
                    psidot = fg["psidot_radps"] if ok else (G_FTPS2 * math.tan(math.radians(30.0)) / fg["vt_fps"] if turn else 0.0)
                    beta = fg["beta_rad"] if ok else 0.0
                    sol, t_ours = ours(trim_mcap, aircraft_xml, fg["vt_fps"], h, psidot, beta, extra)
                    real = [s for s in sol["solutions"] if s["status"] == "real"]
                    in_engine = [s for s in real if not s["thrust_outside_engine"]]
                    holds = ok and fg["linear_ftps2"] < 1e-3 and fg["angular_radps2"] < 1e-4
                    rows.append({
                        "fgtrim_holds": holds,
                        "turn": turn, "altitude_ft": h, "kcas": kcas, "vt_fps": fg["vt_fps"],
                        "fgtrim_ok": ok, "fgtrim_s": t_fg, "fgtrim": fg,
                        "ours_s": t_ours, "ours": sol, "ours_real": len(real), "ours_in_engine": len(in_engine),
                        "match": min((matches(fg, s) for s in real), default=None) if holds else None,
                    })
        # Every trim of ours within the engine's range, on JSBSim.
        pinned = set(rows[0]["ours"]["model"].get("jsbsim_surfaces", [])) if rows else set()
        os.makedirs(os.path.join(work, "check"))
        name = check.prepared(aircraft_xml, pinned, os.path.join(work, "check"))
        fdm = jsbsim.FGFDMExec(os.path.join(work, "check"), None)
        fdm.set_debug_level(0)
        fdm.load_model(name)
        fdm.load_planet(os.path.join(work, "check", "planet.xml"), False)
        for r in rows:
            r["checks"] = []
            for s in r["ours"]["solutions"]:
                if s["status"] == "real" and not s["thrust_outside_engine"]:
                    a = check.accelerations(fdm, s["jsbsim"], pinned)
                    r["checks"].append(a)
            del r["ours"]
    summary = summarize(rows)
    with open(out_json, "w") as f:
        json.dump({"rows": rows, "summary": summary}, f, indent=1)
    print(table(summary, os.path.basename(aircraft_xml)))


def summarize(rows):
    out = {}
    for turn in (False, True):
        rs = [r for r in rows if r["turn"] == turn]
        claimed = [r for r in rs if r["fgtrim_ok"]]
        ok = [r for r in claimed if r["fgtrim_holds"]]
        failed = [r for r in rs if not r["fgtrim_holds"]]
        lin = max([max(abs(a[k]) for k in ("udot_ftps2", "vdot_ftps2", "wdot_ftps2")) for r in rs for a in r["checks"]], default=0.0)
        ang = max([max(abs(a[k]) for k in ("pdot_radps2", "qdot_radps2", "rdot_radps2")) for r in rs for a in r["checks"]], default=0.0)
        out["turn" if turn else "level"] = {
            "conditions": len(rs),
            "fgtrim_ok": len(ok),
            "fgtrim_failed": len(failed),
            "fgtrim_false_success": len(claimed) - len(ok),
            "fgtrim_ms_per_success": 1e3 * sum(r["fgtrim_s"] for r in ok) / max(len(ok), 1),
            "fgtrim_ms_per_run": 1e3 * sum(r["fgtrim_s"] for r in rs) / max(len(rs), 1),
            "fgtrim_matched_by_ours": sum(1 for r in ok if r["match"] is not None and r["match"] < 2e-3),
            "fgtrim_worst_match": max((r["match"] for r in ok if r["match"] is not None), default=None),
            "ours_conditions_with_trims": sum(1 for r in rs if r["ours_in_engine"] > 0),
            "ours_trims_in_engine": sum(r["ours_in_engine"] for r in rs),
            "ours_trims_real": sum(r["ours_real"] for r in rs),
            "ours_ms_per_condition_process": 1e3 * sum(r["ours_s"] for r in rs) / max(len(rs), 1),
            "fgtrim_failed_where_ours_found": sum(1 for r in failed if r["ours_in_engine"] > 0),
            "jsbsim_worst_linear_ftps2": lin,
            "jsbsim_worst_angular_radps2": ang,
        }
    return out


def table(s, name):
    lines = [
        f"| {name} | conditions | FGTrim trims | FGTrim failed (of which claimed success) | FGTrim ms/trim | FGTrim trims among ours | trim-mcap conditions with trims | trim-mcap trims (in engine range) | where FGTrim failed, trim-mcap found | worst JSBSim accel. of ours (ft/s², rad/s²) |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for k in ("level", "turn"):
        v = s[k]
        lines.append(
            f"| {k} | {v['conditions']} | {v['fgtrim_ok']} | {v['fgtrim_failed']} ({v['fgtrim_false_success']}) | {v['fgtrim_ms_per_success']:.1f} | "
            f"{v['fgtrim_matched_by_ours']} of {v['fgtrim_ok']} | {v['ours_conditions_with_trims']} | {v['ours_trims_in_engine']} | "
            f"{v['fgtrim_failed_where_ours_found']} of {v['fgtrim_failed']} | {v['jsbsim_worst_linear_ftps2']:.1e}, {v['jsbsim_worst_angular_radps2']:.1e} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    main()
