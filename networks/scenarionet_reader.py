#!/usr/bin/python3
"""Reads one ScenarioNet scenario pickle and dumps what the C++ importer needs to JSON.

Run with Debian's /usr/bin/python3; needs numpy only (a ScenarioNet scenario is a plain dict of
numpy arrays, so no MetaDrive or ScenarioNet classes are needed to unpickle it).

Usage:
  scenarionet_reader.py dump SCENARIO.pkl OUT.json [--default-lane-width M]
  scenarionet_reader.py list DIR OUT.json

`dump` writes {"source", "id", "dataset", "coordinate", "dt", "num_steps", "sdc_id",
"has_lane_topology", "traffic_side", "traffic_side_votes", "lanes", "tracks"} (see docs/importers.md).
Coordinates are the log's own (metres); headings are rad counter-clockwise from +x.
`list` writes {"scenarios": [paths]}: the scenario pickles of a ScenarioNet dataset folder (from
dataset_summary.pkl and dataset_mapping.pkl) or, without a summary, every *.pkl in the folder.

Errors: one line "scenarionet_reader: FILE: what" on stderr and exit status 2.
"""

import json
import math
import os
import pickle
import sys

import numpy as np

# ScenarioNet lane types that cars drive on (BIKE_LANE is left out).
DRIVABLE_LANE_TYPES = ("LANE_SURFACE_STREET", "LANE_FREEWAY", "LANE_UNKNOWN",
                       "LANE_SURFACE_UNSTRUCTURE")
ROAD_EDGE_TYPES = ("ROAD_EDGE_BOUNDARY", "ROAD_EDGE_MEDIAN")
REQUIRED_KEYS = ("length", "metadata", "tracks", "map_features")
ALL_KEYS = "id, version, length, metadata, tracks, dynamic_map_states, map_features"
REQUIRED_STATE_KEYS = ("position", "heading", "velocity", "valid")

# Lane width estimation (metres).
MIN_LANE_WIDTH = 2.5
MAX_LANE_WIDTH = 4.5
# A road edge farther than this from a lane centre line does not bound that lane.
MAX_EDGE_DISTANCE = 0.5 * MAX_LANE_WIDTH


class ReaderError(Exception):
    """Bad input; the message says what was expected."""


def fail(path, what):
    sys.stderr.write("scenarionet_reader: %s: %s\n" % (path, what))
    sys.exit(2)


class PlainUnpickler(pickle.Unpickler):
    """Unpickles ScenarioNet files without MetaDrive: MetaDrive's ScenarioDescription (a dict
    subclass some versions pickle) loads as a plain dict, and numpy 2's numpy._core module paths
    map to numpy 1's numpy.core."""

    def find_class(self, module, name):
        if module.startswith("numpy._core"):
            module = "numpy.core" + module[len("numpy._core"):]
        try:
            return super().find_class(module, name)
        except (ImportError, AttributeError):
            if module.split(".")[0] in ("metadrive", "scenarionet") and name == "ScenarioDescription":
                return dict
            raise ReaderError("the pickle needs the Python class %s.%s, which is not available "
                              "(expected a ScenarioNet scenario of dicts and numpy arrays)"
                              % (module, name))


def load_pickle(path):
    if not os.path.isfile(path):
        raise ReaderError("no such file")
    try:
        with open(path, "rb") as f:
            return PlainUnpickler(f).load()
    except ReaderError:
        raise
    except (pickle.UnpicklingError, EOFError, ValueError, TypeError, AttributeError,
            IndexError, KeyError, ImportError, MemoryError, OverflowError) as e:
        raise ReaderError("corrupt or truncated pickle (%s: %s)" % (type(e).__name__, e))


def as_id(x):
    """Feature and track ids as strings (ScenarioNet mixes int and str ids)."""
    if isinstance(x, (bytes, bytearray)):
        return x.decode()
    if isinstance(x, (np.integer, int)):
        return str(int(x))
    return str(x)


