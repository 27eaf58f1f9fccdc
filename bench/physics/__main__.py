"""python -m bench.physics: print issue 9's figures (see report.py);
python -m bench.physics presets: the fitted presets' table (see presets.py);
python -m bench.physics --game: issue 24's game scenarios, today's terms (see game_report.py)."""

import sys

if sys.argv[1:] == ["presets"]:
    from bench.physics.presets import main
elif sys.argv[1:] == ["--game"]:
    from bench.physics.game_report import main
else:
    from bench.physics.report import main

main()
