#!/usr/bin/env python3
"""Writes the seed corpora of the PCD and rosbag fuzz targets (fuzz/corpus/pcd, fuzz/corpus/bag).

The seeds are committed; this script only documents how they were made and remakes them:

    fuzz/make_corpus.py pcd                 # from datasets/ and ../shared/datasets
    /usr/bin/python3 fuzz/make_corpus.py bag SIM.bag   # needs the ROS 1 python rosbag module;
        # SIM.bag from: pickplace simulate --out /tmp/rec --bag SIM.bag --bag-laser both

PCD seeds are a handful of real points (the tutorial stereo cloud, an mOSD labelled cloud, the
shipped laser sweep) in every encoding and field layout we read, plus broken files. Bag seeds are
the simulated bag cut down to a few scans and a few points, in each laser layout and compression.
"""

import math
import os
import struct
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CORPUS = os.path.join(ROOT, "fuzz", "corpus")
SHARED = os.path.join(os.path.dirname(ROOT), "shared", "datasets")

# ------------------------------------------------------------------------------------------------
# LZF, as PCL's binary_compressed uses it (liblzf's format).


def lzf_decompress(data, out_len):
    out = bytearray()
    i = 0
    while i < len(data) and len(out) < out_len:
        ctrl = data[i]
        i += 1
        if ctrl < 32:
            out += data[i:i + ctrl + 1]
            i += ctrl + 1
        else:
            length = ctrl >> 5
            if length == 7:
                length += data[i]
                i += 1
            ref = len(out) - ((ctrl & 0x1F) << 8) - data[i] - 1
            i += 1
            for k in range(length + 2):
                out.append(out[ref + k])
    return bytes(out)


def lzf_compress(data):
    out = bytearray()
    literal = bytearray()
    table = {}

    def flush():
        while literal:
            chunk = literal[:32]
            out.append(len(chunk) - 1)
            out.extend(chunk)
            del literal[:32]

    i = 0
    while i < len(data):
        if i + 3 <= len(data):
            key = bytes(data[i:i + 3])
            ref = table.get(key)
            table[key] = i
            if ref is not None and i - ref - 1 < 8192:
                n = 3
                while n < min(264, len(data) - i) and data[ref + n] == data[i + n]:
                    n += 1
                flush()
                off = i - ref - 1
                if n - 2 < 7:
                    out.append(((n - 2) << 5) | (off >> 8))
                else:
                    out.append((7 << 5) | (off >> 8))
                    out.append(n - 2 - 7)
                out.append(off & 0xFF)
                i += n
                continue
        literal.append(data[i])
        i += 1
    flush()
    return bytes(out)


# ------------------------------------------------------------------------------------------------
# PCD


def read_pcd(path):
    """Header (dict of lists), fields [(name, size, type, count)], and rows of point records."""
    with open(path, "rb") as f:
        raw = f.read()
    header = {}
    pos = 0
    while True:
        end = raw.index(b"\n", pos)
        line = raw[pos:end].decode()
        pos = end + 1
        if not line or line.startswith("#"):
            continue
        words = line.split()
        header[words[0]] = words[1:]
        if words[0] == "DATA":
            break
    fields = list(zip(header["FIELDS"], map(int, header["SIZE"]), header["TYPE"],
                      map(int, header.get("COUNT", ["1"] * len(header["FIELDS"])))))
    step = sum(s * c for _, s, _, c in fields)
    n = int(header["WIDTH"][0]) * int(header["HEIGHT"][0])
    kind = header["DATA"][0]
    if kind == "binary":
        body = raw[pos:pos + n * step]
    elif kind == "binary_compressed":
        csize, usize = struct.unpack_from("<II", raw, pos)
        soa = lzf_decompress(raw[pos + 8:pos + 8 + csize], usize)
        body = bytearray(n * step)
        off_soa = 0
        off_field = 0
        for _, s, _, c in fields:
            w = s * c
            for p in range(n):
                body[p * step + off_field:p * step + off_field + w] = soa[off_soa:off_soa + w]
                off_soa += w
            off_field += w
    else:
        raise ValueError(path + ": only binary PCDs are read here")
    return header, fields, [bytes(body[p * step:(p + 1) * step]) for p in range(n)]


