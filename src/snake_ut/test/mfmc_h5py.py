#!/usr/bin/python3
"""MFMC files written and checked with h5py, independently of snake_ut's C++ MfmcWriter and MfmcReader.

The cross-tool check of the MFMC module (test_mfmc.cpp, test_tfm_image.cpp run this script with Debian's
python3-h5py). It follows the MFMC specification v2.0.0b of the University of Bristol (dimensions below are in
h5py/C order; the specification lists them in Matlab order, reversed) and writes files the way Bristol's own
tools do, quirks included: numeric attributes as shape-(1,) arrays, indices stored as floats
(PROBE_PLACEMENT_INDEX, ELEMENT_SHAPE), variable-length strings, scalar ELEMENT datasets in single-element laws,
gzip-compressed MFMC_DATA expandable in frames, and USER_ items and untyped groups that readers must skip.

  write PATH --layout plane|fmc|half --content pattern|echo [options]
      plane: like Bristol's example file: one transmit law firing every element with steering DELAYs (a plane
             wave), one receive law per element, int8 samples by default.
      fmc:   full matrix capture written receiver-major (A-scan a = rx * N + tx, the opposite of MfmcWriter's
             order), ELEMENT as shape-(1,) float64, LAW TYPE as fixed-length ASCII, int16 samples by default, and
             frame f placed at placement N_F - 1 - f (so a reader must follow PROBE_PLACEMENT_INDEX).
      half:  half-matrix capture (N (N + 1) / 2 A-scans): each unordered pair {i, j} once, stored as (i, j) with
             i <= j for even A-scans and as (j, i) for odd ones, so a reader must not assume an order.
    Variants (each a way the specification allows, or real writers use, that a reader must take):
      --strings vlen|fixed-nullpad|fixed-nullterm|fixed-spacepad  every TYPE/VERSION attribute in that form
             (fixed-nullterm: a null-terminated type exactly as long as the text, as MATLAB and C writers make it);
      --scalar-attrs  numeric attributes as scalars instead of (1,) arrays;
      --int-indices   ELEMENT and PROBE_PLACEMENT_INDEX as integers instead of floats;
      --nested        PROBE and SEQUENCE groups below intermediate groups (/MEASUREMENT/PROBES/..., ...), LAW
                      groups in a separate group /MEASUREMENT/LAWS, found only by TYPE and object reference;
      --no-root-type  no TYPE attribute on the root (optional in MFMC 2.0.0b);
      --element-shift X  every element x position shifted by X (m), echoes computed from the shifted positions.
  check PATH --elements N --samples N --frames N [--images N --image-size NZ,NX] [options]
      reads a file written by MfmcWriter and checks it against the specification and the test pattern below.

Test contract shared with the C++ tests (keep both sides in step):
  pattern(f, i, j, t) = (31 f + 7 i + 3 j + t) mod 201 - 100, raw sample of frame f, transmit element i (0 for
      the plane layout's one transmit law), receive element j (0-based), time sample t;
  placement b (0-based): position (0.01 b, -0.02, 0.3 + 0.001 b) m, x direction (cos 0.1 b, sin 0.1 b, 0),
      y direction (-sin 0.1 b, cos 0.1 b, 0); MfmcWriter's frame f is placement f;
  image k of USER_TFM: amplitude(k, iz, ix) = k + 0.01 iz + 0.001 ix, FRAME k, SCAN_POINT 10 + k, pose valid for
      even k (placement k), zeros otherwise.
  echo content: a point reflector in contact (element k at x = (k - (N - 1) / 2) pitch, z = 0, z into the part)
      at --reflector X,Z plus f * --reflector-step along x in frame f; A-scan arrival min_k(d_k + tau_k) + tau_j
      (plane) or tau_i + tau_j (fmc), a Gaussian tone burst exp(-((t - t_a) fc / 0.9)^2) cos(2 pi fc (t - t_a)).

Exit status: 0 success; 1 a check failed (every failure printed with FAIL:); 2 bad usage or no h5py.
"""

import argparse
import math
import sys

try:
    import h5py
    import numpy as np
except ImportError as e:  # the package lists name python3-h5py and python3-numpy
    print("mfmc_h5py: %s (install python3-h5py and python3-numpy)" % e, file=sys.stderr)
    sys.exit(2)


def pattern(f, i, j, t):
    return (31 * f + 7 * i + 3 * j + t) % 201 - 100


