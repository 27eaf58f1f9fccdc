"""The names of Godot's filtered wind (docs/calibration.md, "Wind steps"), shared by the shader
(the target) and the driver (the package).

A global cannot be overridden per material or object, so an effect whose motion the drivers
filter also declares the instance uniform FILTERED_WIND, which the driver sets on each
instance given to `filter_wind()`; its default's w < 0 (a wind's w, the gust frequency, never
is) reads the global instead, so an instance nobody filters draws the wind as set. The
displacement reads the choice, the local FILTERED.
"""

FILTERED_WIND = "sway_filtered_wind"
FILTERED = "sway_wind_now"
