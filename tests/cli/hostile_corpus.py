#!/usr/bin/env python3
"""The bad-input corpus: hostile inputs against every command that reads a file.

Each entry runs one hmps command and states what must happen: the exit code (2 for bad input),
a part of the message (the JSON path or the file), and that no output was written. Entries come
in classes (syntax, types, unknown keys, ranges, semantics, STL, limits, command line,
checkpoint, VTU, faults); the run prints one line per entry and a table of outcomes per class.
A crash (signal), a hang (timeout) or a run beyond the memory cap fails the entry whatever it
expected.

Usage: hostile_corpus.py HMPS DATA_DIR [--only SUBSTRING] [--list]
"""
import copy
import json
import re
import os
import resource
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time

HMPS, DATA = sys.argv[1], sys.argv[2]
ONLY = sys.argv[sys.argv.index("--only") + 1] if "--only" in sys.argv else ""
# a sanitizer build (HMPS_SANITIZED=1, set by ctest in build-asan) reserves terabytes of address
# space for its shadow memory and runs 10-20 times slower: there the memory cap is ASan's own
# resident-memory limit (an abort, so a failure) and a hang is five times longer
SANITIZED = os.environ.get("HMPS_SANITIZED") == "1"
TIMEOUT_S = 300 if SANITIZED else 60  # a hang: no entry may run longer
MEMORY_CAP = 8 << 30  # [bytes] of address space per run: "eats memory without a word" fails
if SANITIZED:
    os.environ["ASAN_OPTIONS"] = (os.environ.get("ASAN_OPTIONS", "") +
                                  ":hard_rss_limit_mb=%d:allocator_may_return_null=1" %
                                  (MEMORY_CAP >> 20)).lstrip(":")
TMP = tempfile.mkdtemp(prefix="hmps-corpus-")

CASE = json.load(open(os.path.join(DATA, "small_cantilever.json")))
DOMAIN = json.load(open(os.path.join(DATA, "small_domain.json")))
# a domain that uses every kind of key, so that the generated mutations reach them all
RICH = copy.deepcopy(DOMAIN)
RICH["bodies"] += [
    {"name": "plate", "role": "non-design", "op": "add",
     "box": {"min": [1.75, 0, 0], "max": [2, 1, 0.25]}},
    {"name": "hole", "role": "void",
     "cylinder": {"p0": [1, -0.1, 0.5], "p1": [1, 1.1, 0.5], "radius": 0.2}},
    {"name": "bump", "role": "design", "sphere": {"center": [0.5, 0.5, 0.5], "radius": 0.3}},
]
RICH["load_cases"][0]["self_weight"] = False
RICH["form_finding"].update({
    "history_average": True, "convergence_tolerance": 1e-3, "inner_tolerance": 1e-4,
    "decision_tolerance": 1e-8,
    "analysis": "auto", "nonlinearity_tolerance": 0.01, "nonlinearity_interval": 5,
    "min_moment_ratio": 0.1, "min_member_size": 0, "stabilisation": 3.5, "buckling": "off",
    "buckling_interval": 5, "buckling_weight": 1, "sensitivity": "removal_energy",
    "freeze_supports": False, "frame_interval": 1, "surface": "smooth",
    "keep_out": [{"box": {"min": [0.5, 0, 0.8], "max": [0.8, 1, 1]}}]})

entries = []


def add(cls, name, args, expect_exit=2, expect=None, files=None, no_output=True, setup=None):
    """One entry: `args` with {tmp}/{data}/{out}; `files` maps names to str/bytes/dict."""
    entries.append(dict(cls=cls, name=name, args=args, exit=expect_exit, expect=expect,
                        files=files or {}, no_output=no_output, setup=setup))


def case(cls, name, doc, expect, **kw):
    add(cls, name, ["analyze", "{tmp}/in.json", "--out", "{out}"], expect=expect,
        files={"in.json": doc}, **kw)


def domain(cls, name, doc, expect, command="formfind", **kw):
    args = ["formfind", "{tmp}/in.json", "--out", "{out}", "--quiet"] if command == "formfind" \
        else ["voxelize", "{tmp}/in.json", "--out", "{out}"]
    add(cls, name, args, expect=expect, files={"in.json": doc, **kw.pop("extra", {})}, **kw)


def leaves(doc, path=""):
    """(JSON pointer, value) of every member, depth first."""
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield path + "/" + k, v
            yield from leaves(v, path + "/" + k)
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield path + "/" + str(i), v
            yield from leaves(v, path + "/" + str(i))


def set_at(doc, pointer, value):
    d = copy.deepcopy(doc)
    parts = pointer.strip("/").split("/")
    node = d
    for p in parts[:-1]:
        node = node[int(p)] if isinstance(node, list) else node[p]
    last = parts[-1]
    if value is DELETE:
        del node[last]
    elif isinstance(node, list) and int(last) == len(node):
        node.append(value)
    elif isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return d


DELETE = object()


def wrong_type(v):
    """A value of another JSON type than v, never accepted in its place."""
    if isinstance(v, bool):
        return "yes"
    if isinstance(v, (int, float)):
        return "1"
    if isinstance(v, str):
        return 7
    if isinstance(v, list):
        return {"a": 1}
    return [1]


