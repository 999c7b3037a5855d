# haze.segments, haze.Phase and haze.Distribution against the haze binary: the same numbers as
# `haze airlight` bit for bit on the rows of the mpmath table, and its error messages.
import json
import math
import subprocess

import numpy as np
import pytest

import haze


def airlight(binary, queries):
    """The result lines of `haze airlight` for the query dicts."""
    text = "".join(json.dumps(q) + "\n" for q in queries)
    run = subprocess.run([str(binary), "airlight"], input=text, capture_output=True, text=True)
    return [json.loads(line) for line in run.stdout.splitlines()]


def reference_rows(source_dir, name="segments.jsonl"):
    path = source_dir / "tests" / "airlight" / "reference" / name
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def t_of(v):
    return math.inf if v == "inf" else float(v)


def query_of(row, method=None, tol=None):
    q = {k: row[k] for k in ("eye", "dir", "t0", "t1", "light", "medium")}
    if method is not None:
        q["method"] = method
    if tol is not None:
        q["tol"] = tol
    return q


@pytest.mark.parametrize("method,tol", [("closed-form", None), ("closed-form", 1e-6), ("graded", 1e-8),
                                        ("gauss:16", None)])
def test_every_reference_row_is_bit_identical_to_haze_airlight(source_dir, haze_binary, method, tol):
    rows = reference_rows(source_dir)
    assert len(rows) > 1000
    cli = airlight(haze_binary, [query_of(r, method, tol) for r in rows])
    assert len(cli) == len(rows)
    mismatches = 0
    for row, out in zip(rows, cli):
        assert "error" not in out, out
        L, B = haze.segments(row["eye"], row["dir"], t_of(row["t0"]), t_of(row["t1"]), light=row["light"],
                             medium=row["medium"], method=method, tol=tol)
        assert L.shape == (1,) and B.shape == (1,)
        # Bit for bit: JSON's shortest round-trip decimal reads back as the very double.
        if L[0].hex() != float(out["L"]).hex() or B[0].hex() != float(out["bound"]).hex():
            mismatches += 1
    assert mismatches == 0


def test_one_light_many_rays_in_one_call(source_dir, haze_binary):
    rows = reference_rows(source_dir)
    light, medium = rows[500]["light"], rows[500]["medium"]
    eye = np.array([r["eye"] for r in rows])
    dirs = np.array([r["dir"] for r in rows])
    t0 = np.array([t_of(r["t0"]) for r in rows])
    t1 = np.array([t_of(r["t1"]) for r in rows])
    assert np.isinf(t1).any() and np.isfinite(t1).any()
    L, B = haze.segments(eye, dirs, t0, t1, light=light, medium=medium)
    assert L.shape == (len(rows),) and np.all(np.isfinite(L)) and np.all(np.isfinite(B))
    assert np.all(L <= B * (1 + 1e-12) + 1e-300)
    queries = [dict(query_of(r), light=light, medium=medium) for r in rows]
    cli = airlight(haze_binary, queries)
    np.testing.assert_array_equal(L, np.array([c["L"] for c in cli]))
    np.testing.assert_array_equal(B, np.array([c["bound"] for c in cli]))
    # Broadcasting one eye over many directions gives the same values as repeating it.
    L1, _ = haze.segments(eye[7], dirs[:50], 0.0, np.inf, light=light, medium=medium)
    L2, _ = haze.segments(np.repeat(eye[7:8], 50, axis=0), dirs[:50], np.zeros(50), np.full(50, np.inf),
                          light=light, medium=medium)
    np.testing.assert_array_equal(L1, L2)


BAD_QUERIES = [
    ({"intensity": 1}, {"sigma_s": 0.1}, None),                                  # no light position
    ({"position": [0, 1, 0]}, {"sigma_s": -1}, None),                            # negative sigma_s
    ({"position": [0, 1, 0], "distribution": {"spot": 3}}, {"sigma_s": 0.1}, None),  # odd spot
    ({"position": [0, 1, 0]}, {"sigma_s": 0.1, "phase": {"hg": 1.5}}, None),     # g out of range
    ({"position": [0, 1, 0], "colour": 1}, {"sigma_s": 0.1}, None),              # unknown key
    ({"position": [0, 1, 0]}, {"sigma_s": 0.1}, "raymarch:x"),                   # bad method
    ({"position": [0, 1, 0]}, {"sigma_s": 0.1}, "gauss:8+tol"),                  # tol on gauss
]


@pytest.mark.parametrize("light,medium,method", BAD_QUERIES)
def test_bad_queries_raise_haze_error_with_the_cli_text(haze_binary, light, medium, method):
    q = {"eye": [0, 0, 0], "dir": [1, 0, 0], "t1": 5, "light": light, "medium": medium}
    kwargs = {}
    if method == "gauss:8+tol":
        q["method"], q["tol"] = "gauss:8", 1e-6
        kwargs = {"method": "gauss:8", "tol": 1e-6}
    elif method is not None:
        q["method"] = method
        kwargs = {"method": method}
    (out,) = airlight(haze_binary, [q])
    prefix = "<stdin>:1: error: "
    assert out["error"].startswith(prefix), out
    with pytest.raises(haze.Error) as e:
        haze.segments([0, 0, 0], [1, 0, 0], 0.0, 5.0, light=light, medium=medium, **kwargs)
    assert str(e.value) == out["error"][len(prefix):]
    assert isinstance(e.value, ValueError)


