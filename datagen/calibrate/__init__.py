"""``datagen calibrate``: a machine fitted to measured healthy recordings of it.

One concept per module: :mod:`~datagen.calibrate.speed` (shaft speed from a tacho or the spectrum),
:mod:`~datagen.calibrate.spectrum` (Welch PSDs, smoothing, residuals per band),
:mod:`~datagen.calibrate.background` (coloured noise and sensor floor in closed form, line
amplitudes), :mod:`~datagen.calibrate.path` (the transfer path's modes and each recording's
background fitted to the PSDs), :mod:`~datagen.calibrate.ranges` (randomization ranges covering a
spread); these are pure functions of arrays. :mod:`~datagen.calibrate.pipeline` reads a dataset,
simulates the machine and runs the fits; :mod:`~datagen.calibrate.outputs` writes the calibrated
machine and a manifest, :mod:`~datagen.calibrate.report` the report. See docs/calibrate.md.
"""