def unpack_values(fields, record):
    """One record as its values, by field, in the text an ascii PCD would hold."""
    out = []
    off = 0
    codes = {("F", 4): "<f", ("F", 8): "<d", ("U", 4): "<I", ("I", 4): "<i", ("U", 1): "<B",
             ("U", 2): "<H", ("I", 1): "<b", ("I", 2): "<h", ("U", 8): "<Q", ("I", 8): "<q"}
    for name, s, t, c in fields:
        for _ in range(c):
            v = struct.unpack_from(codes[(t, s)], record, off)[0]
            off += s
            if name in ("rgb",) and t == "F":
                # PCL writes packed colours as their integer value in ascii.
                v = struct.unpack("<I", struct.pack("<f", v))[0]
                out.append(str(v))
            elif t == "F":
                out.append("nan" if math.isnan(v) else repr(float(v)))
            else:
                out.append(str(v))
    return out


def write_pcd(path, fields, width, height, records, kind, viewpoint, header_edits=None,
              cut=None):
    """Writes records (bytes each) as a PCD of `kind`; header_edits replace header lines."""
    lines = [
        "# .PCD v0.7 - Point Cloud Data file format",
        "VERSION 0.7",
        "FIELDS " + " ".join(f[0] for f in fields),
        "SIZE " + " ".join(str(f[1]) for f in fields),
        "TYPE " + " ".join(f[2] for f in fields),
        "COUNT " + " ".join(str(f[3]) for f in fields),
        "WIDTH %d" % width,
        "HEIGHT %d" % height,
        "VIEWPOINT " + " ".join(viewpoint),
        "POINTS %d" % (width * height),
        "DATA " + kind,
    ]
    for key, value in (header_edits or {}).items():
        lines = [(key + " " + value if value is not None else None) if l.split(" ")[0] == key
                 else l for l in lines]
        lines = [l for l in lines if l is not None]
    text = ("\n".join(lines) + "\n").encode()
    if kind == "ascii":
        body = "".join(" ".join(unpack_values(fields, r)) + "\n" for r in records).encode()
    elif kind == "binary":
        body = b"".join(records)
    else:
        soa = bytearray()
        off = 0
        for _, s, _, c in fields:
            w = s * c
            for r in records:
                soa += r[off:off + w]
            off += w
        packed = lzf_compress(bytes(soa))
        body = struct.pack("<II", len(packed), len(soa)) + packed
    data = text + body
    if cut is not None:
        data = data[:cut(len(text), len(data))]
    with open(path, "wb") as f:
        f.write(data)


def crop(records, width, x0, y0, w, h):
    return [records[(y0 + y) * width + x0 + x] for y in range(h) for x in range(w)]


