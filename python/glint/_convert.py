"""Conversions of other libraries' meshes into the arrays glint takes.

Duck-typed: nothing here imports trimesh, so glint works without it. Called
by ``Scene.add_mesh`` when it is given an object with ``vertices`` and
``faces`` attributes (a ``trimesh.Trimesh``).
"""

from __future__ import annotations

from typing import Any, Dict, Optional

import numpy as np


def _known_normals(mesh: Any) -> Optional[np.ndarray]:
    """The vertex normals a trimesh mesh holds already, or None (never computes them)."""
    cache = getattr(mesh, "_cache", None)
    try:
        held = cache is not None and "vertex_normals" in cache
    except Exception:
        held = False
    if not held:
        return None
    return np.array(mesh.vertex_normals, dtype=np.float64)


def from_trimesh(mesh: Any) -> Dict[str, Any]:
    """The arrays of a ``trimesh.Trimesh``-like object.

    Returns a dict with ``vertices`` (N, 3), ``faces`` (M, 3), ``normals``
    (N, 3), and ``colors`` (N, 4) uint8 when the mesh has vertex or face
    colours (face colours are averaged to the vertices by trimesh), plus a
    ``name``. Normals the mesh already holds (given to trimesh, or read from
    its file) are used; otherwise glint computes angle-weighted normals itself
    (trimesh's default kind, without asking trimesh to compute them, which
    wants scipy). Vertices whose given normal is zero get glint's.
    """
    if hasattr(mesh, "geometry") and not hasattr(mesh, "faces"):
        raise ValueError(
            "mesh: a trimesh.Scene holds several meshes; add each one, or pass "
            "scene.dump(concatenate=True) (or load with trimesh.load(path, force='mesh'))"
        )
    vertices = np.asarray(mesh.vertices)
    faces = np.asarray(mesh.faces)
    out: Dict[str, Any] = {"vertices": vertices, "faces": faces}
    normals = _known_normals(mesh)
    if normals is not None and normals.shape == vertices.shape:
        zero = np.linalg.norm(normals, axis=1) < 1e-12 if len(normals) else np.zeros(0, bool)
        if zero.any():
            from ._glint import Mesh

            normals[zero] = Mesh(vertices, faces).normals[zero]
        out["normals"] = normals
    visual = getattr(mesh, "visual", None)
    if visual is not None and getattr(visual, "kind", None) in ("vertex", "face"):
        colors = np.asarray(visual.vertex_colors)
        if colors.shape[:1] == vertices.shape[:1]:
            out["colors"] = colors
    metadata = getattr(mesh, "metadata", None) or {}
    name = metadata.get("name") or metadata.get("file_name")
    out["name"] = str(name) if name else "trimesh"
    return out
