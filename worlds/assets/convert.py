"""Convert a Sweet Home 3D model to render-ready parts: Z-up metres, one mesh per colour and texture.

PyBullet draws a mesh in one colour and one texture, so the model is split into one mesh per
(material colour, texture image). A textured part keeps its UV coordinates and its image, saved
beside it (RGB PNG, power-of-two sides of at most ``texture_max_px``, prefiltered to at most
``texture_max_px_per_m`` texels per metre of surface) and named by the part's own MTL file,
which PyBullet reads when it creates the visual shape; its colour is the material's
diffuse colour, which PyBullet multiplies by the texture. A material whose mesh has no UVs is
drawn in its texture's mean colour. The Y-up model is rotated to Z-up (x, y, z) -> (x, -z, y),
scaled to the catalogue's width/depth/height, centred on its footprint with its base at z = 0,
and decimated to a face budget for rendering speed; a decimated textured part takes each face's
UVs from the texture map of the nearest original face. Collision is the bounding box (the builder
makes it from ``size_m``).
"""

from __future__ import annotations

import hashlib
import math
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from numpy.typing import NDArray
from PIL import Image
from scipy.spatial import cKDTree

from finder.errors import FinderError
from worlds.assets.manifest import ConvertedAsset, ConvertedPart, Rgba, write_manifest
from worlds.assets.spec import AssetSpec

Y_UP_TO_Z_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


class AssetConversionError(FinderError):
    """A catalogue model that cannot be read or converted."""


@dataclass(frozen=True)
class ConvertConfig:
    face_budget: int = 3000
    min_faces_per_part: int = 24
    texture_max_px: int = 512  # longest side of a saved texture; sides are powers of two
    # Texels per metre of surface a saved texture keeps at most: about the Kinect's pixels per metre
    # at 0.5 m (640 x 480). TinyRenderer samples without mipmaps, so a finer texture (a wood grain
    # tiled 35 times over a bedside table) renders as noise; it is prefiltered down instead.
    texture_max_px_per_m: float = 1024.0


@dataclass(frozen=True)
class _UvMap:
    """Texture coordinates and, per face, the index of each corner's coordinate."""

    coords: FloatArray  # (n, 2)
    faces: IntArray  # (faces, 3)


@dataclass(frozen=True)
class _SourcePart:
    """The merged meshes of one (colour, texture) of the model, before normalisation."""

    rgba: Rgba
    vertices: FloatArray
    faces: IntArray
    uv: FloatArray | None = None  # per vertex, with ``image``
    image: Image.Image | None = None


def _extract_model(archive: zipfile.ZipFile, model_path: str, into: Path) -> Path:
    inner = model_path.lstrip("/")
    folder = inner.rsplit("/", 1)[0] + "/"
    members = [n for n in archive.namelist() if n.startswith(folder)]
    if inner not in members:
        raise AssetConversionError(f"model {model_path!r} is not in {archive.filename}")
    for name in members:
        archive.extract(name, into)
    return into / inner


def _material_image(mesh: trimesh.Trimesh) -> Image.Image | None:
    material = getattr(mesh.visual, "material", None)
    if material is None:
        return None
    image = getattr(material, "image", None) or getattr(material, "baseColorTexture", None)
    return image if isinstance(image, Image.Image) else None


def _mesh_uv(mesh: trimesh.Trimesh) -> FloatArray | None:
    """The mesh's per-vertex UVs, if it has a texture image and usable UVs."""
    uv = getattr(mesh.visual, "uv", None)
    if _material_image(mesh) is None or uv is None:
        return None
    uv = np.asarray(uv, dtype=np.float64)
    if uv.shape != (len(mesh.vertices), 2) or not np.isfinite(uv).all():
        return None
    return uv


def _rounded_rgba(colour_255: NDArray[np.float64]) -> Rgba:
    r, g, b, a = (colour_255 / 255.0).tolist()
    return (round(r, 4), round(g, 4), round(b, 4), round(max(a, 0.3), 4))