# --- generated: every member of the analysis case and the rich domain with a wrong type, and
# an unknown key in every object
for doc, fn, cls in ((CASE, case, "types (case)"), (RICH, domain, "types (domain)")):
    for ptr, v in leaves(doc):
        fn(cls, "type" + ptr, set_at(doc, ptr, wrong_type(v)), ptr)
    objs = [("", doc)] + [(p, v) for p, v in leaves(doc) if isinstance(v, dict)]
    for ptr, v in objs:
        fn("unknown keys", "unknown" + (ptr or "/"), set_at(doc, ptr + "/zzz", 1) if ptr
           else {**doc, "zzz": 1}, ptr + "/zzz: unknown key")

# --- required members missing
for ptr in ["/material", "/material/E", "/material/poisson", "/material/density", "/lattice",
            "/lattice/l0", "/lattice/boxes", "/loads/0/force", "/loads/0/region",
            "/constraints/0/fix", "/constraints/0/region"]:
    case("missing", "missing" + ptr, set_at(CASE, ptr, DELETE), ptr)
for ptr in ["/l0", "/material", "/material/E", "/bodies", "/supports/0/region",
            "/supports/0/fix", "/load_cases/0/loads/0/force", "/load_cases/0/loads/0/region"]:
    domain("missing", "missing" + ptr, set_at(DOMAIN, ptr, DELETE), ptr)

# --- values out of range
ranges_case = [("/material/E", 0), ("/material/E", -1e9), ("/material/poisson", 0.5),
               ("/material/poisson", -1.2), ("/material/density", -1), ("/lattice/l0", 0),
               ("/lattice/l0", -0.004), ("/solver/max_steps", -5), ("/solver/max_steps", 1.5),
               ("/solver/max_steps", 4294967297), ("/output/history_interval", 0),
               ("/output/history_interval", -1), ("/output/history_interval", 2 ** 31),
               ("/constraints/0/fix", []), ("/constraints/0/fix", ["w"]),
               ("/constraints/0/fix", ["x", "x"]), ("/loads/0/force", [0, 0]),
               ("/loads/0/force", [0, 0, 0, 1]), ("/lattice/boxes/0/min", [0, 0]),
               ("/lattice/boxes/0/max", [-0.02, 0.012, 0.012])]
for ptr, v in ranges_case:
    case("ranges", "range%s=%s" % (ptr, json.dumps(v)), set_at(CASE, ptr, v),
         ptr.replace("/boxes/0/max", "/boxes/0"))
ranges_domain = [("/l0", 0), ("/l0", -1), ("/material/E", 0), ("/material/poisson", 0.5),
                 ("/material/density", 0), ("/units", "inch"), ("/bodies", []),
                 ("/bodies/0/role", "solid"), ("/bodies/0/op", "xor"),
                 ("/bodies/0/box/max", [0, 1, 1]), ("/bodies/0/box/min", [0, 0]),
                 ("/load_cases/0/weight", 0), ("/load_cases/0/weight", -1),
                 ("/load_cases/0/loads/0/force", [0, 0]), ("/supports/0/fix", []),
                 ("/supports/0/fix", ["q"]), ("/form_finding/target_volume_fraction", 0),
                 ("/form_finding/target_volume_fraction", 1.01),
                 ("/form_finding/evolution_rate", 0), ("/form_finding/evolution_rate", 1.5),
                 ("/form_finding/max_addition_ratio", -0.1),
                 ("/form_finding/filter_radius", 0.01), ("/form_finding/filter_radius", -1),
                 ("/form_finding/max_iterations", -1), ("/form_finding/max_iterations", 2.5),
                 ("/form_finding/max_iterations", 2 ** 40),
                 ("/form_finding/convergence_tolerance", -1),
                 ("/form_finding/inner_tolerance", 0), ("/form_finding/inner_tolerance", 2),
                 ("/form_finding/decision_tolerance", -1), ("/form_finding/decision_tolerance", 1),
                 ("/form_finding/analysis", "cubic"),
                 ("/form_finding/nonlinearity_tolerance", -0.1),
                 ("/form_finding/nonlinearity_interval", 0),
                 ("/form_finding/min_moment_ratio", 1.5), ("/form_finding/min_member_size", -1),
                 ("/form_finding/stabilisation", -1), ("/form_finding/buckling", "maybe"),
                 ("/form_finding/buckling_interval", 0), ("/form_finding/buckling_weight", -1),
                 ("/form_finding/sensitivity", "energy"), ("/form_finding/frame_interval", -1),
                 ("/form_finding/frame_interval", 2 ** 31), ("/form_finding/surface", "round")]
for ptr, v in ranges_domain:
    base = RICH if ptr.startswith("/form_finding") else DOMAIN
    domain("ranges", "range%s=%s" % (ptr, json.dumps(v)), set_at(base, ptr, v),
           ptr.replace("/box/max", "/box"))

