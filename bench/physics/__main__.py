"""python -m bench.physics: print issue 9's figures (see report.py);
python -m bench.physics presets [--before]: the fitted presets' table (see presets.py);
python -m bench.physics --game: issue 24's game scenarios, the refitted materials (game_report.py);
python -m bench.physics --game --before: the same, the materials as issue 24 found them."""

import sys

if sys.argv[1:2] == ["presets"] and sys.argv[2:] in ([], ["--before"]):
    from functools import partial

    from bench.physics.presets import main

    main = partial(main, before=sys.argv[2:] == ["--before"])
elif sys.argv[1:2] == ["--game"] and sys.argv[2:] in ([], ["--before"]):
    from functools import partial

    from bench.physics.game_report import main

    main = partial(main, before=sys.argv[2:] == ["--before"])
else:
    from bench.physics.report import main

main()
