#!/usr/bin/env python3
"""Writes the ready scenes of scenes/ (docs/scenes.md): a T-junction, a single-lane
roundabout, a tight urban corner and a loading dock, drawn in a local metric frame (X east, Y north, metres),
right-hand traffic. Deterministic: run it again and the files come out byte-identical.

    python3 tools/make_scenes.py scenes
"""
import json
import math
import sys
from pathlib import Path

STEP = 0.25  # spacing of the points along paths and kerbs [m]
ARM_HALF_WIDTH = 5.0  # the roundabout's arms: two 3.5 m lanes flared by 1.5 m each side [m]


def line(a, b):
    n = max(1, math.ceil(math.dist(a, b) / STEP))
    return [(a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n) for k in range(n + 1)]


def arc(c, r, a0, a1):
    """Points on the circle about c of radius r from angle a0 to a1 [rad] (either way)."""
    n = max(2, math.ceil(abs(a1 - a0) * r / STEP))
    return [(c[0] + r * math.cos(a0 + (a1 - a0) * k / n), c[1] + r * math.sin(a0 + (a1 - a0) * k / n))
            for k in range(n + 1)]


def join(*parts):
    out = []
    for p in parts:
        for q in p:
            if not out or math.dist(out[-1], q) > 1e-9:
                out.append(q)
    return out


def rounded(p):
    return [[round(x, 3) + 0.0, round(y, 3) + 0.0] for x, y in p]


def feature(kind, fid, geometry_type, coordinates, **props):
    return {"type": "Feature", "id": fid, "properties": {"kind": kind, **props},
            "geometry": {"type": geometry_type, "coordinates": coordinates}}


def straight(a, b):
    """A kerb's straight: its two ends are all it needs."""
    return [a, b]


def kerb(fid, pts, **props):
    return feature("kerb", fid, "LineString", rounded(pts), **props)


def path(fid, pts, **props):
    return feature("path", fid, "LineString", rounded(pts), **props)


def circle(c, r, n=48):
    pts = [(c[0] + r * math.cos(2 * math.pi * k / n), c[1] + r * math.sin(2 * math.pi * k / n)) for k in range(n)]
    return rounded(pts + pts[:1])


def collection(name, description, features):
    return {"type": "FeatureCollection", "name": name, "description": " ".join(description.split()),
            "frame": "local", "features": features}


def t_junction():
    """Main road east–west (7 m, kerbs at y = ±3.5), side road north (7 m, kerbs at x = ±3.5);
    the corner kerbs have radii 12 m (north-east, the right turn) and 15 m (north-west)."""
    ne, nw = 12.0, 15.0
    cne = (3.5 + ne, 3.5 + ne)
    cnw = (-3.5 - nw, 3.5 + nw)
    f = [
        kerb("south-kerb", straight((-90, -3.5), (90, -3.5))),
        kerb("north-west-kerb", join(straight((-90, 3.5), (cnw[0], 3.5)),
                                     arc(cnw, nw, -math.pi / 2, 0.0),
                                     straight((-3.5, cnw[1]), (-3.5, 90)))),
        kerb("north-east-kerb", join(straight((3.5, 90), (3.5, cne[1])),
                                     arc(cne, ne, math.pi, 1.5 * math.pi),
                                     straight((cne[0], 3.5), (90, 3.5)))),
        # A signpost on the footway 1 m behind the 12 m corner's apex.
        feature("obstacle", "signpost", "Polygon",
                [circle((cne[0] - (ne - 1.15) / math.sqrt(2), cne[1] - (ne - 1.15) / math.sqrt(2)), 0.15, 12)]),
    ]
    # Right turn from the main road (westbound, lane y = +1.75) into the side road (northbound,
    # lane x = +1.75), on the lane centres: about the 12 m corner's centre.
    r = ne + 1.75
    f.append(path("right-turn", join(line((90, 1.75), (cne[0], 1.75)),
                                     arc(cne, r, 1.5 * math.pi, math.pi),
                                     line((1.75, cne[1]), (1.75, 90)))))
    # The same turn swung wide over both lanes, as a driver of a long combination makes it:
    # on y = -1 along the main road, about the corner's centre, then on x = -1.
    rw = cne[1] + 1.0
    f.append(path("right-turn-wide", join(line((90, -1.0), (cne[0], -1.0)),
                                          arc(cne, rw, 1.5 * math.pi, math.pi),
                                          line((cne[0] - rw, cne[1]), (cne[0] - rw, 90)))))
    # Left turn from the main road (eastbound, lane y = -1.75) into the side road
    # (northbound, x = +1.75): about the 15 m corner's centre moved to fit both lanes.
    rl = 1.75 - cnw[0]
    cl = (1.75 - rl, -1.75 + rl)
    f.append(path("left-turn", join(line((-90, -1.75), (cl[0], -1.75)),
                                    arc(cl, rl, -math.pi / 2, 0.0),
                                    line((1.75, cl[1]), (1.75, 90)))))
    return collection("t-junction", t_junction.__doc__.strip(), f)


