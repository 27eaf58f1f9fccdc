"""Back ends: the shared printer, the variant interface, the target contract (`target.py`)
and rendering; the targets themselves live in `swaygen.targets`, one module each."""
