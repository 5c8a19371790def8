"""Datasets: many objects, many views each, every pass and camera file.

``glint.dataset.render(source, out, ...)`` is ``glint dataset SOURCE -o OUT``
from Python, with the same options under the same names (docs/dataset.md)::

    import glint.dataset
    summary = glint.dataset.render("models/", "out/", views=24, size=256,
                                   passes=["rgb", "depth", "mask"])

The run is resumable: files are written whole or not at all, a view whose
files exist is not rendered again, and an object whose ``done.json`` matches
the config is not even read. Objects render one after another, each view on
every core; with ``client=`` (a ``dask.distributed.Client``) they render on
the cluster's workers instead, one task an object, while this process
writes ``OUT/log.jsonl`` as they come back. The workers need glint
installed and ``OUT`` and the mesh files at the same paths (a shared
filesystem).
"""

from __future__ import annotations

import os
import sys
import warnings
from dataclasses import dataclass, field
from typing import Any, Callable, Optional, Sequence, Union

from . import _glint

__all__ = ["Summary", "render"]


@dataclass(frozen=True)
class Summary:
    """What a run did, as ``glint dataset`` prints it at the end."""

    #: Objects rendered, now or before.
    done: int
    #: Objects already complete (not read).
    skipped: int
    #: Objects that failed: ``(path, message)``.
    failed: list = field(default_factory=list)
    #: Views rendered now.
    views_rendered: int = 0
    #: Views whose files were already there.
    views_skipped: int = 0
    #: Wall time in seconds.
    seconds: float = 0.0
    #: Each object's outcome (the dicts ``on_object`` receives), in order.
    objects: list = field(default_factory=list)


def _render_one(object_id: str, path: str, config: str, out: str, max_memory: Any, threads: Optional[int]) -> dict:
    """One object of a plan (a Dask task: module-level, so it pickles)."""
    return _glint._dataset_object(object_id, path, config, out, max_memory=max_memory, threads=threads)


def _outcome_line(result: dict) -> str:
    if result["status"] == "failed":
        return f"glint: error: {result['error']}"
    if result["status"] == "skipped":
        what = "already complete"
    else:
        what = f"{result['rendered']} rendered, {result['skipped']} already there"
    return (
        f"glint: {result['id']}: {result['views']} views ({what}), {result['triangles']} triangles, "
        f"{result['seconds']:.2f} s"
    )


def _progress_bar(progress: Optional[bool], quiet: bool, total: int) -> Any:
    """A tqdm bar over the objects, or None: ``progress=None`` shows one
    where tqdm is installed and stderr is a terminal, ``True`` always
    (tqdm required), ``False`` and ``quiet`` never."""
    if quiet or progress is False:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        if progress:
            raise ImportError("progress=True needs tqdm (pip install tqdm, or glint[progress])") from None
        return None
    return tqdm(total=total, unit="object", file=sys.stderr, disable=None if progress is None else False)