def turned(pts, phi):
    s, c = math.sin(phi), math.cos(phi)
    return [(c * x - s * y, s * x + c * y) for x, y in pts]


def roundabout():
    """Single-lane roundabout, inscribed circle diameter 28 m (outer kerb r = 14 m), central
    island r = 5 m inside a mountable truck apron to r = 8 m; four two-lane arms flared to 10 m with
    15 m entry and exit kerb radii; right-hand traffic, counter-clockwise circulation on the
    lane centre r = 11 m."""
    R, island, apron, rf = 14.0, 5.0, 8.0, 15.0
    f = []
    # The outer kerb between the east and the north arm: the east arm's kerb y = 3.5, a 10 m
    # fillet onto the circle, the circle, a fillet onto the north arm's kerb x = 3.5; the
    # other three quarters are this one turned.
    w = ARM_HALF_WIDTH
    xc = math.sqrt((R + rf) ** 2 - (w + rf) ** 2)
    c1, c2 = (xc, w + rf), (w + rf, xc)
    t1 = math.atan2(c1[1], c1[0])
    quarter = join(straight((90, w), (xc, w)),
                   arc(c1, rf, -math.pi / 2, t1 - math.pi),
                   arc((0, 0), R, t1, math.pi / 2 - t1),
                   arc(c2, rf, math.pi / 2 - t1 - math.pi, -math.pi),
                   straight((w, xc), (w, 90)))
    for q, name in enumerate(["north-east", "north-west", "south-west", "south-east"]):
        f.append(kerb(f"{name}-kerb", turned(quarter, q * math.pi / 2)))
    f.append(feature("obstacle", "central-island", "Polygon", [circle((0, 0), island, 72)]))
    f.append(feature("overrun", "truck-apron", "Polygon",
                     [circle((0, 0), apron, 96), list(reversed(circle((0, 0), island, 72)))]))
    # Paths: enter from the east arm (westbound, lane y = +1.75) by a 20 m fillet, circulate
    # on r = 11 m, leave by a 20 m fillet at the first (north), second (west) or third (south)
    # exit onto the outbound lane.
    rc, re = 11.0, 20.0
    ce = (math.sqrt((rc + re) ** 2 - (1.75 + re) ** 2), 1.75 + re)
    te = math.atan2(ce[1], ce[0])
    entry = join(line((90, 1.75), (ce[0], 1.75)), arc(ce, re, -math.pi / 2, te - math.pi))
    cx = (1.75 + re, ce[0])  # the north exit's fillet centre
    tx = math.atan2(cx[1], cx[0])
    for q, name in [(1, "east-to-north"), (2, "east-to-west"), (3, "east-to-south")]:
        phi = (q - 1) * math.pi / 2
        centre = turned([cx], phi)[0]
        fillet = arc(centre, re, tx - math.pi + phi, -math.pi + phi)
        end = fillet[-1]
        heading = math.pi / 2 + phi
        far = (end[0] + 80 * math.cos(heading), end[1] + 80 * math.sin(heading))
        f.append(path(name, join(entry, arc((0, 0), rc, te, tx + phi), fillet, line(end, far))))
    return collection("roundabout", roundabout.__doc__.strip(), f)


