"""lidarad's experiment layer (issue 13): experiment files (analysis.experiment), the sweep runner
(analysis.run), tables (analysis.tables) and the run-directory reader (analysis.rundir). Run with
Debian's /usr/bin/python3 (numpy, PyYAML) from the repository root: python3 -m analysis.run ..."""