def test_bad_rows_name_the_row():
    light, medium = {"position": [0, 1, 0]}, {"sigma_s": 0.1}
    with pytest.raises(haze.Error, match=r"^row 2: t1: must be ≥ t0"):
        haze.segments(np.zeros((3, 3)), [1, 0, 0], [0, 0, 3], [1, 1, 1], light=light, medium=medium)
    with pytest.raises(haze.Error, match=r"^row 0: dir: must not be the zero vector"):
        haze.segments([0, 0, 0], [0, 0, 0], 0, 1, light=light, medium=medium)
    with pytest.raises(haze.Error, match=r"^row 1: t0: expected a finite number"):
        haze.segments([0, 0, 0], [1, 0, 0], [0, np.nan], 1, light=light, medium=medium)
    with pytest.raises(haze.Error, match="same number of rows"):
        haze.segments(np.zeros((3, 3)), np.ones((2, 3)), 0, 1, light=light, medium=medium)
    with pytest.raises(haze.Error, match=r"shape \(n, 3\)"):
        haze.segments(np.zeros((3, 2)), [1, 0, 0], 0, 1, light=light, medium=medium)


def test_phase_and_distribution_evaluate_the_grammar_on_arrays():
    mu = np.linspace(-1, 1, 201)
    rayleigh = haze.Phase("rayleigh")
    np.testing.assert_allclose(rayleigh(mu), 3 / (16 * np.pi) * (1 + mu**2), rtol=1e-14, atol=0)
    iso = haze.Phase({"legendre": [1.0]})
    np.testing.assert_allclose(iso(mu), np.full_like(mu, 1 / (4 * np.pi)), rtol=1e-15)
    # Truncated Henyey-Greenstein at tol 1e-4: within its tolerance of the exact function where
    # that is small, and normalised (∫Φ dω = 2π ∫Φ dμ = 1).
    g = 0.8
    hg = haze.Phase({"hg": g, "tol": 1e-4})
    assert hg.order > 8
    exact = (1 - g * g) / (4 * np.pi * (1 + g * g - 2 * g * mu) ** 1.5)
    x, w = np.polynomial.legendre.leggauss(200)  # exact for the polynomial (order < 400)
    assert hg.order < 400 and abs(2 * np.pi * np.dot(w, hg(x)) - 1) < 1e-12
    assert np.max(np.abs(hg(mu) - exact)) < 1e-3 * exact.max()
    spot = haze.Distribution({"spot": 10})
    np.testing.assert_allclose(spot(mu), mu**10, rtol=1e-13, atol=1e-15)  # max D = 1
    cone = haze.Distribution({"spot": 2, "cutoff": 0.5})
    np.testing.assert_array_equal(cone(np.array([0.25, 0.49])), [0.0, 0.0])
    np.testing.assert_allclose(cone(np.array([0.5, 0.9, 1.0])), [0.25, 0.81, 1.0], rtol=1e-14)
    assert spot.intensity is None and spot.order == 10
    # Any shape in, the same shape out.
    grid = np.linspace(-1, 1, 12).reshape(3, 4)
    assert spot(grid).shape == (3, 4)
    with pytest.raises(haze.Error, match=r"in \[-1, 1\]"):
        spot(np.array([0.0, 1.5]))


def test_distribution_files_in_haze_fit_format(source_dir):
    path = source_dir / "tests" / "fuzz" / "corpus" / "distribution_file" / "light.json"
    d = haze.Distribution({"file": str(path)})  # legendre_b [1, 0.6, 0.2], 1 W/sr
    x = np.linspace(-1, 1, 101)
    np.testing.assert_allclose(d(x), 1 + 0.6 * x + 0.2 * (3 * x * x - 1) / 2, rtol=1e-14, atol=1e-15)
    assert d.intensity == 1.0 and d.order == 2


def test_bad_distributions_raise_haze_error(haze_binary, tmp_path):
    for bad in [{"spot": 3}, {"legendre": []}, {"spot": 2, "cutoff": 1.5}, "searchlight", 7]:
        q = {"eye": [0, 0, 0], "dir": [1, 0, 0], "light": {"position": [0, 1, 0], "distribution": bad},
             "medium": {"sigma_s": 0.1}}
        (out,) = airlight(haze_binary, [q])
        with pytest.raises(haze.Error) as e:
            haze.Distribution(bad)
        # The query names the key path light.distribution, the object its own "distribution".
        assert "light." + str(e.value) == out["error"][len("<stdin>:1: error: "):]
    broken = tmp_path / "fit.json"
    broken.write_text('{"legendre_b": [1, 0,\n  oops]}\n')
    with pytest.raises(haze.Error, match=r"fit\.json\" at line 2, column 3: "):
        haze.Distribution({"file": str(broken)})
    with pytest.raises(haze.Error):
        haze.Phase({"hg": 0.5, "order": -1})
    with pytest.raises(haze.Error, match="expected JSON-like values"):
        haze.Phase({"hg": object()})
