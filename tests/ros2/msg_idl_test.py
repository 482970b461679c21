#!/usr/bin/env python3
"""ros2.msg_matches_idl: ros2/drcmpc_msgs/msg/*.msg are idl/drcmpc.idl's structs field for field.

ROS 2 maps message drcmpc_msgs/msg/X to the DDS type drcmpc_msgs::msg::dds_::X_ and each field
type as below; a ROS 2 node reads the service's samples only if the order, names and types of
the fields agree exactly. Fails naming the first message and field that differ.
Usage: msg_idl_test.py SOURCE_DIR
"""
import pathlib
import re
import sys

PRIMITIVES = {"float64": "double", "int32": "long", "bool": "boolean", "string": "string"}


def idl_structs(text):
    """{struct name: [(type, field)]} of the structs inside module drcmpc_msgs::msg::dds_."""
    text = re.sub(r"//[^\n]*", "", text)
    body = text.split("module dds_", 1)[1]
    structs = {}
    for name, fields in re.findall(r"struct\s+(\w+)\s*\{([^}]*)\}", body.split("module drcmpc")[0]):
        structs[name] = [tuple(f.rsplit(None, 1)) for f in
                         (" ".join(x.split()) for x in fields.split(";")) if f]
    return structs


def msg_fields(path):
    out = []
    for line in path.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        ftype, fname = line.split()
        seq = ftype.endswith("[]")
        base = ftype[:-2] if seq else ftype
        idl = PRIMITIVES.get(base, base + "_")
        out.append(("sequence<%s>" % idl if seq else idl, fname))
    return out


def main():
    root = pathlib.Path(sys.argv[1])
    structs = idl_structs((root / "idl/drcmpc.idl").read_text())
    msgs = {p.stem + "_": msg_fields(p) for p in sorted((root / "ros2/drcmpc_msgs/msg").glob("*.msg"))}
    errors = []
    for name in sorted(set(structs) | set(msgs)):
        if name not in msgs:
            errors.append("IDL struct %s has no %s.msg" % (name, name[:-1]))
        elif name not in structs:
            errors.append("%s.msg has no IDL struct %s" % (name[:-1], name))
        elif msgs[name] != structs[name]:
            for i, (m, s) in enumerate(zip(msgs[name] + [None] * 99, structs[name] + [None] * 99)):
                if m != s:
                    errors.append("%s.msg field %d: msg %s, IDL %s" % (name[:-1], i, m, s))
                    break
    cmake = (root / "ros2/drcmpc_msgs/CMakeLists.txt").read_text()
    for name in msgs:
        if "msg/%s.msg" % name[:-1] not in cmake:
            errors.append("ros2/drcmpc_msgs/CMakeLists.txt does not generate msg/%s.msg" % name[:-1])
    if errors:
        print("\n".join(errors), file=sys.stderr)
        return 1
    print("%d messages match idl/drcmpc.idl" % len(msgs))
    return 0


if __name__ == "__main__":
    sys.exit(main())
