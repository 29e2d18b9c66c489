#!/usr/bin/python3
"""Reads one ScenarioNet scenario pickle and dumps what the C++ importer needs to JSON.

Run with Debian's /usr/bin/python3; needs numpy only (a ScenarioNet scenario is a plain dict of
numpy arrays, so no MetaDrive or ScenarioNet classes are needed to unpickle it).

Scenario files come from other people, and unpickling runs whatever the pickle names: this reader
therefore loads only plain data (load_pickle: an allow-list of globals and opcodes checked before
anything is built, limits on size and nesting; see "Safe unpickling" below and docs/importers.md).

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

import collections
import io
import json
import math
import os
import pickle
import pickletools
import sys

import numpy as np

# ScenarioNet lane types that cars drive on (BIKE_LANE is left out).
DRIVABLE_LANE_TYPES = ("LANE_SURFACE_STREET", "LANE_FREEWAY", "LANE_UNKNOWN",
                       "LANE_SURFACE_UNSTRUCTURE")
ROAD_EDGE_TYPES = ("ROAD_EDGE_BOUNDARY", "ROAD_EDGE_MEDIAN")
REQUIRED_KEYS = ("length", "metadata", "tracks", "map_features")
ALL_KEYS = "id, version, length, metadata, tracks, dynamic_map_states, map_features"
REQUIRED_STATE_KEYS = ("position", "heading", "velocity", "valid")

# Coordinates are metres in the log's frame (Waymo: within 10^4 m of its origin); a larger one is a
# broken file, and would make the lane sampling below ask for terabytes.
MAX_COORDINATE = 1.0e7
MAX_SAMPLES = 100000  # points per polyline in sample_points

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


# ---------------------------------------------------------------------------------------------
# Safe unpickling. A pickle is a program: unpickling runs whatever callables it names. A scenario
# file from someone else must therefore never name anything but what ScenarioNet's own files use.
# Three checks, each refusing with ReaderError:
#   1. before anything is built, a scan of the opcode stream (pickletools.genops): only the opcodes
#      of plain data, every named global on the allow-list below, MARK nesting and file size within
#      the limits;
#   2. while loading, find_class hands out only checking stand-ins for those globals (the numpy
#      reconstructors check their arguments before they allocate anything);
#   3. after loading, a walk of the result: only builtin containers and scalars and numeric, bool
#      or string numpy arrays, nested at most MAX_NESTING deep, within MAX_ITEMS and MAX_ARRAY_BYTES
#      (shared references counted each time they are reached, as the importer would read them).

MAX_PICKLE_BYTES = 512 * 1024 * 1024  # the largest scenario or dataset pickle read
MAX_MARK_DEPTH = 64                    # nested MARKs (containers being filled) in the stream
MAX_NESTING = 32                       # nested containers in the result (ScenarioNet: 7)
MAX_ITEMS = 20 * 1000 * 1000           # container entries and scalars reached in the result
MAX_ARRAY_BYTES = 2 * 1024 * 1024 * 1024  # numpy array bytes reached in the result
MAX_ARRAY_DIMS = 4
ARRAY_KINDS = "biufcUS"                # numpy dtype kinds allowed: bool, ints, floats, complex, str

# Opcodes that load something other than plain data: persistent ids and extension registry
# (callables chosen by the reader's environment), INST/OBJ/NEWOBJ_EX (call any class with any
# arguments), out-of-band buffers. NEWOBJ stays: it only reaches the classes find_class returns.
REFUSED_OPCODES = frozenset(("PERSID", "BINPERSID", "EXT1", "EXT2", "EXT4", "INST", "OBJ",
                             "NEWOBJ_EX", "NEXT_BUFFER", "READONLY_BUFFER"))
STRING_OPCODES = frozenset(("SHORT_BINUNICODE", "BINUNICODE", "BINUNICODE8", "UNICODE", "STRING",
                            "BINSTRING", "SHORT_BINSTRING"))
NO_STACK_OPCODES = frozenset(("MEMOIZE", "PUT", "BINPUT", "LONG_BINPUT", "FRAME", "PROTO"))
GET_OPCODES = frozenset(("GET", "BINGET", "LONG_BINGET"))
PUT_OPCODES = frozenset(("PUT", "BINPUT", "LONG_BINPUT"))


def _check_dtype(dt, what):
    if not isinstance(dt, np.dtype) or dt.kind not in ARRAY_KINDS or dt.hasobject \
            or dt.fields is not None or dt.subdtype is not None:
        name = "%s (%s)" % (dt.str, dt.name) if isinstance(dt, np.dtype) else repr(dt)
        raise ReaderError("refused pickle: numpy dtype %s in %s (only bool, integer, float, "
                          "complex and string dtypes are read)" % (name, what))
    return dt


def _check_shape(shape, what):
    if (not isinstance(shape, tuple) or len(shape) > MAX_ARRAY_DIMS
            or not all(type(n) is int and n >= 0 for n in shape)):
        raise ReaderError("refused pickle: %s with shape %r (expected a tuple of at most %d sizes)"
                          % (what, shape, MAX_ARRAY_DIMS))
    return shape


class _NdarrayToken:
    """What find_class gives for numpy.ndarray: only _reconstruct accepts it; it cannot be called
    (an ndarray(shape) call would allocate any size) and has no attributes to set."""
    __slots__ = ()


_NDARRAY = _NdarrayToken()


class _Checked:
    """A callable stand-in for one allowed global. A class with __slots__ (not a function) so that
    the pickle's BUILD cannot set attributes on it."""
    __slots__ = ()
    name = ""

    def __call__(self, *args):
        raise NotImplementedError