def id_list(value):
    if value is None:
        return []
    return [as_id(v) for v in list(value)]


def neighbour_ids(value):
    """left_neighbor/right_neighbor: a list of dicts with feature_id (Waymo) or a list of ids."""
    out = []
    for v in list(value if value is not None else []):
        out.append(as_id(v["feature_id"]) if isinstance(v, dict) else as_id(v))
    return out


def polyline_xy(feature):
    pts = np.asarray(feature.get("polyline", np.zeros((0, 2))), dtype=np.float64)
    if pts.ndim != 2 or pts.shape[0] == 0:
        return np.zeros((0, 2))
    return pts[:, :2]


def point_polyline_distances(points, polyline):
    """Distance of each of points [N, 2] to the polyline [M, 2] (segments), metres."""
    if len(polyline) == 1:
        return np.linalg.norm(points - polyline[0], axis=1)
    a = polyline[:-1][None, :, :]
    ab = (polyline[1:] - polyline[:-1])[None, :, :]
    ap = points[:, None, :] - a
    denom = np.maximum((ab * ab).sum(axis=2), 1e-12)
    t = np.clip((ap * ab).sum(axis=2) / denom, 0.0, 1.0)
    closest = a + t[:, :, None] * ab
    return np.linalg.norm(points[:, None, :] - closest, axis=2).min(axis=1)


def sample_points(polyline, step):
    """Points every `step` metres along the polyline [N, 2] (at least its two ends)."""
    seg = np.linalg.norm(np.diff(polyline, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0.0:
        return polyline[:1]
    n = max(2, int(math.ceil(s[-1] / step)) + 1)
    q = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(q, s, polyline[:, 0]), np.interp(q, s, polyline[:, 1])], axis=1)


