"""``granflow plot``: figures from HDF5 run outputs.

    granflow plot flow RUN.h5 [RUN.h5 ...] [--labels a,b] [--rate [--window S] [--no-mean]]
                       [--mass] -o FIG.png
    granflow plot frame RUN.h5 [--snapshot K] [--colour-by layer|speed|material|none] -o F.png

``flow`` overlays the discharge curves (``/timeseries/flow``, written by the ``flow``
diagnostic): cumulative particles, or with ``--rate`` the rate per sampling interval (with
``--window S`` a centred moving average over S seconds on top) and each run's mean rate;
``--mass`` plots kg and kg/s instead. ``frame`` renders stored snapshot K (``/particles/all``,
written by the
``snapshots`` diagnostic; negative K counts from the end) with the renderer of the ``pictures``
diagnostic: the walls present at that time (stored with the snapshot), layers from the heights
in the first snapshot, the run's title and time, a scale bar in metres and, by speed, a colour
bar (default top: the free-fall speed over the frame's height, as in the pictures).
Exit codes: 0 written, 2 bad input.
"""
from __future__ import annotations

from granflow.cli import verbosity


def add_parser(sub) -> None:
    p = sub.add_parser("plot", help="figures from run outputs (discharge curves, snapshots)")
    what = p.add_subparsers(dest="plot", metavar="WHAT", help="the figure: flow or frame")
    f = what.add_parser("flow", help="overlay discharge curves of runs (from the flow diagnostic)")
    f.add_argument("runs", nargs="+", metavar="RUN.h5", help="HDF5 outputs with /timeseries/flow")
    f.add_argument("--labels", help="comma-separated legend labels, one per file "
                   "(default: file names)")
    f.add_argument("--rate", action="store_true", help="plot the discharge rate instead of the "
                   "cumulative count")
    f.add_argument("--mass", action="store_true", help="mass (kg, kg/s) instead of particles")
    f.add_argument("--window", type=float, metavar="SECONDS", help="with --rate: also draw a "
                   "centred moving average over this many seconds (at least one sampling "
                   "interval of the flow diagnostic)")
    f.add_argument("--no-mean", action="store_true", help="with --rate: leave out each run's "
                   "mean rate (dashed line over the time it discharged, value in the legend)")
    f.add_argument("--title", help="figure title")
    f.add_argument("-o", "--output", required=True, help="figure file (png, pdf, svg)")
    f.set_defaults(func=flow_main)
    r = what.add_parser("frame", help="render one stored snapshot")
    r.add_argument("run", metavar="RUN.h5", help="HDF5 output with snapshots")
    r.add_argument("--snapshot", type=int, default=-1, metavar="K",
                   help="snapshot index (default -1: the last)")
    r.add_argument("--colour-by", "--color-by", dest="colour_by", default="layer",
                   choices=("layer", "speed", "material", "none"), help="disk colours "
                   "(default layer)")
    r.add_argument("--layers", type=int, default=8, help="horizontal layers (default 8)")
    r.add_argument("--speed-max", type=float, help="top of the speed colour scale (m/s)")
    r.add_argument("--limits", help="x_min,x_max,y_min,y_max (m; default: the walls and the "
                   "first snapshot's particles, plus 5 %%)")
    r.add_argument("--size-px", type=int, default=800, help="width in pixels (default 800)")
    r.add_argument("--dpi", type=int, default=100, help="dpi (default 100)")
    r.add_argument("-o", "--output", required=True, help="image file (png)")
    r.set_defaults(func=frame_main)
    p.set_defaults(func=lambda args: _usage(p))


def _usage(parser) -> int:
    parser.print_help()
    return 2


def flow_main(args) -> int:
    from granflow.viz.flow_curves import plot_flow_curves

    labels = None
    if args.window is not None and not (args.rate and args.window > 0):
        return verbosity.fail(args, f"granflow plot flow: error: --window {args.window:g}: a "
                              "positive number of seconds, with --rate")
    if args.labels is not None:
        labels = [s.strip() for s in args.labels.split(",")]
    try:
        out = plot_flow_curves(args.runs, labels, out=args.output,
                               quantity="rate" if args.rate else "cumulative", mass=args.mass,
                               title=args.title, window=args.window, show_mean=not args.no_mean)
    except (OSError, ValueError) as exc:
        return verbosity.fail(args, f"granflow plot flow: error: {exc}")
    print(f"{out}: {'rate' if args.rate else 'cumulative'} discharge of {len(args.runs)} run(s)")
    return 0


def _parse_limits(text: str):
    parts = [s for s in text.split(",") if s.strip()]
    try:
        vals = tuple(float(s) for s in parts)
    except ValueError:
        vals = ()
    if len(vals) != 4 or not (vals[0] < vals[1] and vals[2] < vals[3]):
        raise ValueError(f"--limits '{text}': expected x_min,x_max,y_min,y_max with "
                         "x_min < x_max and y_min < y_max")
    return vals


