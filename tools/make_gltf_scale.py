#!/usr/bin/env python3
"""Writes a glTF 2.0 scene of about a million triangles for the loader's scale measurement
(docs/bench/gltf-scale-*.txt):

  * a height field of W x H quads (2 W H triangles, one mesh, one node),
  * a sphere mesh of S triangles used by N nodes (instanced: one geometry, N objects), half of
    them animated (translation keys), so the top-level scene is rebuilt every frame while the
    sphere's own BVH is built once.

  tools/make_gltf_scale.py OUT.gltf [--grid 1000x500] [--spheres 20] [--sphere-rings 100]

Only the Python standard library: the buffer is written with the array module.
"""
import argparse
import array
import json
import math
import os


def height(x, z):
    return 0.15 * math.sin(3.0 * x) * math.cos(2.0 * z) + 0.05 * math.sin(11.0 * x + 7.0 * z)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--grid", default="1000x500")
    ap.add_argument("--spheres", type=int, default=20)
    ap.add_argument("--sphere-rings", type=int, default=100)
    a = ap.parse_args()
    gw, gh = (int(v) for v in a.grid.split("x"))

    buf = bytearray()
    views, accessors = [], []

    def add(data, kind, component, target, count, lo=None, hi=None):
        while len(buf) % 4:
            buf.append(0)
        views.append({"buffer": 0, "byteOffset": len(buf), "byteLength": len(data) * data.itemsize,
                      "target": target})
        buf.extend(data.tobytes())
        acc = {"bufferView": len(views) - 1, "componentType": component, "count": count,
               "type": kind}
        if lo is not None:
            acc["min"], acc["max"] = lo, hi
        accessors.append(acc)
        return len(accessors) - 1

    def positions_accessor(p):
        xs, ys, zs = p[0::3], p[1::3], p[2::3]
        return add(p, "VEC3", 5126, 34962, len(p) // 3, [min(xs), min(ys), min(zs)],
                   [max(xs), max(ys), max(zs)])

    # Height field over [-4, 4] x [-2, 2].
    p = array.array("f")
    for j in range(gh + 1):
        z = -2.0 + 4.0 * j / gh
        for i in range(gw + 1):
            x = -4.0 + 8.0 * i / gw
            p.extend((x, height(x, z), z))
    idx = array.array("I")
    for j in range(gh):
        for i in range(gw):
            v = j * (gw + 1) + i
            idx.extend((v, v + gw + 1, v + 1, v + 1, v + gw + 1, v + gw + 2))
    ground = {"attributes": {"POSITION": positions_accessor(p)},
              "indices": add(idx, "SCALAR", 5125, 34963, len(idx)), "material": 0}

    # A UV sphere of radius 0.25.
    rings, segs = a.sphere_rings, 2 * a.sphere_rings
    p = array.array("f")
    for r in range(rings + 1):
        th = math.pi * r / rings
        for s in range(segs + 1):
            ph = 2 * math.pi * s / segs
            p.extend((0.25 * math.sin(th) * math.cos(ph), 0.25 * math.cos(th),
                      0.25 * math.sin(th) * math.sin(ph)))
    idx = array.array("I")
    for r in range(rings):
        for s in range(segs):
            v = r * (segs + 1) + s
            idx.extend((v, v + 1, v + segs + 1, v + 1, v + segs + 2, v + segs + 1))
    sphere = {"attributes": {"POSITION": positions_accessor(p)},
              "indices": add(idx, "SCALAR", 5125, 34963, len(idx)), "material": 1}
    sphere_tris = len(idx) // 3

    times = array.array("f", [0.0, 1.0, 2.0])
    t_acc = add(times, "SCALAR", 5126, None, 3, [0.0], [2.0])
    nodes = [{"mesh": 0, "name": "ground"}]
    channels, samplers = [], []
    for k in range(a.spheres):
        x = -3.5 + 7.0 * (k % 10) / 9.0
        z = -1.2 + 2.4 * (k // 10) / max(1, (a.spheres - 1) // 10)
        nodes.append({"mesh": 1, "name": "sphere%d" % k, "translation": [x, 0.6, z]})
        if k % 2 == 0:
            keys = array.array("f", [x, 0.6, z, x, 1.2, z, x, 0.6, z])
            out = add(keys, "VEC3", 5126, None, 3)
            samplers.append({"input": t_acc, "output": out, "interpolation": "LINEAR"})
            channels.append({"sampler": len(samplers) - 1,
                             "target": {"node": len(nodes) - 1, "path": "translation"}})
    for v in views:
        if v["target"] is None:
            del v["target"]
    bin_name = os.path.splitext(os.path.basename(a.out))[0] + ".bin"
    gltf = {
        "asset": {"version": "2.0", "generator": "mcnr tools/make_gltf_scale.py"},
        "scene": 0, "scenes": [{"nodes": list(range(len(nodes)))}], "nodes": nodes,
        "meshes": [{"primitives": [ground]}, {"primitives": [sphere]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.6, 0.6, 0.55, 1],
                                                "metallicFactor": 0, "roughnessFactor": 0.8}},
                      {"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.3, 0.2, 1],
                                                "metallicFactor": 0, "roughnessFactor": 0.3}}],
        "animations": [{"channels": channels, "samplers": samplers}] if channels else [],
        "buffers": [{"uri": bin_name, "byteLength": len(buf)}],
        "bufferViews": views, "accessors": accessors,
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.05}}],
    }
    nodes.append({"camera": 0, "translation": [0, 3.0, 6.0],
                  "rotation": [-0.2588190, 0, 0, 0.9659258]})
    gltf["scenes"][0]["nodes"].append(len(nodes) - 1)
    if not gltf["animations"]:
        del gltf["animations"]
    with open(os.path.join(os.path.dirname(os.path.abspath(a.out)), bin_name), "wb") as f:
        f.write(buf)
    with open(a.out, "w") as f:
        json.dump(gltf, f)
    print("%s: %d unique triangles (%d ground + %d sphere), %d rendered (%d sphere instances)"
          % (a.out, 2 * gw * gh + sphere_tris, 2 * gw * gh, sphere_tris,
             2 * gw * gh + a.spheres * sphere_tris, a.spheres))


if __name__ == "__main__":
    main()