def urban_corner():
    """A tight urban corner: a right turn from a 7 m street (lanes 3.5 m) into a 6 m one-way
    street, corner kerb radius 8 m, a lamp post 0.6 m behind the kerb at the apex."""
    r = 8.0
    c = (3.0 + r, 3.5 + r)
    f = [
        kerb("far-kerb", straight((-60, -3.5), (60, -3.5))),
        kerb("west-kerb", join(straight((-60, 3.5), (-3.0, 3.5)), straight((-3.0, 3.5), (-3.0, 70)))),
        kerb("corner-kerb", join(straight((3.0, 70), (3.0, c[1])), arc(c, r, math.pi, 1.5 * math.pi),
                                 straight((c[0], 3.5), (60, 3.5)))),
        feature("obstacle", "lamp-post", "Polygon",
                [circle((c[0] - (r - 0.6 - 0.1) / math.sqrt(2), c[1] - (r - 0.6 - 0.1) / math.sqrt(2)), 0.1, 12)]),
    ]
    rp = r + 1.75 + 1.0
    f.append(path("right-turn", join(line((60, c[1] - rp), (c[0], c[1] - rp)),
                                     arc(c, rp, 1.5 * math.pi, math.pi),
                                     line((c[0] - rp, c[1]), (c[0] - rp, 70)))))
    return collection("urban-corner", urban_corner.__doc__.strip(), f)


def clothoid_path(pieces, start, heading, ds=0.01):
    """Points every STEP along pieces of (length, curvature at start, curvature at end)
    [m, 1/m], curvature linear along each, from `start` heading `heading` [rad]."""
    x, y, h = start[0], start[1], heading
    pts, travelled, next_at = [(x, y)], 0.0, STEP
    for length, k0, k1 in pieces:
        n = max(1, round(length / ds))
        for i in range(n):
            k = k0 + (k1 - k0) * (i + 0.5) / n
            step = length / n
            x += step * math.cos(h + 0.5 * k * step)
            y += step * math.sin(h + 0.5 * k * step)
            h += k * step
            travelled += step
            if travelled >= next_at - 1e-9:
                pts.append((x, y))
                next_at += STEP
    if math.dist(pts[-1], (x, y)) > 1e-6:
        pts.append((x, y))
    return pts, (x, y), h


def loading_dock():
    """A loading dock: a building face along y = 0 with bays every 4 m, semitrailers parked in
    the bays either side of the free one (x = 0), a yard 72 m deep. Path `reverse-into-bay`
    is for backing (roadtrain drive --reverse): the last unit's effective axle travels west,
    turns right through a 90° curve of R = 20 m between 20 m clothoids and backs 30 m north
    into the bay, stopping 4.6 m short of the dock face (the EMS semitrailer's rear 0.3 m
    short of it)."""
    f = [
        feature("obstacle", "dock-building", "Polygon",
                [rounded([(-40, 0), (100, 0), (100, 12), (-40, 12), (-40, 0)])]),
        kerb("yard-edge-south", straight((-40, -72), (100, -72))),
        kerb("yard-edge-west", straight((-40, -72), (-40, 0))),
    ]
    for x in (-8.0, -4.0, 4.0, 8.0):
        w, length = 1.275, 13.6
        f.append(feature("obstacle", f"parked-semitrailer-{'w' if x < 0 else 'e'}{abs(int(x / 4))}", "Polygon",
                         [rounded([(x - w, -length), (x + w, -length), (x + w, -0.3), (x - w, -0.3),
                                   (x - w, -length)])]))
    k = 1.0 / 20.0
    pieces = [(10.0, 0.0, 0.0), (20.0, 0.0, -k), (20.0 * (math.pi / 2 - 20.0 * k), -k, -k),
              (20.0, -k, 0.0), (30.0, 0.0, 0.0)]
    pts, end, _ = clothoid_path(pieces, (0.0, 0.0), math.pi)
    dx, dy = 0.0 - end[0], -4.6 - end[1]
    pts = [(x + dx, y + dy) for x, y in pts]
    f.append(path("reverse-into-bay", pts))
    return collection("loading-dock", loading_dock.__doc__.strip(), f)


def main(out):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for scene in (t_junction(), roundabout(), urban_corner(), loading_dock()):
        # One feature per line: small files that still diff well.
        head = {k: v for k, v in scene.items() if k != "features"}
        text = json.dumps(head, ensure_ascii=False)[:-1] + ', "features": [\n'
        text += ",\n".join(json.dumps(f, separators=(",", ":")) for f in scene["features"])
        (out / f"{scene['name']}.geojson").write_text(text + "\n]}\n")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "scenes")
