# haze.load_scene and Scene.render against `haze render`: the same channels with the same
# float32 values as its EXR (read back through haze.read_image, haze's own OpenImageIO module),
# scene errors with the same text, and Ctrl-C.
import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import haze


def cli_render(binary, scene, out, *options):
    run = subprocess.run([str(binary), "render", str(scene), "-o", str(out), "-q", *options],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return haze.read_image(str(out))


@pytest.mark.parametrize("scene,crop,options", [
    ("default.toml", (96, 160, 64, 128), {}),
    ("fence.toml", (160, 288, 192, 256), {"shadows": "sampled:8"}),
    ("searchlight.toml", (100, 164, 80, 144), {"spp": 4, "method": "graded:1e-6"}),
])
def test_render_equals_haze_render_exr(source_dir, haze_binary, tmp_path, scene, crop, options):
    path = source_dir / "scenes" / scene
    args = ["--crop", ",".join(map(str, crop))]
    for k, v in options.items():
        args += ["--" + k, str(v)]
    exr = cli_render(haze_binary, path, tmp_path / "cli.exr", *args)
    s = haze.load_scene(str(path))
    frame = s.render(crop=crop, **options)
    assert set(frame) == set(exr), (sorted(frame), sorted(exr))
    for name in ("R", "G", "B", "medium.G", "surface.G", "Z", "lit_intervals", "lit_fraction.L0",
                 "shadow_boundaries.L0"):
        assert name in frame
    w, h = crop[1] - crop[0], crop[3] - crop[2]
    for name, a in frame.items():
        assert a.dtype == np.float32 and a.shape == (h, w), name
        np.testing.assert_array_equal(a, exr[name], err_msg=name)
    # Not a blank image: the medium glows and the values are finite.
    assert frame["medium.G"].max() > 0
    assert np.all(np.isfinite(frame["R"]))


def test_crop_reproduces_the_full_frame(source_dir):
    s = haze.load_scene(str(source_dir / "scenes" / "searchlight.toml"))
    assert s.resolution == (320, 240) and s.lights >= 1
    full = s.render()
    part = s.render(crop=(40, 72, 100, 116))
    for name in full:
        np.testing.assert_array_equal(part[name], full[name][100:116, 40:72], err_msg=name)


def test_scene_errors_carry_haze_render_text(haze_binary, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[camera]\nvfov = "wide"\n\n[[light]]\nposition = [0, 1, 0]\n')
    run = subprocess.run([str(haze_binary), "render", str(bad), "-o", str(tmp_path / "x.exr"), "-q"],
                         capture_output=True, text=True)
    assert run.returncode == 1
    with pytest.raises(haze.Error) as e:
        haze.load_scene(str(bad))
    assert str(e.value) == run.stderr.rstrip("\n")
    assert str(e.value).startswith(f"{bad}:2:8: error:")
    for text in ["", "[[light]]\nposition = [0, 1, 0]\nbrightness = 3\n", "[medium]\nphase = {hg = 2}\n"]:
        bad.write_text(text)
        with pytest.raises(haze.Error, match="error"):
            haze.load_scene(str(bad))
    with pytest.raises(haze.Error):
        haze.load_scene(str(tmp_path / "missing.toml"))


def test_bad_render_options_raise(source_dir):
    s = haze.load_scene(str(source_dir / "scenes" / "default.toml"))
    with pytest.raises(haze.Error, match="nope"):
        s.render(method="nope")
    with pytest.raises(haze.Error):
        s.render(shadows="sampled:0")
    with pytest.raises(haze.Error):
        s.render(crop=(0, 10, 0, 100000))
    with pytest.raises(haze.Error, match="four integers"):
        s.render(crop=(0, 10))
    with pytest.raises(haze.Error):
        s.render(spp=0)


def test_ctrl_c_stops_a_render(source_dir):
    # A render of minutes, interrupted after half a second by SIGINT: KeyboardInterrupt soon after.
    code = textwrap.dedent(f"""
        import os, signal, threading, time, haze
        s = haze.load_scene({str(source_dir / "scenes" / "stage.toml")!r})
        threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        start = time.monotonic()
        try:
            s.render(spp=64, threads=1)
            print("finished")
        except KeyboardInterrupt:
            print("interrupted %.3f" % (time.monotonic() - start))
    """)
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                         env=dict(os.environ))
    assert run.returncode == 0, run.stderr
    word, seconds = run.stdout.split()
    assert word == "interrupted"
    assert 0.4 < float(seconds) < 30 and math.isfinite(float(seconds))
