"""docs/figures/cms_psd.png: PSD at the casing above a bearing with an outer-race spall, fidelity lpm
against cms with both virtual sensors (the seed's Figure 10 comparison).

    python docs/figures/cms_psd.py        # ~1 minute once the casing and its modes are cached
"""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from scipy.signal import welch

from datagen.machines.load import load_machine
from datagen.sim.simulate import Settings, default_scenario, simulate

machine = load_machine("unsw_spur_gearbox")
scenario = default_scenario(machine, "bearing_outer_race")
runs = {"lpm (34 DOF)": Settings(), "cms, recovery (188 DOF)": Settings(fidelity="cms"),
        "cms, impulse response": Settings(fidelity="cms", virtual_sensor="impulse_response")}
fig, ax = plt.subplots(figsize=(9, 4.5))
for label, settings in runs.items():
    rec = simulate(machine, scenario, 4.0, 4, settings)
    f, p = welch(rec.accel["casing_above_output_de"], rec.fs, nperseg=4096)
    ax.plot(f / 1e3, 10 * np.log10(p), lw=0.8, label=label)
ax.set(xlabel="frequency (kHz)", ylabel="PSD (dB re 1 (m/s²)²/Hz)", xlim=(0, 20),
       title="UNSW gearbox, 1 mm outer-race spall on output_de, 10 Hz, 50 N·m: sensor above the bearing")
ax.grid(alpha=0.3)
ax.legend()
fig.tight_layout()
fig.savefig(Path(__file__).with_suffix(".png"), dpi=120)