def lane_width(feature, polyline, lanes_xy, road_edges_xy, default_width):
    """(width m, source) of one lane: from the data's per-point half widths, else from the
    distance to neighbour lane centre lines, else from the nearest road edges, else the default."""
    w = feature.get("width")
    if w is not None:
        w = np.asarray(w, dtype=np.float64)
        if w.ndim == 2 and w.shape[1] == 2:
            total = w[:, 0] + w[:, 1]
            ok = (w[:, 0] > 0.25) & (w[:, 1] > 0.25) & (total <= 2.0 * MAX_LANE_WIDTH)
            if ok.any():
                return float(np.clip(np.median(total[ok]), MIN_LANE_WIDTH, MAX_LANE_WIDTH)), "data"
        elif w.ndim <= 1 and w.size >= 1 and np.isfinite(w).all() and float(np.median(w)) > 0:
            return float(np.clip(np.median(w), MIN_LANE_WIDTH, MAX_LANE_WIDTH)), "data"
    samples = sample_points(polyline, 2.0) if len(polyline) > 1 else polyline
    polygon = feature.get("polygon")
    if polygon is not None and len(polygon) >= 3 and len(samples) >= 3:
        ring = np.asarray(polygon, dtype=np.float64)[:, :2]
        ring = np.concatenate([ring, ring[:1]])
        k = max(1, len(samples) // 10)  # skip the ends, which lie next to the polygon's end caps
        inner = samples[k:len(samples) - k] if len(samples) > 2 * k else samples
        d = point_polyline_distances(inner, ring)
        if np.isfinite(d).all() and float(np.median(d)) > 0.5:
            return float(np.clip(2.0 * np.median(d), MIN_LANE_WIDTH, MAX_LANE_WIDTH)), "polygon"
    dists = []
    for nid in neighbour_ids(feature.get("left_neighbor")) + neighbour_ids(feature.get("right_neighbor")):
        other = lanes_xy.get(nid)
        if other is not None and len(other) > 0:
            d = point_polyline_distances(samples, other)
            dists.append(float(np.median(d)))
    dists = [d for d in dists if MIN_LANE_WIDTH * 0.8 <= d <= MAX_LANE_WIDTH * 1.5]
    if dists:
        return float(np.clip(min(dists), MIN_LANE_WIDTH, MAX_LANE_WIDTH)), "neighbours"
    half = []
    lo = samples.min(axis=0) - MAX_EDGE_DISTANCE
    hi = samples.max(axis=0) + MAX_EDGE_DISTANCE
    for edge in road_edges_xy:
        if (edge.max(axis=0) < lo).any() or (edge.min(axis=0) > hi).any():
            continue  # bounding boxes apart: farther than MAX_EDGE_DISTANCE
        d = point_polyline_distances(samples, edge)
        near = d[d <= MAX_EDGE_DISTANCE]
        if len(near) >= max(1, len(d) // 2):
            half.append(float(np.median(near)))
    if len(half) >= 2:
        half.sort()
        return float(np.clip(half[0] + half[1], MIN_LANE_WIDTH, MAX_LANE_WIDTH)), "road_edges"
    if len(half) == 1:
        return float(np.clip(2.0 * half[0], MIN_LANE_WIDTH, MAX_LANE_WIDTH)), "road_edges"
    return float(default_width), "default"


def traffic_side(lanes_xy):
    """Votes from antiparallel lane pairs 2..8 m apart: in right-hand traffic the opposite
    direction lies to the left of a lane. Returns (side, {"right": n, "left": m})."""
    pts, dirs, owner = [], [], []
    for k, (lid, pl) in enumerate(sorted(lanes_xy.items())):
        if len(pl) < 2:
            continue
        p = sample_points(pl, 5.0)
        if len(p) < 2:
            continue
        d = np.gradient(p, axis=0)
        n = np.linalg.norm(d, axis=1, keepdims=True)
        good = n[:, 0] > 1e-6
        pts.append(p[good])
        dirs.append(d[good] / n[good])
        owner.append(np.full(int(good.sum()), k))
    votes = {"right": 0, "left": 0}
    if not pts:
        return "unknown", votes
    p = np.concatenate(pts)
    d = np.concatenate(dirs)
    o = np.concatenate(owner)
    for i in range(len(p)):
        off = p - p[i]
        dist = np.linalg.norm(off, axis=1)
        cand = (dist >= 2.0) & (dist <= 8.0) & (o != o[i]) & ((d @ d[i]) < -0.9)
        if not cand.any():
            continue
        j = np.flatnonzero(cand)[np.argmin(dist[cand])]
        cross = d[i, 0] * off[j, 1] - d[i, 1] * off[j, 0]
        votes["right" if cross > 0 else "left"] += 1
    total = votes["right"] + votes["left"]
    if total < 10:
        return "unknown", votes
    if votes["right"] >= 0.7 * total:
        return "right", votes
    if votes["left"] >= 0.7 * total:
        return "left", votes
    return "unknown", votes


def finite_list(a, digits):
    a = np.asarray(a, dtype=np.float64)
    a = np.where(np.isfinite(a), a, 0.0)
    return [round(float(v), digits) for v in a]


def track_scalar(state, key, valid, default):
    v = state.get(key)
    if v is None:
        return default
    v = np.asarray(v, dtype=np.float64).reshape(-1)
    if v.size == 0:
        return default
    if v.size == valid.size and valid.any():
        v = v[valid]
    v = v[np.isfinite(v) & (v > 0)]
    return float(np.median(v)) if v.size else default


def dump(path, out_path, default_width):
    data = load_pickle(path)
    if not isinstance(data, dict):
        raise ReaderError("not a ScenarioNet scenario: the pickle holds a %s, expected a dict with "
                          "keys %s" % (type(data).__name__, ALL_KEYS))
    missing = [k for k in REQUIRED_KEYS if k not in data]
    if missing:
        raise ReaderError("not a ScenarioNet scenario: missing keys %s (expected keys %s)"
                          % (", ".join(missing), ALL_KEYS))
    meta = data["metadata"] if isinstance(data["metadata"], dict) else {}
    num_steps = int(data["length"])
    ts = meta.get("ts")
    dt = 0.1
    if ts is not None and len(ts) >= 2:
        dt = round(float(np.median(np.diff(np.asarray(ts, dtype=np.float64)))), 4)
    tracks_in = data["tracks"]
    if not isinstance(tracks_in, dict):
        raise ReaderError("not a ScenarioNet scenario: 'tracks' is not a dict")
    sdc_id = meta.get("sdc_id")
    if sdc_id is None:
        raise ReaderError("no ego (sdc) track: metadata has no 'sdc_id'")
    sdc_id = as_id(sdc_id)
    keyed = {as_id(k): v for k, v in tracks_in.items()}
    if sdc_id not in keyed:
        raise ReaderError("no ego (sdc) track: metadata.sdc_id '%s' is not a key of 'tracks'" % sdc_id)

    tracks = []
    for tid in sorted(keyed, key=lambda s: (len(s), s)):
        tr = keyed[tid]
        state = tr.get("state") if isinstance(tr, dict) else None
        if not isinstance(state, dict) or any(k not in state for k in REQUIRED_STATE_KEYS):
            raise ReaderError("track '%s' is not a ScenarioNet track: expected state with keys %s"
                              % (tid, ", ".join(REQUIRED_STATE_KEYS)))
        pos = np.asarray(state["position"], dtype=np.float64)
        vel = np.asarray(state["velocity"], dtype=np.float64)
        heading = np.asarray(state["heading"], dtype=np.float64).reshape(-1)
        valid = np.asarray(state["valid"]).reshape(-1).astype(bool)
        if (pos.ndim != 2 or pos.shape[0] != num_steps or pos.shape[1] < 2 or vel.ndim != 2
                or vel.shape[0] != num_steps or heading.size != num_steps or valid.size != num_steps):
            raise ReaderError("track '%s': state arrays must have length %d (position [T,3], "
                              "velocity [T,2], heading [T], valid [T])" % (tid, num_steps))
        valid = valid & np.isfinite(pos[:, :2]).all(axis=1) & np.isfinite(heading)
        tracks.append({
            "id": tid,
            "type": str(tr.get("type", "UNKNOWN")),
            "length": round(track_scalar(state, "length", valid, 4.5), 3),
            "width": round(track_scalar(state, "width", valid, 2.0), 3),
            "valid": [bool(v) for v in valid],
            "x": finite_list(pos[:, 0], 3),
            "y": finite_list(pos[:, 1], 3),
            "heading": finite_list(heading, 4),
            "vx": finite_list(vel[:, 0], 3),
            "vy": finite_list(vel[:, 1], 3),
        })
    sdc = next(t for t in tracks if t["id"] == sdc_id)
    if not any(sdc["valid"]):
        raise ReaderError("no ego (sdc) track: track '%s' has no valid frame" % sdc_id)

    features = data["map_features"]
    if not isinstance(features, dict):
        raise ReaderError("not a ScenarioNet scenario: 'map_features' is not a dict")
    lanes_xy, lane_features, road_edges_xy = {}, {}, []
    for fid, f in features.items():
        if not isinstance(f, dict):
            continue
        ftype = str(f.get("type", ""))
        if ftype in DRIVABLE_LANE_TYPES:
            lanes_xy[as_id(fid)] = polyline_xy(f)
            lane_features[as_id(fid)] = f
        elif ftype in ROAD_EDGE_TYPES:
            pl = polyline_xy(f)
            if len(pl) >= 2:
                road_edges_xy.append(pl)
    has_topology = any(len(id_list(f.get("entry_lanes"))) + len(id_list(f.get("exit_lanes"))) > 0
                       for f in lane_features.values())
    lanes = []
    for lid in sorted(lane_features, key=lambda s: (len(s), s)):
        f = lane_features[lid]
        pl = lanes_xy[lid]
        if len(pl) < 2:
            width, source = float(default_width), "default"
        else:
            width, source = lane_width(f, pl, lanes_xy, road_edges_xy, default_width)
        speed = f.get("speed_limit_kmh")
        if speed is None and f.get("speed_limit_mph") is not None:
            speed = float(f["speed_limit_mph"]) * 1.609344
        speed_ms = None
        if speed is not None and np.isfinite(float(speed)) and float(speed) > 0:
            speed_ms = round(float(speed) / 3.6, 3)
        lanes.append({
            "id": lid,
            "type": str(f.get("type")),
            "x": finite_list(pl[:, 0], 3),
            "y": finite_list(pl[:, 1], 3),
            "width": round(width, 3),
            "width_source": source,
            "entry": id_list(f.get("entry_lanes")),
            "exit": id_list(f.get("exit_lanes")),
            "left": neighbour_ids(f.get("left_neighbor")),
            "right": neighbour_ids(f.get("right_neighbor")),
            "speed_limit": speed_ms,
        })
    side, votes = traffic_side(lanes_xy)
    out = {
        "source": os.path.abspath(path),
        "id": as_id(data.get("id", meta.get("scenario_id", os.path.splitext(os.path.basename(path))[0]))),
        "dataset": str(meta.get("dataset", "")),
        "coordinate": str(meta.get("coordinate", "")),
        "dt": dt,
        "num_steps": num_steps,
        "sdc_id": sdc_id,
        "has_lane_topology": bool(has_topology),
        "traffic_side": side,
        "traffic_side_votes": votes,
        "lanes": lanes,
        "tracks": tracks,
    }
    with open(out_path, "w") as f:
        json.dump(out, f, separators=(",", ":"))


def list_dataset(folder, out_path):
    if not os.path.isdir(folder):
        raise ReaderError("no such folder")
    summary_path = os.path.join(folder, "dataset_summary.pkl")
    mapping_path = os.path.join(folder, "dataset_mapping.pkl")
    files = []
    if os.path.isfile(summary_path):
        summary = load_pickle(summary_path)
        if not isinstance(summary, dict):
            raise ReaderError("dataset_summary.pkl: expected a dict {scenario file: summary}")
        mapping = load_pickle(mapping_path) if os.path.isfile(mapping_path) else {}
        if not isinstance(mapping, dict):
            raise ReaderError("dataset_mapping.pkl: expected a dict {scenario file: sub-folder}")
        for name in sorted(summary):
            files.append(os.path.normpath(os.path.join(folder, str(mapping.get(name, "")), str(name))))
    else:
        for name in sorted(os.listdir(folder)):
            if name.endswith(".pkl") and name != "dataset_mapping.pkl":
                files.append(os.path.join(folder, name))
    if not files:
        raise ReaderError("no scenario pickles (expected dataset_summary.pkl or *.pkl files)")
    with open(out_path, "w") as f:
        json.dump({"scenarios": files}, f)


def main(argv):
    if len(argv) >= 4 and argv[1] == "dump":
        width = 3.5
        if len(argv) == 6 and argv[4] == "--default-lane-width":
            width = float(argv[5])
        elif len(argv) != 4:
            fail(argv[2], "usage: dump SCENARIO.pkl OUT.json [--default-lane-width M]")
        try:
            dump(argv[2], argv[3], width)
        except ReaderError as e:
            fail(argv[2], str(e))
    elif len(argv) == 4 and argv[1] == "list":
        try:
            list_dataset(argv[2], argv[3])
        except ReaderError as e:
            fail(argv[2], str(e))
    else:
        fail("-", "usage: scenarionet_reader.py dump SCENARIO.pkl OUT.json | list DIR OUT.json")


if __name__ == "__main__":
    main(sys.argv)
