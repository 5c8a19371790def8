"""glint.dataset.render: the CLI's `glint dataset` from Python, the same
options, the same files; resumable; on a Dask cluster the same files again."""

from __future__ import annotations

import json
import os
import signal
import subprocess

import pytest

import glint

TETRAHEDRON = """v 0 0 0
v 1 0 0
v 0 1 0
v 0 0 1
f 1 3 2
f 1 2 4
f 1 4 3
f 2 3 4
"""

# A square pyramid.
PYRAMID = """v -1 0 -1
v 1 0 -1
v 1 0 1
v -1 0 1
v 0 1.5 0
f 1 2 3 4
f 1 5 2
f 2 5 3
f 3 5 4
f 4 5 1
"""

OPTIONS = {"views": 3, "size": "40x32", "samples": 1, "passes": ["rgb", "depth", "mask"], "cameras": "nerf,colmap"}
FLAGS = ["--views", "3", "--size", "40x32", "--samples", "1", "--passes", "rgb,depth,mask", "--cameras", "nerf,colmap"]


def models(tmp_path):
    folder = tmp_path / "models"
    (folder / "sub").mkdir(parents=True)
    (folder / "tetrahedron.obj").write_text(TETRAHEDRON)
    (folder / "sub" / "pyramid.obj").write_text(PYRAMID)
    return folder


def files(root):
    """Every file under `root` but the logs (their times differ), by relative path."""
    return {
        p.relative_to(root).as_posix(): p.read_bytes()
        for p in sorted(root.rglob("*"))
        if p.is_file() and p.name != "log.jsonl"
    }


def test_the_same_files_as_the_cli_with_the_same_options(tmp_path, cli):
    source = models(tmp_path)
    summary = glint.dataset.render(source, tmp_path / "py", quiet=True, **OPTIONS)
    subprocess.run([str(cli), "dataset", str(source), "-o", str(tmp_path / "cli"), "-q", *FLAGS], check=True)
    made = files(tmp_path / "py")
    assert made == files(tmp_path / "cli")
    assert {"tetrahedron/images/0002.png", "sub_pyramid/depth/0000.exr", "tetrahedron/transforms.json"} <= set(made)
    assert (summary.done, summary.skipped, summary.failed, summary.views_rendered) == (2, 0, [], 6)
    log = [json.loads(line) for line in (tmp_path / "py" / "log.jsonl").read_text().splitlines()]
    assert [(e["object"], e["status"], e["rendered"]) for e in log] == [("sub_pyramid", "done", 3), ("tetrahedron", "done", 3)]


def test_a_second_run_resumes_and_a_changed_config_is_refused(tmp_path):
    source, out = models(tmp_path), tmp_path / "out"
    glint.dataset.render(source, out, quiet=True, **OPTIONS)
    seen = []
    again = glint.dataset.render(source, out, quiet=True, on_object=seen.append, **OPTIONS)
    assert (again.done, again.skipped, again.views_rendered, again.views_skipped) == (2, 2, 0, 6)
    assert [r["status"] for r in seen] == ["skipped", "skipped"]
    # One view's file gone: only that view is rendered again.
    (out / "tetrahedron" / "images" / "0001.png").unlink()
    third = glint.dataset.render(source, out, quiet=True, **OPTIONS)
    assert third.views_rendered == 0  # done.json still matches: the object is not read
    (out / "tetrahedron" / "done.json").unlink()
    fourth = glint.dataset.render(source, out, quiet=True, **OPTIONS)
    assert (fourth.views_rendered, fourth.views_skipped) == (1, 5)
    with pytest.raises(glint.SceneError, match="another config"):
        glint.dataset.render(source, out, quiet=True, **{**OPTIONS, "views": 4})