class _Reconstruct(_Checked):
    """numpy.core.multiarray._reconstruct(ndarray, (0,), b'b'): an empty array that BUILD then
    fills from bytes (ndarray.__setstate__ checks that they match shape and dtype)."""
    __slots__ = ()
    name = "numpy.core.multiarray._reconstruct"

    def __call__(self, *args):
        if len(args) != 3 or args[0] is not _NDARRAY or args[1] != (0,) or args[2] not in (b"b", "b"):
            raise ReaderError("refused pickle: %s called with unexpected arguments" % self.name)
        return np.core.multiarray._reconstruct(np.ndarray, (0,), b"b")


class _Dtype(_Checked):
    __slots__ = ()
    name = "numpy.dtype"

    def __call__(self, *args):
        if not 1 <= len(args) <= 3 or not isinstance(args[0], str) or len(args[0]) > 16 \
                or not all(isinstance(a, bool) for a in args[1:]):
            raise ReaderError("refused pickle: numpy.dtype%r (expected a short type code)" % (args,))
        try:
            dt = np.dtype(*args)
        except (TypeError, ValueError) as e:
            raise ReaderError("refused pickle: numpy.dtype%r: %s" % (args, e))
        return _check_dtype(dt, "a numpy.dtype call")


class _Scalar(_Checked):
    """numpy.core.multiarray.scalar(dtype, bytes): one numpy scalar from its raw bytes."""
    __slots__ = ()
    name = "numpy.core.multiarray.scalar"

    def __call__(self, *args):
        if len(args) != 2 or not isinstance(args[1], bytes):
            raise ReaderError("refused pickle: %s called with unexpected arguments" % self.name)
        dt = _check_dtype(args[0], "a numpy scalar")
        if len(args[1]) != dt.itemsize:
            raise ReaderError("refused pickle: a numpy %s scalar of %d bytes" % (dt, len(args[1])))
        return np.core.multiarray.scalar(dt, args[1])


class _FromBuffer(_Checked):
    """numpy.core.numeric._frombuffer(bytes, dtype, shape, order): an array in pickle protocol 5."""
    __slots__ = ()
    name = "numpy.core.numeric._frombuffer"

    def __call__(self, *args):
        if len(args) != 4 or not isinstance(args[0], (bytes, bytearray)) or args[3] not in ("C", "F"):
            raise ReaderError("refused pickle: %s called with unexpected arguments" % self.name)
        dt = _check_dtype(args[1], "an array")
        shape = _check_shape(args[2], "an array")
        if math.prod(shape) * dt.itemsize != len(args[0]):
            raise ReaderError("refused pickle: an array of shape %r and dtype %s from %d bytes"
                              % (shape, dt, len(args[0])))
        return np.frombuffer(args[0], dtype=dt).reshape(shape, order=args[3]).copy(order="K")


class _Encode(_Checked):
    """_codecs.encode(str, 'latin1'): how pickle protocols 0-2 write bytes."""
    __slots__ = ()
    name = "_codecs.encode"

    def __call__(self, *args):
        if len(args) != 2 or not isinstance(args[0], str) or args[1] != "latin1":
            raise ReaderError("refused pickle: %s called with unexpected arguments" % self.name)
        return args[0].encode("latin1")


_SCALAR_TYPES = (type(None), bool, int, float, complex, str, bytes)
_CONTAINER_TYPES = (list, tuple, set, frozenset, dict, collections.defaultdict)


class _Builtin(_Checked):
    """A builtin type, callable on already loaded data only: scalar types on scalars (str(x) of a
    container would write its repr, any size), container types on one container. Not a type, so
    NEWOBJ cannot reach it either."""
    __slots__ = ()
    type = None

    def __call__(self, *args):
        t = type(self).type
        if t in (list, tuple, set, frozenset, dict):
            ok = len(args) <= 1 and all(isinstance(a, _CONTAINER_TYPES) for a in args)
        else:
            ok = len(args) <= 3 and all(isinstance(a, _SCALAR_TYPES) for a in args)
        if not ok:
            raise ReaderError("refused pickle: builtins.%s called on %s"
                              % (t.__name__, ", ".join(type(a).__name__ for a in args)))
        return t(*args)