def _part_colour(mesh: trimesh.Trimesh) -> Rgba:
    """The part's colour: the material's diffuse colour, times the texture's mean colour unless the
    texture is kept (a mesh with UVs), where PyBullet multiplies the two itself."""
    visual = mesh.visual
    material = getattr(visual, "material", None)
    if material is None:
        return _rounded_rgba(np.asarray(getattr(visual, "main_color", [200, 200, 200, 255]), dtype=float))
    colour = np.asarray(getattr(material, "main_color", [200, 200, 200, 255]), dtype=float)
    image = _material_image(mesh)
    if image is not None and _mesh_uv(mesh) is None:
        pixels = np.asarray(image.convert("RGB").resize((16, 16)), dtype=float).reshape(-1, 3)
        colour = np.concatenate([pixels.mean(axis=0) * colour[:3] / 255.0, colour[3:4]])
    return _rounded_rgba(colour)


def _image_digest(image: Image.Image) -> str:
    return hashlib.sha1(f"{image.mode}{image.size}".encode() + image.tobytes(), usedforsecurity=False).hexdigest()


def _merge(rgba: Rgba, meshes: list[trimesh.Trimesh], textured: bool) -> _SourcePart:
    """One part from meshes of the same colour (and texture): stacked vertices, UVs and faces."""
    offsets = np.cumsum([0] + [len(m.vertices) for m in meshes[:-1]])
    vertices = np.concatenate([np.asarray(m.vertices, dtype=np.float64) for m in meshes])
    faces = np.concatenate([np.asarray(m.faces, dtype=np.int64) + o for m, o in zip(meshes, offsets, strict=True)])
    if not textured:
        return _SourcePart(rgba, vertices, faces)
    uvs = [_mesh_uv(m) for m in meshes]
    return _SourcePart(rgba, vertices, faces, np.concatenate([u for u in uvs if u is not None]),
                       _material_image(meshes[0]))


def _load_parts(obj_path: Path) -> list[_SourcePart]:
    try:
        scene = trimesh.load(obj_path, force="scene")
    except Exception as error:  # trimesh raises many types on bad files
        raise AssetConversionError(f"cannot read {obj_path.name}: {error}") from error
    if not isinstance(scene, trimesh.Scene):
        raise AssetConversionError(f"{obj_path.name} did not load as a scene")
    groups: dict[tuple[Rgba, str], list[trimesh.Trimesh]] = {}
    for mesh in scene.dump(concatenate=False):
        if isinstance(mesh, trimesh.Trimesh) and len(mesh.faces) > 0:
            image = _material_image(mesh) if _mesh_uv(mesh) is not None else None
            texture = "" if image is None else _image_digest(image)
            groups.setdefault((_part_colour(mesh), texture), []).append(mesh)
    if not groups:
        raise AssetConversionError(f"{obj_path.name} holds no triangles")
    return [_merge(rgba, meshes, texture != "") for (rgba, texture), meshes in sorted(groups.items())]


def _normalise(vertices: list[FloatArray], size_m: tuple[float, float, float]) -> list[FloatArray]:
    """Rotate Y-up to Z-up, then scale and centre every part by the joint bounding box."""
    rotated = [v @ Y_UP_TO_Z_UP.T for v in vertices]
    stacked = np.concatenate(rotated)
    lo, hi = stacked.min(axis=0), stacked.max(axis=0)
    scale = np.asarray(size_m) / np.maximum(hi - lo, 1e-9)
    offset = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2]])
    return [(v - offset) * scale for v in rotated]


def _decimate(mesh: trimesh.Trimesh, target_faces: int) -> trimesh.Trimesh:
    if len(mesh.faces) <= target_faces:
        return mesh
    try:
        return mesh.simplify_quadric_decimation(face_count=target_faces)
    except (ImportError, ValueError):  # no fast_simplification backend: keep the full mesh
        return mesh