@pytest.mark.parametrize(
    "options, words",
    [
        ({"pattern": "spiral"}, "pattern: unknown value 'spiral'; use fibonacci, orbit, random, hemisphere"),
        ({"size": "64y"}, "size: must be WIDTHxHEIGHT or W, got '64y'"),
        ({"passes": ["rgb", "albedo"]}, "passes: unknown value 'albedo'"),
        ({"fov": [10, 20, 30]}, "fov: takes one value or MIN,MAX, got 3 values"),
        ({"shard": "2/2"}, "shard: must be I/N with 0 <= I < N, got '2/2'"),
        ({"views": -1}, "views: must be from 0"),
    ],
)
def test_bad_options_name_themselves_before_anything_renders(tmp_path, options, words):
    out = tmp_path / "out"
    with pytest.raises(ValueError, match=words.replace("(", r"\(").replace(")", r"\)")):
        glint.dataset.render(models(tmp_path), out, quiet=True, **options)
    assert not (out / "log.jsonl").exists()


def test_a_bad_file_fails_alone_and_the_run_goes_on(tmp_path):
    source = models(tmp_path)
    (source / "broken.obj").write_text("v 0 0 0\nf 1 2 3\n")
    summary = glint.dataset.render(source, tmp_path / "out", quiet=True, **OPTIONS)
    assert summary.done == 2
    [(path, message)] = summary.failed
    assert path.endswith("broken.obj") and "broken.obj" in message
    with pytest.raises(FileNotFoundError):
        glint.dataset.render(tmp_path / "nowhere", tmp_path / "out2", quiet=True)


def test_shards_split_the_objects(tmp_path):
    source = models(tmp_path)
    first = glint.dataset.render(source, tmp_path / "a", quiet=True, shard="0/2", **OPTIONS)
    second = glint.dataset.render(source, tmp_path / "b", quiet=True, shard=(1, 2), **OPTIONS)
    assert [r["id"] for r in first.objects] == ["sub_pyramid"]
    assert [r["id"] for r in second.objects] == ["tetrahedron"]