def placement(b):
    a = 0.1 * b
    return ((0.01 * b, -0.02, 0.3 + 0.001 * b), (math.cos(a), math.sin(a), 0.0), (-math.sin(a), math.cos(a), 0.0))


def element_x(n, pitch, shift=0.0):
    return [(k - 0.5 * (n - 1)) * pitch + shift for k in range(n)]


VLEN_UTF8 = h5py.string_dtype("utf-8")


def set_string(obj, name, value, style="vlen"):
    """Scalar string attribute: variable-length UTF-8 as Bristol's files, or fixed-length ASCII null-padded (h5py),
    null-terminated and exactly as long as the text (MATLAB, C writers), or space-padded (Fortran) to 8 more."""
    if style == "vlen":
        obj.attrs.create(name, value, dtype=VLEN_UTF8)
    elif style == "fixed-nullpad":
        obj.attrs.create(name, np.bytes_(value))
    else:
        text = value.encode("ascii")
        pad = style == "fixed-spacepad"
        if pad:
            text += b" " * 8
        tid = h5py.h5t.C_S1.copy()
        tid.set_size(len(text))
        tid.set_strpad(h5py.h5t.STR_SPACEPAD if pad else h5py.h5t.STR_NULLTERM)
        if name in obj.attrs:
            del obj.attrs[name]
        aid = h5py.h5a.create(obj.id, name.encode("ascii"), tid, h5py.h5s.create(h5py.h5s.SCALAR))
        aid.write(np.array(text, dtype="S%d" % len(text)), mtype=tid)  # no conversion: the bytes as given


SCALAR_ATTRS = False  # --scalar-attrs


def set_number(obj, name, values):
    """Float attribute stored as a 1-D array, shape (1,) for a single value (Bristol's files), or as a scalar."""
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    obj.attrs.create(name, v[0] if SCALAR_ATTRS and v.size == 1 else v)


# ------------------------------------------------------------------------------------------------------------
# write


def echo_frame(args, f, tx_laws, rx_elements, dtype):
    """Samples (N_A x N_T) of a point reflector for the given transmit laws [(elements, delays)] per A-scan."""
    n = args.elements
    x = np.array(element_x(n, args.pitch, args.element_shift))
    xr = args.reflector[0] + f * args.reflector_step
    zr = args.reflector[1]
    tau = np.hypot(x - xr, zr) / args.c_l
    t = args.start_time + args.time_step * np.arange(args.samples)
    out = np.zeros((len(rx_elements), args.samples))
    for a, ((elements, delays), j) in enumerate(zip(tx_laws, rx_elements)):
        ta = min(d + tau[k] for k, d in zip(elements, delays)) + tau[j]
        u = t - ta
        out[a] = np.exp(-((u * args.frequency / 0.9) ** 2)) * np.cos(2.0 * math.pi * args.frequency * u)
    if dtype == "float32":
        return out.astype(np.float32)
    full = 100.0 if dtype == "int8" else 10000.0
    return np.round(full * out).astype(dtype)


def pattern_frame(args, f, tx_elements, rx_elements, dtype):
    t = np.arange(args.samples)
    rows = [(31 * f + 7 * i + 3 * j + t) % 201 - 100 for i, j in zip(tx_elements, rx_elements)]
    return np.array(rows).astype(dtype)


