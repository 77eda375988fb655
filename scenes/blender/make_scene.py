# Makes scenes/blender/tumbling-box.gltf (+ .bin): a small animated scene exported from Blender,
# the test data of mcnr's glTF loader (tests/test_gltf.cpp, docs/gltf.md).
#
#   blender -b --factory-startup --python scenes/blender/make_scene.py
#
# Two seconds at 24 fps: a box that slides and turns over a floor, a wooden ball (material
# custom property "mcnr" -> glTF material extras, procedural wood), a point light whose radius is
# a custom property (-> the light's extras), and a camera that dollies in.
import math
import os

import bpy

here = os.path.dirname(os.path.abspath(__file__))
out = os.path.join(here, "tumbling-box.gltf")

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.fps = 24
scene.frame_start = 0
scene.frame_end = 48


def material(name, color, roughness=0.5, metallic=0.0):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    bsdf = m.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*color, 1.0)
    bsdf.inputs["Roughness"].default_value = roughness
    bsdf.inputs["Metallic"].default_value = metallic
    return m


bpy.ops.mesh.primitive_plane_add(size=8.0, location=(0, 0, 0))
floor = bpy.context.object
floor.name = "floor"
floor.data.materials.append(material("floor", (0.7, 0.7, 0.68), roughness=0.9))

bpy.ops.mesh.primitive_cube_add(size=1.0, location=(-1.5, 0, 0.5))
box = bpy.context.object
box.name = "box"
box.data.materials.append(material("red", (0.8, 0.15, 0.1), roughness=0.4))
box.keyframe_insert("location", frame=0)
box.keyframe_insert("rotation_euler", frame=0)
box.location = (1.5, 0.5, 0.5)
box.rotation_euler = (0, 0, math.radians(90))
box.keyframe_insert("location", frame=48)
box.keyframe_insert("rotation_euler", frame=48)

bpy.ops.mesh.primitive_uv_sphere_add(radius=0.6, location=(0.3, -1.4, 0.6), segments=24,
                                     ring_count=12)
ball = bpy.context.object
ball.name = "ball"
wood = material("wood", (0.6, 0.4, 0.2), roughness=0.6)
wood["mcnr"] = {"wood": {"ring_frequency": 9.0, "axis": [0.0, 1.0, 0.0]}}
ball.data.materials.append(wood)

bpy.ops.object.light_add(type="POINT", location=(2.0, -2.0, 4.0))
lamp = bpy.context.object
lamp.name = "lamp"
# glTF intensity = W / (4 pi) * 683 cd: 1 W is about 54 cd, a unit-ish exposure for mcnr.
lamp.data.energy = 1.0
lamp.data["radius"] = 0.25

bpy.ops.object.camera_add(location=(0, -9, 4.5))
cam = bpy.context.object
cam.name = "camera"
cam.data.angle = math.radians(40)
cam.rotation_euler = (math.radians(65), 0, 0)
cam.keyframe_insert("location", frame=0)
cam.location = (0, -7, 3.6)
cam.keyframe_insert("location", frame=48)
scene.camera = cam

bpy.ops.export_scene.gltf(filepath=out, export_format="GLTF_SEPARATE", export_cameras=True,
                          export_lights=True, export_extras=True, export_animations=True,
                          export_yup=True, export_apply=True)
print("wrote", out)