def test_a_dask_cluster_writes_the_same_files(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    source = models(tmp_path)
    local = glint.dataset.render(source, tmp_path / "local", quiet=True, **OPTIONS)
    with distributed.Client(processes=False, n_workers=2, threads_per_worker=1, dashboard_address=None) as client:
        remote = glint.dataset.render(source, tmp_path / "dask", quiet=True, client=client, **OPTIONS)
    assert files(tmp_path / "dask") == files(tmp_path / "local")
    assert [r["id"] for r in remote.objects] == [r["id"] for r in local.objects]
    assert (remote.done, remote.views_rendered) == (2, 6)
    assert len((tmp_path / "dask" / "log.jsonl").read_text().splitlines()) == 2


def test_a_dask_worker_killed_mid_run_loses_nothing(tmp_path):
    """Two worker processes; one is killed (SIGKILL) as the first object
    comes back. Dask gives its tasks to the other (and the nanny restarts
    it); an object cut mid-write is rendered again, its temporary files
    swept: the tree equals a single-process run's, byte for byte."""
    distributed = pytest.importorskip("dask.distributed")
    source = tmp_path / "models"
    source.mkdir()
    for k in range(8):
        (source / f"m{k}.obj").write_text(PYRAMID if k % 2 else TETRAHEDRON)
    options = {"views": 8, "size": 64, "samples": 2, "passes": ["rgb", "depth", "mask"]}
    glint.dataset.render(source, tmp_path / "local", quiet=True, **options)
    killed = []
    with distributed.LocalCluster(
        n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        victim = sorted(client.run(os.getpid).values())[0]

        def kill_one(result):
            if not killed:
                os.kill(victim, signal.SIGKILL)
                killed.append(result["id"])

        remote = glint.dataset.render(
            source, tmp_path / "dask", quiet=True, client=client, on_object=kill_one, **options
        )
    assert killed
    assert (remote.done, remote.failed) == (8, [])
    assert files(tmp_path / "dask") == files(tmp_path / "local")


def test_ray_distance_camera_normals_and_16_bit_colour_as_the_cli_writes_them(tmp_path, cli):
    source = models(tmp_path)
    passes = "rgb,distance,camera_normal,depth16"
    extra = {"views": 2, "size": 24, "samples": 1, "passes": passes, "bit_depth": 16}
    glint.dataset.render(source, tmp_path / "py", quiet=True, **extra)
    flags = ["--views", "2", "--size", "24", "--samples", "1", "--passes", passes]
    subprocess.run(
        [str(cli), "dataset", str(source), "-o", str(tmp_path / "cli"), "-q", *flags, "--bit-depth", "16"], check=True
    )
    made = files(tmp_path / "py")
    assert made == files(tmp_path / "cli")
    assert {"tetrahedron/distance/0001.exr", "tetrahedron/camera_normals/0000.exr"} <= set(made)
    # IHDR: bit depth 16, colour type 6 (RGBA) for colour, 0 (grey) for depth16.
    assert made["tetrahedron/images/0000.png"][24:26] == bytes([16, 6])
    assert made["tetrahedron/depth16/0001.png"][24:26] == bytes([16, 0])
    with pytest.raises(glint.SceneError, match="bit_depth: must be 8 or 16, got 12"):
        glint.dataset.render(source, tmp_path / "bad", quiet=True, bit_depth=12)
    # Views at distance 10 see depths up to 11 radii: more than 65535 steps of 1e-4.
    with pytest.raises(glint.SceneError, match="depth_scale: .* up to 11 radii"):
        glint.dataset.render(source, tmp_path / "bad", quiet=True, passes="depth16", radius=10)


def test_png_compression_random_lights_materials_and_bop_as_the_cli_writes_them(tmp_path, cli):
    source = models(tmp_path)
    extra = {"views": 3, "size": 24, "samples": 1, "passes": "rgb,mask", "png_compression": "best"}
    extra.update(materials=["brass", "chrome"], cameras="bop")
    lights = {"lights": "random", "light_count": (2, 4), "light_intensity": 0.7, "light_spread": 70, "light_tint": 0.3}
    glint.dataset.render(source, tmp_path / "py", quiet=True, **extra, **lights)
    flags = ["--views", "3", "--size", "24", "--samples", "1", "--passes", "rgb,mask", "--png-compression", "best"]
    flags += ["--lights", "random", "--light-count", "2,4", "--light-intensity", "0.7", "--light-spread", "70"]
    flags += ["--light-tint", "0.3", "--materials", "brass,chrome", "--cameras", "bop"]
    subprocess.run([str(cli), "dataset", str(source), "-o", str(tmp_path / "cli"), "-q", *flags], check=True)
    made = files(tmp_path / "py")
    assert made == files(tmp_path / "cli")
    record = json.loads(made["tetrahedron/lights.json"])
    assert json.loads(made["tetrahedron/done.json"])["material"] in ("brass", "chrome")
    assert {"tetrahedron/scene_camera.json", "tetrahedron/scene_gt.json"} <= set(made)
    # Each object draws its own lights (the seed mixes in the object's id).
    assert record != json.loads(made["sub_pyramid/lights.json"])
    for view in record["views"]:
        assert 2 <= len(view["lights"]) - 1 <= 4
        for light in view["lights"][1:]:
            assert 0.7 * 0.7 - 1e-6 <= min(light["color"]) <= max(light["color"]) <= 0.7 + 1e-6
    with pytest.raises(glint.SceneError, match="png_compression: unknown value"):
        glint.dataset.render(source, tmp_path / "bad", quiet=True, png_compression="zopfli")
    with pytest.raises(glint.SceneError, match="light_tint: must be in"):
        glint.dataset.render(source, tmp_path / "bad", quiet=True, lights="random", light_tint=2)


def test_a_progress_bar_with_tqdm(tmp_path, capsys):
    pytest.importorskip("tqdm")
    source = models(tmp_path)
    glint.dataset.render(source, tmp_path / "out", views=2, size=16, samples=1, passes="mask", progress=True)
    err = capsys.readouterr().err
    # tqdm's bar: both objects done, the views per second, each object's line.
    assert "2/2" in err and "views/s" in err, err
    assert "glint: tetrahedron: 2 views (2 rendered, 0 already there)" in err, err
    glint.dataset.render(source, tmp_path / "out2", views=1, size=16, samples=1, passes="mask", quiet=True)
    assert capsys.readouterr().err == ""
