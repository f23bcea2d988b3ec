"""Writes stability_map.ipynb from stability_map.py: each "# %%" block a cell ("# %% [markdown]"
blocks as text), outputs stripped. Run it after editing the script; the test runs both."""

import json
import pathlib
import re

here = pathlib.Path(__file__).parent
source = (here / "stability_map.py").read_text()
cells = []
for block in re.split(r"^# %%", source, flags=re.M)[1:]:
    head, _, body = block.partition("\n")
    body = body.strip("\n")
    if head.strip() == "[markdown]":
        text = "\n".join(line[2:] if line.startswith("# ") else line.lstrip("#") for line in body.splitlines())
        cells.append({"cell_type": "markdown", "metadata": {}, "source": text.splitlines(keepends=True)})
    else:
        cells.append({"cell_type": "code", "execution_count": None, "metadata": {}, "outputs": [],
                      "source": body.splitlines(keepends=True)})
nb = {"cells": cells,
      "metadata": {"kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
                   "language_info": {"name": "python"}},
      "nbformat": 4, "nbformat_minor": 5}
for i, c in enumerate(nb["cells"]):
    c["id"] = f"cell-{i}"
(here / "stability_map.ipynb").write_text(json.dumps(nb, indent=1) + "\n")
