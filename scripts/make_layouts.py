#!/usr/bin/env python3
"""Writes the shipped Foxglove layouts, layouts/trim-sweep.json (subsonic sweeps) and
layouts/trim-sweep-mach.json (Mach sweeps), from one description: `python3 scripts/make_layouts.py`.

Why generated: the two layouts share their plot, 3D and log panels, and a layout is a few hundred
lines of JSON that Foxglove writes without comments. The paths they read are the channels of
`generate --viz` (README, "Looking at a sweep in Foxglove or Lichtblick"); why XY plots read
/viz/lines, and why series filter whole messages, is in docs/viewer.md. The viewer test
(crates/trim-cli/tests/it/viewer.rs) opens both and checks that every panel draws.
"""
import json
GREEN, RED = "#2ca02c", "#d62728"
def series(path, label, color):
    return {"value": path, "enabled": True, "timestampMethod": "receiveTime", "label": label, "color": color}
def plot(title, paths, x, ymin=None, ymax=None, xmin=None, xmax=None, xval="custom"):
    c = {"foxglovePanelTitle": title, "paths": paths, "xAxisVal": xval,
         "xAxisPath": {"value": x, "enabled": True},
         "showXAxisLabels": True, "showYAxisLabels": True, "showLegend": False,
         "legendDisplay": "floating", "showPlotValuesInLegend": False, "isSynced": False,
         "sidebarDimension": 240}
    for k, v in [("minYValue", ymin), ("maxYValue", ymax), ("minXValue", xmin), ("maxXValue", xmax)]:
        if v is not None:
            c[k] = v
    return c
def three_d(topics, follow, offset):
    return {"cameraState": {"distance": 110, "perspective": True, "phi": 65, "thetaOffset": 150,
                            "targetOffset": offset, "target": [0, 0, 0],
                            "targetOrientation": [0, 0, 0, 1], "fovy": 45, "near": 0.5, "far": 20000},
            "followMode": "follow-position", "followTf": follow,
            "scene": {"transforms": {"showLabel": False, "axisScale": 3}},
            "transforms": {},
            "topics": {t: {"visible": True} for t in topics},
            "layers": {"grid": {"visible": True, "frameLocked": True, "label": "Grid", "instanceId": "grid",
                                "layerId": "foxglove.Grid", "size": 400, "divisions": 20, "lineWidth": 1,
                                "color": "#248eff66", "position": [0, 0, 0], "rotation": [0, 0, 0],
                                "frameId": "trim_world"}},
            "publish": {"type": "point", "poseTopic": "/move_base_simple/goal", "pointTopic": "/clicked_point",
                        "poseEstimateTopic": "/initialpose", "poseEstimateXDeviation": 0.5,
                        "poseEstimateYDeviation": 0.5, "poseEstimateThetaDeviation": 0.26179939},
            "imageMode": {}}
def eigen(title, topic):
    return plot(title, [series(f"{topic}.eigenvalues_im[:]", "eigenvalues", "#9467bd")],
                f"{topic}.eigenvalues_re[:]", xval="currentCustom")
# The log and the current point, in both layouts (the right column, under the 3D view).
LOG_AND_POINTS = {
    "RosOut!log": {"searchTerms": [], "minLogLevel": 1, "topicToRender": "/viz/log"},
    "RawMessages!points": {"topicPath": "/trim/points", "diffTopicPath": "", "diffMethod": "custom",
                           "diffEnabled": False, "showFullMessageForDiff": False, "expansion": "all"},
}


def right_column(split):
    """The 3D view above the log and the current point."""
    return {"direction": "column", "first": "3D!scene",
            "second": {"direction": "row", "first": "RosOut!log", "second": "RawMessages!points", "splitPercentage": 50},
            "splitPercentage": split}


