"""Every trim handed to JSBSim itself: body accelerations on JSBSim's own equations of motion.

Usage: python check.py AIRCRAFT_XML TRIMS_JSON [--fgtrim]

AIRCRAFT_XML is `.../aircraft/NAME/NAME.xml` of the installed `jsbsim` wheel; TRIMS_JSON the
output of `trim-mcap solve ... --json` (one object) or a JSON list of them. For each real
trim, its `jsbsim` properties are set on a copy of the aircraft in which

- the aero and the FCS read the properties the trim pins (`fcs/elevator-pos-rad`, the FCS
  nodes that are images of a surface) under new names (`trim/...`) that nothing else writes,
  so the FCS stays off the surfaces while the surfaces it schedules from the flight state
  (the f16's leading-edge flap, its flaperon) are computed by JSBSim's own components;
- the planet does not rotate and is very large (flat Earth, constant gravity 9.80665 m/s²),
  the equations the trims are solved on;

then `run_ic()`, the engines put at steady state (`get_steady_state`, what FGTrim calls) and
`run_ic()` again, and the accelerations `accelerations/{u,v,w}dot-ft_sec2`,
`{p,q,r}dot-rad_sec2` read. Prints one JSON object per trim on stdout.
"""

import json
import math
import os
import shutil
import sys
import tempfile
import xml.etree.ElementTree as ET

import jsbsim

PLANET = """<?xml version="1.0"?>
<planet name="flat-nonrotating">
  <equatorial_radius unit="M"> 6.356766e12 </equatorial_radius>
  <polar_radius unit="M"> 6.356766e12 </polar_radius>
  <rotation_rate unit="RAD/SEC"> 0.0 </rotation_rate>
  <GM unit="M3/SEC2"> {gm!r} </GM>
  <J2> 0.0 </J2>
</planet>
""".format(gm=9.80665 * 6.356766e12 ** 2)

READ_TAGS = {"property", "p", "independentVar", "input"}


def rename_reads(root, pinned):
    """Every read of a pinned property becomes a read of trim/<name>."""
    def swap(text):
        t = text.strip()
        neg = t.startswith("-")
        name = t[1:].strip() if neg else t
        if name in pinned:
            return ("-" if neg else "") + "trim/" + name
        return None

    for el in root.iter():
        if el.tag in READ_TAGS and el.text:
            new = swap(el.text)
            if new is not None:
                el.text = new
        if el.tag in ("test", "default") and "value" in el.attrib:
            new = swap(el.attrib["value"])
            if new is not None:
                el.attrib["value"] = new
        if el.tag == "test" and el.text:
            lines = []
            for line in el.text.splitlines():
                words = line.split()
                lines.append(" ".join(swap(w) or w for w in words))
            el.text = "\n".join(lines)
        if el.tag in ("min", "max") and el.text:
            new = swap(el.text)
            if new is not None:
                el.text = new


def prepared(aircraft_xml, pinned, workdir):
    """A JSBSim root in `workdir` with a copy of the aircraft whose reads are renamed."""
    src_root = os.path.dirname(os.path.dirname(os.path.dirname(aircraft_xml)))
    name = os.path.splitext(os.path.basename(aircraft_xml))[0]
    for sub in ("engine", "systems"):
        if os.path.isdir(os.path.join(src_root, sub)):
            os.symlink(os.path.join(src_root, sub), os.path.join(workdir, sub))
    dst = os.path.join(workdir, "aircraft", name)
    shutil.copytree(os.path.dirname(aircraft_xml), dst)
    tree = ET.parse(aircraft_xml)
    rename_reads(tree.getroot(), pinned)
    tree.write(os.path.join(dst, name + ".xml"))
    with open(os.path.join(workdir, "planet.xml"), "w") as f:
        f.write(PLANET)
    return name


def accelerations(fdm, props, pinned):
    for k, v in props.items():
        if k in pinned:
            fdm["trim/" + k] = v
        else:
            fdm[k] = v
    fdm["propulsion/set-running"] = -1
    # In trim status the FCS's kinematics (gear, flaps) reach their input in one step, as
    # FGTrim has them: the FCS at steady state, as the import takes it.
    fdm.set_trim_status(True)
    fdm.run_ic()
    fdm.get_propulsion().get_steady_state()
    fdm.run_ic()
    fdm.set_trim_status(False)
    return {
        "udot_ftps2": fdm["accelerations/udot-ft_sec2"],
        "vdot_ftps2": fdm["accelerations/vdot-ft_sec2"],
        "wdot_ftps2": fdm["accelerations/wdot-ft_sec2"],
        "pdot_radps2": fdm["accelerations/pdot-rad_sec2"],
        "qdot_radps2": fdm["accelerations/qdot-rad_sec2"],
        "rdot_radps2": fdm["accelerations/rdot-rad_sec2"],
        "thrust_lbs": sum(fdm["propulsion/engine[%d]/thrust-lbs" % i] for i in range(fdm.get_propulsion().get_num_engines())),
        # The f16's scheduled surfaces, where the aircraft has them.
        "lef_rad": optional(fdm, "fcs/lef-pos-rad"),
        "flaperon_rad": optional(fdm, "fcs/flaperon-mix-rad"),
        "gear": optional(fdm, "gear/gear-pos-norm"),
    }


def optional(fdm, name):
    try:
        return fdm[name]
    except KeyError:
        return None


def main():
    aircraft_xml, trims_json = sys.argv[1], sys.argv[2]
    with open(trims_json) as f:
        data = json.load(f)
    outputs = data if isinstance(data, list) else [data]
    trims = [s for o in outputs for s in o["solutions"] if s["status"] == "real"]
    # Pinned: the surfaces and the FCS nodes that are their images (the model's `surfaces`).
    pinned = set()
    for o in outputs:
        pinned |= set(o["model"].get("jsbsim_surfaces", []))
    with tempfile.TemporaryDirectory() as work:
        name = prepared(aircraft_xml, pinned, work)
        fdm = jsbsim.FGFDMExec(work, None)
        fdm.set_debug_level(0)
        fdm.load_model(name)
        fdm.load_planet(os.path.join(work, "planet.xml"), False)
        for t in trims:
            a = accelerations(fdm, t["jsbsim"], pinned)
            a["alpha_rad"] = t["alpha_rad"]
            a["theta_rad"] = t["theta_rad"]
            a["phi_rad"] = t["phi_rad"]
            a["throttle"] = t["throttle"]
            a["thrust_outside_engine"] = t["thrust_outside_engine"]
            print(json.dumps(a))


if __name__ == "__main__":
    main()
