"""python -m bench.physics: print issue 9's figures (see report.py);
python -m bench.physics presets: the fitted presets' table (see presets.py)."""

import sys

if sys.argv[1:] == ["presets"]:
    from bench.physics.presets import main
else:
    from bench.physics.report import main

main()