def make_pcd():
    out = os.path.join(CORPUS, "pcd")
    os.makedirs(out, exist_ok=True)

    # Organized XYZRGB stereo (the PCL tutorial cloud): a 4 x 3 patch on the mug and table, and
    # a patch with NaN (unmatched) points from the image's corner.
    h, fields, recs = read_pcd(os.path.join(SHARED, "pcl-tutorial",
                                            "table_scene_mug_stereo_textured.pcd"))
    width = int(h["WIDTH"][0])
    vp = h["VIEWPOINT"]
    mug = crop(recs, width, 300, 240, 4, 3)
    corner = crop(recs, width, 0, 0, 3, 2)
    for kind in ("ascii", "binary", "binary_compressed"):
        write_pcd(os.path.join(out, "stereo_xyzrgb_organized_%s.pcd" % kind), fields, 4, 3, mug,
                  kind, vp)
    write_pcd(os.path.join(out, "stereo_nan_corner_binary.pcd"), fields, 3, 2, corner, "binary",
              vp)

    # mOSD layout: label first, rgba as an unsigned integer.
    h, fields, recs = read_pcd(os.path.join(SHARED, "mosd-learn", "learn0.pcd"))
    width = int(h["WIDTH"][0])
    patch = crop(recs, width, 320, 300, 3, 3)
    for kind in ("ascii", "binary_compressed"):
        write_pcd(os.path.join(out, "mosd_label_xyz_rgba_%s.pcd" % kind), fields, 3, 3, patch,
                  kind, h["VIEWPOINT"])

    # Unorganized laser sweep (ours) with its VIEWPOINT, as x y z and as doubles with padding.
    h, fields, recs = read_pcd(os.path.join(ROOT, "datasets", "recordings", "swap", "laser.pcd"))
    sweep = recs[::4000][:10]
    vp = h["VIEWPOINT"]
    for kind in ("ascii", "binary", "binary_compressed"):
        write_pcd(os.path.join(out, "laser_xyz_%s.pcd" % kind), fields, len(sweep), 1, sweep,
                  kind, vp)
    doubles = [struct.pack("<ddd", *struct.unpack("<fff", r)) + b"\0" * 4 for r in sweep]
    write_pcd(os.path.join(out, "laser_xyz_f8_padding_binary.pcd"),
              [("x", 8, "F", 1), ("y", 8, "F", 1), ("z", 8, "F", 1), ("_", 1, "U", 4)],
              len(sweep), 1, doubles, "binary", vp)
    labelled = [r + struct.pack("<I", i % 3 + 1) for i, r in enumerate(sweep)]
    write_pcd(os.path.join(out, "map_xyzl_ascii.pcd"), fields + [("label", 4, "U", 1)],
              len(sweep), 1, labelled, "ascii", vp)
    normals = [r + struct.pack("<fff", 0.0, 0.0, 1.0) for r in sweep[:3]]
    write_pcd(os.path.join(out, "xyz_normal_count3_binary.pcd"),
              fields + [("normal", 4, "F", 3)], 3, 1, normals, "binary", vp)

    # Broken files: each is one way a user's file goes wrong.
    three = sweep[:3]
    write_pcd(os.path.join(out, "bad_truncated_binary.pcd"), fields, 3, 1, three, "binary", vp,
              cut=lambda head, total: head + 17)
    write_pcd(os.path.join(out, "bad_truncated_compressed.pcd"), fields, 3, 1, three,
              "binary_compressed", vp, cut=lambda head, total: total - 5)
    write_pcd(os.path.join(out, "bad_points_not_width_x_height.pcd"), fields, 3, 1, three,
              "ascii", vp, header_edits={"POINTS": "4"})
    write_pcd(os.path.join(out, "bad_viewpoint_quaternion.pcd"), fields, 3, 1, three, "ascii",
              ["0", "0", "0", "0", "0", "0", "0"])
    write_pcd(os.path.join(out, "bad_no_z.pcd"), fields[:2], 3, 1, [r[:8] for r in three],
              "binary", vp)
    write_pcd(os.path.join(out, "bad_huge_width.pcd"), fields, 3, 1, three, "binary", vp,
              header_edits={"WIDTH": "4294967295", "POINTS": None})
    write_pcd(os.path.join(out, "bad_size_mismatch.pcd"), fields, 3, 1, three, "ascii", vp,
              header_edits={"SIZE": "4 4"})
    with open(os.path.join(out, "bad_not_a_pcd.pcd"), "wb") as f:
        f.write(b"this is not a point cloud\n1 2 3\n")
    with open(os.path.join(out, "bad_empty.pcd"), "wb") as f:
        pass


# ------------------------------------------------------------------------------------------------
# rosbag (ROS 1 python modules: run with /usr/bin/python3)