def _transfer_uv(source: trimesh.Trimesh, source_uv: FloatArray, target: trimesh.Trimesh, k: int = 8) -> _UvMap:
    """UVs for ``target`` (a decimation of ``source``, which drops them): each face takes the affine
    texture map of the nearest of ``k`` source faces (by centre) that faces its way, so no face
    stretches across a seam of the texture; its corners get their own coordinates."""
    usable = np.flatnonzero(source.area_faces > 1e-12)
    if len(usable) == 0 or len(target.faces) == 0:
        raise AssetConversionError("a textured part has no faces of non-zero area")
    k = min(k, len(usable))
    _, nearest = cKDTree(source.triangles_center[usable]).query(target.triangles_center, k=k)
    candidates = usable[np.asarray(nearest).reshape(len(target.faces), k)]
    agrees = np.einsum("fkj,fj->fk", source.face_normals[candidates], target.face_normals) > 0.5
    chosen = candidates[np.arange(len(candidates)), np.where(agrees.any(axis=1), agrees.argmax(axis=1), 0)]
    triangles = np.repeat(source.triangles[chosen], 3, axis=0)
    barycentric = trimesh.triangles.points_to_barycentric(triangles, target.triangles.reshape(-1, 3))
    corners = np.repeat(source_uv[source.faces[chosen]], 3, axis=0)  # (3 * faces, 3, 2)
    coords = np.einsum("nk,nkj->nj", barycentric, corners)
    return _UvMap(coords, np.arange(len(coords), dtype=np.int64).reshape(-1, 3))


def _textured_mesh(mesh: trimesh.Trimesh, uv: FloatArray, target_faces: int) -> tuple[trimesh.Trimesh, _UvMap]:
    """The part decimated to ``target_faces`` with its UVs. Its vertices are welded first: trimesh splits
    them at every UV seam, and decimating the split mesh tore it apart (a sofa lost its arms)."""
    if len(mesh.faces) <= target_faces:
        return mesh, _UvMap(uv, np.asarray(mesh.faces, dtype=np.int64))
    welded = trimesh.Trimesh(vertices=mesh.vertices, faces=mesh.faces, process=False)
    welded.merge_vertices(merge_tex=True, merge_norm=True)
    reduced = _decimate(welded, target_faces)
    if reduced is welded:
        return mesh, _UvMap(uv, np.asarray(mesh.faces, dtype=np.int64))
    return reduced, _transfer_uv(mesh, uv, reduced)


def _power_of_two_below(n: float, cap: int) -> int:
    return min(cap, 2 ** max(0, math.floor(math.log2(max(n, 1.0)))))


def _texels_per_m(mesh: trimesh.Trimesh, uv: _UvMap, size_px: tuple[int, int]) -> float:
    """How finely a texture of ``size_px`` covers ``mesh``: texels per metre, from the UV area per
    surface area (0 for a mesh or map of no area)."""
    corners = uv.coords[uv.faces]
    d1, d2 = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    uv_area = 0.5 * float(np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]).sum())
    area = float(mesh.area)
    return math.sqrt(uv_area * size_px[0] * size_px[1] / area) if area > 0.0 and uv_area > 0.0 else 0.0


def texture_image(image: Image.Image, max_px: int, scale: float = 1.0) -> Image.Image:
    """The image as PyBullet should get it: RGB (PyBullet drops alpha: transparent texels take the
    mean colour of the opaque ones, not whatever colour they hide), each side scaled by ``scale``
    and cut to the largest power of two not above it, at most ``max_px``."""
    rgba = np.asarray(image.convert("RGBA"), dtype=np.float64)
    alpha = rgba[:, :, 3:] / 255.0
    if alpha.min() < 1.0:
        mean = (rgba[:, :, :3] * alpha).sum(axis=(0, 1)) / max(float(alpha.sum()), 1e-9)
        rgba[:, :, :3] = rgba[:, :, :3] * alpha + mean * (1.0 - alpha)
    rgb = Image.fromarray(np.clip(np.rint(rgba[:, :, :3]), 0, 255).astype(np.uint8), "RGB")
    width, height = rgb.size
    size = (_power_of_two_below(width * scale, max_px), _power_of_two_below(height * scale, max_px))
    return rgb if size == rgb.size else rgb.resize(size, Image.Resampling.LANCZOS)


