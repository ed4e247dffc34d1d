"""Textured conversion on a tiny hand-made catalogue: UVs, texture images and the manifest."""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from worlds.assets.convert import ConvertConfig, convert_asset, texture_image
from worlds.assets.manifest import read_manifest
from worlds.assets.spec import AssetSpec

RED, BLUE, GREEN = (255, 0, 0), (0, 0, 255), (0, 160, 0)
SPEC = AssetSpec("sh3d:Test:Test#panel", "nightstand", (0.6, 0.4, 0.9), "sh3d", catalogue="Test",
                 model_path="/test/panel/panel.obj")

# Y-up, 2 wide (x) by 1 high (y), facing +z (the front): a textured quad, a plain green triangle
# behind it (it gives the model depth) and a quad of the same white with another texture.
OBJ = """mtllib panel.mtl
v 0 0 0
v 2 0 0
v 2 1 0
v 0 1 0
v 0 0 -1
v 2 0 -1
v 1 1 -1
vt 0 0
vt 1 0
vt 1 1
vt 0 1
usemtl cloth
f 1/1 2/2 3/3
f 1/1 3/3 4/4
usemtl frame
f 5 7 6
usemtl stripes
f 5/1 6/2 2/3
"""
MTL = """newmtl cloth
Kd 1 1 1
map_Kd cloth.png
newmtl frame
Kd 0 0.627451 0
newmtl stripes
Kd 1 1 1
map_Kd stripes.png
"""