# --- syntax and encoding of the JSON text itself
good = json.dumps(DOMAIN)
syntax = {
    "empty file": "", "only whitespace": "  \n\t ", "truncated": good[: len(good) // 2],
    "trailing garbage": good + " }", "two documents": good + good, "root array": "[1, 2]",
    "root number": "42", "root string": '"domain"', "root null": "null",
    "NaN literal": good.replace('"l0": 0.125', '"l0": NaN'),
    "Infinity literal": good.replace('"l0": 0.125', '"l0": Infinity'),
    "number beyond double": good.replace('"l0": 0.125', '"l0": 1e400'),
    "negative beyond double": good.replace('"l0": 0.125', '"l0": -1e400'),
    "single quotes": good.replace('"', "'"), "unterminated string": '{"name": "abc',
    "control character in string": '{"name": "a\x01b"}',
    "deep nesting": "[" * 100000 + "]" * 100000,
    "deep nesting of objects": '{"a":' * 50000 + "1" + "}" * 50000,
    "bad escape": '{"name": "\\q"}', "lone surrogate": '{"name": "\\ud800"}',
    "hex number": good.replace('"l0": 0.125', '"l0": 0x10'),
    "leading plus": good.replace('"l0": 0.125', '"l0": +0.125'),
    "unclosed comment": good + " /* no end",
}
for name, text in syntax.items():
    domain("syntax", name, text, "in.json")
add("syntax", "invalid UTF-8 in a string", ["formfind", "{tmp}/in.json", "--out", "{out}",
    "--quiet"], expect="in.json",
    files={"in.json": good.replace('"small_domain"', '"small_\\u00e9"').encode()
           .replace(b"\\u00e9", b"\xff\xfe")})
add("syntax", "NUL byte", ["analyze", "{tmp}/in.json", "--out", "{out}"], expect="in.json",
    files={"in.json": json.dumps(CASE).encode().replace(b'"name"', b'"na\x00me"')})
add("syntax", "UTF-16 file", ["analyze", "{tmp}/in.json", "--out", "{out}"], expect="in.json",
    files={"in.json": json.dumps(CASE).encode("utf-16")})

# --- semantics: well-formed values that describe no sensible problem
sem_case = {
    "constraint selects nothing": (set_at(CASE, "/constraints/0/region",
                                          {"point": [9, 9, 9]}), "/constraints/0/region"),
    "load selects nothing": (set_at(CASE, "/loads/0/region", {"box": {
        "min": [1, 1, 1], "max": [2, 2, 2]}}), "/loads/0/region"),
    "zero force": (set_at(CASE, "/loads/0/force", [0, 0, 0]), "/loads"),
    "only z fixed": (set_at(CASE, "/constraints/0/fix", ["z"]), "/constraints"),
    "no constraints": (set_at(CASE, "/constraints", []), "/constraints"),
    "empty lattice": (set_at(CASE, "/lattice/boxes", []), "no particle"),
    "box smaller than l0": (set_at(CASE, "/lattice/boxes/0/max", [-0.0159, 0.0001, 0.0001]),
                            "/lattice"),
    "unstable alpha": (set_at(CASE, "/solver/alpha", 5.0), "/solver/alpha"),
    "force of 1e300 N": (set_at(CASE, "/loads/0/force", [0, 0, -1e300]), "/loads"),
    "E of 1e300 Pa": (set_at(CASE, "/material/E", 1e300), "/material/E"),
    "E of 1e-300 Pa": (set_at(CASE, "/material/E", 1e-300), "/material/E"),
    "density of 1e-300": (set_at(CASE, "/material/density", 1e-300), "/material/density"),
    "poisson 0.4999999": (set_at(CASE, "/material/poisson", 0.4999999), "/material/poisson"),
    "load point far away": (set_at(CASE, "/loads/0/region", {"point": [1, 1, 1]}),
                            "/loads/0/region"),
    "face load off its face": (set_at(CASE, "/loads/0/face", "-x"), "/loads/0/face"),
    "face load on a side it does not touch": (set_at(CASE, "/loads/0/face", "+y"),
                                              "/loads/0/face"),
    "face not an axis": (set_at(CASE, "/loads/0/face", "x"), "/loads/0/face"),
    "face of a point load inside": (set_at(set_at(CASE, "/loads/0/face", "+z"), "/loads/0/region",
                                           {"point": [0.01, 0.006, 0.006]}), "/loads/0/face"),
    "face clamp on particles off that face": (set_at(CASE, "/constraints/0/face", "+x"),
                                              "/constraints/0/face"),
    "face clamp not an axis": (set_at(CASE, "/constraints/0/face", "z"), "/constraints/0/face"),
    "face clamp a number": (set_at(CASE, "/constraints/0/face", 1), "/constraints/0/face"),
}
for name, (doc, expect) in sem_case.items():
    case("semantics", name, doc, expect)
sem_domain = {
    "support selects nothing": (set_at(DOMAIN, "/supports/0/region", {"box": {
        "min": [5, 5, 5], "max": [6, 6, 6]}}), "/supports/0/region"),
    "load selects nothing": (set_at(DOMAIN, "/load_cases/0/loads/0/region", {"point": [
        9, 9, 9]}), "/load_cases/0/loads/0/region"),
    "zero force": (set_at(DOMAIN, "/load_cases/0/loads/0/force", [0, 0, 0]), "/load_cases/0"),
    "force of 1e300 N": (set_at(DOMAIN, "/load_cases/0/loads/0/force", [0, 0, -1e300]),
                         "/load_cases/0/loads"),
    "force in kN read as N x 1e6": (set_at(DOMAIN, "/load_cases/0/loads/0/force",
                                           [0, 0, -1e15]), "/load_cases/0/loads"),
    "weight of 1e308": (set_at(DOMAIN, "/load_cases/0/weight", 1e308), "/load_cases/0/weight"),
    "E of 1e300 Pa": (set_at(DOMAIN, "/material/E", 1e300), "/material/E"),
    "E of 1e-300 Pa": (set_at(DOMAIN, "/material/E", 1e-300), "/material/E"),
    "rigid motion free": (set_at(DOMAIN, "/supports/0/fix", ["z"]), "/supports"),
    "no supports": (set_at(DOMAIN, "/supports", []), "/supports"),
    "no load cases": (set_at(DOMAIN, "/load_cases", []), "/load_cases"),
    "all void": (set_at(DOMAIN, "/bodies/0/role", "void"), "no particle"),
    "subtract only": (set_at(DOMAIN, "/bodies/0/op", "subtract"), "no particle"),
    "all non-design": (set_at(DOMAIN, "/bodies/0/role", "non-design"), "design"),
    "sphere radius zero": (set_at(DOMAIN, "/bodies/0", {"name": "b", "sphere": {
        "center": [1, 0.5, 0.5], "radius": 0}}), "/bodies/0/sphere/radius"),
    "sphere radius negative": (set_at(DOMAIN, "/bodies/0", {"name": "b", "sphere": {
        "center": [1, 0.5, 0.5], "radius": -1}}), "/bodies/0/sphere/radius"),
    "cylinder of zero length": (set_at(DOMAIN, "/bodies/0", {"name": "b", "cylinder": {
        "p0": [1, 0.5, 0.5], "p1": [1, 0.5, 0.5], "radius": 0.3}}), "/bodies/0/cylinder"),
    "cylinder radius negative": (set_at(DOMAIN, "/bodies/0", {"name": "b", "cylinder": {
        "p0": [0, 0.5, 0.5], "p1": [2, 0.5, 0.5], "radius": -0.3}}), "/bodies/0/cylinder/radius"),
    "body with two shapes": (set_at(DOMAIN, "/bodies/0/sphere", {"center": [0, 0, 0],
                                                                 "radius": 1}), "/bodies/0"),
    "body with no shape": (set_at(DOMAIN, "/bodies/0/box", DELETE), "/bodies/0"),
    "region with two selectors": (set_at(DOMAIN, "/supports/0/region/point", [0, 0, 0]),
                                  "/supports/0/region"),
    "face of a missing body": (set_at(DOMAIN, "/supports/0/region", {"face": {
        "body": "nothing", "side": "-x"}}), "/supports/0/region/face/body"),
    "face side unknown": (set_at(DOMAIN, "/supports/0/region", {"face": {
        "body": "domain", "side": "left"}}), "/supports/0/region/face/side"),
    "plane axis unknown": (set_at(DOMAIN, "/supports/0/region", {"plane": {
        "axis": "w", "at": 0}}), "/supports/0/region/plane/axis"),
    "symmetry plane off lattice": (set_at(DOMAIN, "/symmetry", [{"axis": "y", "at": 0.3}]),
                                   "/symmetry/0"),
    "symmetry plane not a mirror": (set_at(DOMAIN, "/symmetry", [{"axis": "x", "at": 0.5}]),
                                    "/symmetry/0"),
    "two planes on one axis": (set_at(DOMAIN, "/symmetry", [{"axis": "y", "at": 0.5},
                                                            {"axis": "y", "at": 0.5}]),
                               "/symmetry/1"),
    "duplicate body names": (set_at(DOMAIN, "/bodies/1", copy.deepcopy(DOMAIN["bodies"][0])),
                             "/bodies/1/name"),
    "duplicate load-case names": (set_at(DOMAIN, "/load_cases/1", copy.deepcopy(
        DOMAIN["load_cases"][0])), "/load_cases/1/name"),
    "duplicate keys": (good.replace('"l0": 0.125', '"l0": 0.125, "l0": 0.25'),
                       "/l0: duplicate key"),
    "mm domain with metre sizes": (set_at(set_at(DOMAIN, "/units", "mm"), "/l0", 1e-4),
                                   "/l0"),
    "l0 larger than the domain": (set_at(set_at(DOMAIN, "/l0", 5.0),
                                         "/form_finding/filter_radius", DELETE), "no particle"),
    "a name with a quote": (set_at(DOMAIN, "/load_cases/0/name", 'a"b'),
                            "/load_cases/0/name"),
    "an empty name": (set_at(DOMAIN, "/bodies/0/name", ""), "/bodies/0/name"),
    "a name of 1000 characters": (set_at(DOMAIN, "/name", "n" * 1000), "/name"),
}
for name, (doc, expect) in sem_domain.items():
    domain("semantics", name, doc, expect)


# --- STL bodies
def stl_ascii(tris, name="s"):
    out = ["solid " + name]
    for t in tris:
        out += ["facet normal 0 0 0", "outer loop"] + \
               ["vertex %.17g %.17g %.17g" % tuple(v) for v in t] + ["endloop", "endfacet"]
    return "\n".join(out + ["endsolid " + name]) + "\n"


def stl_binary(tris, count=None):
    b = bytearray(b"hmps corpus".ljust(80, b" "))
    b += struct.pack("<I", len(tris) if count is None else count)
    for t in tris:
        b += struct.pack("<3f", 0, 0, 0)
        for v in t:
            b += struct.pack("<3f", *v)
        b += b"\0\0"
    return bytes(b)


def cube(lo, hi):
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    v = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
         (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
    faces = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
    tris = []
    for a, b, c, d in faces:
        tris += [(v[a], v[b], v[c]), (v[a], v[c], v[d])]
    return tris


CUBE = cube((0, 0, 0), (2, 1, 1))
stl_dom = set_at(DOMAIN, "/bodies/0", {"name": "part", "stl": "part.stl"})
inverted = [(t[0], t[2], t[1]) for t in CUBE]
zero_area = CUBE + [((0, 0, 0), (1, 0, 0), (2, 0, 0))]
stl_cases = {
    "missing file": (None, "part.stl"),
    "empty file": ("", "part.stl"),
    "open mesh": (stl_ascii(CUBE[:-1]), "/bodies/0/stl"),
    "not finite vertex": (stl_ascii(CUBE).replace("vertex 2", "vertex nan", 1), "/bodies/0/stl"),
    "garbage text": ("solid x\nthis is not an stl\n", "/bodies/0/stl"),
    "binary with huge count": (stl_binary(CUBE, count=2 ** 31), "/bodies/0/stl"),
    "binary truncated": (stl_binary(CUBE)[:-30], "/bodies/0/stl"),
    "binary header only": (stl_binary([]), "/bodies/0/stl"),
    "facet with four vertices": (stl_ascii(CUBE).replace(
        "endloop", "vertex 0 0 0\nendloop", 1), "/bodies/0/stl"),
    "facet with two vertices": (re.sub(r"vertex [^\n]*\n", "", stl_ascii(CUBE), count=1),
                                "/bodies/0/stl"),
    "malformed vertex": (stl_ascii(CUBE).replace("vertex ", "vertex x", 1), "/bodies/0/stl"),
    "a shell through itself": (stl_ascii([tuple(((-0.5, 0.2, 0.2) if v == (2, 1, 1) else v)
                                                for v in t) for t in CUBE]), "intersects itself"),
    "a directory": ("DIR", "/bodies/0/stl"),
}
for name, (content, expect) in stl_cases.items():
    files = {"in.json": stl_dom}
    if content == "DIR":
        files["part.stl/"] = ""
    elif content is not None:
        files["part.stl"] = content
    domain("STL", name, stl_dom, expect, extra={k: v for k, v in files.items()
                                                if k != "in.json"})
# accepted with a word: a zero-area facet is dropped, seams within rounding are welded, an
# inside-out mesh is turned, overlapping shells are united
domain("STL", "inside-out mesh turned (exit 0 voxelize)", stl_dom, "inside out",
       command="voxelize", expect_exit=0, no_output=False,
       extra={"part.stl": stl_ascii(inverted)})
domain("STL", "overlapping shells united (exit 0 voxelize)", stl_dom, "their union",
       command="voxelize", expect_exit=0, no_output=False,
       extra={"part.stl": stl_ascii(CUBE + cube((1.0, 0.4, 0.4), (1.9, 0.9, 0.9)))})
domain("STL", "zero-area facet dropped (exit 0 voxelize)", stl_dom, "zero-area", command="voxelize",
       expect_exit=0, no_output=False, extra={"part.stl": stl_ascii(zero_area)})
jitter = [tuple(tuple(c + (1e-15 if (i + j) % 2 else 0) for c in v) for j, v in enumerate(t))
          for i, t in enumerate(CUBE)]
domain("STL", "seams within rounding welded (exit 0 voxelize)", stl_dom, "welded",
       command="voxelize", expect_exit=0, no_output=False, extra={"part.stl": stl_ascii(jitter)})

# --- resource limits
limits_case = {
    "l0 1e-5 on a 5 cm bar": set_at(CASE, "/lattice/l0", 1e-5),
    "box of 1e30": set_at(CASE, "/lattice/boxes/0/max", [1e30, 0.012, 0.012]),
    "box of 1e300 cube": set_at(CASE, "/lattice/boxes/0", {"min": [-1e300] * 3,
                                                           "max": [1e300] * 3}),
    "ten thousand boxes": set_at(CASE, "/lattice/boxes", [
        {"min": [-0.016, 0, 0], "max": [10.0, 10.0, 10.0]}] * 10000),
    "a hundred thousand loads": set_at(CASE, "/loads", [CASE["loads"][0]] * 100000),
}
for name, doc in limits_case.items():
    case("limits", name, doc, "/loads: has 100000 entries" if "loads" in name
         else "--max-particles")
domain("limits", "a thousand load cases", set_at(DOMAIN, "/load_cases", [
    dict(DOMAIN["load_cases"][0], name="c%d" % k) for k in range(1000)]),
    "/load_cases: has 1000 entries")
limits_domain = {
    "l0 1e-4": set_at(DOMAIN, "/l0", 1e-4),
    "box to 1e30": set_at(DOMAIN, "/bodies/0/box/max", [1e30, 1, 1]),
    "box of -1e300..1e300": set_at(DOMAIN, "/bodies/0/box", {"min": [-1e300] * 3,
                                                            "max": [1e300] * 3}),
    "sphere radius 1e4": set_at(DOMAIN, "/bodies/0", {"name": "s", "sphere": {
        "center": [0, 0, 0], "radius": 1e4}}),
    "cylinder radius 1e3": set_at(DOMAIN, "/bodies/0", {"name": "c", "cylinder": {
        "p0": [0, 0, 0], "p1": [2, 0, 0], "radius": 1e3}}),
    "mm domain marked m": set_at(set_at(DOMAIN, "/bodies/0/box/max", [2000, 1000, 1000]),
                                 "/l0", 0.125),
    "void body of 1e30 (no bound)": set_at(DOMAIN, "/bodies/1", {"name": "v", "role": "void",
                                                                 "box": {"min": [-1e30] * 3,
                                                                         "max": [1e30] * 3}}),
}
for name, doc in limits_domain.items():
    exp = "no particle" if "void body" in name else "--max-particles"
    domain("limits", name, doc, exp)
    if "void" not in name:
        domain("limits", name + " (voxelize)", doc, "--max-particles", command="voxelize")
add("limits", "domain is /dev/zero", ["formfind", "/dev/zero", "--out", "{out}"],
    expect="not a regular file")
add("limits", "case is /dev/zero", ["analyze", "/dev/zero", "--out", "{out}"],
    expect="not a regular file")
add("limits", "case is a directory", ["analyze", "{tmp}", "--out", "{out}"],
    expect="not a regular file")
add("limits", "stl is /dev/zero", ["formfind", "{tmp}/in.json", "--out", "{out}"],
    expect="not a regular file", files={"in.json": set_at(DOMAIN, "/bodies/0", {
        "name": "z", "stl": "/dev/zero"})})
add("limits", "a 20 MB sparse case file", ["analyze", "{tmp}/big.json", "--out", "{out}"],
    expect="larger than", setup="truncate -s 20M {tmp}/big.json")

# --- the command line
for args, expect in [
    (["analyze", "{data}/small_cantilever.json", "--out", "{out}", "--threads", "100000"],
     "--threads"),
    (["analyze", "{data}/small_cantilever.json", "--out", "{out}", "--threads", "-1"],
     "--threads"),
    (["formfind", "{data}/small_domain.json", "--out", "{out}", "--threads", "x"], "--threads"),
    (["formfind", "{data}/small_domain.json", "--out", "{out}", "--max-particles", "0"],
     "--max-particles"),
    (["formfind", "{data}/small_domain.json", "--out", "{out}", "--stop-after", "-3"],
     "--stop-after"),
    (["formfind", "{data}/small_domain.json"], "--out"),
    (["formfind", "--out", "{out}"], "DOMAIN"),
    (["formfind", "{data}/small_domain.json", "--out", "{out}", "--resume", "{out}"],
     "not both"),
    (["analyze", "{data}/small_cantilever.json"], "--out"),
    (["analyze", "{tmp}/nothing.json", "--out", "{out}"], "nothing.json"),
    (["analyze", "{data}/small_cantilever.json", "--out", "{out}", "--bogus"], "--bogus"),
    (["nocommand"], "subcommand"),
    (["buckle", "{data}/small_cantilever.json", "--out", "{out}", "--modes", "0"], "--modes"),
    (["buckle", "{data}/small_cantilever.json", "--out", "{out}", "--path", "-1"], "--path"),
    (["buckle", "{data}/small_cantilever.json", "--out", "{out}", "--imperfection", "nan"],
     "--imperfection"),
    (["picture", "{data}/small_cantilever.json", "--out", "{tmp}/p.png", "--width", "0"],
     "--width"),
    (["picture", "{data}/small_cantilever.json", "--out", "{tmp}/p.png", "--width", "1000000"],
     "--width"),
    (["picture", "{data}/small_cantilever.json", "--out", "{tmp}/p.png", "--view", "diagonal"],
     "--view"),
    (["mesh", "{tmp}/nowhere", "--out", "{tmp}/m.stl", "--l0", "-1"], "--l0"),
    (["mesh", "{tmp}/nowhere", "--out", "{tmp}/m.stl", "--smooth", "-1"], "--smooth"),
    (["mesh", "{tmp}/nowhere", "--out", "{tmp}/m.stl"], "nowhere"),
    (["mesh", "{tmp}/nowhere", "--out", "{tmp}/m.stl", "--units", "ft"], "--units"),
    (["verify", "--strategy", "magic"], "--strategy"),
]:
    add("command line", " ".join(args[:1] + args[2:]), args, expect=expect)
add("command line", "analyze --out is a file", ["analyze", "{data}/small_cantilever.json",
    "--out", "{tmp}/afile"], expect="afile", files={"afile": "x"}, no_output=False)
add("command line", "formfind --out is a file", ["formfind", "{data}/small_domain.json",
    "--out", "{tmp}/afile", "--quiet"], expect="names a file", files={"afile": "x"},
    no_output=False)
add("command line", "formfind --out below a file", ["formfind", "{data}/small_domain.json",
    "--out", "{tmp}/afile/sub", "--quiet"], expect="afile", files={"afile": "x"},
    no_output=False)
add("command line", "voxelize --out below a file", ["voxelize", "{data}/small_domain.json",
    "--out", "{tmp}/afile/sub"], expect="afile", files={"afile": "x"}, no_output=False)
add("command line", "picture of an STL --view x (an axis view is for particle files)",
    ["picture", "{tmp}/part.stl", "--out", "{tmp}/p.png", "--view", "x"], expect="--view x",
    files={"part.stl": stl_ascii(CUBE)})
add("command line", "mesh --out in a missing folder (created, exit 0)", ["mesh", "{tmp}/p.vtu",
    "--out", "{tmp}/no/such/m.stl"], expect_exit=0, expect="m.stl", setup="VTU",
    no_output=False)
add("command line", "mesh --remesh far below the spacing (an edge in the wrong unit)",
    ["mesh", "{tmp}/p.vtu", "--out", "{tmp}/m.stl", "--remesh", "1e-6"], expect="--remesh",
    setup="VTU")
add("command line", "buckle --out below a file", ["buckle", "{data}/small_cantilever.json",
    "--out", "{tmp}/afile/sub"], expect="afile", files={"afile": "x"}, no_output=False)

# --- checkpoints and resumes
add("checkpoint", "resume a missing folder", ["formfind", "--resume", "{tmp}/none"],
    expect="checkpoint")
for name, mangle in [("empty", lambda b: b""), ("truncated", lambda b: b[: len(b) // 2]),
                     ("wrong magic", lambda b: b"XXXXXXXX" + b[8:]),
                     ("flipped bytes", lambda b: b[:40] + bytes(x ^ 0xFF for x in b[40:80])
                      + b[80:]),
                     ("huge count", lambda b: b[:8] + b"\xff" * 16 + b[24:]),
                     ("text", lambda b: b"checkpoint\n"),
                     ("appended garbage", lambda b: b + b"garbage")]:
    add("checkpoint", "resume a checkpoint: " + name, ["formfind", "--resume", "{tmp}/run"],
        expect="checkpoint", setup=("CHECKPOINT", mangle), no_output=False)
add("checkpoint", "resume after the domain was deleted", ["formfind", "--resume", "{tmp}/run"],
    expect="in.json", setup=("CHECKPOINT_NODOMAIN", None), no_output=False)
add("checkpoint", "resume after the domain was edited", ["formfind", "--resume", "{tmp}/run"],
    expect="was changed since the run", setup=("CHECKPOINT_EDIT", None), no_output=False)

# --- VTU readers (picture, mesh)
vtu_bad = {"empty": b"", "text": b"hello", "xml without points": b"<?xml version=\"1.0\"?>"
           b"<VTKFile type=\"UnstructuredGrid\"></VTKFile>"}
for name, content in vtu_bad.items():
    add("VTU", "picture of a VTU: " + name, ["picture", "{tmp}/p.vtu", "--out", "{tmp}/p.png"],
        expect="p.vtu", files={"p.vtu": content})
    add("VTU", "mesh of a VTU: " + name, ["mesh", "{tmp}/p.vtu", "--out", "{tmp}/m.stl"],
        expect="p.vtu", files={"p.vtu": content})
for name in ["truncated", "huge offset", "points count huge", "field missing"]:
    add("VTU", "picture of a VTU: " + name, ["picture", "{tmp}/p.vtu", "--out", "{tmp}/p.png"] +
        (["--field", "nope"] if name == "field missing" else []),
        expect="nope" if name == "field missing" else "p.vtu", setup=("VTU_MANGLE", name))
    add("VTU", "mesh of a VTU: " + name, ["mesh", "{tmp}/p.vtu", "--out", "{tmp}/m.stl"],
        expect="p.vtu", setup=("VTU_MANGLE", name)) if name != "field missing" else None


# --- faults: a full disk (a 48 kB tmpfs mounted for the entry, 8 kB for the small outputs of
# analyze and the zlib-compressed picture of about 40 kB; skipped where mounting is not
# allowed). The run fails (exit 1) saying why, and leaves no temporary file behind.
for name, args in [
    ("voxelize", ["voxelize", "{data}/small_domain.json", "--out", "{full}/out"]),
    ("formfind", ["formfind", "{data}/small_domain.json", "--out", "{full}/out", "--quiet"]),
    ("analyze", ["analyze", "{data}/small_cantilever.json", "--out", "{full}/out"]),
    ("mesh", ["mesh", "{tmp}/p.vtu", "--out", "{full}/m.stl"]),
    ("picture", ["picture", "{tmp}/p.vtu", "--out", "{full}/p.png", "--field", "role",
                 "--width", "2000"]),
]:
    add("faults", name + " onto a full disk", args, expect_exit=1,
        expect="No space left on device", no_output=False,
        setup=("FULLDISK", "8k" if name in ("analyze", "picture") else "48k"))

# a read-only file system as --out (a tmpfs mounted read-only): bad input, exit 2
for name, args in [("voxelize", ["voxelize", "{data}/small_domain.json", "--out", "{full}/out"]),
                   ("formfind", ["formfind", "{data}/small_domain.json", "--out", "{full}/out",
                                 "--quiet"]),
                   ("analyze", ["analyze", "{data}/small_cantilever.json", "--out",
                                "{full}/out"])]:
    add("faults", name + " onto a read-only file system", args, expect_exit=2,
        expect="Read-only file system", no_output=False, setup=("FULLDISK", "64k,ro"))
# a domain file whose name is not UTF-8 and which has no "name": its name is made safe
BAD_NAME = b"domain\xff\xfe.json".decode("utf-8", "surrogateescape")
add("syntax", "a file name that is not UTF-8 (exit 0 voxelize)",
    ["voxelize", "{tmp}/" + BAD_NAME, "--out", "{out}"], expect_exit=0, expect="",
    no_output=False, files={BAD_NAME: set_at(DOMAIN, "/name", DELETE)})

# --- running the corpus
def materialise(e, d):
    for name, content in e["files"].items():
        p = os.path.join(d, name)
        if name.endswith("/"):
            os.makedirs(p, exist_ok=True)
        elif isinstance(content, (dict, list)):
            open(p, "w").write(json.dumps(content))
        elif isinstance(content, bytes):
            open(p, "wb").write(content)
        else:
            open(p, "w").write(content)


VTU_CACHE = {}


def base_vtu():
    if "vtu" not in VTU_CACHE:
        d = tempfile.mkdtemp(dir=TMP)
        subprocess.run([HMPS, "voxelize", os.path.join(DATA, "small_domain.json"), "--out", d],
                       capture_output=True, check=True)
        VTU_CACHE["vtu"] = open(os.path.join(d, "particles.vtu"), "rb").read()
    return VTU_CACHE["vtu"]


def checkpoint_run(d):
    shutil.copy(os.path.join(DATA, "small_domain.json"), os.path.join(d, "in.json"))
    subprocess.run([HMPS, "formfind", os.path.join(d, "in.json"), "--out", os.path.join(d, "run"),
                    "--quiet", "--stop-after", "1"], capture_output=True)


def run_setup(e, d):
    s = e["setup"]
    if s is None:
        return
    if isinstance(s, str) and s == "VTU":
        open(os.path.join(d, "p.vtu"), "wb").write(base_vtu())
    elif isinstance(s, str):
        subprocess.run(s.format(tmp=d), shell=True, check=True)
    elif s[0] == "VTU_MANGLE":
        b = base_vtu()
        if s[1] == "truncated":
            b = b[: len(b) // 2]
        elif s[1] == "huge offset":
            # the first Float64 array (the version byte of the field data comes first)
            b = re.sub(rb'(<DataArray type="Float64"[^>]*format="appended" offset=")\d+',
                       rb'\g<1>99999999999', b, count=1)
        elif s[1] == "points count huge":
            b = b.replace(b'NumberOfPoints="', b'NumberOfPoints="9999999', 1)
        open(os.path.join(d, "p.vtu"), "wb").write(b)
    elif s[0].startswith("CHECKPOINT"):
        checkpoint_run(d)
        f = os.path.join(d, "run", "checkpoint.bin")
        if s[0] == "CHECKPOINT":
            b = open(f, "rb").read()
            open(f, "wb").write(s[1](b))
        elif s[0] == "CHECKPOINT_NODOMAIN":
            os.remove(os.path.join(d, "in.json"))
        elif s[0] == "CHECKPOINT_EDIT":
            doc = json.load(open(os.path.join(d, "in.json")))
            doc["material"]["E"] /= 210
            json.dump(doc, open(os.path.join(d, "in.json"), "w"))


def limit_memory():
    if not SANITIZED:
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_CAP, MEMORY_CAP))
    os.setsid()


def run(e, index):
    d = os.path.join(TMP, "e%03d" % index)
    os.makedirs(d)
    materialise(e, d)
    full = os.path.join(d, "full")
    if isinstance(e["setup"], tuple) and e["setup"][0] == "FULLDISK":
        os.makedirs(full)
        open(os.path.join(d, "p.vtu"), "wb").write(base_vtu())
        if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=" + e["setup"][1], "tmpfs", full],
                          capture_output=True).returncode != 0:
            return None, "skipped", "", 0.0
        try:
            return run_mounted(e, d, full)
        finally:
            subprocess.run(["umount", full], capture_output=True)
    run_setup(e, d)
    return run_mounted(e, d, full)


def run_mounted(e, d, full):
    out = os.path.join(d, "out")
    args = [a.format(tmp=d, data=DATA, out=out, full=full) for a in e["args"]]
    before = set(os.listdir(d))
    t0 = time.time()
    try:
        p = subprocess.run([HMPS] + args, capture_output=True, timeout=TIMEOUT_S,
                           preexec_fn=limit_memory, env={**os.environ, "OMP_NUM_THREADS": "1"})
        code, err = p.returncode, p.stderr.decode("utf-8", "replace")
    except subprocess.TimeoutExpired:
        code, err = "timeout", ""
    wall = time.time() - t0
    problems = []
    if code == "timeout":
        problems.append("hang (> %d s)" % TIMEOUT_S)
    elif code < 0:
        problems.append("crash (signal %d)" % -code)
    elif code != e["exit"]:
        problems.append("exit %d, expected %d" % (code, e["exit"]))
    if e["expect"] and code != "timeout" and e["expect"] not in err:
        problems.append("message lacks %r" % e["expect"])
    if e["no_output"] and e["exit"] != 0:
        written = set(os.listdir(d)) - before
        if written:
            problems.append("wrote " + ", ".join(sorted(written)))
    if e["exit"] != 0 and code in (1, 2):
        # nothing half-written anywhere: no temporary files left behind
        for root, _, fs in os.walk(d):
            for f in fs:
                if ".tmp" in f:
                    problems.append("left " + os.path.join(root, f))
    return problems, code, err, wall


def main():
    chosen = [e for e in entries if e is not None and ONLY in e["cls"] + " " + e["name"]]
    if "--list" in sys.argv:
        for e in chosen:
            print("%-16s %s" % (e["cls"], e["name"]))
        return 0
    table = {}
    failed = 0
    for i, e in enumerate(chosen):
        problems, code, err, wall = run(e, i)
        row = table.setdefault(e["cls"], [0, 0])
        if problems is None:
            print("skip %-14s %s: cannot mount a tmpfs here" % (e["cls"], e["name"]))
            continue
        row[0] += 1
        first = err.strip().splitlines()[0][:150] if err.strip() else ""
        if problems:
            failed += 1
            print("FAIL %-14s %s: %s\n     %s" % (e["cls"], e["name"], "; ".join(problems), first))
        else:
            row[1] += 1
            print("ok   %-14s %s (exit %s, %.2f s): %s" % (e["cls"], e["name"], code, wall, first))
    print("\n| class | inputs | as expected |\n|---|---|---|")
    for cls, (n, ok) in table.items():
        print("| %s | %d | %d |" % (cls, n, ok))
    total = sum(n for n, _ in table.values())
    print("| all | %d | %d |" % (total, total - failed))
    shutil.rmtree(TMP, ignore_errors=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