def render(
    source: Union[str, os.PathLike],
    out: Union[str, os.PathLike],
    *,
    config: Union[str, os.PathLike, None] = None,
    views: Optional[int] = None,
    pattern: Optional[str] = None,
    azimuths: Optional[int] = None,
    elevations: Optional[Sequence[float]] = None,
    radius: Union[float, Sequence[float], None] = None,
    fov: Union[float, Sequence[float], None] = None,
    seed: Optional[int] = None,
    size: Union[int, str, Sequence[int], None] = None,
    samples: Optional[int] = None,
    passes: Union[str, Sequence[str], None] = None,
    bit_depth: Optional[int] = None,
    depth_scale: Optional[float] = None,
    cameras: Union[str, Sequence[str], None] = None,
    png_compression: Optional[str] = None,
    lights: Optional[str] = None,
    light_count: Union[int, Sequence[int], None] = None,
    light_intensity: Union[float, Sequence[float], None] = None,
    light_spread: Optional[float] = None,
    light_tint: Optional[float] = None,
    materials: Union[str, Sequence[str], None] = None,
    shard: Union[str, Sequence[int], None] = None,
    threads: Optional[int] = None,
    max_memory: Union[str, int, None] = None,
    quiet: bool = False,
    progress: Optional[bool] = None,
    on_object: Optional[Callable[[dict], None]] = None,
    client: Any = None,
) -> Summary:
    """Render every object of ``source`` into ``out``; see the module doc.

    ``source``: a folder (every .obj .ply .stl .gltf .glb under it), a glob
    (``*``, ``?``, ``**``), a manifest (.csv with a header ``path[,id]``, or
    .jsonl lines ``{"path": ..., "id": ...}``) or one mesh file. ``config``: a
    TOML file with any of the options; the keywords override it. The options
    are ``glint dataset``'s flags: ``views``; ``pattern`` ("fibonacci",
    "orbit", "random", "hemisphere"); ``azimuths`` and ``elevations`` (orbit);
    ``radius`` and ``fov`` (a number or ``(min, max)``); ``seed``; ``size``
    (``"WxH"``, an int, or ``(w, h)``); ``samples``; ``passes`` ("rgb",
    "depth", "normal", "mask", "distance", "camera_normal", "depth16",
    "instance"; a
    list or a comma-separated string); ``bit_depth`` (8 or 16: the colour
    PNG's); ``depth_scale`` (object radii per step of "depth16");
    ``cameras`` ("nerf", "opencv", "colmap", "bop"); ``png_compression`` ("fast",
    the default, "balanced" or "best": zlib's default and best levels;
    the same pixels at each); ``lights`` ("rig", "random" or "file") and the random lights' ranges
    ``light_count`` (an int or ``(min, max)``), ``light_intensity`` (a
    number or ``(min, max)``), ``light_spread`` (degrees) and
    ``light_tint``; ``materials`` (preset names, ``glint.Material.presets()``: one
    for every object, or several to draw each object's from); ``shard`` (``"i/n"`` or ``(i,
    n)``: the objects whose index in the sorted list is i modulo n);
    ``threads`` and ``max_memory`` (each render's, as ``glint.render``'s).

    Each object's outcome is a dict (``id``, ``path``, ``status`` "done",
    "skipped" or "failed", ``views``, ``rendered``, ``skipped``,
    ``triangles``, ``seconds``, ``error``, ``warnings``); ``on_object`` gets
    each as it comes, and unless ``quiet`` a line goes to stderr as the CLI
    prints it, above a tqdm progress bar (objects, views/s, time left) when
    tqdm is installed and stderr is a terminal (``progress=True``: always,
    ``False``: never). A failing object does not stop the run: it is in
    ``Summary.failed``. A bad option or source raises (``glint.SceneError``,
    ``FileNotFoundError``) before anything renders.
    """
    out = os.fspath(out)
    config_text, objects = _glint._dataset_plan(
        os.fspath(source),
        out,
        config=None if config is None else os.fspath(config),
        views=views,
        pattern=pattern,
        azimuths=azimuths,
        elevations=elevations,
        radius=radius,
        fov=fov,
        seed=seed,
        size=size,
        samples=samples,
        passes=passes,
        bit_depth=bit_depth,
        depth_scale=depth_scale,
        cameras=cameras,
        png_compression=png_compression,
        lights=lights,
        light_count=light_count,
        light_intensity=light_intensity,
        light_spread=light_spread,
        light_tint=light_tint,
        materials=materials,
        shard=shard,
    )
    import time

    start = time.perf_counter()
    results: list = []
    bar = _progress_bar(progress, quiet, len(objects))
    rendered = 0

    def finished(result: dict) -> None:
        nonlocal rendered
        _glint._dataset_append_log(out, [result["log"]])
        for w in result["warnings"]:
            warnings.warn(f"{result['path']}: {w}", stacklevel=3)
        if not quiet:
            line = _outcome_line(result)
            if bar is not None:
                bar.write(line, file=sys.stderr)
            else:
                print(line, file=sys.stderr)
        if bar is not None:
            rendered += result["rendered"]
            bar.set_postfix_str(f"{rendered / (time.perf_counter() - start):.1f} views/s", refresh=False)
            bar.update(1)
        if on_object is not None:
            on_object(result)
        results.append(result)

    if client is None:
        for object_id, path in objects:
            finished(_render_one(object_id, path, config_text, out, max_memory, threads))
    else:
        from dask.distributed import as_completed

        futures = [
            client.submit(_render_one, object_id, path, config_text, out, max_memory, threads, pure=False)
            for object_id, path in objects
        ]
        for future in as_completed(futures):
            finished(future.result())
        # The order objects were given in, whatever order they finished in.
        order = {object_id: k for k, (object_id, _) in enumerate(objects)}
        results.sort(key=lambda r: order[r["id"]])
    if bar is not None:
        bar.close()

    ok = [r for r in results if r["status"] != "failed"]
    summary = Summary(
        done=len(ok),
        skipped=sum(r["status"] == "skipped" for r in results),
        failed=[(r["path"], r["error"]) for r in results if r["status"] == "failed"],
        views_rendered=sum(r["rendered"] for r in ok),
        views_skipped=sum(r["skipped"] for r in ok),
        seconds=time.perf_counter() - start,
        objects=results,
    )
    if not quiet:
        rate = summary.views_rendered / summary.seconds if summary.seconds > 0 else 0.0
        print(
            f"glint: {len(objects)} objects: {summary.done} done ({summary.skipped} already complete), "
            f"{len(summary.failed)} failed; {summary.views_rendered} views rendered, {summary.views_skipped} "
            f"already there; {summary.seconds:.2f} s ({rate:.1f} views/s)",
            file=sys.stderr,
        )
    return summary
