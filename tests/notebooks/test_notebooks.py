"""Every notebook in notebooks/ runs top to bottom, with warnings as errors.

The kernel is this interpreter (a kernel spec written on the fly into a temporary folder, so no
``ipykernel install`` is needed and the notebook sees exactly the environment under test). A
first cell, not saved, turns warnings into errors. The notebooks run in their own folder, so
paths like ``../vehicles`` work; reports they write go to a temporary folder (``ROCKETLIN_REPORTS``).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))

nbformat = pytest.importorskip(
    "nbformat", reason="nbformat is a test dependency (pip install -e '.[test]')"
)
nbclient = pytest.importorskip(
    "nbclient", reason="nbclient is a test dependency (pip install -e '.[test]')"
)
pytest.importorskip("ipykernel", reason="ipykernel is a test dependency (pip install -e '.[test]')")

WARNINGS_AS_ERRORS = "import warnings\nwarnings.simplefilter('error')"


def _kernel_manager(folder: Path):
    """A KernelManager for a kernel spec that runs ``sys.executable -m ipykernel_launcher``."""
    from jupyter_client.kernelspec import KernelSpecManager
    from jupyter_client.manager import KernelManager

    spec_dir = folder / "kernels" / "rocketlin-test"
    spec_dir.mkdir(parents=True)
    spec = {
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "rocketlin test kernel",
        "language": "python",
    }
    (spec_dir / "kernel.json").write_text(json.dumps(spec))
    ksm = KernelSpecManager(kernel_dirs=[str(folder / "kernels")])
    return KernelManager(kernel_name="rocketlin-test", kernel_spec_manager=ksm)


def test_there_is_a_quickstart_notebook():
    assert (ROOT / "notebooks" / "01_quickstart.ipynb") in NOTEBOOKS


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_runs_with_warnings_as_errors(path, tmp_path, monkeypatch):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    nb.cells.insert(0, nbformat.v4.new_code_cell(WARNINGS_AS_ERRORS))
    monkeypatch.setenv("ROCKETLIN_REPORTS", str(tmp_path / "reports"))
    client = nbclient.NotebookClient(
        nb,
        km=_kernel_manager(tmp_path),
        timeout=300,
        allow_errors=False,
        resources={"metadata": {"path": str(path.parent)}},
    )
    client.execute()
    errors = [
        o
        for c in nb.cells
        if c.cell_type == "code"
        for o in c.get("outputs", [])
        if o.output_type == "error"
    ]
    assert errors == []
    stderr = [o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
              if o.output_type == "stream" and o.get("name") == "stderr"]  # fmt: skip
    assert not any("Warning" in s for s in stderr), stderr
