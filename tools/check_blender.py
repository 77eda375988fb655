# Checks that Blender reads a frame mcnr wrote as a compositor would use it: the passes, the
# float object index and the Cryptomatte layer, by compositing a matte of one object.
#
#   blender -b --factory-startup --python tools/check_blender.py -- DIR/frame_NNNN.exr OUT_DIR
#
# DIR/sequence.json (or DIR/../sequence.json) names the objects; the matte is the floor's. Exits 0 when every check
# passes, 1 otherwise; prints one line per check.
import json
import os
import sys

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
path, out_dir = os.path.abspath(args[0]), os.path.abspath(args[1])
failures = []


def check(ok, what):
    print(("ok: " if ok else "FAIL: ") + what)
    if not ok:
        failures.append(what)


image = bpy.data.images.load(path)
scene = bpy.context.scene
scene.use_nodes = True
tree = scene.node_tree
for n in list(tree.nodes):
    tree.nodes.remove(n)

source = tree.nodes.new("CompositorNodeImage")
source.image = image
check(image.type == "MULTILAYER", "read as a multilayer EXR (found %s)" % image.type)
passes = [o.name for o in source.outputs]
print("passes:", passes)
for name in ["Combined", "Alpha", "Depth", "IndexOB", "CryptoObject00", "albedo", "emission",
             "shadow", "reflection", "spot", "N"]:
    check(name in passes, "pass " + name)
for name in ["id", "occluders", "mirrored", "lights"]:
    check(name not in passes, "no bookkeeping pass " + name)

# The Cryptomatte node finds the layer from the header's metadata.
crypto = tree.nodes.new("CompositorNodeCryptomatteV2")
crypto.source = "IMAGE"
crypto.image = image
check(crypto.layer_name == "CryptoObject",
      "Cryptomatte layer CryptoObject (found %r)" % crypto.layer_name)

# The object to take a matte of: the floor of sequence.json, next to the frame or one folder up
# (denoised/ is in the folder that has it).
folder = os.path.dirname(path)
if not os.path.exists(os.path.join(folder, "sequence.json")):
    folder = os.path.dirname(folder)
sequence = json.load(open(os.path.join(folder, "sequence.json")))
objects = {o["name"]: o["id"] for o in sequence["objects"]}
target = "floor" if "floor" in objects else next(iter(objects))
target_id = objects[target]
crypto.matte_id = target
tree.links.new(source.outputs["Combined"], crypto.inputs["Image"])

# Composite the matte and the object index into files (Cycles renders an empty scene, the
# compositor does the work), read them back and compare.
scene.render.engine = "CYCLES"
scene.cycles.samples = 1
scene.render.resolution_x, scene.render.resolution_y = sequence["width"], sequence["height"]
scene.render.resolution_percentage = 100
scene.render.use_compositing = True
for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj)
composite = tree.nodes.new("CompositorNodeComposite")
tree.links.new(crypto.outputs["Matte"], composite.inputs["Image"])
output = tree.nodes.new("CompositorNodeOutputFile")
output.base_path = out_dir
output.format.file_format = "OPEN_EXR"
output.format.color_depth = "32"
output.file_slots.clear()
for slot in ("matte_", "index_", "alpha_"):
    output.file_slots.new(slot)
tree.links.new(crypto.outputs["Matte"], output.inputs["matte_"])
tree.links.new(source.outputs["IndexOB"], output.inputs["index_"])
tree.links.new(source.outputs["Alpha"], output.inputs["alpha_"])
scene.frame_set(1)
bpy.ops.render.render(write_still=False)


def red(name):
    return list(bpy.data.images.load(os.path.join(out_dir, name + "0001.exr")).pixels)[0::4]


matte, index, alpha = red("matte_"), red("index_"), red("alpha_")
check(len(matte) == len(index) == sequence["width"] * sequence["height"],
      "the matte and the index were written (%d and %d pixels)" % (len(matte), len(index)))
ids = sorted(set(round(v) for v in index))
check(len(ids) >= 3 and all(v == round(v) for v in index),
      "IndexOB holds whole object ids (found %s)" % ids[:12])
check(0 < sum(alpha) / len(alpha) < 1 and min(alpha) >= 0 and max(alpha) <= 1,
      "Alpha is a coverage in [0, 1]")
inside = [m for m, i in zip(matte, index) if round(i) == target_id]
outside = [m for m, i in zip(matte, index) if round(i) != target_id]
check(len(inside) > 0, "%s (id %d) is in the frame" % (target, target_id))
mean_in, mean_out = sum(inside) / max(len(inside), 1), sum(outside) / max(len(outside), 1)
check(mean_in > 0.9, "the Cryptomatte matte of %s covers its pixels (mean %.3f)" % (target, mean_in))
check(mean_out < 0.05, "and little else (mean %.3f)" % mean_out)
sys.exit(1 if failures else 0)
