#!/usr/bin/env python3
"""Writes the seed corpus of fuzz_mvn_datagram (fuzz_corpus/): valid MVN datagrams of every
supported type, straight from the protocol specification, plus a few multi-datagram streams in
the fuzzer's stream form (2-byte big-endian length before each datagram).
Run: tests/mvn_gateway/make_fuzz_corpus.py  (the output is checked in; rerun after changes)."""
import math
import os
import struct

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fuzz_corpus")


def header(type_hex, sample, dgc, items, payload, char=0, body=23, props=0, fingers=0, tc=1000):
    return (b"MXTP" + type_hex.encode() + struct.pack(">IBBIBBBBHH", sample, dgc, items, tc, char, body,
                                                      props, fingers, 0, len(payload)) + payload)


def quat_items(first, last, k=0):
    out = b""
    for i in range(first, last + 1):
        a = 0.1 * i + 0.01 * k
        out += struct.pack(">i3f4f", i, 0.01 * i, -0.02 * i, 1.0 + 0.03 * i,
                           math.cos(a / 2), 0.6 * math.sin(a / 2), 0.0, 0.8 * math.sin(a / 2))
    return out


def pstr(s):
    b = s.encode()
    return struct.pack(">i", len(b)) + b


def seeds():
    yield "quat_pose", header("02", 1, 0x80, 23, quat_items(1, 23))
    yield "quat_pose_props_fingers", header("02", 2, 0x80, 67, quat_items(1, 67), props=4, fingers=40)
    yield "quat_pose_legacy_header", header("02", 3, 0x80, 23, quat_items(1, 23), body=0)
    euler = b"".join(struct.pack(">i6f", i, 10.0 * i, 1.5, -2.0, 90.0, -45.0, i) for i in range(1, 24))
    yield "euler_pose", header("01", 4, 0x80, 23, euler)
    points = b"".join(struct.pack(">i3f", 256 + i, 0.1 * i, 1.0, 2.0) for i in range(38))
    yield "points", header("03", 5, 0x80, 38, points)
    yield "meta_data", header("12", 6, 0x80, 1, b"name:Operator\nxmid:11AB23\ncolor:FF8000\n")
    yield "meta_data_prefixed", header("12", 7, 0x80, 1, pstr("name:Operator\n"))
    scaling = (struct.pack(">I", 2) + pstr("Pelvis") + struct.pack(">3f", 0, 0, 0.95) + pstr("L5") +
               struct.pack(">3f", 0, 0, 1.05) + struct.pack(">I", 1) + struct.pack(">HH", 1, 13) +
               pstr("pSacrum") + struct.pack(">I3f", 5, -0.1, 0, 0.02))
    yield "scaling", header("13", 8, 0x80, 0, scaling)
    joints = b"".join(struct.pack(">ii3f", 256 * (j + 1) + 2, 256 * (j + 2) + 1, j, -5.0, 30.0) for j in range(22))
    yield "joint_angles", header("20", 9, 0x80, 22, joints)
    yield "center_of_mass", header("24", 10, 0x80, 1, struct.pack(">3f", 0.1, -0.2, 0.9))
    yield "center_of_mass_long", header("24", 11, 0x80, 1, struct.pack(">9f", *range(9)))
    yield "time_code", header("25", 12, 0x80, 1, b"01:02:03.456")
    yield "unknown_type", header("21", 13, 0x80, 23, bytes(23 * 40))

    def stream(*dgs):
        return b"".join(struct.pack(">H", len(d)) + d for d in dgs)

    parts = [header("02", 20, 0x00, 8, quat_items(1, 8, 20)), header("02", 20, 0x01, 8, quat_items(9, 16, 20)),
             header("02", 20, 0x82, 7, quat_items(17, 23, 20))]
    yield "stream_split_in_order", stream(*parts)
    yield "stream_split_out_of_order", stream(parts[2], parts[0], parts[1])
    other = [header("02", 20, 0x00, 12, quat_items(1, 12, 20), char=1),
             header("02", 20, 0x81, 11, quat_items(13, 23, 20), char=1)]
    yield "stream_two_characters", stream(parts[0], other[0], parts[1], other[1], parts[2])
    yield "stream_sequence", stream(*(header("02", k, 0x80, 23, quat_items(1, 23, k)) for k in (0, 1, 2, 2, 5, 4, 3)))


def main():
    os.makedirs(OUT, exist_ok=True)
    for name, data in seeds():
        with open(os.path.join(OUT, name + ".bin"), "wb") as f:
            f.write(data)
        print(f"{name}.bin {len(data)} bytes")


if __name__ == "__main__":
    main()
