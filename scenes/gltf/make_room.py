#!/usr/bin/env python3
"""Writes scenes/gltf/room.gltf: a small glTF 2.0 scene for haze's glTF import and its tests.

A ground quad, a box used by two nodes (one under a parent, so that transforms compose), a
perspective camera, a point light "Lamp" and a spot light "Spot" (KHR_lights_punctual), and
materials with a base colour (one also with metallic-roughness values, which haze ignores and
reports). The buffer is embedded as a base64 data URI, so the scene is one file. Run from
anywhere: python3 scenes/gltf/make_room.py (standard library only; the output is deterministic).
"""
import base64
import json
import math
import os
import struct

# Geometry: float32 VEC3 positions, uint16 indices, one buffer.
ground_pos = [(-5, 0, -5), (5, 0, -5), (5, 0, 5), (-5, 0, 5)]
ground_idx = [0, 2, 1, 0, 3, 2]  # counter-clockwise seen from +y
box_pos = [(x, y, z) for z in (-0.5, 0.5) for y in (-0.5, 0.5) for x in (-0.5, 0.5)]
# Vertex i = x + 2y + 4z (0/1 per axis); two triangles per face.
box_idx = [0, 2, 3, 0, 3, 1,  4, 5, 7, 4, 7, 6,  0, 1, 5, 0, 5, 4,
           2, 6, 7, 2, 7, 3,  0, 4, 6, 0, 6, 2,  1, 3, 7, 1, 7, 5]

blob = bytearray()
views, accessors = [], []


def add(data, target):
    while len(blob) % 4:
        blob.append(0)
    views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data), "target": target})
    blob.extend(data)
    return len(views) - 1


def positions(points):
    view = add(b"".join(struct.pack("<3f", *p) for p in points), 34962)
    lo = [min(p[k] for p in points) for k in range(3)]
    hi = [max(p[k] for p in points) for k in range(3)]
    accessors.append({"bufferView": view, "componentType": 5126, "count": len(points), "type": "VEC3",
                      "min": lo, "max": hi})
    return len(accessors) - 1


def indices(idx):
    view = add(struct.pack("<%dH" % len(idx), *idx), 34963)
    accessors.append({"bufferView": view, "componentType": 5123, "count": len(idx), "type": "SCALAR"})
    return len(accessors) - 1


ground = {"attributes": {"POSITION": positions(ground_pos)}, "indices": indices(ground_idx), "material": 0}
box = {"attributes": {"POSITION": positions(box_pos)}, "indices": indices(box_idx), "material": 1}


def about(axis, degrees):
    """Unit quaternion (x, y, z, w) of a rotation about a coordinate axis."""
    h = math.radians(degrees) / 2
    q = [0.0, 0.0, 0.0, math.cos(h)]
    q["xyz".index(axis)] = math.sin(h)
    return q


doc = {
    "asset": {"version": "2.0", "generator": "haze scenes/gltf/make_room.py"},
    "extensionsUsed": ["KHR_lights_punctual"],
    "scene": 0,
    "scenes": [{"nodes": [0, 1, 2, 4, 5, 6]}],
    "nodes": [
        {"name": "ground", "mesh": 0},
        {"name": "box", "mesh": 1, "translation": [0.8, 0.5, 0], "rotation": about("y", 30),
         "scale": [0.6, 1, 0.6]},
        {"name": "pillar-base", "translation": [-1.5, 0, -0.5], "children": [3]},
        {"name": "pillar", "mesh": 1, "translation": [0, 1, 0], "scale": [0.3, 2, 0.3]},
        {"name": "camera", "camera": 0, "translation": [0, 2, 7], "rotation": about("x", -12)},
        {"name": "lamp", "translation": [2, 3, 2], "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"name": "spot", "translation": [-1, 4, 1], "rotation": about("x", -90),
         "extensions": {"KHR_lights_punctual": {"light": 1}}},
    ],
    "meshes": [{"name": "ground", "primitives": [ground]}, {"name": "box", "primitives": [box]}],
    "materials": [
        {"name": "ground", "pbrMetallicRoughness": {"baseColorFactor": [0.6, 0.6, 0.55, 1], "metallicFactor": 1,
                                                     "roughnessFactor": 1}},
        {"name": "red", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.3, 0.2, 1], "metallicFactor": 0,
                                                  "roughnessFactor": 0.5}},
    ],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 0.7, "aspectRatio": 1.5, "znear": 0.1}}],
    "extensions": {"KHR_lights_punctual": {"lights": [
        {"name": "Lamp", "type": "point", "color": [1, 0.9, 0.8], "intensity": 3000},
        {"name": "Spot", "type": "spot", "color": [1, 1, 1], "intensity": 20000,
         "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.45}},
    ]}},
    "bufferViews": views,
    "accessors": accessors,
    "buffers": [{"byteLength": len(blob),
                 "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()}],
}

out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "room.gltf")
with open(out, "w") as f:
    json.dump(doc, f, indent=1)
    f.write("\n")
print("wrote", out)
