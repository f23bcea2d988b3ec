"""Runs a notebook top to bottom headless (nbclient, the python3 kernel of this
interpreter); any cell's error fails with the cell and its traceback. With a second argument
N, at least N cells must show a figure inline (an image/png output): the kernel's own
backend draws them, so MPLBACKEND is not passed on."""

import os
import sys

import nbclient
import nbformat

os.environ.setdefault("PYDEVD_DISABLE_FILE_VALIDATION", "1")  # the kernel's debugger note
os.environ.pop("MPLBACKEND", None)  # the kernel's inline backend, as in Jupyter
nb = nbformat.read(sys.argv[1], as_version=4)
for cell in nb.cells:
    if cell.cell_type == "code" and (cell.get("outputs") or cell.get("execution_count")):
        sys.exit(f"{sys.argv[1]}: outputs are not stripped (run examples/make_notebook.py)")
client = nbclient.NotebookClient(nb, timeout=600, kernel_name="python3")
try:
    client.execute()
except nbclient.exceptions.CellExecutionError as e:
    sys.exit(f"{sys.argv[1]}: a cell failed:\n{e}")
figures = sum(any("image/png" in o.get("data", {}) for o in c.get("outputs", [])) for c in nb.cells)
if len(sys.argv) > 2 and figures < int(sys.argv[2]):
    sys.exit(f"{sys.argv[1]}: {figures} cells show a figure inline, fewer than {sys.argv[2]}")
print(f"{sys.argv[1]}: {sum(c.cell_type == 'code' for c in nb.cells)} code cells ran, {figures} show a figure")
