"""`talus plot` as a package: common (tables, manifest, geometry), run, study, calibration; tools/talus_plot.py is its command."""
