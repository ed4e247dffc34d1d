"""Convert a Sweet Home 3D model to render-ready parts: Z-up metres, one mesh per colour.

PyBullet draws a multi-material OBJ in one colour, so the model is split into one mesh per
material colour (textures are reduced to their mean colour). The Y-up model is rotated to
Z-up (x, y, z) -> (x, -z, y), scaled to the catalogue's width/depth/height, centred on its
footprint with its base at z = 0, and decimated to a face budget for rendering speed.
Collision is the bounding box (the builder makes it from ``size_m``).
"""

from __future__ import annotations

import json
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from numpy.typing import NDArray

from finder.errors import FinderError
from worlds.assets.spec import AssetSpec

CONVERTER_VERSION = "1"
Y_UP_TO_Z_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


class AssetConversionError(FinderError):
    """A catalogue model that cannot be read or converted."""


@dataclass(frozen=True)
class ConvertConfig:
    face_budget: int = 3000
    min_faces_per_part: int = 24


@dataclass(frozen=True)
class ConvertedPart:
    mesh_path: Path
    rgba: tuple[float, float, float, float]


@dataclass(frozen=True)
class ConvertedAsset:
    asset_id: str
    size_m: tuple[float, float, float]
    parts: tuple[ConvertedPart, ...]


def _extract_model(archive: zipfile.ZipFile, model_path: str, into: Path) -> Path:
    inner = model_path.lstrip("/")
    folder = inner.rsplit("/", 1)[0] + "/"
    members = [n for n in archive.namelist() if n.startswith(folder)]
    if inner not in members:
        raise AssetConversionError(f"model {model_path!r} is not in {archive.filename}")
    for name in members:
        archive.extract(name, into)
    return into / inner


def _part_colour(mesh: trimesh.Trimesh) -> tuple[float, float, float, float]:
    visual = mesh.visual
    material = getattr(visual, "material", None)
    if material is None:
        colour = np.asarray(getattr(visual, "main_color", [200, 200, 200, 255]), dtype=float)
    else:
        image = getattr(material, "image", None) or getattr(material, "baseColorTexture", None)
        colour = np.asarray(getattr(material, "main_color", [200, 200, 200, 255]), dtype=float)
        if image is not None:
            pixels = np.asarray(image.convert("RGB").resize((16, 16)), dtype=float).reshape(-1, 3)
            colour = np.concatenate([pixels.mean(axis=0) * colour[:3] / 255.0, colour[3:4]])
    r, g, b, a = (colour / 255.0).tolist()
    return (round(r, 4), round(g, 4), round(b, 4), round(max(a, 0.3), 4))


def _load_parts(obj_path: Path) -> list[tuple[tuple[float, float, float, float], trimesh.Trimesh]]:
    try:
        scene = trimesh.load(obj_path, force="scene")
    except Exception as error:  # trimesh raises many types on bad files
        raise AssetConversionError(f"cannot read {obj_path.name}: {error}") from error
    if not isinstance(scene, trimesh.Scene):
        raise AssetConversionError(f"{obj_path.name} did not load as a scene")
    by_colour: dict[tuple[float, float, float, float], list[trimesh.Trimesh]] = {}
    for mesh in scene.dump(concatenate=False):
        if isinstance(mesh, trimesh.Trimesh) and len(mesh.faces) > 0:
            by_colour.setdefault(_part_colour(mesh), []).append(mesh)
    if not by_colour:
        raise AssetConversionError(f"{obj_path.name} holds no triangles")
    parts = []
    for colour, meshes in sorted(by_colour.items()):
        merged = trimesh.util.concatenate(meshes)
        if isinstance(merged, trimesh.Trimesh):
            parts.append((colour, merged))
    return parts


def _normalise(vertices: list[NDArray[np.float64]], size_m: tuple[float, float, float]) -> list[NDArray[np.float64]]:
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


def convert_asset(spec: AssetSpec, catalogue_path: Path, out_dir: Path, config: ConvertConfig | None = None
                  ) -> ConvertedAsset:
    """Convert ``spec``'s model into ``out_dir`` (part OBJs + ``asset.json``)."""
    cfg = config or ConvertConfig()
    with tempfile.TemporaryDirectory() as tmp:
        try:
            with zipfile.ZipFile(catalogue_path) as archive:
                obj_path = _extract_model(archive, spec.model_path, Path(tmp))
        except (OSError, zipfile.BadZipFile) as error:
            raise AssetConversionError(f"cannot open catalogue {catalogue_path}: {error}") from error
        parts = _load_parts(obj_path)
    total_faces = sum(len(m.faces) for _, m in parts)
    verts = _normalise([np.asarray(m.vertices, dtype=np.float64) for _, m in parts], spec.size_m)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for k, ((rgba, mesh), v) in enumerate(zip(parts, verts, strict=True)):
        part = trimesh.Trimesh(vertices=v, faces=mesh.faces, process=False)
        share = max(cfg.min_faces_per_part, int(cfg.face_budget * len(mesh.faces) / total_faces))
        part = _decimate(part, share)
        path = out_dir / f"part_{k}.obj"
        path.write_text(trimesh.exchange.obj.export_obj(part, include_normals=True, include_color=False,
                                                       include_texture=False, write_texture=False), encoding="utf-8")
        written.append(ConvertedPart(path, rgba))
    converted = ConvertedAsset(spec.asset_id, spec.size_m, tuple(written))
    write_manifest(converted, out_dir / "asset.json")
    return converted


def write_manifest(asset: ConvertedAsset, path: Path) -> None:
    doc = {"converter_version": CONVERTER_VERSION, "asset_id": asset.asset_id, "size_m": list(asset.size_m),
           "parts": [{"file": p.mesh_path.name, "rgba": list(p.rgba)} for p in asset.parts]}
    path.write_text(json.dumps(doc, indent=1), encoding="utf-8")


def read_manifest(path: Path) -> ConvertedAsset | None:
    """The converted asset described by ``path``, or None if missing, stale or broken."""
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
        if doc.get("converter_version") != CONVERTER_VERSION:
            return None
        parts = tuple(ConvertedPart(path.parent / p["file"], (p["rgba"][0], p["rgba"][1], p["rgba"][2], p["rgba"][3]))
                      for p in doc["parts"])
        size = doc["size_m"]
    except (OSError, ValueError, KeyError, TypeError, IndexError):
        return None
    if not all(p.mesh_path.is_file() for p in parts):
        return None
    return ConvertedAsset(doc["asset_id"], (size[0], size[1], size[2]), parts)