def load_snapshot(path, k: int) -> dict:
    """Snapshot ``k`` of an output file with its time, the first snapshot's positions and the
    walls present at that time: dict with position, velocity, radius, material, time, index,
    position0, y0 (first snapshot's heights), walls (S, 2, 2). The walls are the snapshot's own
    wall cells; files written before snapshots held them get the segments of ``/walls``
    without those removed by then (``remove_at``, events)."""
    import h5py
    import numpy as np
    import yaml

    from granflow.io.snapshots import read_snapshot, snapshot_count

    with h5py.File(path, "r") as f:
        n = snapshot_count(f)
        if not n:
            raise ValueError(f"{path}: no snapshots (add a 'snapshots' diagnostic to the "
                             "config)")
        if not -n <= k < n:
            raise ValueError(f"--snapshot {k}: {path} has {n} snapshots "
                             f"(0..{n - 1}, or negative from the end)")
        snap = read_snapshot(f, k)
        if snap["position"].shape[1] != 2:
            raise ValueError(f"{path}: snapshot {k % n} is 3D; 'plot frame' draws 2D runs "
                             "(open 3D runs in ParaView, see 'granflow export')")
        out = {key: snap[key] for key in ("position", "velocity", "radius", "material")
               if key in snap}
        out["time"] = snap["time"]
        out["index"] = k % n
        out["position0"] = read_snapshot(f, 0)["position"]
        out["y0"] = out["position0"][:, 1]
        walls = np.zeros((0, 2, 2))
        if snap["walls"] is not None:
            points, cells, _ = snap["walls"]
            walls = points[cells] if len(cells) else walls
        elif "walls" in f and "a" in f["walls"] and len(f["walls/a"]):
            a, b = f["walls/a"][()], f["walls/b"][()]
            ids = [w.decode() for w in f["walls/id"][()]]
            removed = _removal_times(yaml.safe_load(f.attrs.get("config_yaml", "")) or {})
            keep = np.array([removed.get(w, np.inf) > out["time"] for w in ids])
            walls = np.stack([a, b], axis=1)[keep]
        out["walls"] = walls
        raw = yaml.safe_load(f.attrs.get("config_yaml", "")) or {}
        out["title"] = str(raw.get("title") or "")
        out["gravity"] = tuple(raw.get("gravity") or (0.0, 0.0))
    return out


def _removal_times(raw: dict) -> dict[str, float]:
    """Wall id -> removal time (``remove_at`` and ``events``, groups expanded) of a resolved
    config; walls of a geometry builder are included when the config validates here."""
    try:
        from granflow.config import validate

        cfg = validate(raw)
        walls = [w.model_dump() for w in cfg.all_walls()]
        events = [e.model_dump() for e in cfg.events]
    except (ValueError, OSError, AttributeError):  # other plugins or an older config layout
        walls = [w for w in raw.get("walls") or [] if isinstance(w, dict)]
        events = [e for e in raw.get("events") or [] if isinstance(e, dict)]
    times: dict[str, float] = {}
    for w in walls:
        if w.get("remove_at") is not None:
            times[w["id"]] = float(w["remove_at"])
    for e in events:
        if e.get("at") is None:
            continue
        names = set(e.get("remove") or [])
        for w in walls:
            if w.get("id") in names or set(w.get("groups") or []) & names:
                times[w["id"]] = min(float(e["at"]), times.get(w["id"], float("inf")))
    return times


def frame_main(args) -> int:
    from granflow.viz import frames as fr

    try:
        limits = _parse_limits(args.limits) if args.limits else None
        s = load_snapshot(args.run, args.snapshot)
    except (OSError, ValueError) as exc:
        return verbosity.fail(args, f"granflow plot frame: error: {exc}")
    pos, rad = s["position"], s["radius"]
    bar = None
    walls = s["walls"] if len(s["walls"]) else None
    if limits is None:
        limits = fr.default_limits(walls, s["position0"], rad)
    if args.colour_by == "layer":
        colours = fr.colours_by_layer(fr.layer_index(s["y0"], args.layers))
    elif args.colour_by == "speed":  # the pictures diagnostic's default scale: free fall
        top = args.speed_max or fr.free_fall_speed(limits, s["gravity"])
        colours, top = fr.colours_by_speed(s["velocity"], top)
        bar = (fr.SPEED_CMAP, 0.0, top if top > 0 else 1.0, "speed |v| (m/s)")
    elif args.colour_by == "material":
        colours = fr.colours_by_material(s["material"])
    else:
        colours = fr.uniform_colours(len(pos))
    title = f"t = {s['time']:.4f} s"
    if s["title"]:
        title = f"{s['title']}\n{title}"
    fr.render_frame(args.output, pos, rad, colours, walls, title=title, limits=limits,
                    size_px=args.size_px, dpi=args.dpi, colour_bar=bar)
    print(f"{args.output}: snapshot {s['index']} (t = {s['time']:.6g} s, {len(pos)} particles)")
    return 0