def _rows(fmt: str, values: NDArray[np.generic]) -> str:
    """One ``fmt`` line per row of ``values``, formatted in one go (np.savetxt loops in Python)."""
    return (fmt + "\n") * len(values) % tuple(np.asarray(values).ravel().tolist())


def _obj_text(mesh: trimesh.Trimesh, uv: _UvMap | None = None, material: str | None = None) -> str:
    """Wavefront OBJ of ``mesh`` with vertex normals and, given ``uv``, texture coordinates; with
    ``material``, the lines that use that material of ``<material>.mtl``."""
    head = f"mtllib {material}.mtl\nusemtl {material}\n" if material else ""
    faces = np.asarray(mesh.faces, dtype=np.int64) + 1
    text = head + _rows("v %.6f %.6f %.6f", mesh.vertices) + _rows("vn %.5f %.5f %.5f", mesh.vertex_normals)
    if uv is None:
        return text + _rows("f %d//%d %d//%d %d//%d", np.repeat(faces, 2, axis=1))
    corners = np.stack([faces, uv.faces + 1, faces], axis=2).reshape(-1, 9)
    return text + _rows("vt %.6f %.6f", uv.coords) + _rows("f %d/%d/%d %d/%d/%d %d/%d/%d", corners)


def _mtl_text(material: str, rgba: Rgba, texture_file: str) -> str:
    r, g, b, a = rgba
    return f"newmtl {material}\nKd {r:.4f} {g:.4f} {b:.4f}\nd {a:.4f}\nmap_Kd {texture_file}\n"


def _write_part(source: _SourcePart, vertices: FloatArray, target_faces: int, out_dir: Path, k: int,
                cfg: ConvertConfig) -> ConvertedPart:
    """Decimate and write part ``k``: ``part_<k>.obj``, and for a texture ``part_<k>.mtl`` and ``.png``."""
    mesh = trimesh.Trimesh(vertices=vertices, faces=source.faces, process=False)
    stem = f"part_{k}"
    path = out_dir / f"{stem}.obj"
    if source.uv is None or source.image is None:
        path.write_text(_obj_text(_decimate(mesh, target_faces)), encoding="utf-8")
        return ConvertedPart(path, source.rgba)
    reduced, uv = _textured_mesh(mesh, source.uv, target_faces)
    density = _texels_per_m(reduced, uv, source.image.size)
    scale = min(1.0, cfg.texture_max_px_per_m / density) if density > 0.0 else 1.0
    texture = out_dir / f"{stem}.png"
    texture_image(source.image, cfg.texture_max_px, scale).save(texture, compress_level=1)
    (out_dir / f"{stem}.mtl").write_text(_mtl_text(stem, source.rgba, texture.name), encoding="utf-8")
    path.write_text(_obj_text(reduced, uv, stem), encoding="utf-8")
    return ConvertedPart(path, source.rgba, texture)


def convert_asset(spec: AssetSpec, catalogue_path: Path, out_dir: Path, config: ConvertConfig | None = None
                  ) -> ConvertedAsset:
    """Convert ``spec``'s model into ``out_dir`` (part OBJs, their MTLs and textures, ``asset.json``)."""
    cfg = config or ConvertConfig()
    with tempfile.TemporaryDirectory() as tmp:
        try:
            with zipfile.ZipFile(catalogue_path) as archive:
                obj_path = _extract_model(archive, spec.model_path, Path(tmp))
        except (OSError, zipfile.BadZipFile) as error:
            raise AssetConversionError(f"cannot open catalogue {catalogue_path}: {error}") from error
        parts = _load_parts(obj_path)
    total_faces = sum(len(p.faces) for p in parts)
    verts = _normalise([p.vertices for p in parts], spec.size_m)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for k, (part, v) in enumerate(zip(parts, verts, strict=True)):
        share = max(cfg.min_faces_per_part, int(cfg.face_budget * len(part.faces) / total_faces))
        written.append(_write_part(part, v, share, out_dir, k, cfg))
    converted = ConvertedAsset(spec.asset_id, spec.size_m, tuple(written))
    write_manifest(converted, out_dir / "asset.json")
    return converted