def make_bag(sim_bag):
    import rosbag  # noqa: E402 (ROS 1 only)

    out = os.path.join(CORPUS, "bag")
    os.makedirs(out, exist_ok=True)
    msgs = list(rosbag.Bag(sim_bag).read_messages())

    def small_cloud(msg, rows, cols, step):
        """A rows x cols patch of an organized cloud (every step-th point of an unorganized one)."""
        import copy
        m = copy.deepcopy(msg)
        ps = msg.point_step
        if msg.height > 1:
            y0, x0 = msg.height // 2, msg.width // 2
            data = b"".join(msg.data[(y0 + y) * msg.row_step + x0 * ps:
                                     (y0 + y) * msg.row_step + (x0 + cols) * ps]
                            for y in range(rows))
            m.width, m.height = cols, rows
        else:
            data = b"".join(msg.data[i * ps:(i + 1) * ps]
                            for i in range(0, msg.width, step))[:ps * cols]
            m.width, m.height = len(data) // ps, 1
        m.row_step = m.width * ps
        m.data = data
        return m

    def small_scan(msg, keep):
        import copy
        m = copy.deepcopy(msg)
        stride = max(1, len(msg.ranges) // keep)
        m.ranges = msg.ranges[::stride]
        m.intensities = msg.intensities[::stride] if msg.intensities else []
        m.angle_increment = msg.angle_increment * stride
        m.angle_max = m.angle_min + m.angle_increment * (len(m.ranges) - 1)
        return m

    scans = [i for i, (t, _, _) in enumerate(msgs) if t == "/tilt_scan"]
    # 10 scan lines (a sweep needs 10) spread over the sweep, its first and last among them, and
    # the /joint_states and /tf written just before each (the last pair also places the stereo).
    keep_scans = {scans[round(k * (len(scans) - 1) / 9)] for k in range(10)}
    keep_tf = {i - d for i in keep_scans for d in (1, 2)}

    def write(name, laser, compression="none", definitions=True):
        """definitions=False leaves the message definitions (text, some KB) out of the bag:
        readers deserialize by type and md5 and never parse it, and the seed stays small."""
        classes = {type(m) for _, m, _ in msgs}
        saved = {c: c._full_text for c in classes}
        if not definitions:
            for c in classes:
                c._full_text = ""
        with rosbag.Bag(os.path.join(out, name), "w", compression=compression) as bag:
            for i, (topic, msg, t) in enumerate(msgs):
                if topic == "/tilt_scan":
                    if laser in ("scans", "both") and i in keep_scans:
                        bag.write(topic, small_scan(msg, 12), t)
                    continue
                if topic in ("/tf", "/joint_states") and i not in keep_tf:
                    continue
                if topic == "/tilt_scan_cloud":
                    if laser in ("cloud", "both"):
                        bag.write(topic, small_cloud(msg, 0, 8, 4000), t)
                    continue
                if topic == "/narrow_stereo_textured/points2":
                    bag.write(topic, small_cloud(msg, 2, 3, 0), t)
                    continue
                bag.write(topic, msg, t)
        for c, text in saved.items():
            c._full_text = text

    write("sim_scans.bag", "scans", definitions=False)
    write("sim_cloud.bag", "cloud", definitions=False)
    write("sim_both_bz2.bag", "both", "bz2", definitions=False)
    try:
        write("sim_cloud_lz4.bag", "cloud", "lz4", definitions=False)
    except Exception as e:  # roslz4's python module may be missing
        print("no lz4 bag:", e)
    # Broken: a bag cut in half (no index), and one with only its version line.
    with open(os.path.join(out, "sim_cloud.bag"), "rb") as f:
        data = f.read()
    with open(os.path.join(out, "bad_truncated.bag"), "wb") as f:
        f.write(data[:len(data) // 2])
    with open(os.path.join(out, "bad_magic_only.bag"), "wb") as f:
        f.write(b"#ROSBAG V2.0\n")


if __name__ == "__main__":
    what = sys.argv[1] if len(sys.argv) > 1 else ""
    if what == "pcd":
        make_pcd()
    elif what == "bag" and len(sys.argv) == 3:
        make_bag(sys.argv[2])
    else:
        sys.exit(__doc__)
