"""Repackage the Khronos BoxTextured sample (BoxTextured/BoxTextured-Embedded.gltf,
copied unchanged from KhronosGroup/glTF-Sample-Assets, Models/BoxTextured/glTF-Embedded)
into the other packagings glint must read, byte for byte the same buffer and image:

- BoxTextured/glTF/BoxTextured.gltf + BoxTextured0.bin + CesiumLogoFlat.png (the
  Khronos "glTF" packaging's file names),
- BoxTextured/glTF-Binary/BoxTextured.glb (GLB 2: JSON chunk, BIN chunk holding the
  buffer then the image, each 4-byte aligned),
- BoxWithSpaces/Box With Spaces.gltf (URIs percent-encoded, as Khronos's BoxWithSpaces)
  and BoxWithSpaces/Box With Spaces raw.gltf (the same files named with raw spaces,
  as some exporters write them).

Run from this folder: python make_packagings.py (standard library only).
"""

import base64
import json
import os
import struct

here = os.path.dirname(os.path.abspath(__file__))
src = json.load(open(os.path.join(here, "BoxTextured", "BoxTextured-Embedded.gltf")))


def payload(uri):
    return base64.b64decode(uri.split(",", 1)[1])


buf = payload(src["buffers"][0]["uri"])
png = payload(src["images"][0]["uri"])


def write(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data)


def with_uris(bin_uri, png_uri):
    doc = json.loads(json.dumps(src))
    doc["buffers"][0]["uri"] = bin_uri
    doc["images"][0] = {"uri": png_uri}
    return (json.dumps(doc, indent=4) + "\n").encode()


# glTF + .bin + .png
d = os.path.join(here, "BoxTextured", "glTF")
write(os.path.join(d, "BoxTextured.gltf"), with_uris("BoxTextured0.bin", "CesiumLogoFlat.png"))
write(os.path.join(d, "BoxTextured0.bin"), buf)
write(os.path.join(d, "CesiumLogoFlat.png"), png)

# Spaces in names: percent-encoded URIs, and raw ones.
d = os.path.join(here, "BoxWithSpaces")
write(os.path.join(d, "Box With Spaces.bin"), buf)
write(os.path.join(d, "Cesium Logo Flat.png"), png)
write(os.path.join(d, "Box With Spaces.gltf"), with_uris("Box%20With%20Spaces.bin", "Cesium%20Logo%20Flat.png"))
write(os.path.join(d, "Box With Spaces raw.gltf"), with_uris("Box With Spaces.bin", "Cesium Logo Flat.png"))

# GLB: the image follows the buffer in the BIN chunk, in a new buffer view.
doc = json.loads(json.dumps(src))
offset = (len(buf) + 3) & ~3
blob = buf + b"\0" * (offset - len(buf)) + png
blob += b"\0" * (-len(blob) % 4)
doc["buffers"] = [{"byteLength": offset + len(png)}]
doc["bufferViews"].append({"buffer": 0, "byteOffset": offset, "byteLength": len(png)})
doc["images"][0] = {"bufferView": len(doc["bufferViews"]) - 1, "mimeType": "image/png"}
text = json.dumps(doc, separators=(",", ":")).encode()
text += b" " * (-len(text) % 4)
body = struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(blob), 0x004E4942) + blob
write(os.path.join(here, "BoxTextured", "glTF-Binary", "BoxTextured.glb"), struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)
