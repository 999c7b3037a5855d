# haze.fit against `haze fit`: the same coefficients, the same function, the same error texts.
import json
import subprocess

import numpy as np
import pytest

import haze

if not hasattr(haze, "fit"):
    pytest.skip("haze built without haze fit (-DHAZE_FIT=OFF)", allow_module_level=True)


@pytest.mark.parametrize("profile,tol", [("ies_1986_rotational.ies", 0.01), ("spot_lower_hemisphere.ies", 1e-3),
                                         ("profile_rotational.csv", 0.02)])
def test_fit_equals_haze_fit(source_dir, haze_binary, tmp_path, profile, tol):
    path = source_dir / "tests" / "fit" / "data" / profile
    out = tmp_path / "fit.json"
    run = subprocess.run([str(haze_binary), "fit", str(path), "-o", str(out), "--tol", str(tol)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    written = json.loads(out.read_text())
    d, report = haze.fit(str(path), tol=tol)
    assert report["legendre"] == written["legendre_b"]  # bit for bit
    assert report["order"] == written["order"] == d.order
    assert d.intensity == written["intensity"]["watt_per_sr"]
    assert report["rms_error"] <= tol or not report["met_tolerance"]
    x = np.linspace(-1, 1, 401)
    np.testing.assert_array_equal(d(x), haze.Distribution({"file": str(out)})(x))
    # The report's profile: angles from 0 to 180 degrees with the values fitted.
    assert report["theta_deg"][0] == 0 and report["theta_deg"][-1] == 180
    assert report["value"].shape == report["theta_deg"].shape and report["value"].max() == report["peak"]
    assert json.loads(report["json"])["legendre_b"] == written["legendre_b"]


def test_fit_errors_carry_haze_fit_text(haze_binary, tmp_path):
    bad = tmp_path / "bad.ies"
    bad.write_text("IESNA:LM-63-2002\nTILT=NONE\n1 1000 1 3 1 1 2 0.5 0.5 0\n1 1 100\n0 90 180\n0\n100 50\n")
    run = subprocess.run([str(haze_binary), "fit", str(bad), "-o", str(tmp_path / "o.json")],
                         capture_output=True, text=True)
    assert run.returncode == 1
    prefix = "haze fit: error: "
    assert run.stderr.startswith(prefix)
    with pytest.raises(haze.Error) as e:
        haze.fit(str(bad))
    assert prefix + str(e.value) == run.stderr.rstrip("\n")
    with pytest.raises(haze.Error):
        haze.fit(str(tmp_path / "missing.ies"))
    with pytest.raises(haze.Error, match="tol"):
        haze.fit(str(bad), tol=0)