def halves(width: int, height: int) -> Image.Image:
    """Left half red, right half blue."""
    pixels = np.zeros((height, width, 3), dtype=np.uint8)
    pixels[:, : width // 2] = RED
    pixels[:, width // 2 :] = BLUE
    return Image.fromarray(pixels, "RGB")


def _png(image: Image.Image) -> bytes:
    out = io.BytesIO()
    image.save(out, format="PNG")
    return out.getvalue()


def write_catalogue(folder: Path, obj: str = OBJ, mtl: str = MTL) -> Path:
    """A catalogue zip holding the panel model and its two textures (a 600 x 40 one, not a power of two)."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{SPEC.catalogue}.sh3f"
    stripes = np.zeros((64, 64, 3), dtype=np.uint8)
    stripes[::8] = 255
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("test/panel/panel.obj", obj)
        z.writestr("test/panel/panel.mtl", mtl)
        z.writestr("test/panel/cloth.png", _png(halves(600, 40)))
        z.writestr("test/panel/stripes.png", _png(Image.fromarray(stripes, "RGB")))
    return path


def _lines(path: Path, prefix: str) -> list[list[str]]:
    return [line.split()[1:] for line in path.read_text(encoding="utf-8").splitlines() if line.startswith(prefix)]


def test_textured_parts_keep_uvs_and_images_and_the_manifest_names_them(tmp_path: Path) -> None:
    asset = convert_asset(SPEC, write_catalogue(tmp_path / "furniture"), tmp_path / "out")
    textured = [p for p in asset.parts if p.texture_path is not None]
    plain = [p for p in asset.parts if p.texture_path is None]
    assert len(textured) == 2  # one white, two textures: two parts
    assert [p.rgba for p in plain] == [(0.0, 0.6275, 0.0, 1.0)]
    assert all(p.rgba == (1.0, 1.0, 1.0, 1.0) for p in textured)  # the texture brings the colour
    assert not _lines(plain[0].mesh_path, "vt ") and not _lines(plain[0].mesh_path, "mtllib")
    manifest = json.loads((tmp_path / "out" / "asset.json").read_text(encoding="utf-8"))
    named = [p["texture"] for p in manifest["parts"] if "texture" in p]
    assert sorted(named) == sorted(p.texture_path.name for p in textured if p.texture_path is not None)
    assert read_manifest(tmp_path / "out" / "asset.json") == asset
    cloth = next(p for p in textured if len(_lines(p.mesh_path, "f ")) == 2)
    assert cloth.texture_path is not None
    vt = np.array(_lines(cloth.mesh_path, "vt "), dtype=float)
    assert sorted(map(tuple, vt)) == [(0.0, 0.0), (0.0, 1.0), (1.0, 0.0), (1.0, 1.0)]
    assert all(len(corner.split("/")) == 3 for face in _lines(cloth.mesh_path, "f ") for corner in face)
    stem = cloth.mesh_path.stem
    assert _lines(cloth.mesh_path, "mtllib") == [[f"{stem}.mtl"]]
    assert ["map_Kd", cloth.texture_path.name] in [line.split() for line in
                                                   (tmp_path / "out" / f"{stem}.mtl").read_text().splitlines()]
    image = np.asarray(Image.open(cloth.texture_path))
    assert image.shape == (32, 512, 3)  # 600 x 40 -> powers of two, at most 512
    assert tuple(image[16, 128]) == RED and tuple(image[16, 384]) == BLUE


def test_decimated_textured_part_keeps_its_texture_map(tmp_path: Path) -> None:
    # A 20 x 20 grid of quads with u = x / 2, v = y: after decimation every corner's UV must still
    # be its position's (a plane's texture map is affine, so the transfer is exact).
    n = 20
    xs, ys = np.meshgrid(np.linspace(0.0, 2.0, n + 1), np.linspace(0.0, 1.0, n + 1))
    vertices = [f"v {x:.6f} {y:.6f} 0" for x, y in zip(xs.ravel(), ys.ravel(), strict=True)]
    uvs = [f"vt {x / 2.0:.6f} {y:.6f}" for x, y in zip(xs.ravel(), ys.ravel(), strict=True)]
    faces = []
    for row in range(n):
        for col in range(n):
            a = row * (n + 1) + col + 1
            b, c, d = a + 1, a + n + 2, a + n + 1
            faces += [f"f {a}/{a} {b}/{b} {c}/{c}", f"f {a}/{a} {c}/{c} {d}/{d}"]
    obj = "\n".join(["mtllib panel.mtl", *vertices, *uvs, "usemtl cloth", *faces, "v 0 0 -1", "usemtl frame",
                     f"f {len(vertices) + 1} 1 2"]) + "\n"
    folder = tmp_path / "furniture"
    asset = convert_asset(SPEC, write_catalogue(folder, obj), tmp_path / "out", ConvertConfig(face_budget=100))
    (part,) = [p for p in asset.parts if p.texture_path is not None]
    v = np.array(_lines(part.mesh_path, "v "), dtype=float)
    vt = np.array(_lines(part.mesh_path, "vt "), dtype=float)
    corners = np.array([c.split("/") for f in _lines(part.mesh_path, "f ") for c in f], dtype=int) - 1
    assert 24 <= len(corners) // 3 < 2 * n * n  # decimated
    position = v[corners[:, 0]]  # the model's x in [0, 2] is now [-0.3, 0.3], its y in [0, 1] now z in [0, 0.9]
    expected = np.column_stack([(position[:, 0] + 0.3) / 0.6, position[:, 2] / 0.9])
    assert np.allclose(vt[corners[:, 1]], expected, atol=1e-4)


def test_a_finely_tiled_texture_is_prefiltered_to_the_texel_budget(tmp_path: Path) -> None:
    # The 600 x 40 texture tiled 50 times over the 0.6 x 0.9 m panel: about 10 500 texels per metre,
    # ten times the 1024 kept, so the saved image shrinks tenfold (to powers of two: 32 x 2).
    obj = OBJ.replace("vt 1 0\nvt 1 1\nvt 0 1", "vt 50 0\nvt 50 50\nvt 0 50")
    asset = convert_asset(SPEC, write_catalogue(tmp_path / "furniture", obj), tmp_path / "out")
    cloth = next(p for p in asset.parts if p.texture_path is not None and len(_lines(p.mesh_path, "f ")) == 2)
    assert cloth.texture_path is not None and Image.open(cloth.texture_path).size == (32, 2)


def test_texture_image_flattens_alpha_onto_the_opaque_colour() -> None:
    pixels = np.zeros((4, 8, 4), dtype=np.uint8)
    pixels[:, :4] = (200, 100, 0, 255)  # opaque orange, then transparent black
    out = np.asarray(texture_image(Image.fromarray(pixels, "RGBA"), 512))
    assert out.shape == (4, 8, 3) and (out == (200, 100, 0)).all()


@pytest.mark.parametrize("suffix", [".png", ".mtl"])
def test_a_missing_texture_or_material_makes_the_cached_conversion_stale(tmp_path: Path, suffix: str) -> None:
    asset = convert_asset(SPEC, write_catalogue(tmp_path / "furniture"), tmp_path / "out")
    part = next(p for p in asset.parts if p.texture_path is not None)
    part.mesh_path.with_suffix(suffix).unlink()
    assert read_manifest(tmp_path / "out" / "asset.json") is None


UVS = "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"


@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")  # trimesh, on the NaN
@pytest.mark.parametrize("obj", [OBJ.replace(UVS, "").replace("/1", "").replace("/2", "").replace("/3", "")
                                 .replace("/4", ""), OBJ.replace(UVS, UVS.replace("vt 1 1", "vt nan 1"))])
def test_unusable_uvs_fall_back_to_the_mean_colour(tmp_path: Path, obj: str) -> None:
    # A textured material whose UVs are missing or not finite is drawn in its texture's mean colour.
    asset = convert_asset(SPEC, write_catalogue(tmp_path / "furniture", obj), tmp_path / "out")
    cloth = [p for p in asset.parts if p.rgba[1] < 0.1]  # red and blue halves: purple
    assert len(cloth) == 1 and cloth[0].texture_path is None
    assert cloth[0].rgba[0] == pytest.approx(0.5, abs=0.02) and cloth[0].rgba[2] == pytest.approx(0.5, abs=0.02)