def write(args):
    global SCALAR_ATTRS
    SCALAR_ATTRS = args.scalar_attrs
    n = args.elements
    plane = args.layout == "plane"
    dtype = args.dtype or ("int8" if plane else "int16")
    x = element_x(n, args.pitch, args.element_shift)
    strings = args.strings or "vlen"
    with h5py.File(args.path, "w") as h:
        if not args.no_root_type:
            set_string(h, "TYPE", "MFMC", strings)
        set_string(h, "VERSION", "2.0.0", strings)
        h.create_group("NOTES").attrs["COMMENT"] = "an untyped group: not part of MFMC"
        if args.nested:
            top = h.create_group("MEASUREMENT")
            probe_parent = top.create_group("PROBES")
            seq_parent = top.create_group("RUN").create_group("SEQUENCES")
            law_parent = top.create_group("LAWS")
        else:
            probe_parent = seq_parent = h

        probe = probe_parent.create_group("PROBE<1>")
        set_string(probe, "TYPE", "PROBE", strings)
        set_number(probe, "CENTRE_FREQUENCY", [args.frequency])
        set_string(probe, "USER_ATTRIBUTE", "written by mfmc_h5py.py")
        probe["ELEMENT_POSITION"] = np.array([[xk, 0.0, 0.0] for xk in x])
        probe["ELEMENT_MAJOR"] = np.tile([0.0, 0.5 * args.elevation, 0.0], (n, 1))
        probe["ELEMENT_MINOR"] = np.tile([0.5 * args.width, 0.0, 0.0], (n, 1))
        probe["ELEMENT_SHAPE"] = np.ones(n)  # float, as Bristol writes it (the specification says integer)

        seq = seq_parent.create_group("SEQUENCE<1>")
        if not args.nested:
            law_parent = seq
        set_string(seq, "TYPE", "SEQUENCE", strings)
        set_number(seq, "TIME_STEP", [args.time_step])
        set_number(seq, "START_TIME", [args.start_time])
        set_number(seq, "SPECIMEN_VELOCITY", [args.c_s, args.c_l])
        ref_dtype = h5py.ref_dtype
        probe_ref = probe.ref

        def law(name, elements, delays=None):
            g = law_parent.create_group(name)
            set_string(g, "TYPE", "LAW", args.strings or ("vlen" if plane else "fixed-nullpad"))
            if plane and len(elements) == 1:
                g.create_dataset("ELEMENT", data=np.int32(elements[0] + 1))  # scalar, as in Bristol's file
            elif plane or args.int_indices:
                g["ELEMENT"] = np.array(elements, dtype=np.int32) + 1
            else:
                g["ELEMENT"] = np.array(elements, dtype=np.float64) + 1.0  # float-typed indices
            g.create_dataset("PROBE", data=[probe_ref] * len(elements), dtype=ref_dtype)
            if delays is not None:
                g["DELAY"] = np.array(delays, dtype=np.float64)
            return g.ref

        if plane:
            rx_refs = [law("LAW<%d>" % (j + 1), [j]) for j in range(n)]
            steer = math.radians(args.steer_deg)
            delays = [xk * math.sin(steer) / args.c_l for xk in x]
            tx_ref = law("LAW<%d>" % (n + 1), list(range(n)), delays)
            tx_elements = [0] * n  # the pattern's i for the one transmit law
            rx_elements = list(range(n))
            transmit = [tx_ref] * n
            receive = rx_refs
            tx_laws = [(list(range(n)), delays)] * n
        else:
            refs = [law("LAW<%d>" % (e + 1), [e]) for e in range(n)]
            if args.layout == "half":  # each unordered pair once, in alternating order
                pairs = [(i, j) for i in range(n) for j in range(i, n)]
                pairs = [(i, j) if a % 2 == 0 else (j, i) for a, (i, j) in enumerate(pairs)]
                tx_elements = [i for i, _ in pairs]
                rx_elements = [j for _, j in pairs]
            else:
                tx_elements = [a % n for a in range(n * n)]  # receiver-major: a = rx * N + tx
                rx_elements = [a // n for a in range(n * n)]
            transmit = [refs[i] for i in tx_elements]
            receive = [refs[j] for j in rx_elements]
            tx_laws = [([i], [0.0]) for i in tx_elements]
        na = len(transmit)
        seq.create_dataset("TRANSMIT_LAW", data=transmit, dtype=ref_dtype)
        seq.create_dataset("RECEIVE_LAW", data=receive, dtype=ref_dtype)
        seq.create_dataset("PROBE_LIST", data=[probe_ref], dtype=ref_dtype)
        seq.create_dataset("USER_DATASET", data=np.zeros((1, 10, 10)), maxshape=(None, 10, 10), chunks=(1, 10, 10))

        data = seq.create_dataset("MFMC_DATA", shape=(0, na, args.samples), maxshape=(None, na, args.samples),
                                  chunks=(1, na, args.samples), dtype=dtype, compression="gzip",
                                  compression_opts=4)
        index_type = np.int32 if args.int_indices else np.float64
        index = seq.create_dataset("PROBE_PLACEMENT_INDEX", shape=(0, na), maxshape=(None, na), chunks=(1, na),
                                   dtype=index_type)
        poses = {name: seq.create_dataset(name, shape=(0, 1, 3), maxshape=(None, 1, 3), chunks=(1, 1, 3),
                                          dtype=np.float64)
                 for name in ("PROBE_POSITION", "PROBE_X_DIRECTION", "PROBE_Y_DIRECTION")}
        for b in range(args.frames):  # one placement per frame, appended as an acquisition would
            for name, v in zip(("PROBE_POSITION", "PROBE_X_DIRECTION", "PROBE_Y_DIRECTION"), placement(b)):
                poses[name].resize(b + 1, axis=0)
                poses[name][b, 0, :] = v
        for f in range(args.frames):
            if args.content == "pattern":
                samples = pattern_frame(args, f, tx_elements, rx_elements, dtype)
            else:
                samples = echo_frame(args, f, tx_laws, rx_elements, dtype)
            data.resize(f + 1, axis=0)
            data[f] = samples
            b = f if plane else args.frames - 1 - f
            index.resize(f + 1, axis=0)
            index[f] = np.full(na, b + 1, dtype=index_type)  # 1-based, float as in Bristol's files by default
    return 0


# ------------------------------------------------------------------------------------------------------------
# check


class Checker:
    def __init__(self):
        self.failures = 0

    def fail(self, what):
        print("FAIL: " + what)
        self.failures += 1

    def expect(self, ok, what):
        if not ok:
            self.fail(what)
        return ok

    def near(self, got, want, what, tol=1e-12):
        got = np.asarray(got, dtype=np.float64)
        want = np.asarray(want, dtype=np.float64)
        ok = got.shape == want.shape and bool(np.all(np.abs(got - want) <= tol * np.maximum(1.0, np.abs(want))))
        return self.expect(ok, "%s = %s, expected %s" % (what, got.tolist(), want.tolist()))


def as_text(v):
    if isinstance(v, bytes):
        return v.decode("ascii", "replace")
    if isinstance(v, np.ndarray) and v.size == 1:
        return as_text(v.reshape(-1)[0])
    return v if isinstance(v, str) else None


def number_attr(c, obj, name, size):
    """A float attribute of `size` values (the specification's [1] or [2]); None when wrong."""
    if name not in obj.attrs:
        c.fail("%s has no attribute %s" % (obj.name, name))
        return None
    v = np.asarray(obj.attrs[name])
    if not c.expect(v.dtype.kind == "f", "%s/%s is %s, expected a float" % (obj.name, name, v.dtype)):
        return None
    if not c.expect(v.size == size, "%s/%s has %d values, expected %d" % (obj.name, name, v.size, size)):
        return None
    return v.reshape(-1)


def dataset(c, group, name, kinds, ndim):
    if name not in group or not isinstance(group[name], h5py.Dataset):
        c.fail("%s has no dataset %s" % (group.name, name))
        return None
    d = group[name]
    c.expect(d.dtype.kind in kinds, "%s is %s, expected class %s" % (d.name, d.dtype, kinds))
    c.expect(d.ndim == ndim, "%s has %d dimensions, expected %d" % (d.name, d.ndim, ndim))
    return d


def index_values(c, d, what, n):
    """1-based indices of an integer dataset, or of a float one with integral values (Bristol writes floats)."""
    v = np.asarray(d[()]).reshape(-1)
    if v.dtype.kind == "f":
        if not c.expect(bool(np.all(v == np.round(v))), "%s holds non-integral indices %s" % (what, v.tolist())):
            return None
        print("note: %s stores indices as %s (the specification says integer; Bristol's files do the same)"
              % (what, v.dtype))
    elif not c.expect(v.dtype.kind in "iu", "%s is %s, expected integer indices" % (what, v.dtype)):
        return None
    v = v.astype(np.int64)
    c.expect(bool(np.all((v >= 1) & (v <= n))), "%s has indices %s outside 1..%d" % (what, v.tolist(), n))
    return v


def typed_groups(h):
    found = {}

    def visit(name, obj):
        if isinstance(obj, h5py.Group) and "TYPE" in obj.attrs:
            found.setdefault(as_text(obj.attrs["TYPE"]), []).append(obj)

    h.visititems(visit)
    return found


def check_probe(c, h, args):
    probes = typed_groups(h).get("PROBE", [])
    if not c.expect(len(probes) == 1, "%d PROBE groups, expected 1" % len(probes)):
        return None
    probe = probes[0]
    f = number_attr(c, probe, "CENTRE_FREQUENCY", 1)
    if f is not None:
        c.near(f[0], args.frequency, probe.name + "/CENTRE_FREQUENCY")
    n = args.elements
    vectors = {}
    for name in ("ELEMENT_POSITION", "ELEMENT_MAJOR", "ELEMENT_MINOR"):
        d = dataset(c, probe, name, "f", 2)
        if d is not None and c.expect(d.shape == (n, 3), "%s is %s, expected (%d, 3)" % (d.name, d.shape, n)):
            vectors[name] = d[()]
    shape = dataset(c, probe, "ELEMENT_SHAPE", "iuf", 1)
    if shape is not None and c.expect(shape.shape == (n,), "%s is %s, expected (%d,)" % (shape.name, shape.shape, n)):
        v = shape[()]
        c.expect(bool(np.all(np.isin(v, (1, 2)))), "%s = %s, expected 1 (rectangular) or 2" % (shape.name, v))
        if v.dtype.kind == "f":
            print("note: %s is %s (the specification says integer; Bristol's files do the same)"
                  % (shape.name, v.dtype))
    if "ELEMENT_POSITION" in vectors:
        pos = vectors["ELEMENT_POSITION"]
        c.near(np.diff(pos[:, 0]), np.full(n - 1, args.pitch), "element spacing along the probe x axis", 1e-9)
        c.near(pos[:, 1], np.zeros(n), "element y positions")
    if "ELEMENT_MAJOR" in vectors and "ELEMENT_MINOR" in vectors:
        major, minor = vectors["ELEMENT_MAJOR"], vectors["ELEMENT_MINOR"]
        c.expect(bool(np.all(np.linalg.norm(major, axis=1) > 0) and np.all(np.linalg.norm(minor, axis=1) > 0)),
                 "element major / minor vectors must not be zero")
        dots = np.abs(np.sum(major * minor, axis=1))
        c.expect(bool(np.all(dots <= 1e-12)), "element major and minor vectors are not orthogonal: %s" % dots)
    return probe


def law_entries(c, h, ref, probe, n):
    """(elements 0-based, delays) of the LAW group a reference points to; None when invalid."""
    if not c.expect(bool(ref), "a null law reference"):
        return None
    g = h[ref]
    if not c.expect(isinstance(g, h5py.Group) and as_text(g.attrs.get("TYPE")) == "LAW",
                    "%s is referenced as a law but its TYPE is %r" % (g.name, g.attrs.get("TYPE"))):
        return None
    el = dataset(c, g, "ELEMENT", "iuf", 1)
    pr = dataset(c, g, "PROBE", "O", 1)
    if el is None or pr is None:
        return None
    elements = index_values(c, el, el.name, n)
    refs = pr[()]
    if not c.expect(len(refs) == el.size, "%s has %d entries, ELEMENT %d" % (pr.name, len(refs), el.size)):
        return None
    for r in refs:
        c.expect(h[r] == probe, "%s points to %s, expected %s" % (pr.name, h[r].name, probe.name))
    if elements is None:
        return None
    delays = g["DELAY"][()] if "DELAY" in g else np.zeros(len(elements))
    return [int(e) - 1 for e in elements], delays


def check_sequence(c, h, probe, args):
    seqs = typed_groups(h).get("SEQUENCE", [])
    if not c.expect(len(seqs) == 1, "%d SEQUENCE groups, expected 1" % len(seqs)):
        return
    seq = seqs[0]
    n, nf, nt = args.elements, args.frames, args.samples
    v = number_attr(c, seq, "TIME_STEP", 1)
    if v is not None:
        c.near(v[0], args.time_step, seq.name + "/TIME_STEP")
    v = number_attr(c, seq, "START_TIME", 1)
    if v is not None:
        c.near(v[0], args.start_time, seq.name + "/START_TIME")
    v = number_attr(c, seq, "SPECIMEN_VELOCITY", 2)
    if v is not None:
        c.near(v, [args.c_s, args.c_l], seq.name + "/SPECIMEN_VELOCITY [shear, longitudinal]")
    data = dataset(c, seq, "MFMC_DATA", "iuf", 3)
    if data is None or not c.expect(data.shape == (nf, n * n, nt), "%s is %s, expected (%d, %d, %d)"
                                    % (data.name, data.shape, nf, n * n, nt)):
        return
    c.expect(data.maxshape[0] is None, "%s cannot grow in frames (maxshape %s)" % (data.name, data.maxshape))
    laws = []
    for name in ("TRANSMIT_LAW", "RECEIVE_LAW"):
        d = dataset(c, seq, name, "O", 1)
        if d is None or not c.expect(d.shape == (n * n,), "%s is %s, expected (%d,)" % (d.name, d.shape, n * n)):
            return
        laws.append([law_entries(c, h, r, probe, n) for r in d[()]])
    pairs = []
    for a, (tx, rx) in enumerate(zip(*laws)):
        if tx is None or rx is None:
            return
        if not c.expect(len(tx[0]) == 1 and len(rx[0]) == 1, "A-scan %d: an FMC law names one element" % a):
            return
        pairs.append((tx[0][0], rx[0][0]))
    c.expect(sorted(pairs) == [(i, j) for i in range(n) for j in range(n)],
             "the A-scans do not hold every (transmitter, receiver) pair once")
    plist = dataset(c, seq, "PROBE_LIST", "O", 1)
    if plist is not None and c.expect(plist.shape == (1,), "%s is %s, expected (1,)" % (plist.name, plist.shape)):
        c.expect(h[plist[0]] == probe, "%s does not point to %s" % (plist.name, probe.name))
    pose = {}
    for name in ("PROBE_POSITION", "PROBE_X_DIRECTION", "PROBE_Y_DIRECTION"):
        d = dataset(c, seq, name, "f", 3)
        if d is None or not c.expect(d.ndim == 3 and d.shape[1:] == (1, 3) and d.shape[0] >= 1,
                                     "%s is %s, expected (N_B, 1, 3)" % (d.name, d.shape)):
            return
        pose[name] = d[()]
    nb = pose["PROBE_POSITION"].shape[0]
    idx = dataset(c, seq, "PROBE_PLACEMENT_INDEX", "iuf", 2)
    if idx is None or not c.expect(idx.shape == (nf, n * n), "%s is %s, expected (%d, %d)"
                                   % (idx.name, idx.shape, nf, n * n)):
        return
    index = index_values(c, idx, idx.name, nb)
    if index is None:
        return
    index = index.reshape(nf, n * n)
    raw = data[()]
    t = np.arange(nt)
    for f in range(nf):
        want = np.array([(31 * f + 7 * i + 3 * j + t) % 201 - 100 for i, j in pairs])
        bad = np.argwhere(raw[f].astype(np.int64) != want)
        if bad.size:
            a, k = bad[0]
            c.fail("%s frame %d A-scan %d (tx %d, rx %d) sample %d = %s, expected %d (%d samples differ)"
                   % (data.name, f, a, pairs[a][0], pairs[a][1], k, raw[f, a, k], want[a, k], len(bad)))
        c.expect(bool(np.all(index[f] == index[f][0])), "frame %d has A-scans at different placements" % f)
        b = int(index[f][0]) - 1
        for name, v in zip(("PROBE_POSITION", "PROBE_X_DIRECTION", "PROBE_Y_DIRECTION"), placement(f)):
            c.near(pose[name][b, 0], v, "%s of frame %d" % (name, f))


def check_images(c, h, args):
    users = typed_groups(h).get("USER_TFM", [])
    if args.images == 0:
        c.expect(not users, "a USER_TFM group where no image was stored")
        return
    if not c.expect(len(users) == 1, "%d USER_TFM groups, expected 1" % len(users)):
        return
    g = users[0]
    nz, nx = args.image_size
    image = dataset(c, g, "IMAGE", "f", 3)
    if image is None or not c.expect(image.shape == (args.images, nz, nx), "%s is %s, expected (%d, %d, %d)"
                                     % (image.name, image.shape, args.images, nz, nx)):
        return
    for name, want in (("NX", nx), ("NZ", nz)):
        v = number_attr(c, g, name, 1)
        if v is not None:
            c.near(v[0], want, g.name + "/" + name)
    for name in ("X0", "Z0", "DX", "DZ", "VELOCITY"):
        number_attr(c, g, name, 1)
    for name in ("PATH", "MODE"):
        c.expect(as_text(g.attrs.get(name)) is not None, "%s has no string attribute %s" % (g.name, name))
    iz, ix = np.meshgrid(np.arange(nz), np.arange(nx), indexing="ij")
    for k in range(args.images):
        c.near(image[k], k + 0.01 * iz + 0.001 * ix, "%s[%d]" % (image.name, k), 1e-6)
    per_image = {name: g[name][()] if name in g else None
                 for name in ("FRAME", "SCAN_POINT", "POSE_VALID", "PROBE_POSITION", "PROBE_X_DIRECTION",
                              "PROBE_Y_DIRECTION", "STAMP", "COUPLED", "FRONT_WALL_DB")}
    for name, v in per_image.items():
        c.expect(v is not None and len(v) == args.images, "%s/%s missing or not one entry per image" % (g.name, name))
    if c.failures:
        return
    c.near(per_image["FRAME"], np.arange(args.images), g.name + "/FRAME")
    c.near(per_image["SCAN_POINT"], 10 + np.arange(args.images), g.name + "/SCAN_POINT")
    for k in range(args.images):
        valid = k % 2 == 0
        c.near(per_image["POSE_VALID"][k], 1.0 if valid else 0.0, "%s/POSE_VALID[%d]" % (g.name, k))
        for name, v in zip(("PROBE_POSITION", "PROBE_X_DIRECTION", "PROBE_Y_DIRECTION"), placement(k)):
            c.near(per_image[name][k], v if valid else (0.0, 0.0, 0.0), "%s/%s[%d]" % (g.name, name, k))


def check(args):
    c = Checker()
    try:
        h = h5py.File(args.path, "r")
    except OSError as e:
        print("FAIL: cannot open %s as HDF5: %s" % (args.path, e))
        return 1
    with h:
        c.expect(as_text(h.attrs.get("TYPE")) == "MFMC", "root TYPE = %r, expected MFMC" % h.attrs.get("TYPE"))
        c.expect(as_text(h.attrs.get("VERSION")) == "2.0.0", "root VERSION = %r, expected 2.0.0"
                 % h.attrs.get("VERSION"))
        probe = check_probe(c, h, args)
        if probe is not None:
            check_sequence(c, h, probe, args)
        check_images(c, h, args)
    print("mfmc_h5py check %s: %s" % (args.path, "%d failure(s)" % c.failures if c.failures else "ok"))
    return 1 if c.failures else 0


# ------------------------------------------------------------------------------------------------------------


def pair(text):
    try:
        a, b = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError("expected two numbers A,B, got %r" % text)
    return a, b


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    for name in ("write", "check"):
        s = sub.add_parser(name)
        s.add_argument("path")
        s.add_argument("--elements", type=int, default=16)
        s.add_argument("--pitch", type=float, default=0.6e-3, help="m")
        s.add_argument("--frames", type=int, default=2)
        s.add_argument("--samples", type=int, default=1000)
        s.add_argument("--time-step", type=float, default=1e-8, help="s")
        s.add_argument("--start-time", type=float, default=0.0, help="s")
        s.add_argument("--frequency", type=float, default=5e6, help="Hz, probe centre frequency")
        s.add_argument("--c-l", type=float, default=6000.0, help="m/s, specimen longitudinal velocity")
        s.add_argument("--c-s", type=float, default=3000.0, help="m/s, specimen shear velocity")
    w = sub.choices["write"]
    w.add_argument("--layout", choices=("plane", "fmc", "half"), required=True)
    w.add_argument("--strings", choices=("vlen", "fixed-nullpad", "fixed-nullterm", "fixed-spacepad"))
    w.add_argument("--scalar-attrs", action="store_true")
    w.add_argument("--int-indices", action="store_true")
    w.add_argument("--nested", action="store_true")
    w.add_argument("--no-root-type", action="store_true")
    w.add_argument("--element-shift", type=float, default=0.0, help="m along x, every element")
    w.add_argument("--content", choices=("pattern", "echo"), required=True)
    w.add_argument("--dtype", choices=("int8", "int16", "float32"))
    w.add_argument("--width", type=float, default=0.5e-3, help="m, element width along the row")
    w.add_argument("--elevation", type=float, default=10e-3, help="m, element length across the row")
    w.add_argument("--steer-deg", type=float, default=10.0, help="plane-wave steering angle")
    w.add_argument("--reflector", type=pair, default=(0.0, 0.012), help="X,Z of the reflector in frame 0 (m)")
    w.add_argument("--reflector-step", type=float, default=1e-3, help="m along x per frame")
    k = sub.choices["check"]
    k.add_argument("--images", type=int, default=0)
    k.add_argument("--image-size", type=lambda s: tuple(int(v) for v in s.split(",")), default=(0, 0),
                   help="NZ,NX of the stored images")
    args = p.parse_args(argv)
    if args.elements < 1 or args.frames < 1 or args.samples < 1:
        p.error("--elements, --frames and --samples must be positive")
    return write(args) if args.command == "write" else check(args)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
