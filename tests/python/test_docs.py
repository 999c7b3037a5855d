# The example of docs/python.md runs from the checkout and prints what it says.
import contextlib
import io
import os
import re



def test_python_md_example_runs(source_dir):
    text = (source_dir / "docs" / "python.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) == 1
    code = blocks[0]
    assert len(code.strip().splitlines()) < 30
    out = io.StringIO()
    cwd = os.getcwd()
    os.chdir(source_dir)
    try:
        with contextlib.redirect_stdout(out):
            exec(compile(code, "docs/python.md", "exec"), {})
    finally:
        os.chdir(cwd)
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("boundaries per ray: mean ")
    # The fence's gaps: most rays of the band cross many boundaries, and sampled:16 misses some.
    mean = float(re.search(r"mean ([0-9.]+)", lines[0]).group(1))
    assert 5 < mean < 25
    missed = float(re.search(r"misses per ray: ([-0-9.]+)", out.getvalue()).group(1))
    assert missed > 1
    assert "nan" not in out.getvalue() and "inf" not in out.getvalue()