def _builtin_standin(t):
    return type("_Builtin_" + t.__name__, (_Builtin,), {"__slots__": (), "type": t})()


# bytes and bytearray are left out: bytes(n) allocates n bytes.
_BUILTINS = {t.__name__: _builtin_standin(t) for t in (int, float, complex, str, bool, list, dict,
                                                       tuple, set, frozenset)}


class _DefaultDict(_Checked):
    __slots__ = ()
    name = "collections.defaultdict"

    def __call__(self, *args):
        if len(args) > 1 or (args and not isinstance(args[0], _Builtin)):
            raise ReaderError("refused pickle: collections.defaultdict called with %s (expected a "
                              "builtin type as its factory)" % ", ".join(type(a).__name__ for a in args))
        return collections.defaultdict(*args)


_NUMPY_GLOBALS = {"_reconstruct": _Reconstruct(), "scalar": _Scalar(), "_frombuffer": _FromBuffer()}
ALLOWED_GLOBALS = ("builtins.{%s}, numpy.ndarray, numpy.dtype, numpy.core.multiarray._reconstruct, "
                   "numpy.core.multiarray.scalar, numpy.core.numeric._frombuffer, "
                   "collections.defaultdict, _codecs.encode (latin1), metadrive/scenarionet ...ScenarioDescription (as a dict)"
                   % ", ".join(sorted(_BUILTINS)))


def allowed_global(module, name):
    """The stand-in find_class returns for module.name, or None when it is not allowed."""
    if module.startswith("numpy._core"):  # numpy 2's module paths
        module = "numpy.core" + module[len("numpy._core"):]
    if module == "builtins":
        return _BUILTINS.get(name)
    if module == "__builtin__":  # protocols 0-2 name Python 2's builtins
        return _BUILTINS.get({"long": "int", "unicode": "str"}.get(name, name))
    if module == "numpy":
        return {"ndarray": _NDARRAY, "dtype": _Dtype()}.get(name)
    if module == "numpy.core.multiarray" and name in ("_reconstruct", "scalar"):
        return _NUMPY_GLOBALS[name]
    if module == "numpy.core.numeric" and name == "_frombuffer":
        return _NUMPY_GLOBALS[name]
    if module == "collections" and name == "defaultdict":
        return _DefaultDict()
    if module == "_codecs" and name == "encode":
        return _Encode()
    if module.split(".")[0] in ("metadrive", "scenarionet") and name == "ScenarioDescription":
        return dict  # MetaDrive's dict subclass, read as the plain mapping it is
    return None


def refused_global(module, name):
    return ReaderError(
        "refused pickle: it asks for the Python callable %s.%s; a ScenarioNet scenario needs only "
        "dicts, lists, scalars and numpy arrays, so nothing else is loaded (nothing was run; "
        "allowed: %s)" % (module, name, ALLOWED_GLOBALS))


def scan_pickle(data):
    """Check 1: the opcode stream, before anything is built."""
    memo = {}      # memo index -> the string stored there (None: something else)
    pushed = []    # what the last stack-changing opcodes pushed (a string, or None)
    marks = 0
    try:
        for op, arg, pos in pickletools.genops(data):
            name = op.name
            if name in REFUSED_OPCODES:
                raise ReaderError("refused pickle: opcode %s at byte %d (loads something other "
                                  "than plain data); nothing was loaded or run" % (name, pos))
            if name == "MARK":
                marks += 1
                if marks > MAX_MARK_DEPTH:
                    raise ReaderError("refused pickle: nested more than %d levels deep"
                                      % MAX_MARK_DEPTH)
            elif pickletools.markobject in op.stack_before:
                marks -= 1
            if name == "GLOBAL":
                module, _, attr = arg.partition(" ")
                if allowed_global(module, attr) is None:
                    raise refused_global(module, attr)
                pushed.append(None)
            elif name == "STACK_GLOBAL":
                if len(pushed) < 2 or not isinstance(pushed[-2], str) or not isinstance(pushed[-1], str):
                    raise ReaderError("refused pickle: a global named by computed values; nothing "
                                      "was loaded or run")
                if allowed_global(pushed[-2], pushed[-1]) is None:
                    raise refused_global(pushed[-2], pushed[-1])
                pushed.append(None)
            elif name in STRING_OPCODES:
                pushed.append(arg if isinstance(arg, str) else None)
            elif name in GET_OPCODES:
                pushed.append(memo.get(arg))
            elif name == "MEMOIZE":
                memo[len(memo)] = pushed[-1] if pushed else None
            elif name in PUT_OPCODES:
                memo[arg] = pushed[-1] if pushed else None
            elif name not in NO_STACK_OPCODES:
                pushed.append(None)
            if len(pushed) > 2:
                del pushed[:-2]
    except ValueError as e:  # genops: unknown opcode, truncated argument, missing STOP
        raise ReaderError("corrupt or truncated pickle (%s)" % e)


