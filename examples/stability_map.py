# %% [markdown]
# # A stability map from Python
#
# A small study of the spin damping c_phi against the tip stiffness k = k1 = k2, run with
# `softpinch.study`, its map drawn with matplotlib, one trajectory of it replayed and
# plotted, and the Hopf point c_phi* of the paper's grasp. (The notebook
# `stability_map.ipynb` is made from this script by `make_notebook.py`.)

# %%
import pathlib
import tempfile

import matplotlib.pyplot as plt  # inline in a notebook; without a display, to the files only
import numpy as np

import softpinch

print("softpinch", softpinch.__version__)
work = pathlib.Path(tempfile.mkdtemp(prefix="softpinch_example_"))

# %% [markdown]
# ## The study: 4 values of c_phi (0 and three decades) times 3 stiffnesses, 3 s each

# %%
study_file = work / "cphi_k.toml"
study_file.write_text(
    """
scenario = "paper"
[set]
t_end = 3.0
spin_rate0 = 5.0
[[axis]]
name = "c_phi"
values = [0.0, 1e-5, 1e-4, 1e-3]
[[axis]]
name = "k1"
tied = ["k2"]
values = [1e5, 2e5, 3e5]
"""
)
study = softpinch.study(str(study_file), out=work / "study", plot=False)
samples = study.samples
print(len(samples["sample"]), "samples;", dict(zip(*np.unique(samples["status"], return_counts=True))))

# %% [markdown]
# ## The map: the spin rate's RMS over the last second (log colour), per c_phi and k

# %%
c_values = np.unique(samples["c_phi"])
k_values = np.unique(samples["k1"])
rms = np.full((len(k_values), len(c_values)), np.nan)
for c, k, r in zip(samples["c_phi"], samples["k1"], samples["spin_rms_final"]):
    rms[np.searchsorted(k_values, k), np.searchsorted(c_values, c)] = r
fig, ax = plt.subplots(figsize=(6.5, 3.8), layout="constrained")
mesh = ax.imshow(np.log10(rms), origin="lower", aspect="auto", cmap="viridis")
ax.set_xticks(range(len(c_values)), [f"{c:g}" for c in c_values])
ax.set_yticks(range(len(k_values)), [f"{k:g}" for k in k_values])
ax.set_xlabel("c_phi [N m s]")
ax.set_ylabel("k1 = k2 [N/m^2]")
fig.colorbar(mesh, label="log10 spin RMS, last second [rad/s]")
fig.savefig(work / "map.png", dpi=100)
assert np.isfinite(rms).all()
plt.show()

# %% [markdown]
# ## One trajectory: the undamped sample keeps spinning (the paper's finding at c_phi = 0)

# %%
undamped = int(np.flatnonzero((samples["c_phi"] == 0) & (samples["k1"] == 3e5))[0])
damped = int(np.flatnonzero((samples["c_phi"] == 1e-3) & (samples["k1"] == 3e5))[0])
fig, ax = plt.subplots(figsize=(6.5, 3.2), layout="constrained")
for i, label in ((undamped, "c_phi = 0"), (damped, "c_phi = 1e-3")):
    run = study.replay(i)
    ax.plot(run.trajectory["t"], run.trajectory["spin_rate"], label=label)
ax.set_xlabel("t [s]")
ax.set_ylabel("spin rate [rad/s]")
ax.legend()
fig.savefig(work / "spin.png", dpi=100)
assert samples["spin_rms_final"][undamped] > 10 * samples["spin_rms_final"][damped]
plt.show()

# %% [markdown]
# ## The Hopf point c_phi*: below it the spin mode of the paper's X_d grows

# %%
eq = softpinch.equilibrium("paper")
st = softpinch.stability(eq)
hopf = st.hopf("c_phi")
print(st.verdict, "at c_phi = 1e-3: spin damping ratio", st.spin_mode["damping_ratio"], "; c_phi* =", hopf["c_phi_star"], "N m s")
assert hopf["status"] == "located" and hopf["c_phi_star"] > 0