L = "/viz/lines.trims[:]"
S = '/viz/lines{stability=="stable"}.trims[:]'
U = '/viz/lines{stability=="unstable"}.trims[:]'
def subsonic():
    cfg = {
        "Plot!speed": plot("‖v‖/v_c against α, rad: every trim (green stable, red unstable)",
            [series(f"{S}.speed_ratio", "stable", GREEN), series(f"{U}.speed_ratio", "unstable", RED)],
            f"{L}.alpha_rad", ymin=0, ymax=3),
        "Plot!turn": plot("ψ̇v_c/g against α, rad: every trim (green stable, red unstable)",
            [series(f"{S}.turn_rate_ratio", "stable", GREEN), series(f"{U}.turn_rate_ratio", "unstable", RED)],
            f"{L}.alpha_rad", ymin=-20, ymax=20),
        "Plot!controls": plot("controls against α, rad: T/W blue, δe purple, δa orange, δr cyan (rad)",
            [series(f"{L}.thrust_over_weight", "T/W", "#1f77b4"), series(f"{L}.elevator_rad", "δe", "#9467bd"),
             series(f"{L}.aileron_rad", "δa", "#ff7f0e"), series(f"{L}.rudder_rad", "δr", "#17becf")],
            f"{L}.alpha_rad", ymin=-1.5, ymax=1.5),
        "Plot!eigen0": eigen("branch 0 (high-speed root): eigenvalues of the current trim, Im against Re (1/s)", "/trim/subsonic/branch_0"),
        "Plot!eigen1": eigen("branch 1 (low-speed root): eigenvalues of the current trim, Im against Re (1/s)", "/trim/subsonic/branch_1"),
        "StateTransitions!classes": {
            "foxglovePanelTitle": "events along the grid, and each branch's class (annotated files)",
            "paths": [
                {"value": "/trim/events.kind", "timestampMethod": "receiveTime", "label": "event"},
                {"value": "/trim/subsonic/branch_0/analysis.class", "timestampMethod": "receiveTime", "label": "branch 0 class"},
                {"value": "/trim/subsonic/branch_1/analysis.class", "timestampMethod": "receiveTime", "label": "branch 1 class"},
            ],
            "isSynced": True},
        "3D!scene": three_d(["/viz/branch_0/helix", "/viz/branch_1/helix"], "aircraft/branch_0", [0, 20, 0]),
        **LOG_AND_POINTS,
    }
    layout = {"direction": "row",
        "first": {"direction": "column",
            "first": {"direction": "row", "first": "Plot!speed", "second": "Plot!turn", "splitPercentage": 50},
            "second": {"direction": "column",
                "first": {"direction": "row", "first": "Plot!controls",
                          "second": {"direction": "row", "first": "Plot!eigen0", "second": "Plot!eigen1", "splitPercentage": 50},
                          "splitPercentage": 50},
                "second": "StateTransitions!classes", "splitPercentage": 60},
            "splitPercentage": 40},
        "second": right_column(60),
        "splitPercentage": 62}
    return {"configById": cfg, "globalVariables": {}, "userNodes": {}, "playbackConfig": {"speed": 1}, "layout": layout}
def mach():
    I = '/viz/lines{extrapolated==false}.trims[:]'
    X = '/viz/lines{extrapolated==true}.trims[:]'
    GREY = "#7f7f7f"
    cfg = {
        "Plot!speed": plot("airspeed, m/s, against α, rad: trims of the tables blue, of the extrapolated tables grey",
            [series(f"{I}.airspeed_mps", "inside the tables", "#1f77b4"), series(f"{X}.airspeed_mps", "extrapolated", GREY)], f"{L}.alpha_rad"),
        "Plot!turn": plot("turn rate ψ̇, rad/s, against airspeed, m/s: inside the tables blue, extrapolated grey",
            [series(f"{I}.turn_rate_radps", "inside the tables", "#1f77b4"), series(f"{X}.turn_rate_radps", "extrapolated", GREY)], f"{L}.airspeed_mps"),
        "Plot!throttle": plot("throttle against airspeed, m/s: inside the tables orange, extrapolated grey (0–1 inside the engine's range)",
            [series(f"{I}.throttle", "inside the tables", "#ff7f0e"), series(f"{X}.throttle", "extrapolated", GREY)], f"{L}.airspeed_mps", ymin=-0.2, ymax=1.5),
        "Plot!surfaces": plot("surfaces against α, rad: δe purple, δa orange, δr cyan (rad)",
            [series(f"{L}.elevator_rad", "δe", "#9467bd"), series(f"{L}.aileron_rad", "δa", "#ff7f0e"), series(f"{L}.rudder_rad", "δr", "#17becf")],
            f"{L}.alpha_rad", ymin=-0.6, ymax=0.6),
        "3D!scene": three_d([f"/viz/branch_{b}/helix" for b in range(33)], "aircraft/branch_8", [0, 0, 0]),
        **LOG_AND_POINTS,
    }
    layout = {"direction": "row",
        "first": {"direction": "column",
            "first": {"direction": "row", "first": "Plot!speed", "second": "Plot!turn", "splitPercentage": 50},
            "second": {"direction": "row", "first": "Plot!throttle", "second": "Plot!surfaces", "splitPercentage": 50},
            "splitPercentage": 50},
        "second": right_column(60),
        "splitPercentage": 62}
    return {"configById": cfg, "globalVariables": {}, "userNodes": {}, "playbackConfig": {"speed": 1}, "layout": layout}
if __name__ == "__main__":
    import pathlib
    import sys

    # With --check: write nothing, fail when a committed layout differs from this script's.
    check = "--check" in sys.argv[1:]
    out = pathlib.Path(__file__).resolve().parent.parent / "layouts"
    stale = []
    for name, layout in [("trim-sweep.json", subsonic()), ("trim-sweep-mach.json", mach())]:
        text = json.dumps(layout, indent=2, ensure_ascii=False) + "\n"
        path = out / name
        if check:
            if not path.exists() or path.read_text() != text:
                stale.append(f"layouts/{name}")
        else:
            path.write_text(text)
            print(f"layouts/{name}")
    if stale:
        sys.exit(f"{', '.join(stale)} differ from scripts/make_layouts.py: run it and commit the result")