class SafeUnpickler(pickle.Unpickler):
    """Check 2: globals resolve only to the stand-ins of allowed_global."""

    def find_class(self, module, name):
        found = allowed_global(module, name)
        if found is None:
            raise refused_global(module, name)
        return found

    def persistent_load(self, pid):
        raise ReaderError("refused pickle: persistent id %r" % (pid,))


def check_loaded(obj):
    """Check 3: the loaded result is plain data within the limits."""
    budget = {"items": 0, "bytes": 0}

    def walk(o, depth):
        if depth > MAX_NESTING:
            raise ReaderError("refused pickle: containers nested more than %d deep (or a "
                              "container holding itself)" % MAX_NESTING)
        budget["items"] += 1
        if budget["items"] > MAX_ITEMS:
            raise ReaderError("refused pickle: more than %d values" % MAX_ITEMS)
        t = type(o)
        if o is None or t in (bool, int, float, complex, str, bytes):
            return
        if t is np.ndarray:
            _check_dtype(o.dtype, "an array")
            if o.ndim > MAX_ARRAY_DIMS:
                raise ReaderError("refused pickle: an array of %d dimensions" % o.ndim)
            budget["bytes"] += o.nbytes
            if budget["bytes"] > MAX_ARRAY_BYTES:
                raise ReaderError("refused pickle: more than %d bytes of arrays" % MAX_ARRAY_BYTES)
            return
        if isinstance(o, np.generic):
            _check_dtype(o.dtype, "a numpy scalar")
            return
        if t in (dict, collections.defaultdict):
            if t is collections.defaultdict and not isinstance(o.default_factory, (_Builtin, type(None))):
                raise ReaderError("refused pickle: a defaultdict with factory %r" % (o.default_factory,))
            for k, v in o.items():
                walk(k, depth + 1)
                walk(v, depth + 1)
            return
        if t in (list, tuple, set, frozenset):
            for v in o:
                walk(v, depth + 1)
            return
        raise ReaderError("refused pickle: it holds a %s.%s (expected dicts, lists, scalars and "
                          "numpy arrays)" % (t.__module__, t.__qualname__))

    walk(obj, 0)
    return obj


def load_pickle(path):
    if not os.path.isfile(path):
        raise ReaderError("no such file")
    size = os.path.getsize(path)
    if size > MAX_PICKLE_BYTES:
        raise ReaderError("refused pickle: %d bytes, more than the %d bytes a scenario may have"
                          % (size, MAX_PICKLE_BYTES))
    with open(path, "rb") as f:
        data = f.read()
    if len(data) < 2 or data[0] != 0x80 or not 2 <= data[1] <= 5:
        raise ReaderError("not a pickle of protocol 2 to 5 (ScenarioNet writes protocol 4): the "
                          "file starts with %r" % data[:8])
    scan_pickle(data)
    try:
        obj = SafeUnpickler(io.BytesIO(data)).load()
    except ReaderError:
        raise
    except (pickle.UnpicklingError, EOFError, ValueError, TypeError, AttributeError,
            IndexError, KeyError, ImportError, MemoryError, OverflowError, RecursionError) as e:
        raise ReaderError("corrupt or truncated pickle (%s: %s)" % (type(e).__name__, e))
    return check_loaded(obj)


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
    xy = pts[:, :2]
    if (np.abs(xy[np.isfinite(xy)]) > MAX_COORDINATE).any():
        raise ReaderError("a map feature has coordinates beyond %g m (expected a log's local frame)"
                          % MAX_COORDINATE)
    return xy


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
    n = min(MAX_SAMPLES, max(2, int(math.ceil(s[-1] / step)) + 1))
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
    if not (math.isfinite(dt) and dt > 0):
        raise ReaderError("metadata.ts gives a time step of %r s (expected increasing times)" % dt)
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
        except (TypeError, ValueError, KeyError, AttributeError, IndexError, OverflowError,
                MemoryError) as e:
            # plain data (load_pickle checked that) of the wrong shape somewhere
            fail(argv[2], "not a ScenarioNet scenario (%s: %s; expected keys %s with ScenarioNet's "
                 "value types)" % (type(e).__name__, e, ALL_KEYS))
    elif len(argv) == 4 and argv[1] == "list":
        try:
            list_dataset(argv[2], argv[3])
        except ReaderError as e:
            fail(argv[2], str(e))
    else:
        fail("-", "usage: scenarionet_reader.py dump SCENARIO.pkl OUT.json | list DIR OUT.json")


if __name__ == "__main__":
    main(sys.argv)
