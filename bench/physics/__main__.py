"""python -m bench.physics: print issue 9's figures (see report.py)."""

from bench.physics.report import main

main()
